//! The interface operator H: consistency (exact for linear fields), conservation of force and
//! power, and rejection of points outside the plate.

use solid_fem::interface::InterfaceOperator;
use solid_fem::mesh::PlateMesh;
use solid_fem::{FemError, FemParams, FemSolid, MeshParams, PlateGeometry, SolidParticipant};

fn mesh() -> PlateMesh {
    PlateMesh::new(&PlateGeometry::turek_hron(), &MeshParams::new(8, 2)).unwrap()
}

/// Points filling the plate like SPH dummy particles: a grid of spacing `dx` offset by `dx/2`
/// from the edges, plus points on the three free edges and at the tip corners.
fn plate_points(dx: f64) -> Vec<[f64; 2]> {
    let g = PlateGeometry::turek_hron();
    let mut points = Vec::new();
    let (y0, y1) = (0.19, 0.21);
    let mut y = y0 + 0.5 * dx;
    while y < y1 {
        let mut x = g.clamp_x(y) + 0.5 * dx;
        while x < g.tip_x() {
            points.push([x, y]);
            x += dx;
        }
        y += dx;
    }
    for k in 0..=20 {
        let x = 0.26 + 0.34 * k as f64 / 20.0;
        points.push([x, y0]);
        points.push([x, y1]);
    }
    points.extend([[0.6, y0], [0.6, 0.2], [0.6, y1], [0.6, 0.2037]]);
    points
}

#[test]
fn interpolation_is_exact_for_linear_fields() {
    let mesh = mesh();
    let points = plate_points(0.0041);
    let h = InterfaceOperator::new(&mesh, &points).unwrap();
    // w(X) = c + A X, one linear field per component.
    let field = |x: [f64; 2]| {
        [
            0.3 - 1.7 * x[0] + 0.4 * x[1],
            -0.2 + 0.9 * x[0] + 2.3 * x[1],
        ]
    };
    let nodal: Vec<f64> = mesh.nodes.iter().flat_map(|&x| field(x)).collect();
    let mut out = vec![[0.0; 2]; points.len()];
    h.interpolate(&nodal, &mut out);
    for (p, o) in points.iter().zip(&out) {
        let w = field(*p);
        assert!(
            (o[0] - w[0]).abs() < 1e-13 && (o[1] - w[1]).abs() < 1e-13,
            "{p:?}"
        );
    }
    // And the point recovers its own reference position X_p = Σ H_pa X_a.
    let coords: Vec<f64> = mesh.nodes.iter().flat_map(|&x| x).collect();
    h.interpolate(&coords, &mut out);
    for (p, o) in points.iter().zip(&out) {
        assert!((o[0] - p[0]).abs() < 1e-14 && (o[1] - p[1]).abs() < 1e-14);
    }
}

#[test]
fn nodal_forces_conserve_total_force_and_power() {
    let mesh = mesh();
    let points = plate_points(0.005);
    let h = InterfaceOperator::new(&mesh, &points).unwrap();
    let forces: Vec<[f64; 2]> = (0..points.len())
        .map(|i| {
            let s = i as f64;
            [(0.37 * s).sin() - 0.2, (1.3 * s).cos() * 0.7]
        })
        .collect();
    let mut nodal = vec![0.0; 2 * mesh.n_nodes()];
    h.add_nodal_forces(&forces, &mut nodal);
    let sum_points = forces
        .iter()
        .fold([0.0; 2], |s, f| [s[0] + f[0], s[1] + f[1]]);
    let sum_nodes: [f64; 2] = [
        nodal.iter().step_by(2).sum(),
        nodal.iter().skip(1).step_by(2).sum(),
    ];
    let scale: f64 = forces.iter().map(|f| f[0].abs() + f[1].abs()).sum();
    for d in 0..2 {
        assert!((sum_points[d] - sum_nodes[d]).abs() < 1e-14 * scale);
    }
    // Power: Σ_a f_a · v_a = Σ_p F_p · v_p for any nodal velocity field v_p = H v.
    let v: Vec<f64> = (0..nodal.len()).map(|i| (0.11 * i as f64).sin()).collect();
    let mut v_points = vec![[0.0; 2]; points.len()];
    h.interpolate(&v, &mut v_points);
    let p_nodes: f64 = nodal.iter().zip(&v).map(|(f, v)| f * v).sum();
    let p_points: f64 = forces
        .iter()
        .zip(&v_points)
        .map(|(f, v)| f[0] * v[0] + f[1] * v[1])
        .sum();
    assert!(
        (p_nodes - p_points).abs() < 1e-13 * scale,
        "{p_nodes} vs {p_points}"
    );
}

#[test]
fn points_outside_the_plate_are_rejected_with_their_index() {
    let mesh = mesh();
    for (bad, what) in [
        ([0.45, 0.2101], "above the top edge"),
        ([0.6001, 0.2], "beyond the tip"),
        ([0.2499, 0.2], "inside the cylinder"),
        ([0.1, 0.1], "far away"),
        ([f64::NAN, 0.2], "not a number"),
    ] {
        let points = vec![[0.4, 0.2], [0.5, 0.195], bad];
        let err = InterfaceOperator::new(&mesh, &points).unwrap_err();
        assert!(
            matches!(err, FemError::PointOutsidePlate { index: 2, .. }),
            "{what}: {err:?}"
        );
        assert!(err.to_string().contains("outside the plate"), "{err}");
    }
}

#[test]
fn participant_checks_setup_and_array_sizes() {
    let params = FemParams::csm3().with_mesh(6, 1);
    let mut solid = FemSolid::new(&params).unwrap();
    assert!(matches!(solid.advance(0.01, &[]), Err(FemError::NotSetUp)));
    solid.setup(&[[0.5, 0.2], [0.6, 0.2]]).unwrap();
    assert_eq!(solid.n_points(), 2);
    let err = solid.advance(0.01, &[[0.0, 0.0]]).unwrap_err();
    assert!(matches!(
        err,
        FemError::InterfaceSize {
            expected: 2,
            got: 1,
            ..
        }
    ));
    assert!(solid.setup(&[[0.7, 0.2]]).is_err());
}

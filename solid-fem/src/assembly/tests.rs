//! Checks that catch almost every assembly bug: tangent against finite differences, symmetry,
//! objectivity, load sums, patch test.

use super::*;
use crate::material::StVenantKirchhoff;
use crate::params::{MeshParams, PlateGeometry};

/// Small deterministic generator (xorshift64*), uniform in [−1, 1).
pub(crate) struct Rng(u64);

impl Rng {
    pub(crate) fn new(seed: u64) -> Self {
        Self(seed.max(1))
    }
    pub(crate) fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let bits = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11;
        2.0 * (bits as f64 / (1u64 << 53) as f64) - 1.0
    }
}

fn setup(nx: usize, ny: usize) -> (PlateMesh, Assembler, StVenantKirchhoff) {
    let mesh = PlateMesh::new(&PlateGeometry::turek_hron(), &MeshParams::new(nx, ny)).unwrap();
    let assembler = Assembler::new(&mesh);
    (
        mesh,
        assembler,
        StVenantKirchhoff::from_shear_poisson(0.5e6, 0.4),
    )
}

/// Random displacement on the free dofs, amplitude `amp` \[m\] (clamped dofs zero).
fn random_state(assembler: &Assembler, amp: f64, seed: u64) -> Vec<f64> {
    let mut rng = Rng::new(seed);
    let dofs = assembler.dofs();
    let mut u = vec![0.0; dofs.n_full()];
    for (i, ui) in u.iter_mut().enumerate() {
        if dofs.free_index(i).is_some() {
            *ui = amp * rng.uniform();
        }
    }
    u
}

fn dense(assembler: &Assembler, values: &[f64]) -> Vec<Vec<f64>> {
    let n = assembler.dofs().n_free();
    let mut a = vec![vec![0.0; n]; n];
    let p = assembler.pattern();
    for j in 0..n {
        for pos in p.col_ptr()[j]..p.col_ptr()[j + 1] {
            a[p.row_idx()[pos]][j] = values[pos];
        }
    }
    a
}

#[test]
fn tangent_matches_central_differences_of_the_internal_force() {
    let (_, assembler, material) = setup(4, 2);
    let dofs = assembler.dofs();
    let n = dofs.n_free();
    // Strains of order 10 %: a thoroughly nonlinear state.
    let u = random_state(&assembler, 2e-3, 7);
    let mut f = vec![0.0; dofs.n_full()];
    let mut k = vec![0.0; assembler.nnz()];
    assembler.internal_force(&material, &u, &mut f, Some(&mut k));
    let k = dense(&assembler, &k);
    let h = 1e-7;
    let (mut fp, mut fm) = (f.clone(), f.clone());
    let (mut free_p, mut free_m) = (vec![0.0; n], vec![0.0; n]);
    let mut max_err: f64 = 0.0;
    let mut max_k: f64 = 0.0;
    for j in 0..n {
        let full_j = (0..dofs.n_full())
            .find(|&i| dofs.free_index(i) == Some(j))
            .unwrap();
        let mut up = u.clone();
        let mut um = u.clone();
        up[full_j] += h;
        um[full_j] -= h;
        assembler.internal_force(&material, &up, &mut fp, None);
        assembler.internal_force(&material, &um, &mut fm, None);
        dofs.gather(&fp, &mut free_p);
        dofs.gather(&fm, &mut free_m);
        for i in 0..n {
            let fd = (free_p[i] - free_m[i]) / (2.0 * h);
            max_err = max_err.max((fd - k[i][j]).abs());
            max_k = max_k.max(k[i][j].abs());
        }
    }
    let rel = max_err / max_k;
    assert!(rel < 1e-6, "max |K − K_FD| / max |K| = {rel:e}");
}

#[test]
fn assembled_tangent_is_symmetric() {
    let (_, assembler, material) = setup(5, 3);
    let u = random_state(&assembler, 2e-3, 11);
    let mut f = vec![0.0; assembler.dofs().n_full()];
    let mut k = vec![0.0; assembler.nnz()];
    assembler.internal_force(&material, &u, &mut f, Some(&mut k));
    let k = dense(&assembler, &k);
    let n = k.len();
    let (mut asym, mut norm) = (0.0f64, 0.0f64);
    for i in 0..n {
        for j in 0..n {
            asym = asym.max((k[i][j] - k[j][i]).abs());
            norm = norm.max(k[i][j].abs());
        }
    }
    assert!(asym <= 1e-14 * norm, "asymmetry {asym:e} of {norm:e}");
}

#[test]
fn rigid_rotation_by_90_degrees_gives_no_internal_force() {
    let (mesh, assembler, material) = setup(6, 2);
    // u = (R − I) X, R = rotation by 90° about the origin: x = (−Y, X).
    let mut u = vec![0.0; 2 * mesh.n_nodes()];
    for (k, x) in mesh.nodes.iter().enumerate() {
        u[2 * k] = -x[1] - x[0];
        u[2 * k + 1] = x[0] - x[1];
    }
    let mut f = vec![0.0; u.len()];
    let energy = assembler.internal_force(&material, &u, &mut f, None);
    // Scale: the force a 1 % stretch would produce at one node.
    let scale = material.mu * 0.01 * mesh.geometry.thickness;
    let max_f = f.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(max_f < 1e-9 * scale, "max |f_int| = {max_f:e}");
    assert!(energy.abs() < 1e-12, "energy {energy:e}");
}

#[test]
fn gravity_load_sums_to_weight_and_mass_to_density_times_area() {
    let rho = 1000.0;
    let g = [0.3, -2.0];
    let exact = PlateGeometry::turek_hron().exact_area();
    for (nx, ny) in [(4, 1), (20, 2), (10, 4)] {
        let (mesh, assembler, _) = setup(nx, ny);
        let area = assembler.area();
        // The isoparametric clamp is the quadratic interpolant of the arc, so the mesh area
        // is Simpson's rule for the arc segment: error ≈ a⁵ |f⁗| / 90 = a⁵/(30 r³) = 2.67e-8
        // m² for ny = 1 (a = h/2, leading order), falling like ny⁻⁴.
        let bound = 3.0e-8 / (ny as f64).powi(4);
        println!("{nx}×{ny}: area {area:.10e}, exact {exact:.10e}");
        assert!(
            (area - exact).abs() < bound,
            "{nx}×{ny}: area {area:.9e} vs exact {exact:.9e}"
        );
        let f = assembler.body_load(rho, g, 2 * mesh.n_nodes());
        let fx: f64 = f.iter().step_by(2).sum();
        let fy: f64 = f.iter().skip(1).step_by(2).sum();
        assert!((fx - rho * g[0] * area).abs() < 1e-13 * rho * area);
        assert!((fy - rho * g[1] * area).abs() < 1e-13 * rho * area);
        if ny >= 2 {
            // The benchmark's 7.00671e-3 m² to its 6 digits.
            assert!((fy / (rho * g[1]) - 7.00671e-3).abs() < 5e-9 + bound);
        }
    }
    // Consistent mass: uᵀ M u for a uniform unit field = ρ × (area of the free part)… checked
    // on the full mesh through the row sums against the body load of unit gravity.
    let (mesh, assembler, _) = setup(6, 2);
    let m = assembler.mass_values(rho);
    let dofs = assembler.dofs();
    let ones = vec![1.0; dofs.n_free()];
    let mut row_sums = vec![0.0; dofs.n_free()];
    assembler.matvec(&m, &ones, &mut row_sums);
    let f = assembler.body_load(rho, [1.0, 1.0], 2 * mesh.n_nodes());
    let mut f_free = vec![0.0; dofs.n_free()];
    dofs.gather(&f, &mut f_free);
    // Row sums over the free columns miss only the couplings to the clamped nodes, so they
    // match the unit body load exactly on nodes that share no element with the clamp.
    for (k, x) in mesh.nodes.iter().enumerate() {
        if x[0] > 0.33 {
            let i = dofs.free_index(2 * k).unwrap();
            assert!((row_sums[i] - f_free[i]).abs() < 1e-12 * f_free[i].abs().max(1e-12));
        }
    }
}

/// Homogeneous deformation `u = (F₀ − I) X`: the isoparametric Q2 space reproduces it, so
/// `F = F₀` at every Gauss point, interior nodes carry no force, and the forces on an edge sum
/// to the traction `P(F₀) N × length`.
#[test]
#[allow(non_snake_case)]
fn patch_test_with_a_homogeneous_deformation() {
    let (mesh, assembler, material) = setup(5, 3);
    let F0 = Matrix2::new(1.02, 0.03, -0.015, 0.97);
    let mut u = vec![0.0; 2 * mesh.n_nodes()];
    for (k, x) in mesh.nodes.iter().enumerate() {
        let X = Vector2::new(x[0], x[1]);
        let ux = (F0 - Matrix2::identity()) * X;
        u[2 * k] = ux[0];
        u[2 * k + 1] = ux[1];
    }
    for e in 0..mesh.n_elements() {
        let nodes = &mesh.elements[e];
        let ue: [[f64; 2]; q2::NODES] =
            std::array::from_fn(|a| [u[2 * nodes[a]], u[2 * nodes[a] + 1]]);
        for qp in assembler.quadrature(e) {
            let F = deformation_gradient(&ue, &qp.grad);
            assert!((F - F0).norm() < 1e-12, "F = {F}");
        }
    }
    let mut f = vec![0.0; u.len()];
    assembler.internal_force(&material, &u, &mut f, None);
    let P = material.first_piola_kirchhoff(&material.point_state(&F0));
    let scale = P.norm() * mesh.geometry.thickness;
    let (ni, nj) = (2 * mesh.nx + 1, 2 * mesh.ny + 1);
    let mut top = Vector2::zeros();
    for i in 0..ni {
        for j in 0..nj {
            let k = i * nj + j;
            let fk = Vector2::new(f[2 * k], f[2 * k + 1]);
            if i > 0 && i + 1 < ni && j > 0 && j + 1 < nj {
                assert!(fk.norm() < 1e-10 * scale, "interior node {i},{j}: {fk}");
            }
            if j + 1 == nj && i > 0 {
                top += fk;
            }
        }
    }
    // Top edge (N = e_y) from the clamp node exclusive: corner nodes share the side edges,
    // so compare the edge's consistent traction integral including the shared corners'
    // top-edge part: assemble it directly from the edge shape functions instead.
    let top_length = mesh.geometry.tip_x() - mesh.nodes[nj - 1][0];
    let expected = P * Vector2::new(0.0, 1.0) * top_length;
    // Corner nodes also carry side-edge forces; subtract them analytically:
    // tip corner gets P e_x × (h/(2 ny) / 6) from the tip edge (Simpson weight 1/6 of an
    // element edge of length h/ny).
    let tip_share = P * Vector2::new(1.0, 0.0) * (mesh.geometry.thickness / mesh.ny as f64 / 6.0);
    let got = top - tip_share;
    // The clamp corner (i = 0) is excluded from `top`; it owns 1/6 of the first top edge.
    let first_edge = mesh.nodes[2 * nj + nj - 1][0] - mesh.nodes[nj - 1][0];
    let expected = expected - P * Vector2::new(0.0, 1.0) * (first_edge / 6.0);
    assert!(
        (got - expected).norm() < 1e-9 * expected.norm(),
        "top edge {got} vs {expected}"
    );
}

/// The blocked assembly is the structured two-phase one, and the parallel and sequential paths
/// give the same bits (the threshold only decides who runs the fixed blocks).
#[test]
fn blocked_assembly_is_two_phase_and_deterministic() {
    // 400 elements: at the parallel threshold.
    let (_, assembler, material) = setup(100, 4);
    assert_eq!(assembler.phase_sizes(), [25, 25]);
    let u = random_state(&assembler, 1e-3, 3);
    let mut f1 = vec![0.0; assembler.dofs().n_full()];
    let mut k1 = vec![0.0; assembler.nnz()];
    let e1 = assembler.internal_force(&material, &u, &mut f1, Some(&mut k1));
    // The same blocks, one at a time on a single-thread pool.
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let (mut f2, mut k2) = (vec![0.0; f1.len()], vec![0.0; k1.len()]);
    let e2 = pool.install(|| assembler.internal_force(&material, &u, &mut f2, Some(&mut k2)));
    assert_eq!(f1, f2);
    assert_eq!(k1, k2);
    assert_eq!(e1, e2);
    // And it equals a plain element-by-element sum to round-off.
    let mut f_ref = vec![0.0; f1.len()];
    let mut f_e = [0.0; ELEMENT_DOFS];
    let mesh = PlateMesh::new(&PlateGeometry::turek_hron(), &MeshParams::new(100, 4)).unwrap();
    for (e, nodes) in mesh.elements.iter().enumerate() {
        let ue: [[f64; 2]; q2::NODES] =
            std::array::from_fn(|a| [u[2 * nodes[a]], u[2 * nodes[a] + 1]]);
        element_force_tangent(&material, assembler.quadrature(e), &ue, &mut f_e, None);
        for (p, fp) in f_e.iter().enumerate() {
            f_ref[2 * nodes[p / 2] + p % 2] += fp;
        }
    }
    let scale = f_ref.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for (a, b) in f1.iter().zip(&f_ref) {
        assert!((a - b).abs() <= 1e-12 * scale);
    }
}

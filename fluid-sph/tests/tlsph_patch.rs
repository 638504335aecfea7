//! TLSPH plate: objectivity, patch tests and the variational consistency of the forces.

use fluid_sph::Kernel;
use fluid_sph::total_lagrangian::params::{ClampModel, GradientCorrection, SurfaceVolumes};
use fluid_sph::total_lagrangian::st_venant_kirchhoff::{Material, von_mises};
use fluid_sph::total_lagrangian::{SphSolidParams, TlsphPlate};

/// Every combination of gradient correction and clamp the plate offers.
fn variants() -> Vec<SphSolidParams> {
    let mut out = Vec::new();
    for gradient in [
        GradientCorrection::QuadraticLeastSquares,
        GradientCorrection::BonetLok,
    ] {
        for clamp in [ClampModel::Arc, ClampModel::Disc] {
            for volumes in [SurfaceVolumes::Simpson, SurfaceVolumes::Trapezoidal] {
                let mut p = SphSolidParams::csm3();
                p.discretisation.gradient = gradient;
                p.discretisation.clamp = clamp;
                p.discretisation.surface_volumes = volumes;
                out.push(p);
            }
        }
    }
    out
}

fn affine(plate: &TlsphPlate, a: [[f64; 2]; 2], c: [f64; 2]) -> Vec<[f64; 2]> {
    plate
        .reference_positions()
        .iter()
        .map(|x| {
            [
                a[0][0] * x[0] + a[0][1] * x[1] + c[0],
                a[1][0] * x[0] + a[1][1] * x[1] + c[1],
            ]
        })
        .collect()
}

/// A rigid rotation by 0.6 rad (plus a translation) of the whole lattice: F = R at every
/// particle, surfaces and corners included, no stress, no force (hourglass penalty on).
#[test]
fn rigid_rotation_is_stress_free() {
    let th: f64 = 0.6;
    let (c, s) = (th.cos(), th.sin());
    for p in variants() {
        let plate = TlsphPlate::new(&p).unwrap();
        // u = (R − I) X + t
        let u = affine(&plate, [[c - 1.0, -s], [s, c - 1.0]], [0.03, -0.02]);
        let mut ws = plate.workspace();
        let mut f = vec![[0.0; 2]; plate.n_particles()];
        plate.internal_forces(&u, &mut ws, &mut f);
        let mu = p.material.mu;
        let force_scale = mu * plate.spacing();
        for (a, force) in f.iter().enumerate() {
            let fa = plate.deformation_gradient(a, &u);
            let err = (fa[0][0] - c).abs()
                + (fa[0][1] + s).abs()
                + (fa[1][0] - s).abs()
                + (fa[1][1] - c).abs();
            assert!(err < 1e-12, "{:?}: F_{a} = {fa:?}", p.discretisation);
            let vm = von_mises(plate.material().cauchy(&fa));
            assert!(vm < 1e-8 * mu, "von Mises {vm} Pa at {a}");
            assert!(
                force[0].hypot(force[1]) < 1e-10 * force_scale,
                "{:?}: force {force:?} on particle {a}",
                p.discretisation,
            );
        }
        assert!(plate.strain_energy(&u).abs() < 1e-20);
    }
}

/// A linear displacement field gives the exact deformation gradient at every particle (both
/// corrections, surfaces, corners, the clamp and the irregular spacing at the arc included).
#[test]
fn uniform_strain_patch_is_exact_everywhere() {
    let grad_u = [[0.012, -0.031], [0.007, -0.018]];
    for p in variants() {
        let plate = TlsphPlate::new(&p).unwrap();
        let u = affine(&plate, grad_u, [1e-3, 2e-3]);
        for a in 0..plate.n_particles() {
            let f = plate.deformation_gradient(a, &u);
            for i in 0..2 {
                for j in 0..2 {
                    let exact = grad_u[i][j] + if i == j { 1.0 } else { 0.0 };
                    assert!(
                        (f[i][j] - exact).abs() < 1e-12,
                        "{:?}: F_{a}[{i}][{j}] = {} at {:?}",
                        p.discretisation,
                        f[i][j],
                        plate.reference_positions()[a]
                    );
                }
            }
        }
    }
}

/// A uniform, traction-free uniaxial stress (ε_yy = −λ/(λ + 2μ) ε_xx) is in equilibrium: the
/// linear part of every particle force, `(f(+e) − f(−e))/2`, vanishes between root and tip,
/// the surface rows included. The discrete divergence passes the patch test, not only the
/// gradient. (The odd part removes the O(e²) geometric nonlinearity of St.Venant–Kirchhoff.)
#[test]
fn uniform_stress_patch_is_in_equilibrium() {
    let e = 1e-6;
    for p in variants() {
        let mut p = p;
        p.hourglass.alpha = 0.0;
        let plate = TlsphPlate::new(&p).unwrap();
        let nu_p = p.material.lambda / (p.material.lambda + 2.0 * p.material.mu);
        let mut ws = plate.workspace();
        let mut force = |e: f64| {
            let u = affine(&plate, [[e, 0.0], [0.0, -nu_p * e]], [0.0, 0.0]);
            let mut f = vec![[0.0; 2]; plate.n_particles()];
            plate.internal_forces(&u, &mut ws, &mut f);
            f
        };
        let (fp, fm) = (force(e), force(-e));
        let sigma = e * (p.material.lambda + 2.0 * p.material.mu) * (1.0 - nu_p * nu_p);
        let reach = 2.5 * plate.kernel().support_radius();
        let x0 = plate.reference_positions();
        let (root, tip) = (p.geometry.root_x(), p.geometry.tip_x());
        let mut checked = 0;
        for a in 0..plate.n_free() {
            if x0[a][0] > root + reach && x0[a][0] < tip - reach {
                let lin = [0.5 * (fp[a][0] - fm[a][0]), 0.5 * (fp[a][1] - fm[a][1])];
                let rel = lin[0].hypot(lin[1]) / (sigma * p.geometry.thickness);
                assert!(
                    rel < 1e-8,
                    "{:?}: |f_{a}| / (σ t) = {rel:e}",
                    p.discretisation
                );
                checked += 1;
            }
        }
        assert!(checked > 200);
    }
}

/// The internal forces are −∂Π/∂x of the discrete energy Π = Σ ω_a Ψ(F_a) (central
/// differences at a finite, non-affine deformation; no hourglass penalty), and they sum to
/// zero over all particles (momentum).
#[test]
fn forces_are_the_energy_gradient_and_balance() {
    let mut p = SphSolidParams::csm3();
    p.hourglass.alpha = 0.0;
    let plate = TlsphPlate::new(&p).unwrap();
    let x0 = plate.reference_positions();
    let u: Vec<[f64; 2]> = x0
        .iter()
        .enumerate()
        .map(|(a, x)| {
            let s = x[0] - 0.25;
            let wiggle = 1e-5 * ((a * 7919) % 13) as f64 / 13.0;
            [-0.05 * s * s + wiggle, -0.3 * s * s * s - 0.6 * wiggle]
        })
        .collect();
    let mut ws = plate.workspace();
    let mut f = vec![[0.0; 2]; plate.n_particles()];
    plate.internal_forces(&u, &mut ws, &mut f);
    let total = f
        .iter()
        .fold([0.0, 0.0], |s, fa| [s[0] + fa[0], s[1] + fa[1]]);
    let scale = f.iter().map(|fa| fa[0].hypot(fa[1])).fold(0.0, f64::max);
    assert!(total[0].hypot(total[1]) < 1e-11 * scale * plate.n_particles() as f64);
    let h = 1e-8;
    for &a in &[0usize, 3, 17, 60, 150, plate.n_free() - 1] {
        for c in 0..2 {
            let (mut up, mut um) = (u.clone(), u.clone());
            up[a][c] += h;
            um[a][c] -= h;
            let fd = -(plate.strain_energy(&up) - plate.strain_energy(&um)) / (2.0 * h);
            assert!(
                (fd - f[a][c]).abs() < 1e-6 * scale,
                "particle {a}, component {c}: −∂Π/∂u = {fd}, force {}",
                f[a][c]
            );
        }
    }
}

/// Mass, volumes and the lattice of the default plate: outer rows on the surfaces, spacing
/// t/(n − 1), Σ V = plate area outside the cylinder (Simpson and trapezoidal rules are exact for
/// the constant), point A a particle.
#[test]
fn lattice_geometry() {
    for n in [5usize, 7, 9] {
        let mut p = SphSolidParams::csm3();
        p.discretisation.particles_across = n;
        let plate = TlsphPlate::new(&p).unwrap();
        assert!((plate.spacing() - 0.02 / (n - 1) as f64).abs() < 1e-15);
        let ys: Vec<f64> = plate.reference_positions().iter().map(|x| x[1]).collect();
        let (lo, hi) = ys
            .iter()
            .fold((f64::MAX, f64::MIN), |(l, h), &y| (l.min(y), h.max(y)));
        assert!((lo - 0.19).abs() < 1e-15 && (hi - 0.21).abs() < 1e-15);
        // Area of the plate outside the disc: 0.35 × 0.02 plus the sliver between the arc and x = 0.25.
        let r: f64 = 0.05;
        let sliver: f64 = {
            let m = 2000;
            (0..m)
                .map(|i| {
                    let y = -0.01 + 0.02 * (i as f64 + 0.5) / m as f64;
                    0.25 - (0.2 + (r * r - y * y).sqrt())
                })
                .sum::<f64>()
                * 0.02
                / m as f64
        };
        let area: f64 = plate.volumes().iter().sum();
        let exact = 0.35 * 0.02 + sliver;
        // Trapezoidal rule along the rows on the arc's irregular last gap: O(Δx²) of the sliver.
        assert!(
            (area - exact).abs() < 2e-3 * exact,
            "n = {n}: Σ V = {area}, exact {exact}"
        );
        let u = vec![[0.0; 2]; plate.n_particles()];
        assert_eq!(plate.point_a_displacement(&u), [0.0, 0.0]);
        for a in plate.n_free()..plate.n_particles() {
            assert!(p.geometry.in_cylinder(plate.reference_positions()[a], 1e-9));
        }
    }
    let mut even = SphSolidParams::csm3();
    even.discretisation.particles_across = 6;
    assert!(
        TlsphPlate::new(&even).is_err(),
        "Simpson needs an odd count"
    );
    even.discretisation.surface_volumes = SurfaceVolumes::Trapezoidal;
    assert!(TlsphPlate::new(&even).is_ok());
}

/// Ganzenmüller's penalty compares `x_ab` with `½(F_a + F_b) X_ab`, which is exact for every
/// quadratic displacement field when `F` is. With the quadratic gradient correction a pure
/// bending field (plus a quadratic stretch) therefore draws no hourglass force at all, at any
/// amplitude (measured 4e-17 of the largest internal force); with the Bonet–Lok correction
/// (exact for linear fields only) the same field does (measured 2e-5 at α = 0.1).
#[test]
fn hourglass_penalty_vanishes_on_quadratic_fields_with_the_quadratic_correction() {
    let hourglass_part = |gradient: GradientCorrection| {
        let forces = |alpha: f64| {
            let mut p = SphSolidParams::csm3();
            p.discretisation.gradient = gradient;
            p.hourglass.alpha = alpha;
            let plate = TlsphPlate::new(&p).unwrap();
            let kappa = 2.0;
            let u: Vec<[f64; 2]> = plate
                .reference_positions()
                .iter()
                .map(|q| {
                    let (x, y) = (q[0] - 0.25, q[1] - 0.2);
                    [
                        -kappa * x * y + 0.3 * x * x,
                        0.5 * kappa * (x * x + 0.4 * y * y),
                    ]
                })
                .collect();
            let mut ws = plate.workspace();
            let mut f = vec![[0.0; 2]; plate.n_particles()];
            plate.internal_forces(&u, &mut ws, &mut f);
            f
        };
        let (with, without) = (forces(0.1), forces(0.0));
        let scale = without.iter().map(|f| f[0].hypot(f[1])).fold(0.0, f64::max);
        let hg = with
            .iter()
            .zip(&without)
            .map(|(a, b)| (a[0] - b[0]).hypot(a[1] - b[1]))
            .fold(0.0, f64::max);
        hg / scale
    };
    let quadratic = hourglass_part(GradientCorrection::QuadraticLeastSquares);
    let bonet_lok = hourglass_part(GradientCorrection::BonetLok);
    assert!(
        quadratic < 1e-9,
        "quadratic correction: |f_HG| / |f| = {quadratic:e}"
    );
    assert!(bonet_lok > 1e-6, "Bonet–Lok: |f_HG| / |f| = {bonet_lok:e}");
}

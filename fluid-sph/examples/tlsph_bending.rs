//! Bending stiffness of the TLSPH lattice: the discrete strain energy `Σ_a ω_a Ψ(F_a)` of the
//! exact plane-strain pure-bending field (u_x = −κ x y, u_y = κ (x² + ν′ y²)/2,
//! ν′ = λ/(λ + 2μ), κ = 1e-4 /m) over the particles of a window in the middle of the plate,
//! per unit length, divided by the exact `½ E′ I κ²`, for each gradient correction, volume
//! rule, resolution and h/Δx; with the strain ε_xx of each row relative to the exact −κ y.
//!
//! ```text
//! cargo run --release -p fluid-sph --example tlsph_bending
//! ```

use fluid_sph::total_lagrangian::params::{GradientCorrection, SurfaceVolumes};
use fluid_sph::total_lagrangian::st_venant_kirchhoff::Material;
use fluid_sph::total_lagrangian::{SphSolidParams, TlsphPlate};

fn main() {
    for grad in [
        GradientCorrection::BonetLok,
        GradientCorrection::QuadraticLeastSquares,
    ] {
        for vols in [
            SurfaceVolumes::Simpson,
            SurfaceVolumes::Trapezoidal,
            SurfaceVolumes::Full,
        ] {
            for n in [5usize, 9, 17] {
                for hdx in [1.3, 1.5, 2.0] {
                    let mut p = SphSolidParams::csm3();
                    p.discretisation.particles_across = n;
                    p.discretisation.h_over_dx = hdx;
                    p.discretisation.surface_volumes = vols;
                    p.discretisation.gradient = grad;
                    p.hourglass.alpha = 0.0;
                    let Ok(plate) = TlsphPlate::new(&p) else {
                        println!("{grad:?} {vols:?} n={n} h/dx={hdx}: plate rejected");
                        continue;
                    };
                    let m = p.material;
                    let nu_p = m.lambda / (m.lambda + 2.0 * m.mu);
                    let kappa = 1e-4;
                    let yc = p.geometry.centreline_y();
                    let x0 = plate.reference_positions();
                    let u: Vec<[f64; 2]> = x0
                        .iter()
                        .map(|q| {
                            let (x, y) = (q[0], q[1] - yc);
                            [-kappa * x * y, 0.5 * kappa * (x * x + nu_p * y * y)]
                        })
                        .collect();
                    let (lo, hi) = (0.35, 0.45);
                    let mut e = 0.0;
                    let mut rows = vec![f64::NAN; n];
                    for (a, xa) in x0.iter().enumerate() {
                        if xa[0] >= lo - 1e-12 && xa[0] < hi - 1e-12 {
                            let f = plate.deformation_gradient(a, &u);
                            e += plate.energy_weights()[a] * plate.material().energy_density(&f);
                            let y = xa[1] - yc;
                            let j = ((y + 0.5 * p.geometry.thickness) / plate.spacing()).round();
                            if y.abs() > 1e-12 {
                                rows[j as usize] = (f[0][0] - 1.0) / (-kappa * y);
                            }
                        }
                    }
                    let ep = m.youngs_modulus() / (1.0 - m.poisson_ratio().powi(2));
                    let exact = 0.5 * ep * p.geometry.thickness.powi(3) / 12.0 * kappa * kappa;
                    let rows: Vec<String> = rows.iter().map(|r| format!("{r:.3}")).collect();
                    println!(
                        "{grad:?} {vols:?} n={n} h/dx={hdx}: energy ratio {:.4}, eps_xx ratio by row [{}]",
                        e / (hi - lo) / exact,
                        rows.join(", ")
                    );
                }
            }
        }
    }
}

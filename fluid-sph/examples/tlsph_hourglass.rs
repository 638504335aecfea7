//! Zero-energy-mode indicator of the TLSPH plate: CSM3 from rest for `T` seconds (default 3)
//! with several hourglass penalties α, then the largest third difference of the displacement
//! along each lattice row, `|u_{i+2} − 3u_{i+1} + 3u_i − u_{i−1}|`, over the free lattice
//! (≈ Δx³ |u‴| for a smooth field, ≈ 8× the amplitude of a particle-scale zigzag), and the
//! energy drift `(E(T) − E(0))/max(kinetic)`.
//!
//! ```text
//! cargo run --release -p fluid-sph --example tlsph_hourglass -- 5 3
//! ```

use fluid_sph::total_lagrangian::velocity_verlet::{PlateState, VelocityVerlet};
use fluid_sph::total_lagrangian::{SphSolidParams, TlsphPlate};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(5);
    let end: f64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(3.0);
    for alpha in [0.0, 0.01, 0.1] {
        let mut p = SphSolidParams::csm3();
        p.discretisation.particles_across = n;
        p.hourglass.alpha = alpha;
        let plate = TlsphPlate::new(&p).expect("plate");
        let mut state = PlateState::at_rest(&plate);
        let mut vv = VelocityVerlet::new(&plate);
        let x0 = plate.reference_positions();
        let g = p.material.gravity;
        let energy = |s: &PlateState| {
            let pot: f64 = (0..plate.n_free())
                .map(|a| -plate.masses()[a] * (g[0] * s.u[a][0] + g[1] * s.u[a][1]))
                .sum();
            s.kinetic_energy(&plate) + plate.strain_energy(&s.u) + pot
        };
        let e0 = energy(&state);
        let mut kmax: f64 = 0.0;
        let steps = (end / 0.01).round() as usize;
        for _ in 0..steps {
            vv.advance(&plate, &mut state, 0.01, plate.body_forces(), 0.0)
                .expect("advance");
            kmax = kmax.max(state.kinetic_energy(&plate));
        }
        let drift = (energy(&state) - e0) / kmax;
        // Third differences along rows (free lattice points with equal spacing).
        let dx = plate.spacing();
        let mut worst: f64 = 0.0;
        let mut at = [0.0; 2];
        let (mut sum2, mut count) = (0.0, 0usize);
        let find = |x: f64, y: f64| {
            (0..plate.n_free())
                .find(|&a| (x0[a][0] - x).abs() < 1e-9 * dx && (x0[a][1] - y).abs() < 1e-9 * dx)
        };
        for &[x, y] in &x0[..plate.n_free()] {
            let idx: Option<Vec<usize>> = [-1.0, 0.0, 1.0, 2.0]
                .iter()
                .map(|k| find(x + k * dx, y))
                .collect();
            if let Some(i) = idx {
                for c in 0..2 {
                    let d3 = state.u[i[3]][c] - 3.0 * state.u[i[2]][c] + 3.0 * state.u[i[1]][c]
                        - state.u[i[0]][c];
                    if d3.abs() > worst {
                        worst = d3.abs();
                        at = [x, y];
                    }
                    sum2 += d3 * d3;
                    count += 1;
                }
            }
        }
        let ua = plate.point_a_displacement(&state.u);
        println!(
            "n={n} alpha={alpha}: t={end} s, u_A=({:.4e}, {:.4e}) m, max third difference {:.3e} m at ({:.4}, {:.4}), RMS {:.3e} m, energy drift {:.2e} of max kinetic",
            ua[0],
            ua[1],
            worst,
            at[0],
            at[1],
            (sum2 / count.max(1) as f64).sqrt(),
            drift
        );
    }
}

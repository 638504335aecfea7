//! Cost of one explicit TLSPH step (deformation gradients, stresses, forces with the hourglass
//! penalty, kick–drift–kick) per particle, for 5, 9 and 17 particles across the CSM3 plate:
//! `steps` steps from a bent state, repeated `repeats` times; the fastest repeat estimates the
//! cost on an idle core, the median what the loaded machine gave. Prints one line per
//! resolution. Run with `RAYON_NUM_THREADS=1` for the single-core cost.
//!
//! ```text
//! RAYON_NUM_THREADS=1 cargo run --release -p fluid-sph --example tlsph_bench -- 2000 7
//! ```

use std::time::Instant;

use fluid_sph::total_lagrangian::velocity_verlet::{PlateState, VelocityVerlet};
use fluid_sph::total_lagrangian::{SphSolidParams, TlsphPlate};

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let steps: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(2000);
    let repeats: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(7);
    for n in [5usize, 9, 17] {
        let mut p = SphSolidParams::csm3();
        p.discretisation.particles_across = n;
        let plate = TlsphPlate::new(&p)?;
        let mut vv = VelocityVerlet::new(&plate);
        let mut state = PlateState::at_rest(&plate);
        // Bend it first (0.05 s of CSM3), so that the stresses are not trivially zero.
        vv.advance(&plate, &mut state, 0.05, plate.body_forces(), 0.0)?;
        let window = steps as f64 * plate.max_time_step();
        let mut per_particle_step = Vec::with_capacity(repeats);
        for _ in 0..repeats {
            let start = Instant::now();
            let report = vv.advance(&plate, &mut state, window, plate.body_forces(), 0.0)?;
            let wall = start.elapsed().as_secs_f64();
            per_particle_step.push(wall / (report.substeps * plate.n_particles()) as f64);
        }
        per_particle_step.sort_by(f64::total_cmp);
        let pairs = plate.neighbourhoods().n_pairs() as f64 / plate.n_particles() as f64;
        println!(
            "across={n} particles={} neighbours/particle={pairs:.1} dt={:.3e}s steps={steps} repeats={repeats} | min {:.3} us, median {:.3} us per particle-step",
            plate.n_particles(),
            plate.max_time_step(),
            per_particle_step[0] * 1e6,
            per_particle_step[repeats / 2] * 1e6,
        );
    }
    Ok(())
}

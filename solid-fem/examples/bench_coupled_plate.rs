//! Cost of the FEM plate as a coupling participant: the FSI2 plate (60 × 2 Q2 mesh, ρ = 10 000,
//! Δt = window = 1 ms) advanced window by window, each window `SUBITERATIONS` times from its
//! start state with interface forces that differ by 1 % from one sub-iteration to the next, as
//! an implicit coupling repeats it. Rounds alternate between the start factorisation reused
//! (what `FemSolid` does since session 11) and refactorised every time, in one process, so that
//! the ratio is read from interleaved measurements on this noisy VM. One JSON line per round;
//! the states of both variants are compared bit for bit at the end of each pair of rounds.
//!
//! `cargo run --release -p solid-fem --example bench_coupled_plate [-- WINDOWS ROUNDS SUBITERATIONS]`
//! (defaults 500, 5, 2).

use std::time::Instant;

use solid_fem::{FemParams, FemSolid, SolidParams, SolidParticipant};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let windows: usize = args.next().map_or(Ok(500), |a| a.parse())?;
    let rounds: usize = args.next().map_or(Ok(5), |a| a.parse())?;
    let subiterations: usize = args.next().map_or(Ok(2), |a| a.parse())?;
    let mut params = FemParams::with_solid(SolidParams::fsi2());
    params.time.dt = 1e-3;
    // interface points on the plate's upper and lower surfaces
    let points: Vec<[f64; 2]> = (0..40)
        .map(|i| {
            let x = 0.25 + 0.35 * (i / 2) as f64 / 19.0;
            [x, if i % 2 == 0 { 0.21 } else { 0.19 }]
        })
        .collect();
    // a 2 Hz lift of 240 N/m in all (FSI2's amplitude), carried by the points
    let force = |t: f64, k: usize| -> Vec<[f64; 2]> {
        let f = 240.0 / points.len() as f64 * (2.0 * std::f64::consts::PI * 2.0 * t).sin();
        points
            .iter()
            .map(|_| [0.0, f * (1.0 + 0.01 * k as f64)])
            .collect()
    };
    let mut solids = [FemSolid::new(&params)?, FemSolid::new(&params)?];
    solids[1].set_reuse_start_tangent(false);
    for s in &mut solids {
        s.setup(&points)?;
    }
    let mut totals = [0.0f64; 2];
    for round in 0..rounds {
        for (variant, solid) in solids.iter_mut().enumerate() {
            let start = Instant::now();
            let mut newton = 0;
            for _ in 0..windows {
                let t0 = solid.time();
                let checkpoint = solid.checkpoint();
                for k in 0..subiterations {
                    if k > 0 {
                        solid.restore(&checkpoint);
                    }
                    solid.advance(params.time.dt, &force(t0 + params.time.dt, k))?;
                    newton += solid.last_report().newton_iterations;
                }
            }
            let seconds = start.elapsed().as_secs_f64();
            totals[variant] += seconds;
            let advances = windows * subiterations;
            println!(
                "{{\"round\":{round},\"reuse\":{},\"advances\":{advances},\"ms_per_advance\":{:.4},\"newton_per_advance\":{:.3}}}",
                variant == 0,
                seconds * 1e3 / advances as f64,
                newton as f64 / advances as f64
            );
        }
        if solids[0].checkpoint() != solids[1].checkpoint() {
            return Err(format!("round {round}: the two variants' states differ").into());
        }
    }
    println!(
        "{{\"reused_over_refactorised\":{:.4},\"states_bitwise_equal\":true}}",
        totals[0] / totals[1]
    );
    Ok(())
}

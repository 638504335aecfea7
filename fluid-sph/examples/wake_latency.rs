//! `cargo run --release -p fluid-sph --example wake_latency`: what one parallel loop costs on 1
//! and 2 rayon threads when the calling thread has just run serial code for a while (the
//! second worker idles, then sleeps, and must be woken).
//!
//! Each iteration runs 64 independent √-÷ chains of 400 links in parallel (≈ 230 µs on one
//! thread), then spins serially for `gap` µs. The extra wall time per iteration at 2 threads
//! over (1-thread loop time / 2 + gap) is the loss per parallel loop. With `warm` the serial
//! code runs through [`serial_with_workers_awake`] (the other worker spins instead of
//! sleeping), as the step's serial stretches do.

use fluid_sph::awake_workers::serial_with_workers_awake;
use rayon::prelude::*;
use std::time::Instant;

fn chain(links: usize, seed: f64) -> f64 {
    let mut x = seed;
    for _ in 0..links {
        x = 0.5 * x + 1.0 / (1.0 + x.sqrt());
    }
    x
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    const ITERATIONS: usize = 2000;
    let cases = [
        (0u128, false),
        (20, false),
        (20, true),
        (100, false),
        (100, true),
        (300, false),
        (300, true),
    ];
    for (gap_us, warm) in cases {
        let mut per_iteration = Vec::new();
        for threads in [1usize, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()?;
            let seconds = pool.install(|| {
                let start = Instant::now();
                let mut s = 0.0;
                for _ in 0..ITERATIONS {
                    s += (0..64usize)
                        .into_par_iter()
                        .with_min_len(1)
                        .map(|i| chain(400, i as f64 + s))
                        .sum::<f64>();
                    let serial = |s: &mut f64| {
                        let gap = Instant::now();
                        while gap.elapsed().as_micros() < gap_us {
                            *s += chain(10, *s) * 1e-9;
                        }
                    };
                    if warm {
                        serial_with_workers_awake(|| serial(&mut s));
                    } else {
                        serial(&mut s);
                    }
                }
                std::hint::black_box(s);
                start.elapsed().as_secs_f64()
            });
            per_iteration.push(seconds / ITERATIONS as f64 * 1e6);
        }
        let (t1, t2) = (per_iteration[0], per_iteration[1]);
        let loop_1 = t1 - gap_us as f64;
        println!(
            "{{\"gap_us\":{gap_us},\"warm\":{warm},\"us_per_iteration_1_thread\":{t1:.1},\"us_per_iteration_2_threads\":{t2:.1},\"loss_per_loop_us\":{:.1}}}",
            t2 - (loop_1 / 2.0 + gap_us as f64)
        );
    }
    Ok(())
}

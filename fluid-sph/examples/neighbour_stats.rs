//! `cargo run --release -p fluid-sph --example neighbour_stats -- DX STEPS EVERY`: the
//! neighbour statistics of the benchmark scene (`fluid_sph::bench`, one thread) every EVERY
//! steps: candidates of the 3 × 3 cells and pairs inside the support per fluid particle, the
//! fraction inside, the mean nearest-neighbour distance in Δx (1 on the initial lattice).
//!
//! It shows that what the pair passes iterate over does not change as the flow develops
//! (session 10: 57.6–57.8 candidates, 19.2–19.5 pairs at Δx = 0.01 over 4 000 steps) while
//! the particles leave the lattice (nearest neighbour 1.00 → 0.96 Δx).
use fluid_sph::scene::ParticleKind;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: neighbour_stats DX STEPS EVERY";
    let arg = |k: usize| args.get(k).ok_or(usage);
    let dx: f64 = arg(0)?.parse()?;
    let total: usize = arg(1)?.parse()?;
    let every: usize = arg(2)?.parse::<usize>()?.max(1);
    let (mut solver, params) = fluid_sph::bench::bench_solver(dx, 1)?;
    let hh = params.h_over_dx * dx;
    let support2 = (2.0 * hh) * (2.0 * hh);
    for step in 0..=total {
        if step % every == 0 {
            let s = solver.state();
            let nx = s.cells.grid.nx;
            let (mut nf, mut cand, mut nb, mut nearest) = (0usize, 0usize, 0usize, 0f64);
            for i in 0..s.pos.len() {
                if s.kind[i] != ParticleKind::Fluid {
                    continue;
                }
                nf += 1;
                let c = s.cell_of[i] as usize;
                let mut dmin = f64::MAX;
                for r in s.cells.ranges(c % nx, c / nx).as_slice() {
                    for k in r.start as usize..r.end as usize {
                        cand += 1;
                        let dxv = s.pos[i][0] - s.pos[k][0];
                        let dy = s.pos[i][1] - s.pos[k][1];
                        let r2 = dxv * dxv + dy * dy;
                        if r2 < support2 && r2 > 0.0 {
                            nb += 1;
                            dmin = dmin.min(r2.sqrt());
                        }
                    }
                }
                if dmin < f64::MAX {
                    nearest += dmin / dx;
                }
            }
            println!(
                "step {step} t {:.3} fluid {nf} cand/p {:.2} nb/p {:.2} pass {:.3} nearest/dx {:.3}",
                s.t,
                cand as f64 / nf as f64,
                nb as f64 / nf as f64,
                nb as f64 / cand as f64,
                nearest / nf as f64,
            );
        }
        if step < total {
            solver.step()?;
        }
    }
    Ok(())
}

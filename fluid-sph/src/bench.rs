//! `fsi bench fluid`: cost of one full fluid time step (both passes, body forces, buffers,
//! shifting, the cell-list rebuild and sort, the blow-up checks) on the Turek–Hron CFD2 channel
//! with cylinder and plate at three resolutions, at the acoustic CFL limit.

use crate::SphError;
use crate::geometry::ChannelGeometry;
use crate::params::FluidParams;
use crate::scene::{ParticleKind, Scene};
use crate::solver::FluidSolver;
use serde::Serialize;
use std::time::Instant;

/// One benchmark measurement (one JSON line).
#[derive(Clone, Debug, Serialize)]
pub struct BenchResult {
    /// Fluid particles (without buffers).
    pub particles: usize,
    /// Fluid + buffer particles.
    pub moving_particles: usize,
    /// Dummy wall particles.
    pub boundary_particles: usize,
    /// Particle spacing \[m\].
    pub dx: f64,
    /// Worker threads.
    pub threads: usize,
    /// Timed steps.
    pub steps: u64,
    /// The `FIELD:=JSON` overrides of the fluid parameters measured (left out when none).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub params: Vec<String>,
    /// Wall time per fluid particle per step \[µs\].
    pub us_per_particle_step: f64,
    /// Wall time per step \[ms\].
    pub ms_per_step: f64,
    /// Process CPU time (user + system, all threads) per fluid particle per step \[µs\], from
    /// /proc/self/stat (Linux; `None` elsewhere). On a loaded machine this is closer to the
    /// unloaded cost than the wall time; CPU time / threads ≈ wall time on an idle machine.
    pub cpu_us_per_particle_step: Option<f64>,
    /// Load average (1 min) when the measurement ended (Linux), to label loaded numbers.
    pub load_average: Option<f64>,
    /// Steps per simulated second at the acoustic limit, 1/Δt.
    pub steps_per_simulated_second: f64,
    /// Wall seconds per simulated second.
    pub wall_s_per_simulated_s: f64,
    /// Solver state and scratch memory per fluid particle \[bytes\].
    pub memory_bytes_per_particle: f64,
    /// Acoustic Courant number used.
    pub cfl_acoustic: f64,
    /// h/Δx.
    pub h_over_dx: f64,
    /// With `BenchOptions::pass_timing`: time per pass on that clock, per fluid particle per
    /// step \[µs\] (thread CPU: the stepping worker only, the whole cost with one thread; wall:
    /// the elapsed time of each pass).
    pub pass_us_per_particle_step: Option<crate::solver::PassTimes>,
}

/// Untimed steps before the timing starts. The scene starts on a square lattice, where the
/// pair passes' support tests repeat from particle to particle; a step moves the particles by
/// the same fraction of Δx at every Δx (u Δt/Δx = 0.6 × 1.3 u/(c0 + u)), so the same number of
/// steps leaves every size equally far from the lattice. Until session 10 the warm-up was 10
/// steps, and the 160k size was timed over its next ~60 steps, nearly on the lattice, while
/// 10k was timed over ~1 000 steps: with a branch per support test that made 160k look 15 %
/// cheaper than it is once the lattice has gone (fluid-sph/docs/benchmark.md, session 10).
pub const DEFAULT_WARMUP_STEPS: usize = 200;

/// Options of [`bench()`].
#[derive(Clone, Debug)]
pub struct BenchOptions {
    /// Particle spacings \[m\] (default 0.01, 0.005, 0.0025: about 10k, 40k, 160k particles).
    pub dx: Vec<f64>,
    /// Thread counts (default 1 and 2).
    pub threads: Vec<usize>,
    /// Wall-time budget per measurement \[s\] (default 3); at least 5 steps are timed.
    pub seconds: f64,
    /// Untimed warm-up steps (default [`DEFAULT_WARMUP_STEPS`]).
    pub warmup: usize,
    /// Time every pass on this clock (default `None`: off).
    pub pass_timing: Option<crate::solver::PassClock>,
    /// `FIELD:=JSON` overrides of the fluid parameters ([`FluidParams::with_overrides`]),
    /// to measure what a method knob costs (default none).
    pub overrides: Vec<String>,
}

impl Default for BenchOptions {
    fn default() -> Self {
        Self {
            dx: vec![0.01, 0.005, 0.0025],
            threads: vec![1, 2],
            seconds: 3.0,
            warmup: DEFAULT_WARMUP_STEPS,
            pass_timing: None,
            overrides: Vec::new(),
        }
    }
}

/// The benchmark's solver at spacing `dx` \[m\] on `threads` threads: the Turek–Hron CFD2
/// channel (Ū = 1 m/s, c0 = 15 m/s) with cylinder and rigid plate, open ends without the
/// ramp, every particle started with the developed parabolic inflow profile.
pub fn bench_solver(dx: f64, threads: usize) -> Result<(FluidSolver, FluidParams), SphError> {
    bench_solver_with(dx, threads, &[] as &[&str])
}

/// [`bench_solver`] with `FIELD:=JSON` overrides of its fluid parameters.
pub fn bench_solver_with<S: AsRef<str>>(
    dx: f64,
    threads: usize,
    overrides: &[S],
) -> Result<(FluidSolver, FluidParams), SphError> {
    let mean = 1.0;
    let params = FluidParams {
        dx,
        u_ref: 1.5 * mean,
        sound_speed: 15.0 * mean,
        threads,
        ..FluidParams::default()
    }
    .with_overrides(overrides)?;
    let mut geom = ChannelGeometry::turek_hron(mean, true);
    if let crate::ChannelEnds::Open(ref mut inflow) = geom.ends {
        inflow.ramp_time = 0.0;
    }
    let mut scene = Scene::channel(&geom, &params)?;
    // start from the developed inflow profile so that particles move and buffers work
    let h = geom.height;
    for (p, v) in scene.pos.iter().zip(scene.vel.iter_mut()) {
        let s = p[1] / h;
        *v = [6.0 * mean * s * (1.0 - s), 0.0];
    }
    let solver = FluidSolver::new(scene, params.clone())?;
    Ok((solver, params))
}

/// Run the benchmark; `each` is called with every result as soon as it is measured.
pub fn bench(
    opts: &BenchOptions,
    mut each: impl FnMut(&BenchResult),
) -> Result<Vec<BenchResult>, SphError> {
    let mut out = Vec::new();
    for &dx in &opts.dx {
        for &threads in &opts.threads {
            let (mut solver, params) = bench_solver_with(dx, threads, &opts.overrides)?;
            let warmup = opts.warmup;
            solver.in_pool(|solver| -> Result<(), SphError> {
                for _ in 0..warmup {
                    solver.step()?;
                }
                Ok(())
            })?;
            solver.set_pass_timing(opts.pass_timing);
            let cpu0 = process_cpu_seconds();
            let start = Instant::now();
            let seconds = opts.seconds;
            // all steps on the pool, as a coupling window runs them (`advance_to`)
            let (steps, dt_sum) = solver.in_pool(|solver| -> Result<(u64, f64), SphError> {
                let (mut steps, mut dt_sum) = (0u64, 0.0);
                while steps < 5 || start.elapsed().as_secs_f64() < seconds {
                    dt_sum += solver.step()?.dt;
                    steps += 1;
                }
                Ok((steps, dt_sum))
            })?;
            let wall = start.elapsed().as_secs_f64();
            let cpu = process_cpu_seconds().zip(cpu0).map(|(a, b)| a - b);
            let n = solver
                .state()
                .kind
                .iter()
                .filter(|&&k| k == ParticleKind::Fluid)
                .count();
            let dt = dt_sum / steps as f64;
            let r = BenchResult {
                particles: n,
                moving_particles: solver.moving_count(),
                boundary_particles: solver.boundary_count(),
                dx,
                threads: solver.threads(),
                steps,
                params: opts.overrides.clone(),
                us_per_particle_step: wall * 1e6 / (steps as f64 * n as f64),
                ms_per_step: wall * 1e3 / steps as f64,
                cpu_us_per_particle_step: cpu.map(|c| c * 1e6 / (steps as f64 * n as f64)),
                load_average: load_average(),
                steps_per_simulated_second: 1.0 / dt,
                wall_s_per_simulated_s: wall / dt_sum,
                memory_bytes_per_particle: solver.memory_bytes() as f64 / n as f64,
                cfl_acoustic: params.cfl_acoustic,
                h_over_dx: params.h_over_dx,
                pass_us_per_particle_step: opts.pass_timing.map(|_| {
                    let t = solver.pass_times();
                    let f = 1e6 / (t.steps.max(1) as f64 * n as f64);
                    crate::solver::PassTimes {
                        drift: t.drift * f,
                        sort: t.sort * f,
                        extrapolate: t.extrapolate * f,
                        pressure: t.pressure * f,
                        momentum: t.momentum * f,
                        body_forces: t.body_forces * f,
                        kick: t.kick * f,
                        continuity: t.continuity * f,
                        shift: t.shift * f,
                        steps: t.steps,
                    }
                }),
            };
            each(&r);
            out.push(r);
        }
    }
    Ok(out)
}

/// utime + stime of this process [s] (Linux /proc/self/stat, clock ticks of 1/100 s).
fn process_cpu_seconds() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/self/stat").ok()?;
    // fields after the parenthesised command name; utime and stime are fields 14 and 15
    let rest = &text[text.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let utime: f64 = f.get(11)?.parse().ok()?;
    let stime: f64 = f.get(12)?.parse().ok()?;
    Some((utime + stime) / 100.0)
}

/// 1-minute load average (Linux /proc/loadavg).
fn load_average() -> Option<f64> {
    std::fs::read_to_string("/proc/loadavg")
        .ok()?
        .split_whitespace()
        .next()?
        .parse()
        .ok()
}

/// One line of `fsi bench machine`: how well *this machine* runs perfectly parallel work on
/// 1 and 2 threads, the ceiling against which the fluid's thread speed-up is judged.
#[derive(Clone, Debug, Serialize)]
pub struct MachineResult {
    /// Which kernel ([`MachineKernel`]; serialised as `compute`, `stream` or `fork_join`).
    pub kernel: MachineKernel,
    /// Worker threads.
    pub threads: usize,
    /// Wall time per item \[ns\] (`compute`: one √-÷ chain of 64 links; `stream`: one f64;
    /// `fork_join`: one parallel loop of two tasks).
    pub ns_per_item: f64,
    /// Process CPU time per item \[ns\] (all threads; /proc/self/stat, Linux).
    pub cpu_ns_per_item: Option<f64>,
    /// Wall-time speed-up against the first thread count measured for this kernel.
    pub speedup: Option<f64>,
    /// Items timed.
    pub items: u64,
    /// Load average (1 min) when the measurement ended (Linux).
    pub load_average: Option<f64>,
}

/// The kernels of [`machine`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum MachineKernel {
    /// A register-resident chain of √ and ÷ per item, as in the SPH pair terms; no memory
    /// traffic.
    Compute,
    /// The sum of a 256 MiB array: memory bandwidth.
    Stream,
    /// A parallel loop of two `compute` tasks of about 20 µs each, the grain of the fluid's
    /// smallest loops: the cost of waking and joining the second worker.
    ForkJoin,
}

impl MachineKernel {
    /// All kernels, in the order they are measured.
    pub const ALL: [Self; 3] = [Self::Compute, Self::Stream, Self::ForkJoin];

    /// One round of the kernel on the current pool; returns the items it did.
    fn round(self, stream: &[f64]) -> u64 {
        use rayon::prelude::*;
        use std::hint::black_box;
        match self {
            Self::Compute => {
                let s: f64 = (0..COMPUTE_ITEMS)
                    .into_par_iter()
                    .with_min_len(4096)
                    .map(chain)
                    .sum();
                black_box(s);
                COMPUTE_ITEMS as u64
            }
            Self::Stream => {
                let s: f64 = stream
                    .par_chunks(1 << 16)
                    .map(|c| c.iter().sum::<f64>())
                    .sum();
                black_box(s);
                stream.len() as u64
            }
            Self::ForkJoin => {
                for _ in 0..FORK_JOIN_LOOPS {
                    let s: f64 = (0..2 * FORK_JOIN_TASK_ITEMS)
                        .into_par_iter()
                        .with_min_len(FORK_JOIN_TASK_ITEMS)
                        .map(chain)
                        .sum();
                    black_box(s);
                }
                FORK_JOIN_LOOPS as u64
            }
        }
    }
}

/// Links of the √-÷ chain per `compute` item.
const CHAIN_LINKS: usize = 64;
/// Items per `compute` round (split over the pool in chunks of 4096).
const COMPUTE_ITEMS: usize = 1 << 20;
/// Parallel loops per `fork_join` round.
const FORK_JOIN_LOOPS: usize = 100;
/// `compute` items per task of a `fork_join` loop (two tasks, about 20 µs each here).
const FORK_JOIN_TASK_ITEMS: usize = 32;
/// f64 values in the `stream` array (256 MiB, far larger than any cache level here).
const STREAM_LEN: usize = 1 << 25;

/// One `compute` item: the chain x ← x/2 + 1/(1 + √x) of [`CHAIN_LINKS`] dependent links, one √
/// and one ÷ each (the operations that bound the SPH pair terms).
fn chain(i: usize) -> f64 {
    let mut x = 1.0 + i as f64 * 1e-7;
    for _ in 0..CHAIN_LINKS {
        x = x.mul_add(0.5, 1.0 / (1.0 + x.sqrt()));
    }
    x
}

/// The machine-ceiling benchmark: each kernel on each thread count, for `seconds` of wall time
/// each; `each` is called with every result as soon as it is measured.
pub fn machine(
    threads: &[usize],
    seconds: f64,
    mut each: impl FnMut(&MachineResult),
) -> Result<Vec<MachineResult>, SphError> {
    let stream: Vec<f64> = (0..STREAM_LEN).map(|i| (i % 7) as f64).collect();
    let mut out = Vec::new();
    for kernel in MachineKernel::ALL {
        let mut first: Option<f64> = None;
        for &t in threads {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(t)
                .build()
                .map_err(|e| SphError::Setup(format!("thread pool: {e}")))?;
            pool.install(|| kernel.round(&stream)); // warm-up: pages, caches, workers
            let cpu0 = process_cpu_seconds();
            let start = Instant::now();
            let mut items = 0u64;
            while items == 0 || start.elapsed().as_secs_f64() < seconds {
                items += pool.install(|| kernel.round(&stream));
            }
            let wall = start.elapsed().as_secs_f64();
            let cpu = process_cpu_seconds().zip(cpu0).map(|(a, b)| a - b);
            let ns = wall * 1e9 / items as f64;
            let speedup = first.map(|f| f / ns);
            first.get_or_insert(ns);
            let r = MachineResult {
                kernel,
                threads: t,
                ns_per_item: ns,
                cpu_ns_per_item: cpu.map(|c| c * 1e9 / items as f64),
                speedup,
                items,
                load_average: load_average(),
            };
            each(&r);
            out.push(r);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn machine_kernels_serialise_under_their_documented_names() {
        let names: Vec<String> = MachineKernel::ALL
            .iter()
            .map(|k| serde_json::to_string(k).unwrap_or_default())
            .collect();
        assert_eq!(names, ["\"compute\"", "\"stream\"", "\"fork_join\""]);
    }

    #[test]
    fn the_chain_is_a_contraction_to_its_fixed_point() {
        // g(x) = x/2 + 1/(1 + √x) has g(1) = 1 and g′(1) = 1/2 − 1/8 = 3/8, so the map contracts
        // by 3/8 per link: every item starts in [1, 1.11) and ends at 1, so no input makes
        // the timed work degenerate (NaN, overflow, subnormals).
        for i in [0, 1, 1 << 19, COMPUTE_ITEMS - 1] {
            let x = chain(i);
            assert!((x - 1.0).abs() < 1e-12, "item {i}: {x}");
        }
    }
}

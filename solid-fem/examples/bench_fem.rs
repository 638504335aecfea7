//! Cost of the FEM plate on CSM3 (dynamic, Δt = 0.005, Newmark): wall time, Newton
//! iterations per step, and time per Newton iteration split into assembly (residual +
//! tangent), numeric factorisation and triangular solves, for a list of meshes.
//!
//! `cargo run --release -p solid-fem --example bench_fem [-- --end-time T]
//! [--cholesky supernodal|simplicial|auto] [NXxNY ...]`
//!
//! Default meshes 60x2 40x4 80x4 120x4 160x8 240x12 320x16; default end time 10 s. The wall
//! time over 10 s is extrapolated linearly from `--end-time` when that is shorter (marked).

use std::time::Instant;

use solid_fem::linear_solver::CholeskyVariant;
use solid_fem::newton::NewtonWorkspace;
use solid_fem::{FemParams, GeneralizedAlpha, PlateModel};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut end_time = 10.0;
    let mut meshes = Vec::new();
    let mut variant = CholeskyVariant::default();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        if a == "--end-time" {
            end_time = args.next().ok_or("--end-time needs a value")?.parse()?;
        } else if a == "--cholesky" {
            variant = match args.next().as_deref() {
                Some("supernodal") => CholeskyVariant::Supernodal,
                Some("simplicial") => CholeskyVariant::Simplicial,
                Some("auto") => CholeskyVariant::Auto,
                other => return Err(format!("--cholesky {other:?}").into()),
            };
        } else {
            let (x, y) = a.split_once('x').ok_or("mesh as NXxNY")?;
            meshes.push((x.parse::<usize>()?, y.parse::<usize>()?));
        }
    }
    if meshes.is_empty() {
        meshes = vec![
            (60, 2),
            (40, 4),
            (80, 4),
            (120, 4),
            (160, 8),
            (240, 12),
            (320, 16),
        ];
    }
    println!("CSM3, Δt = 0.005 s, ρ∞ = 1, simulated {end_time} s per mesh, Cholesky {variant:?}");
    println!(
        "| mesh | free dofs | nnz(K) | nnz(L) | wall 10 s [s] | Newton/step | assembly [ms/it] | factorisation [ms/it] | solve [ms/it] | other [ms/it] | total [ms/it] |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    for (nx, ny) in meshes {
        let params = FemParams::csm3().with_mesh(nx, ny);
        let model = PlateModel::new(&params)?;
        let (n_free, nnz) = (model.n_free(), model.assembler().nnz());
        let load = model.body_load().to_vec();
        let workspace = NewtonWorkspace::with_variant(model.assembler().zero_matrix(), variant)?;
        let mut integrator =
            GeneralizedAlpha::with_workspace(model, params.time, params.newton, workspace)?;
        let steps = (end_time / params.time.dt).round() as usize;
        // The mass factorisation of the initial acceleration is not part of the loop.
        let (asm0, lin0) = (
            integrator.workspace().assembly_timings(),
            integrator.workspace().solver_timings(),
        );
        let start = Instant::now();
        let mut iterations = 0;
        for k in 1..=steps {
            let r = integrator.advance_to(k as f64 * params.time.dt, &load)?;
            iterations += r.newton_iterations;
        }
        let wall = start.elapsed().as_secs_f64();
        let ws = integrator.workspace();
        let (asm, lin) = (ws.assembly_timings(), ws.solver_timings());
        let (assembly, factorize, solve) = (
            asm.assembly - asm0.assembly,
            lin.factorize - lin0.factorize,
            lin.solve - lin0.solve,
        );
        let per_it = |d: std::time::Duration| 1e3 * d.as_secs_f64() / iterations as f64;
        let (a, f, s) = (per_it(assembly), per_it(factorize), per_it(solve));
        let total = 1e3 * wall / iterations as f64;
        let wall_10 = wall * 10.0 / end_time;
        let mark = if end_time < 10.0 {
            " (extrapolated)"
        } else {
            ""
        };
        println!(
            "| {nx} × {ny} | {n_free} | {nnz} | {} | {wall_10:.1}{mark} | {:.2} | {a:.3} | {f:.3} | {s:.3} | {:.3} | {total:.3} |",
            ws.solver.factor_nnz(),
            iterations as f64 / steps as f64,
            total - a - f - s,
        );
    }
    Ok(())
}

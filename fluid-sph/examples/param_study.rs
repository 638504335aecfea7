//! `cargo run --release -p fluid-sph --example param_study -- CASE.toml END_TIME OUT.csv [KEY=VALUE]... [FIELD:=JSON]...`:
//! a fluid-only run of a case with any knob of [`fluid_sph::params::FluidParams`] changed,
//! including those the case schema does not expose (the wall model, the normalisations, the
//! shifting details). `KEY=VALUE` overrides a case key as `--set` does; `FIELD:=JSON` sets a
//! field of the fluid parameters after the case conversion, by its serde name, with a dotted
//! path into nested structs (`laplacian_normalisation:=false`,
//! `shifting.tangential_at_walls:=true`, `wall_viscosity:="free_slip"`). One thread unless
//! `threads:=N`.
//!
//! Writes to OUT.csv the time-weighted mean over each 0.5 ms interval of the force on the
//! tracked bodies [N/m]: `t, drag, lift`, then for each tracked body `NAME_fx, NAME_fy` (its
//! force) and `NAME_fx_viscous, NAME_fy_viscous` (the no-slip part of it; the pressure part is
//! the difference). Prints the mean drag and lift of every 0.5 s span with the same split.

use fluid_sph::params::FluidParams;
use fluid_sph::{FluidSolver, Scene, from_case};
use std::io::Write;

/// Prints the error with its message (`Display`), not its `Debug` form, and exits with 1.
fn main() -> std::process::ExitCode {
    match run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("param_study: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let a: Vec<String> = std::env::args().skip(1).collect();
    if a.len() < 3 {
        return Err("usage: CASE END_TIME OUT.csv [KEY=VALUE]... [FIELD:=JSON]...".into());
    }
    let (case_sets, field_sets) = FluidParams::split_overrides(&a[3..]);
    let case = fsi_cases::Case::load(std::path::Path::new(&a[0]), &case_sets)?;
    let end: f64 = a[1].parse()?;
    let geom = from_case::geometry_from_case(&case)?;
    let base = FluidParams {
        threads: 1,
        ..from_case::params_from_case(&case)?
    };
    let params = base.with_overrides(&field_sets)?;
    eprintln!("{}", serde_json::to_string(&params)?);
    let mut fluid = FluidSolver::new(Scene::channel(&geom, &params)?, params)?;
    let mut out = std::io::BufWriter::new(std::fs::File::create(&a[2])?);
    let tracked = fluid.tracked_bodies();
    write!(out, "t,drag,lift")?;
    for (_, name) in &tracked {
        write!(
            out,
            ",{name}_fx,{name}_fy,{name}_fx_viscous,{name}_fy_viscous"
        )?;
    }
    writeln!(out)?;
    // accumulated impulses per interval: drag, lift, then (fx, fy, fx_visc, fy_visc) per body
    let columns = 2 + 4 * tracked.len();
    let interval = 5e-4;
    let span = 0.5;
    let (mut acc, mut dur, mut next) = (vec![0.0; columns], 0.0, interval);
    let (mut span_acc, mut span_dur, mut span_end) = (vec![0.0; columns], 0.0, span);
    let wall = std::time::Instant::now();
    let mut row = vec![0.0; columns];
    while fluid.time() < end {
        let info = fluid.step()?;
        let f = fluid.tracked_force();
        row[0] = f[0];
        row[1] = f[1];
        for (n, (b, _)) in tracked.iter().enumerate() {
            let fb = fluid.body_forces()[*b];
            let fv = fluid.body_forces_viscous()[*b];
            row[2 + 4 * n..6 + 4 * n].copy_from_slice(&[fb[0], fb[1], fv[0], fv[1]]);
        }
        for k in 0..columns {
            acc[k] += row[k] * info.dt;
            span_acc[k] += row[k] * info.dt;
        }
        dur += info.dt;
        span_dur += info.dt;
        if info.t >= next {
            write!(out, "{:.6}", info.t)?;
            for a in &acc {
                write!(out, ",{}", a / dur)?;
            }
            writeln!(out)?;
            acc.iter_mut().for_each(|a| *a = 0.0);
            dur = 0.0;
            while next <= info.t {
                next += interval;
            }
        }
        if info.t >= span_end {
            out.flush()?;
            let mean = |k: usize| span_acc[k] / span_dur;
            let mut parts = String::new();
            for (n, (_, name)) in tracked.iter().enumerate() {
                let (fx, fxv) = (mean(2 + 4 * n), mean(4 + 4 * n));
                parts += &format!(
                    ", {name} {fx:.2} N (pressure {:.2}, viscous {fxv:.2})",
                    fx - fxv
                );
            }
            println!(
                "{:.1}-{:.1} s: drag {:.2} N, lift {:.2} N{parts} ({} steps, {:.0} s wall)",
                span_end - span,
                span_end,
                mean(0),
                mean(1),
                fluid.steps(),
                wall.elapsed().as_secs_f64()
            );
            span_acc.iter_mut().for_each(|a| *a = 0.0);
            span_dur = 0.0;
            while span_end <= info.t {
                span_end += span;
            }
        }
    }
    out.flush()?;
    Ok(())
}

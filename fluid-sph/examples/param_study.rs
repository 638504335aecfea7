//! `cargo run --release -p fluid-sph --example param_study -- CASE.toml END_TIME OUT.csv [KEY=VALUE]... [FIELD:=JSON]...`:
//! a fluid-only run of a case with any knob of [`fluid_sph::params::FluidParams`] changed,
//! including those the case schema does not expose (the wall model, the normalisations, the
//! shifting details). `KEY=VALUE` overrides a case key as `--set` does; `FIELD:=JSON` sets a
//! field of the fluid parameters after the case conversion, by its serde name, with a dotted
//! path into nested structs (`laplacian_normalisation:=false`,
//! `shifting.tangential_at_walls:=true`, `wall_viscosity:="free_slip"`). One thread.
//!
//! Writes `t, drag, lift` to OUT.csv: the time-weighted mean over each 0.5 ms interval of the
//! force on the tracked bodies [N/m], and prints the mean drag and lift of every 0.5 s span.

use fluid_sph::params::FluidParams;
use fluid_sph::{FluidSolver, Scene, from_case};
use std::io::Write;

/// Sets `path` (dotted) in `value` to `json`; the field must exist.
fn patch(
    value: &mut serde_json::Value,
    path: &str,
    json: &str,
) -> Result<(), Box<dyn std::error::Error>> {
    let mut at = value;
    for key in path.split('.') {
        at = at
            .get_mut(key)
            .ok_or_else(|| format!("FluidParams has no field `{path}` (at `{key}`)"))?;
    }
    *at = serde_json::from_str(json).map_err(|e| format!("`{path}:={json}`: {e}"))?;
    Ok(())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let a: Vec<String> = std::env::args().skip(1).collect();
    if a.len() < 3 {
        return Err("usage: CASE END_TIME OUT.csv [KEY=VALUE]... [FIELD:=JSON]...".into());
    }
    let (field_sets, case_sets): (Vec<&String>, Vec<&String>) =
        a[3..].iter().partition(|s| s.contains(":="));
    let case_sets: Vec<String> = case_sets.into_iter().cloned().collect();
    let case = fsi_cases::Case::load(std::path::Path::new(&a[0]), &case_sets)?;
    let end: f64 = a[1].parse()?;
    let geom = from_case::geometry_from_case(&case)?;
    let mut value = serde_json::to_value(from_case::params_from_case(&case)?)?;
    for s in field_sets {
        let (path, json) = s.split_once(":=").ok_or("FIELD:=JSON")?;
        patch(&mut value, path, json)?;
    }
    let mut params: FluidParams = serde_json::from_value(value)?;
    params.threads = 1;
    params.validate()?;
    eprintln!("{}", serde_json::to_string(&params)?);
    let mut fluid = FluidSolver::new(Scene::channel(&geom, &params)?, params)?;
    let mut out = std::io::BufWriter::new(std::fs::File::create(&a[2])?);
    writeln!(out, "t,drag,lift")?;
    let interval = 5e-4;
    let span = 0.5;
    let (mut acc, mut dur, mut next) = ([0.0; 2], 0.0, interval);
    let (mut span_acc, mut span_dur, mut span_end) = ([0.0; 2], 0.0, span);
    let wall = std::time::Instant::now();
    while fluid.time() < end {
        let info = fluid.step()?;
        let f = fluid.tracked_force();
        for k in 0..2 {
            acc[k] += f[k] * info.dt;
            span_acc[k] += f[k] * info.dt;
        }
        dur += info.dt;
        span_dur += info.dt;
        if info.t >= next {
            writeln!(out, "{:.6},{:.4},{:.4}", info.t, acc[0] / dur, acc[1] / dur)?;
            (acc, dur) = ([0.0; 2], 0.0);
            while next <= info.t {
                next += interval;
            }
        }
        if info.t >= span_end {
            out.flush()?;
            println!(
                "{:.1}-{:.1} s: drag {:.2} N, lift {:.2} N ({} steps, {:.0} s wall)",
                span_end - span,
                span_end,
                span_acc[0] / span_dur,
                span_acc[1] / span_dur,
                fluid.steps(),
                wall.elapsed().as_secs_f64()
            );
            (span_acc, span_dur) = ([0.0; 2], 0.0);
            while span_end <= info.t {
                span_end += span;
            }
        }
    }
    out.flush()?;
    Ok(())
}

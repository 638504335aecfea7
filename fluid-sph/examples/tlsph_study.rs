//! One TLSPH plate run of a CSM case with the knobs outside the case schema set on the command
//! line; prints one result line (and appends it to `--append FILE`). Used for the resolution
//! and parameter studies in `fluid-sph/docs/tlsph.md`.
//!
//! ```text
//! cargo run --release -p fluid-sph --example tlsph_study -- --case csm1 --across 9
//! cargo run --release -p fluid-sph --example tlsph_study -- --case csm3 --across 5 --end-time 10
//! ```

use std::io::Write as _;

use anyhow::{Context, Result, bail};
use clap::Parser;
use fluid_sph::total_lagrangian::SphSolidParams;
use fluid_sph::total_lagrangian::params::{ClampModel, GradientCorrection, SurfaceVolumes};
use fluid_sph::total_lagrangian::standalone::{StandaloneOptions, run};
use fsi_cases::{Case, bundled_case_path};
use fsi_reference::{Measured, RunDir};

#[derive(Parser, Debug)]
struct Args {
    /// Bundled case: csm1, csm2 or csm3.
    #[arg(long, default_value = "csm1")]
    case: String,
    /// Particles across the thickness.
    #[arg(long, default_value_t = 5)]
    across: usize,
    /// h / Δx.
    #[arg(long)]
    h_over_dx: Option<f64>,
    /// Hourglass penalty α.
    #[arg(long)]
    alpha: Option<f64>,
    /// Courant number.
    #[arg(long)]
    cfl: Option<f64>,
    /// Volume rule through the thickness: simpson, trapezoidal or full.
    #[arg(long, default_value = "simpson")]
    volumes: String,
    /// Gradient correction: quadratic or bonet-lok.
    #[arg(long, default_value = "quadratic")]
    gradient: String,
    /// Clamp: arc or disc.
    #[arg(long, default_value = "arc")]
    clamp: String,
    /// End time of a dynamic case [s].
    #[arg(long)]
    end_time: Option<f64>,
    /// Relaxation tolerance of a static case.
    #[arg(long)]
    tolerance: Option<f64>,
    /// Case overrides KEY=VALUE (repeatable), e.g. `--set solid.gravity=[0,-0.02]`.
    #[arg(long = "set")]
    set: Vec<String>,
    /// Run directory (default: a fresh one under the system temp dir).
    #[arg(long)]
    out: Option<std::path::PathBuf>,
    /// Append the result line to this file.
    #[arg(long)]
    append: Option<std::path::PathBuf>,
}

fn fmt(m: Option<Measured>) -> String {
    match m {
        Some(Measured::Steady(v)) => format!("{:.4e}", v),
        Some(Measured::Periodic {
            mean,
            amplitude,
            frequency_hz,
        }) => format!("{:.4e} ± {:.4e} [{:.4} Hz]", mean, amplitude, frequency_hz),
        None => "-".to_owned(),
    }
}

fn main() -> Result<()> {
    let args = Args::parse();
    let mut overrides = vec![format!("solid.sph.particles_across={}", args.across)];
    if let Some(t) = args.end_time {
        overrides.push(format!("run.end_time={t}"));
    }
    overrides.extend(args.set.iter().cloned());
    let case = Case::load(&bundled_case_path(&args.case), &overrides)
        .with_context(|| format!("loading case {}", args.case))?;
    let mut params = SphSolidParams::from_case(&case)?;
    if let Some(h) = args.h_over_dx {
        params.discretisation.h_over_dx = h;
    }
    if let Some(a) = args.alpha {
        params.hourglass.alpha = a;
    }
    if let Some(c) = args.cfl {
        params.time.cfl = c;
    }
    if let Some(t) = args.tolerance {
        params.relaxation.tolerance = t;
    }
    params.discretisation.surface_volumes = match args.volumes.as_str() {
        "simpson" => SurfaceVolumes::Simpson,
        "trapezoidal" => SurfaceVolumes::Trapezoidal,
        "full" => SurfaceVolumes::Full,
        other => bail!("unknown --volumes {other}"),
    };
    params.discretisation.gradient = match args.gradient.as_str() {
        "quadratic" => GradientCorrection::QuadraticLeastSquares,
        "bonet-lok" => GradientCorrection::BonetLok,
        other => bail!("unknown --gradient {other}"),
    };
    params.discretisation.clamp = match args.clamp.as_str() {
        "arc" => ClampModel::Arc,
        "disc" => ClampModel::Disc,
        other => bail!("unknown --clamp {other}"),
    };
    let dir = match &args.out {
        Some(d) => d.clone(),
        None => std::env::temp_dir().join(format!(
            "tlsph_study_{}_{}_{}",
            args.case,
            args.across,
            std::process::id()
        )),
    };
    let run_dir = RunDir::create(&dir).with_context(|| format!("creating {}", dir.display()))?;
    run_dir.write_case(&case.to_toml_string())?;
    let opts = StandaloneOptions {
        vtk: args.out.is_some(),
        progress: false,
        params: Some(params),
        stop: None,
    };
    let outcome = run(&case, &run_dir, &opts).context("TLSPH run")?;
    let s = &outcome.summary;
    let line = format!(
        "{}{} across={} h/dx={} alpha={} cfl={} volumes={:?} gradient={:?} clamp={:?} particles={} steps={} wall={:.2}s | ux={} uy={}",
        args.case,
        if args.set.is_empty() {
            String::new()
        } else {
            format!(" [{}]", args.set.join(" "))
        },
        args.across,
        params.discretisation.h_over_dx,
        params.hourglass.alpha,
        params.time.cfl,
        params.discretisation.surface_volumes,
        params.discretisation.gradient,
        params.discretisation.clamp,
        s.solid.and_then(|x| x.particles).unwrap_or(0),
        outcome.steps,
        s.wall_time_s,
        fmt(s.point_a.and_then(|p| p.ux)),
        fmt(s.point_a.and_then(|p| p.uy)),
    );
    println!("{line}");
    if let Some(path) = &args.append {
        let mut f = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(path)
            .with_context(|| format!("opening {}", path.display()))?;
        writeln!(f, "{line}")?;
    }
    if args.out.is_none() {
        let _ = std::fs::remove_dir_all(&dir);
    }
    Ok(())
}

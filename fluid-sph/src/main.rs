//! `fluid-sph run CASE.toml --out DIR [--set KEY=VALUE]...`: the δ+-SPH fluid alone (CFD1–3 and
//! other fluid-only scenes), writing the run directory of DESIGN §9 and then `fsi report`'s
//! report.md and plots.

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use fluid_sph::standalone::{self, StandaloneOptions};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "fluid-sph",
    version,
    about = "δ+-SPH fluid (Turek–Hron channel)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a fluid-only case (rigid plate or no plate).
    Run {
        /// The case file (e.g. cases/cfd2.toml).
        case: PathBuf,
        /// Run directory to create (must not exist or be empty).
        #[arg(long)]
        out: PathBuf,
        /// Override a case value, e.g. `--set fluid.dx=0.005` (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Worker threads (0 = all cores).
        #[arg(long, default_value_t = 0)]
        threads: usize,
        /// Do not write the ParaView files.
        #[arg(long)]
        no_vtk: bool,
        /// No progress line on stderr.
        #[arg(long)]
        quiet: bool,
    },
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("fluid-sph: error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn run(cli: Cli) -> Result<ExitCode> {
    let Command::Run {
        case,
        out,
        set,
        threads,
        no_vtk,
        quiet,
    } = cli.command;
    let case_data = fsi_cases::Case::load(&case, &set)
        .with_context(|| format!("cannot load case {}", case.display()))?;
    let run_dir = fsi_reference::RunDir::create(&out)
        .with_context(|| format!("cannot create run directory {}", out.display()))?;
    run_dir
        .write_case(&case_data.to_toml_string())
        .with_context(|| format!("cannot write case.toml into {}", out.display()))?;
    let stop = fsi_reference::signals::stop_flag().context("cannot install the signal handlers")?;
    let options = StandaloneOptions {
        vtk: !no_vtk,
        progress: !quiet,
        threads,
        stop: Some(stop),
        ..StandaloneOptions::default()
    };
    let outcome = standalone::run(&case_data, &run_dir, &options).with_context(|| {
        format!(
            "{} failed; {} keeps what was written",
            case_data.name,
            out.display()
        )
    })?;
    println!("{}", out.join("summary.json").display());
    if outcome.summary.status == fsi_reference::RunStatus::Interrupted {
        if let Some(text) = &outcome.summary.error {
            eprintln!("fluid-sph: {text}");
        }
        return Ok(ExitCode::from(fsi_reference::signals::INTERRUPTED_EXIT));
    }
    Ok(ExitCode::SUCCESS)
}

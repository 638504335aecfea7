//! `solid-fem run CASE.toml --out DIR [--set KEY=VALUE]...`: the FEM plate alone (CSM1–3),
//! writing the run directory of DESIGN §9 and then `fsi report`'s report.md and plots.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use solid_fem::standalone::{self, StandaloneOptions};

#[derive(Parser)]
#[command(
    name = "solid-fem",
    version,
    about = "St.Venant–Kirchhoff Q2 FEM plate (Turek–Hron)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a solid-only case (static or dynamic, as `solid.analysis` says).
    Run {
        /// The case file (e.g. cases/csm3.toml).
        case: PathBuf,
        /// Run directory to create (must not exist or be empty).
        #[arg(long)]
        out: PathBuf,
        /// Override a case value, e.g. `--set solid.fem.nx=40` (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Do not write the ParaView files.
        #[arg(long)]
        no_vtk: bool,
        /// No progress lines on stderr.
        #[arg(long)]
        quiet: bool,
    },
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("solid-fem: error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn run(cli: Cli) -> Result<ExitCode> {
    let Command::Run {
        case,
        out,
        set,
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
        stop: Some(stop),
    };
    let run = standalone::run(&case_data, &run_dir, &options).with_context(|| {
        format!(
            "{} failed; {} keeps what was written",
            case_data.name,
            out.display()
        )
    })?;
    let outcome = fsi_reference::report(&out)
        .with_context(|| format!("cannot write the report into {}", out.display()))?;
    println!(
        "{}",
        fsi_reference::report::comparison_table(&outcome.measurements)
    );
    println!("run directory: {}", out.display());
    if run.summary.status == fsi_reference::RunStatus::Interrupted {
        if let Some(text) = &run.summary.error {
            eprintln!("solid-fem: {text}");
        }
        return Ok(ExitCode::from(fsi_reference::signals::INTERRUPTED_EXIT));
    }
    Ok(ExitCode::SUCCESS)
}

//! `fluid-sph run CASE.toml --out DIR [--set KEY=VALUE]...`: the δ+-SPH fluid alone (CFD1–3 and
//! other fluid-only scenes), writing the run directory of DESIGN §9 and then `fsi report`'s
//! report.md and plots. The run writes a restart checkpoint (`DIR/checkpoint/fluid-sph.bin`)
//! every `run.checkpoint_interval` and when SIGINT/SIGTERM stops it; `fluid-sph run --resume
//! DIR` continues it bit for bit, and `fluid-sph run --resume DIR --set run.end_time=T` continues
//! it past the end time it was made with, in the same directory.

use anyhow::{Context, Result, bail};
use clap::{Parser, Subcommand};
use fluid_sph::standalone::{self, FileRestartStore, StandaloneOptions};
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
        #[arg(required_unless_present = "resume")]
        case: Option<PathBuf>,
        /// Run directory to create (must not exist or be empty).
        #[arg(long, required_unless_present = "resume", conflicts_with = "resume")]
        out: Option<PathBuf>,
        /// Override a case value, e.g. `--set fluid.dx=0.005` (repeatable). With --resume only
        /// `--set run.end_time=T`, which continues a finished or stopped run past its end time.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Continue the run in this directory from its restart checkpoint (its own case.toml).
        #[arg(long, value_name = "RUN_DIR", conflicts_with = "case")]
        resume: Option<PathBuf>,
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
        resume,
        threads,
        no_vtk,
        quiet,
    } = cli.command;
    let stop = fsi_reference::signals::stop_flag().context("cannot install the signal handlers")?;
    let options = StandaloneOptions {
        vtk: !no_vtk,
        progress: !quiet,
        threads,
        stop: Some(stop),
        ..StandaloneOptions::default()
    };
    let (case_data, run_dir, out, restart) = match (resume, case, out) {
        (Some(dir), _, _) => {
            let run_dir = fsi_reference::RunDir::open(&dir)
                .with_context(|| format!("cannot resume: no run directory {}", dir.display()))?;
            let case_file = run_dir.file("case.toml");
            let mut case_data = fsi_cases::Case::load(&case_file, &[])
                .with_context(|| format!("cannot resume {}", dir.display()))?;
            if !set.is_empty() {
                case_data = extend(&run_dir, &case_file, case_data, &set, quiet)?;
            }
            let store = FileRestartStore::new(&dir, &case_data);
            if !store.path().exists() {
                bail!(
                    "cannot resume {}: no restart checkpoint {} (the run stopped before its first \
                     checkpoint)",
                    dir.display(),
                    store.path().display()
                );
            }
            let restart = store
                .read()
                .with_context(|| format!("cannot resume {}", dir.display()))?;
            if !quiet {
                eprintln!(
                    "fluid-sph: resuming {} at t = {} s",
                    case_data.name,
                    restart.time()
                );
            }
            (case_data, run_dir, dir, Some(restart))
        }
        (None, Some(case), Some(out)) => {
            let case_data = fsi_cases::Case::load(&case, &set)
                .with_context(|| format!("cannot load case {}", case.display()))?;
            let run_dir = fsi_reference::RunDir::create(&out)
                .with_context(|| format!("cannot create run directory {}", out.display()))?;
            run_dir
                .write_case(&case_data.to_toml_string())
                .with_context(|| format!("cannot write case.toml into {}", out.display()))?;
            (case_data, run_dir, out, None)
        }
        _ => bail!("give a case and --out DIR, or --resume DIR"),
    };
    let options = StandaloneOptions {
        resume_command: Some(format!("fluid-sph run --resume {}", out.display())),
        ..options
    };
    let mut store = FileRestartStore::new(&out, &case_data);
    let outcome =
        standalone::run_resumable(&case_data, &run_dir, &options, Some(&mut store), restart)
            .with_context(|| {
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

/// `--resume DIR --set run.end_time=T`: the run in `run_dir` (case `old`, read from
/// `case_file`) continued to a later end time ([`standalone::extend`], which refuses any other
/// change); logged in log.txt. Returns the extended case.
fn extend(
    run_dir: &fsi_reference::RunDir,
    case_file: &std::path::Path,
    old: fsi_cases::Case,
    set: &[String],
    quiet: bool,
) -> Result<fsi_cases::Case> {
    let dir = run_dir.path();
    let new = fsi_cases::Case::load(case_file, set)
        .with_context(|| format!("cannot resume {}", dir.display()))?;
    let Some(t) = standalone::extend(run_dir, &old, &new)
        .with_context(|| format!("cannot resume {}", dir.display()))?
    else {
        return Ok(new);
    };
    let line = format!(
        "extended from its checkpoint at t = {t} s: run.end_time {} -> {}",
        old.run.end_time, new.run.end_time
    );
    if !quiet {
        eprintln!("fluid-sph: {}: {line}", dir.display());
    }
    run_dir
        .log_writer()
        .and_then(|mut log| log.from(standalone::PARTICIPANT, &line))
        .with_context(|| format!("cannot write the log of {}", dir.display()))?;
    Ok(new)
}

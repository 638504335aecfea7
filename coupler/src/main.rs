//! `fsi`: run, check and report Turek–Hron FSI cases.
//!
//! `fsi` with no arguments is `fsi run`, which runs `cases/fsi2.toml`.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use clap::{Parser, Subcommand, ValueEnum};
use fsi_cases::Case;
use fsi_coupler::launch::{Participant, ParticipantProcess, default_run_dir};

/// Partitioned SPH–FEM fluid–structure interaction: the Turek–Hron benchmark.
#[derive(Debug, Parser)]
#[command(name = "fsi", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run a case: starts only the participants the scene needs, writes a run directory.
    Run(RunArgs),
    /// Validate a case and print it resolved, with its derived numbers.
    Check {
        /// The case file.
        case: PathBuf,
        /// Override a case value, e.g. `--set fluid.dx=0.005` (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
    /// (Re)compute summary.json, report.md and the plots of a run directory from its probes.
    Report {
        /// The run directory.
        run_dir: PathBuf,
        /// Average steady quantities from this time \[s\] to the end of the run, instead of over
        /// the trailing tenth (or the steady criterion's last span): the long mean of a
        /// quantity that wanders about its steady value, with its standard error.
        #[arg(long, value_name = "SECONDS")]
        steady_from: Option<f64>,
    },
    /// Run a grid of settings point by point (resumable) and write a table and a plot of
    /// wall time against the errors to Featflow, with the Pareto front (docs/sweep.md).
    Sweep(fsi_coupler::sweep::SweepArgs),
    /// Benchmarks that print one JSON line per measurement.
    Bench {
        #[command(subcommand)]
        which: BenchCommand,
    },
    /// Participant entry points, started by `fsi run` as separate processes.
    #[command(hide = true)]
    Participant {
        #[command(subcommand)]
        which: ParticipantCommand,
    },
}

#[derive(Debug, Clone, clap::Args)]
struct RunArgs {
    /// The case file (default: cases/fsi2.toml).
    case: Option<PathBuf>,
    /// The run directory (default: `runs/<case>-<UTC time>/`).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Override a case value, e.g. `--set run.end_time=1` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// The solid model (overrides `solid.model`).
    #[arg(long, value_enum)]
    solid: Option<SolidChoice>,
    /// Worker threads per participant (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Continue the coupled or fluid-only run in RUN_DIR from its last checkpoint
    /// (RUN_DIR/checkpoint/), in place, with the case as run (RUN_DIR/case.toml); with
    /// `--set run.end_time=T` (the only key it takes) past the end time it was started with.
    #[arg(long, value_name = "RUN_DIR", conflicts_with_all = ["case", "out", "solid"])]
    resume: Option<PathBuf>,
    /// Start a NEW run (--out) from RUN_DIR's last checkpoint with changed coupling.*,
    /// solid.rho_inf/time_step, fluid method knobs (sound_speed, viscous_form,
    /// density_diffusion, shifting, shifting_at_walls, tensile_instability_control, cfl) or
    /// run.end_time/output settings (the case: CASE, default RUN_DIR/case.toml, with --set).
    #[arg(long, value_name = "RUN_DIR", conflicts_with_all = ["resume", "solid"])]
    fork_from: Option<PathBuf>,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum SolidChoice {
    Fem,
    Sph,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum PassClockChoice {
    Wall,
    ThreadCpu,
}

impl From<PassClockChoice> for fluid_sph::solver::PassClock {
    fn from(c: PassClockChoice) -> Self {
        match c {
            PassClockChoice::Wall => Self::Wall,
            PassClockChoice::ThreadCpu => Self::ThreadCpu,
        }
    }
}

#[derive(Debug, Subcommand)]
enum BenchCommand {
    /// One full fluid time step at the acoustic limit (all passes and the neighbour search),
    /// per fluid particle, for about 10k, 40k and 160k particles on 1 and 2 threads.
    Fluid {
        /// Particle spacings \[m\] (default 0.01, 0.005, 0.0025).
        #[arg(long, value_delimiter = ',')]
        dx: Vec<f64>,
        /// Thread counts (default 1,2).
        #[arg(long, value_delimiter = ',')]
        threads: Vec<usize>,
        /// Wall-time budget per measurement \[s\].
        #[arg(long, default_value_t = 3.0)]
        seconds: f64,
        /// Also time every pass on this clock (`pass_us_per_particle_step`): `wall` for the
        /// elapsed time of each pass (per-pass thread speed-up), `thread-cpu` for the CPU time
        /// of the thread that drives the step (robust to other load, whole cost at 1 thread).
        #[arg(long, value_enum)]
        passes: Option<PassClockChoice>,
        /// Untimed steps before the timed ones (the same number at every size leaves the
        /// particles equally far from the initial lattice: a step moves them the same
        /// fraction of Δx at every Δx).
        #[arg(long, default_value_t = fluid_sph::bench::DEFAULT_WARMUP_STEPS)]
        warmup: usize,
        /// Override a fluid parameter, `FIELD:=JSON` by its serde name (e.g.
        /// `tic_beside_walls:=false`), to measure what a method knob costs (repeatable).
        #[arg(long = "param", value_name = "FIELD:=JSON")]
        params: Vec<String>,
    },
    /// The machine's own ceiling: a compute-bound, a memory-bound and a fork–join kernel on
    /// 1 and 2 threads, so that the fluid's thread speed-up can be read against what the
    /// machine gives perfectly parallel work.
    Machine {
        /// Thread counts (default 1,2); speed-ups are against the first.
        #[arg(long, value_delimiter = ',')]
        threads: Vec<usize>,
        /// Wall-time budget per measurement \[s\].
        #[arg(long, default_value_t = 3.0)]
        seconds: f64,
    },
}

#[derive(Debug, Subcommand)]
enum ParticipantCommand {
    /// The FEM plate, standalone in the given run directory.
    SolidFem(ParticipantArgs),
    /// The total-Lagrangian SPH plate, standalone in the given run directory.
    SolidSph(ParticipantArgs),
    /// The SPH fluid, standalone in the given run directory.
    FluidSph(ParticipantArgs),
}

#[derive(Debug, Clone, clap::Args)]
struct ParticipantArgs {
    /// The resolved case file (the run directory's case.toml).
    #[arg(long)]
    case: PathBuf,
    /// The run directory, already created by the launcher.
    #[arg(long)]
    out: PathBuf,
    /// Serve the coupling protocol (started by the coupler of a coupled run, which passes the
    /// run id in the environment) instead of running standalone.
    #[arg(long)]
    serve: bool,
    /// Standalone fluid: continue from the run directory's restart checkpoint
    /// (`checkpoint/fluid-sph.bin`).
    #[arg(long, conflicts_with = "serve")]
    resume: bool,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let command = cli.command.unwrap_or(Command::Run(RunArgs {
        case: None,
        out: None,
        set: Vec::new(),
        solid: None,
        threads: None,
        resume: None,
        fork_from: None,
    }));
    let result = match command {
        Command::Run(args) => run(args),
        Command::Check { case, set } => check(&case, &set),
        Command::Report {
            run_dir,
            steady_from,
        } => report(&run_dir, steady_from),
        Command::Sweep(args) => fsi_coupler::sweep::run(&args).map(|()| ExitCode::SUCCESS),
        Command::Bench { which } => bench(which),
        Command::Participant { which } => participant(which),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {}", error_text(&e));
            ExitCode::FAILURE
        }
    }
}

/// The error and its causes, each cause only once (library errors often already include
/// their cause's text in their own message).
fn error_text(e: &anyhow::Error) -> String {
    let mut text = e.to_string();
    for cause in e.chain().skip(1) {
        let c = cause.to_string();
        if !text.contains(&c) {
            text.push_str(": ");
            text.push_str(&c);
        }
    }
    text
}

/// The default case: `cases/fsi2.toml` relative to the working directory, or to the source tree
/// this binary was built from.
fn default_case() -> PathBuf {
    let local = PathBuf::from("cases/fsi2.toml");
    if local.exists() {
        return local;
    }
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../cases/fsi2.toml")
}

fn load_case(path: &Path, set: &[String]) -> Result<Case> {
    Ok(Case::load(path, set)?)
}

fn check(case: &Path, set: &[String]) -> Result<ExitCode> {
    let case = load_case(case, set)?;
    println!("{}", case.describe());
    Ok(ExitCode::SUCCESS)
}

fn report(run_dir: &Path, steady_from: Option<f64>) -> Result<ExitCode> {
    if let Some(t0) = steady_from.filter(|t| !(t.is_finite() && *t >= 0.0)) {
        bail!("--steady-from {t0}: the window start must be a finite time ≥ 0 s");
    }
    let mut opts = fsi_reference::ReportOptions::default();
    opts.measure.steady_from_s = steady_from;
    let outcome = fsi_reference::report_with(run_dir, &opts)
        .with_context(|| format!("cannot report on run directory {}", run_dir.display()))?;
    print_outcome(&outcome);
    Ok(ExitCode::SUCCESS)
}

fn run(args: RunArgs) -> Result<ExitCode> {
    let stop = fsi_coupler::signals::stop_flag().context("cannot install the signal handlers")?;
    if let Some(dir) = &args.resume {
        return resume(dir, &args.set, args.threads, stop);
    }
    if let Some(parent) = &args.fork_from {
        return fork(parent, &args, stop);
    }
    let case_path = args.case.clone().unwrap_or_else(default_case);
    let mut set = args.set.clone();
    if let Some(solid) = args.solid {
        let model = match solid {
            SolidChoice::Fem => "fem",
            SolidChoice::Sph => "sph",
        };
        set.push(format!("solid.model=\"{model}\""));
    }
    let case = load_case(&case_path, &set)?;
    let scene = case.derived().scene;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| default_run_dir(&case.name));

    let participants: Vec<Participant> = match (scene.fluid, scene.solid) {
        (false, true) => vec![Participant::solid_of(&case)],
        (true, false) => vec![Participant::FluidSph],
        (true, true) => Vec::new(),
        (false, false) => bail!(
            "{}: the scene has neither a fluid nor an elastic solid: nothing to run",
            case_path.display()
        ),
    };

    let run_dir = fsi_reference::RunDir::create(&out)
        .with_context(|| format!("cannot create run directory {}", out.display()))?;
    run_dir
        .write_case(&case.to_toml_string())
        .with_context(|| format!("cannot write the case into {}", out.display()))?;
    let started = if participants.is_empty() {
        format!(
            "fluid-sph + {} + coupler",
            Participant::solid_of(&case).name()
        )
    } else {
        participants
            .iter()
            .map(|p| p.name())
            .collect::<Vec<_>>()
            .join(" + ")
    };
    eprintln!(
        "fsi: running {} ({started}) in {}",
        case.name,
        out.display()
    );

    if participants.is_empty() {
        let opts = fsi_coupler::fsi_run::FsiOptions {
            threads: args.threads,
            progress: true,
            stop: Some(stop),
            resume: false,
        };
        return coupled(&case, &run_dir, &opts);
    }

    single(&case, &run_dir, &participants, args.threads, &stop, false)
}

/// A fluid-only or solid-only run: its one participant runs standalone (`resume`: the fluid
/// continues from `RUN/checkpoint/fluid-sph.bin`); SIGINT/SIGTERM to `fsi` stop it with
/// SIGTERM, on which it ends after its step with an `interrupted` summary (the fluid with a
/// restart checkpoint first).
fn single(
    case: &Case,
    run_dir: &fsi_reference::RunDir,
    participants: &[Participant],
    threads: Option<usize>,
    stop: &std::sync::atomic::AtomicBool,
    resume: bool,
) -> Result<ExitCode> {
    let out = run_dir.path().to_path_buf();
    let resolved = run_dir.path().join("case.toml");
    let mut participant_args = vec![
        "--case".to_string(),
        resolved.display().to_string(),
        "--out".to_string(),
        out.display().to_string(),
    ];
    if resume {
        participant_args.push("--resume".to_string());
    }
    let mut processes = Vec::new();
    for p in participants {
        processes.push(ParticipantProcess::spawn(
            *p,
            &participant_args,
            &[],
            threads,
        )?);
    }
    let mut failed = Vec::new();
    let mut interrupted = false;
    for proc in &mut processes {
        // Poll, so that SIGINT/SIGTERM to `fsi` stops the participant (its own process group
        // does not get the terminal's Ctrl-C).
        let status = loop {
            if let Some(status) = proc.try_exit_status()? {
                break status;
            }
            if stop.load(std::sync::atomic::Ordering::SeqCst) {
                interrupted = true;
                proc.terminate(std::time::Duration::from_secs(10));
            }
            std::thread::sleep(std::time::Duration::from_millis(50));
        };
        if !status.success() && !interrupted {
            failed.push(format!("{} ({status})", proc.participant.name()));
        }
    }
    if interrupted {
        // The participant, on SIGTERM, ends after its current step and writes an `interrupted`
        // summary with what it measured; if it could not (killed after the grace time), say at
        // least how far the probes got.
        let summary_path = run_dir.file("summary.json");
        let written = std::fs::read_to_string(&summary_path)
            .ok()
            .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
            .filter(|v| v.get("status").and_then(|s| s.as_str()) == Some("interrupted"));
        let sim_time_s = std::fs::read_to_string(run_dir.file("probes.csv"))
            .ok()
            .and_then(|t| fsi_reference::Probes::parse(&t).ok())
            .and_then(|p| p.last_time())
            .unwrap_or(0.0);
        let message = if fluid_sph::standalone::restart_file(&out).exists() {
            format!(
                "interrupted by a signal at t = {sim_time_s} s; checkpoint written: continue \
                 with `fsi run --resume {}`",
                out.display()
            )
        } else {
            let why = if participants.contains(&Participant::FluidSph) {
                "no restart checkpoint was written"
            } else {
                "solid-only runs write no restart checkpoint"
            };
            format!(
                "interrupted by a signal at t = {sim_time_s} s; {why}: run the case again (what \
                 was written stays in {})",
                out.display()
            )
        };
        if let Some(mut v) = written {
            // the participant's summary, with the command that continues the run
            v["error"] = serde_json::Value::String(message.clone());
            let text = serde_json::to_string_pretty(&v).unwrap_or_default();
            fsi_reference::rundir::write_atomic(&summary_path, text.as_bytes())
                .with_context(|| format!("cannot update {}", summary_path.display()))?;
        } else {
            let mut summary =
                fsi_reference::Summary::new(&case.name, fsi_reference::RunStatus::Interrupted);
            summary.sim_time_s = sim_time_s;
            summary.error = Some(message.clone());
            run_dir
                .write_summary(&summary)
                .with_context(|| format!("cannot write the summary into {}", out.display()))?;
        }
        // the report of the part that ran (the summary keeps its status and message)
        match fsi_reference::report(&out) {
            Ok(outcome) => print_outcome(&outcome),
            Err(e) => eprintln!("fsi: report failed: {e}"),
        }
        eprintln!("fsi: {message}");
        return Ok(ExitCode::from(fsi_coupler::signals::INTERRUPTED_EXIT));
    }
    if !failed.is_empty() {
        bail!(
            "participant {} failed; the run directory {} keeps what was written",
            failed.join(", "),
            out.display()
        );
    }
    match fsi_reference::report(&out) {
        Ok(outcome) => print_outcome(&outcome),
        Err(e) => eprintln!("fsi: report failed: {e}"),
    }
    Ok(ExitCode::SUCCESS)
}

/// Runs (or resumes) a coupled case and reports; an interrupted run exits with
/// [`fsi_coupler::signals::INTERRUPTED_EXIT`] and the command that resumes it.
fn coupled(
    case: &Case,
    run_dir: &fsi_reference::RunDir,
    opts: &fsi_coupler::fsi_run::FsiOptions,
) -> Result<ExitCode> {
    use fsi_coupler::fsi_run::{FsiRunError, run_coupled};
    let out = run_dir.path();
    match run_coupled(case, run_dir, opts) {
        Ok(_) => {}
        Err(FsiRunError::Interrupted(message)) => {
            eprintln!("fsi: {message}");
            return Ok(ExitCode::from(fsi_coupler::signals::INTERRUPTED_EXIT));
        }
        Err(e) => {
            return Err(anyhow::Error::new(e).context(format!(
                "coupled run of {} failed; the run directory {} keeps what was written",
                case.name,
                out.display()
            )));
        }
    }
    match fsi_reference::report(out) {
        Ok(outcome) => print_outcome(&outcome),
        Err(e) => eprintln!("fsi: report failed: {e}"),
    }
    Ok(ExitCode::SUCCESS)
}

/// `fsi run --resume RUN_DIR [--set run.end_time=T]`: continues a coupled or fluid-only run
/// from its last checkpoint (with a later end time: [`fsi_coupler::extend`]).
fn resume(
    dir: &Path,
    set: &[String],
    threads: Option<usize>,
    stop: std::sync::Arc<std::sync::atomic::AtomicBool>,
) -> Result<ExitCode> {
    let run_dir = fsi_reference::RunDir::open(dir)
        .with_context(|| format!("cannot resume: no run directory {}", dir.display()))?;
    let case_file = run_dir.file("case.toml");
    let mut case =
        load_case(&case_file, &[]).with_context(|| format!("cannot resume {}", dir.display()))?;
    if !set.is_empty() {
        let extended = load_case(&case_file, set)
            .with_context(|| format!("cannot resume {}", dir.display()))?;
        let changes = fsi_coupler::extend::extend(&run_dir, &case, &extended)
            .with_context(|| format!("cannot resume {}", dir.display()))?;
        if !changes.is_empty() {
            let what = changes
                .iter()
                .map(|c| format!("{} {} -> {}", c.key, c.from, c.to))
                .collect::<Vec<_>>()
                .join(", ");
            let line = format!("extended from its last checkpoint: {what}");
            eprintln!("fsi: {}: {line}", dir.display());
            run_dir
                .log_writer()
                .and_then(|mut log| log.from("fsi", &line))
                .with_context(|| format!("cannot write the log of {}", dir.display()))?;
        }
        case = extended;
    }
    let scene = case.derived().scene;
    if scene.fluid && !scene.solid {
        let file = fluid_sph::standalone::restart_file(dir);
        if !file.exists() {
            bail!(
                "cannot resume {}: no restart checkpoint {} (the run stopped before its first \
                 checkpoint, or was started before fluid-only runs wrote them)",
                dir.display(),
                file.display()
            );
        }
        eprintln!("fsi: resuming {} in {}", case.name, dir.display());
        return single(
            &case,
            &run_dir,
            &[Participant::FluidSph],
            threads,
            &stop,
            true,
        );
    }
    if !(scene.fluid && scene.solid) {
        bail!(
            "cannot resume {}: solid-only runs write no restart checkpoints (they take seconds \
             to minutes: run the case again)",
            dir.display()
        );
    }
    eprintln!("fsi: resuming {} in {}", case.name, dir.display());
    let opts = fsi_coupler::fsi_run::FsiOptions {
        threads,
        progress: true,
        stop: Some(stop),
        resume: true,
    };
    coupled(&case, &run_dir, &opts)
}

/// `fsi run --fork-from PARENT`: a new run directory from PARENT's last checkpoint.
fn fork(
    parent: &Path,
    args: &RunArgs,
    stop: std::sync::Arc<std::sync::atomic::AtomicBool>,
) -> Result<ExitCode> {
    let case_path = args
        .case
        .clone()
        .unwrap_or_else(|| parent.join("case.toml"));
    let case = load_case(&case_path, &args.set)?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| default_run_dir(&case.name));
    let (run_dir, fork) = fsi_coupler::fork::prepare(parent, &case, &out)
        .with_context(|| format!("cannot fork {} into {}", parent.display(), out.display()))?;
    eprintln!(
        "fsi: forking {} at t = {} s into {} (changed: {}; reset: {})",
        parent.display(),
        fork.start.t,
        out.display(),
        fork.changes
            .iter()
            .map(|c| format!("{} {} -> {}", c.key, c.from, c.to))
            .collect::<Vec<_>>()
            .join(", "),
        fork.start.reset.join(", ")
    );
    let opts = fsi_coupler::fsi_run::FsiOptions {
        threads: args.threads,
        progress: true,
        stop: Some(stop),
        resume: true,
    };
    coupled(&case, &run_dir, &opts)
}

fn bench(which: BenchCommand) -> Result<ExitCode> {
    match which {
        BenchCommand::Fluid {
            dx,
            threads,
            seconds,
            passes,
            warmup,
            params,
        } => {
            let mut opts = fluid_sph::bench::BenchOptions {
                seconds,
                warmup,
                pass_timing: passes.map(Into::into),
                overrides: params,
                ..Default::default()
            };
            if !dx.is_empty() {
                opts.dx = dx;
            }
            if !threads.is_empty() {
                opts.threads = threads;
            }
            fluid_sph::bench::bench(&opts, print_json_line).context("fluid benchmark failed")?;
        }
        BenchCommand::Machine { threads, seconds } => {
            let threads = if threads.is_empty() {
                vec![1, 2]
            } else {
                threads
            };
            fluid_sph::bench::machine(&threads, seconds, print_json_line)
                .context("machine benchmark failed")?;
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// One benchmark result as a JSON line on stdout. A closed pipe (`fsi bench … | head`) ends
/// the process quietly instead of panicking in `println!`.
fn print_json_line<T: serde::Serialize>(result: &T) {
    use std::io::Write;
    let line = match serde_json::to_string(result) {
        Ok(line) => line,
        Err(e) => return eprintln!("fsi bench: cannot print a result: {e}"),
    };
    if let Err(e) = writeln!(std::io::stdout().lock(), "{line}") {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            std::process::exit(0);
        }
        eprintln!("fsi bench: cannot print a result: {e}");
    }
}

/// Prints the comparison table of a report and where its files are.
fn print_outcome(outcome: &fsi_reference::ReportOutcome) {
    println!(
        "{}",
        fsi_reference::report::comparison_table(&outcome.measurements)
    );
    println!("report: {}", outcome.report.display());
    if let Some(p) = &outcome.pictures {
        println!("pictures: {} in {:.2} s", p.files.len(), p.seconds);
    }
    if let Some(e) = &outcome.picture_error {
        eprintln!("fsi: pictures not rendered: {e}");
    }
}

fn participant(which: ParticipantCommand) -> Result<ExitCode> {
    use fsi_coupler::participants;
    use fsi_coupler::transport::ipc::{IpcParticipant, IpcSettings};
    let (name, a) = match &which {
        ParticipantCommand::SolidFem(a) => (participants::SOLID, a),
        ParticipantCommand::SolidSph(a) => (participants::SOLID_SPH, a),
        ParticipantCommand::FluidSph(a) => (participants::FLUID, a),
    };
    let case = load_case(&a.case, &[])?;
    if a.serve {
        // Create the node first (the coupler waits for it), then build the solver.
        let transport = IpcParticipant::from_env(name, IpcSettings::default())
            .with_context(|| format!("{name}: cannot connect to the coupler"))?;
        let threads = std::env::var("RAYON_NUM_THREADS")
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(0);
        let end = match which {
            ParticipantCommand::SolidFem(_) => {
                participants::solid::serve(&case, &a.out, transport)?
            }
            ParticipantCommand::SolidSph(_) => {
                participants::solid_sph::serve(&case, &a.out, transport)?
            }
            ParticipantCommand::FluidSph(_) => {
                participants::fluid::serve(&case, &a.out, threads, transport)?
            }
        };
        if end == fsi_coupler::transport::ServeEnd::TerminationRequested {
            // The coupler sends SIGTERM to its participants when a run ends early (its own
            // error, Ctrl-C); say so, so that this line is not read as a second failure.
            bail!(
                "{name}: stopped by a termination signal (the coupler ends its participants so \
                 when the run stops early; the run's own message follows)"
            );
        }
        return Ok(ExitCode::SUCCESS);
    }
    let run_dir = fsi_reference::RunDir::open(&a.out)
        .with_context(|| format!("cannot open run directory {}", a.out.display()))?;
    // `fsi` ends a single-participant run with SIGTERM: the participant finishes its step and
    // writes an `interrupted` summary of what it measured.
    let stop =
        Some(fsi_coupler::signals::stop_flag().context("cannot install the signal handlers")?);
    let status = match which {
        ParticipantCommand::SolidFem(_) => {
            let options = solid_fem::standalone::StandaloneOptions {
                stop,
                ..Default::default()
            };
            solid_fem::standalone::run(&case, &run_dir, &options)
                .with_context(|| format!("solid-fem failed on {}", a.case.display()))?
                .summary
                .status
        }
        ParticipantCommand::SolidSph(_) => {
            let options = fluid_sph::total_lagrangian::standalone::StandaloneOptions {
                stop,
                ..Default::default()
            };
            fluid_sph::total_lagrangian::standalone::run(&case, &run_dir, &options)
                .with_context(|| format!("solid-sph failed on {}", a.case.display()))?
                .summary
                .status
        }
        ParticipantCommand::FluidSph(_) => {
            let options = fluid_sph::standalone::StandaloneOptions {
                stop,
                ..Default::default()
            };
            let mut store = fluid_sph::standalone::FileRestartStore::new(&a.out, &case);
            let resume = if a.resume {
                Some(store.read().context("cannot resume the fluid")?)
            } else {
                None
            };
            fluid_sph::standalone::run_resumable(
                &case,
                &run_dir,
                &options,
                Some(&mut store),
                resume,
            )
            .with_context(|| format!("fluid-sph failed on {}", a.case.display()))?
            .summary
            .status
        }
    };
    if status == fsi_reference::RunStatus::Interrupted {
        return Ok(ExitCode::from(fsi_coupler::signals::INTERRUPTED_EXIT));
    }
    Ok(ExitCode::SUCCESS)
}

//! A coupled FSI run: the coupler process's driver.
//!
//! It starts the fluid and the solid as participant processes (re-executing `fsi` with
//! `participant … --serve`), connects to them over iceoryx2 with a run-unique prefix, hands the
//! fluid's interface points to the solid (`Setup`), then couples window after window with the
//! scheme of the case ([`crate::acceleration::CouplingLoop`]), writing `probes.csv`,
//! `coupling.csv`, ParaView snapshots (`Write`) and finally `summary.json`. Any failure of a
//! participant ends the run with a message that names it and the window; the other process is
//! shut down; what was written stays readable.

use std::cell::RefCell;
use std::rc::Rc;
use std::time::{Duration, Instant};

use fsi_cases::{Case, Predictor as CasePredictor, Scheme as CaseScheme};
use fsi_reference::summary::{CouplingSummary, FluidSummary};
use fsi_reference::{
    CouplingLogWriter, ProbeRow, ProbeWriter, RunDir, RunStatus, SteadyCriterion, SteadyMonitor,
    SteadyVerdict, Summary,
};

use crate::acceleration::{
    AccelerationParams, CapPolicy, CouplingError, CouplingLoop, CouplingLoopState, CouplingParams,
    Field, InterfaceLayout, Predictor, RemotePair, Scheme, StaggeringParams, Window,
};
use crate::checkpoint;
use crate::launch::{LaunchError, Participant, ParticipantProcess};
use crate::participants::fluid::FluidRestart;
use crate::participants::{FLUID, INTERFACE_VALUES_PER_POINT};
use crate::protocol::Command;
use crate::transport::ipc::{
    COUPLER_PID_ENV, IpcCoupler, IpcSettings, RUN_ID_ENV, RunId, cleanup_stale_runs,
};
use crate::transport::{CouplerLink, LinkTiming, ReplyTimeouts, TransportError};

/// Errors of a coupled run.
#[derive(Debug, thiserror::Error)]
pub enum FsiRunError {
    /// The case is not a coupled scene or lacks a section.
    #[error("{0}")]
    Case(String),
    /// A participant could not be started.
    #[error(transparent)]
    Launch(#[from] LaunchError),
    /// The transport failed outside the window loop (connect, setup, finish).
    #[error("{stage}: {source}")]
    Transport {
        /// What the coupler was doing.
        stage: &'static str,
        /// The transport error (names the participant).
        source: TransportError,
    },
    /// The coupling failed in a window (names window, time, participant or quantity).
    #[error(transparent)]
    Coupling(#[from] CouplingError),
    /// Writing the run directory failed.
    #[error(transparent)]
    RunDir(#[from] fsi_reference::RunDirError),
    /// A restart file could not be written or read (names the file).
    #[error(transparent)]
    Checkpoint(#[from] checkpoint::CheckpointError),
    /// SIGINT/SIGTERM: the run stopped after a checkpoint (the message says how to resume).
    #[error("{0}")]
    Interrupted(String),
}

/// Options of the coupled run that are not part of the case.
#[derive(Debug, Clone)]
pub struct FsiOptions {
    /// Rayon threads of each participant (`None`: all cores). The scheme is serial, so the
    /// fluid and the solid never compute at the same time and may both use every core.
    pub threads: Option<usize>,
    /// Print a progress line to stderr about once a second.
    pub progress: bool,
    /// Set (by a signal handler) to stop the run after the current window with a checkpoint
    /// ([`FsiRunError::Interrupted`]).
    pub stop: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
    /// Continue from the run directory's last checkpoint (`checkpoint/coupler.bin`) instead of
    /// starting at t = 0; the run directory's case.toml must be the one it was written with.
    pub resume: bool,
}

impl Default for FsiOptions {
    fn default() -> Self {
        Self {
            threads: None,
            progress: true,
            stop: None,
            resume: false,
        }
    }
}

/// What a finished coupled run reports.
#[derive(Debug, Clone)]
pub struct FsiOutcome {
    /// The summary as written (before the report adds the measured values).
    pub summary: Summary,
}

/// The coupling parameters of a case.
pub fn coupling_params(case: &Case) -> Result<(CouplingParams, f64), FsiRunError> {
    let c = case
        .coupling
        .as_ref()
        .ok_or_else(|| FsiRunError::Case(format!("{}: no [coupling] section", case.origin)))?;
    let (scheme, acceleration) = match c.scheme {
        CaseScheme::Explicit => (
            Scheme::Explicit,
            AccelerationParams::Constant { omega: c.omega },
        ),
        CaseScheme::Constant => (
            Scheme::Implicit,
            AccelerationParams::Constant { omega: c.omega },
        ),
        CaseScheme::Aitken => (
            Scheme::Implicit,
            AccelerationParams::Aitken {
                omega_init: c.omega,
            },
        ),
        CaseScheme::IqnIls => (Scheme::Implicit, AccelerationParams::iqn_ils(c.omega)),
    };
    let params = CouplingParams {
        scheme,
        acceleration,
        rel_tol: c.rel_tol,
        abs_tol: c.abs_tol,
        max_iterations: c.max_iterations,
        on_cap: if c.strict {
            CapPolicy::Strict
        } else {
            CapPolicy::Lenient
        },
        predictor: match c.predictor {
            CasePredictor::Constant => Predictor::Constant,
            CasePredictor::Linear => Predictor::Linear,
            CasePredictor::Quadratic => Predictor::Quadratic,
        },
        staggering: StaggeringParams {
            limit: c.staggering_limit,
            ..StaggeringParams::default()
        },
    };
    Ok((params, c.window))
}

/// Upper estimate of the interface points (the plate's boundary particles) for sizing the
/// shared-memory segments; larger messages still work (the segments grow).
fn estimate_points(case: &Case) -> usize {
    match (&case.plate, &case.fluid) {
        (Some(p), Some(f)) => {
            let layers = (p.thickness / f.dx).ceil() + 8.0;
            ((p.length + p.thickness) / f.dx * layers) as usize + 64
        }
        _ => 1024,
    }
}

/// Runs the coupled case `case` (already written to `run_dir/case.toml`) in `run_dir`; with
/// [`FsiOptions::resume`] it continues from the run directory's last checkpoint instead.
pub fn run_coupled(
    case: &Case,
    run_dir: &RunDir,
    opts: &FsiOptions,
) -> Result<FsiOutcome, FsiRunError> {
    let start = Instant::now();
    let mut log = run_dir.log_writer()?;
    let (params, window) = coupling_params(case)?;
    let scheme_name = case
        .coupling
        .as_ref()
        .map(|c| format!("{:?}", c.scheme).to_lowercase())
        .unwrap_or_default();
    // Read the checkpoint before anything starts: a missing, damaged or foreign one is an
    // error that names the file.
    let resume = if opts.resume {
        let path = checkpoint::dir(run_dir.path()).join(checkpoint::COUPLER_FILE);
        let (header, state): (_, CouplerState) =
            checkpoint::read_file(&path, COUPLER, case.hash())?;
        log.from(
            "fsi",
            &format!(
                "resuming from {} (window {}, t = {} s)",
                path.display(),
                header.window,
                header.t
            ),
        )?;
        Some(state)
    } else {
        None
    };

    let mut settings =
        IpcSettings::for_interface(estimate_points(case), INTERFACE_VALUES_PER_POINT);
    // SIGINT/SIGTERM are the driver's business (FsiOptions::stop): a wait must not return
    // early on them, the current window is finished first.
    settings.handle_termination_signals = false;
    if let Err(e) = cleanup_stale_runs(&settings, None, Duration::from_secs(60)) {
        log.from("fsi", &format!("stale shared memory not cleaned: {e}"))?;
    }
    let run = RunId::generate();
    let solid = Participant::solid_of(case);
    let mut coupler =
        IpcCoupler::new(&run, &[FLUID, solid.name()], settings).map_err(|source| {
            FsiRunError::Transport {
                stage: "creating the coupler's iceoryx2 node",
                source,
            }
        })?;

    let case_file = run_dir.file("case.toml").display().to_string();
    let out = run_dir.path().display().to_string();
    let args: Vec<String> = ["--case", &case_file, "--out", &out, "--serve"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let envs = [
        (RUN_ID_ENV, run.as_str().to_owned()),
        (COUPLER_PID_ENV, std::process::id().to_string()),
    ];
    let processes = Rc::new(RefCell::new(Vec::new()));
    for p in [Participant::FluidSph, solid] {
        let proc = ParticipantProcess::spawn(p, &args, &envs, opts.threads)?;
        log.from(
            "fsi",
            &format!(
                "started {} (pid {}), run {}",
                p.name(),
                proc.id(),
                run.as_str()
            ),
        )?;
        processes.borrow_mut().push(proc);
    }
    let watched = Rc::clone(&processes);
    coupler.set_exit_check(Box::new(move |name| {
        let mut procs = watched.borrow_mut();
        let proc = procs.iter_mut().find(|p| p.participant.name() == name)?;
        match proc.try_exit_status() {
            Ok(Some(status)) => Some(status.to_string()),
            _ => None,
        }
    }));

    let result = couple(
        case, run_dir, coupler, params, window, opts, &mut log, start, resume,
    );
    let shut_down = |procs: &Rc<RefCell<Vec<ParticipantProcess>>>| {
        for p in procs.borrow_mut().iter_mut() {
            p.terminate(Duration::from_secs(10));
        }
    };
    match result {
        Ok(mut summary) => {
            // Participants exit after their Finish reply was taken; give them a moment.
            for p in processes.borrow_mut().iter_mut() {
                let deadline = Instant::now() + Duration::from_secs(15);
                while Instant::now() < deadline {
                    if let Ok(Some(_)) = p.try_exit_status() {
                        break;
                    }
                    std::thread::sleep(Duration::from_millis(20));
                }
            }
            shut_down(&processes);
            summary.coupling.get_or_insert_with(|| CouplingSummary {
                scheme: scheme_name.clone(),
                windows: 0,
                iterations_mean: 0.0,
                iterations_max: 0,
                unconverged_windows: 0,
                staggering_residual: None,
            });
            run_dir.write_summary(&summary)?;
            if summary.status == RunStatus::Interrupted {
                let message = summary.error.clone().unwrap_or_default();
                log.from("fsi", &message)?;
                return Err(FsiRunError::Interrupted(message));
            }
            log.from("fsi", "done")?;
            Ok(FsiOutcome { summary })
        }
        Err(failure) => {
            let (err, partial) = *failure;
            shut_down(&processes);
            let message = err.to_string();
            let _ = log.from("fsi", &format!("error: {message}"));
            let mut summary =
                partial.unwrap_or_else(|| Summary::new(&case.name, RunStatus::Failed));
            summary.status = RunStatus::Failed;
            summary.error = Some(message);
            summary.wall_time_s = start.elapsed().as_secs_f64();
            let _ = run_dir.write_summary(&summary);
            Err(err)
        }
    }
}

/// The writer name of the coupler's restart file.
pub(crate) const COUPLER: &str = "coupler";

/// The coupler's restart state: everything the next window and the outputs depend on.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
struct CouplerState {
    /// Index and start time of the next window.
    next_window: u64,
    t: f64,
    /// Predictor history, Aitken ω / IQN-ILS columns, totals.
    scheme: CouplingLoopState,
    /// Output schedule.
    next_output: f64,
    next_probe: f64,
    snapshot: u64,
    fluid_steps: u64,
    /// Lengths of the logs at the checkpoint (what a resumed run keeps) and the last probe time.
    probes_len: u64,
    probes_last_t: Option<f64>,
    coupling_len: u64,
    iterations_len: u64,
    /// The steady-stop test's samples.
    steady: Option<SteadyMonitor>,
    /// Wall time and its split of the run up to the checkpoint, over all earlier segments
    /// (`timing.wall_s` is the run's wall time so far).
    timing: LoopTiming,
    /// Number of times the run was resumed before.
    resumed: u32,
}

/// A failure inside the window loop, with the summary of what was done so far.
type Failure = Box<(FsiRunError, Option<Summary>)>;

fn file_len(path: &std::path::Path) -> Result<u64, FsiRunError> {
    std::fs::metadata(path)
        .map(|m| m.len())
        .map_err(|e| FsiRunError::RunDir(io_error("reading the length of", path, e)))
}

/// The steady-stop test of the case, if any: monitored columns and criterion.
fn steady_monitor(case: &Case) -> Option<SteadyMonitor> {
    let st = case.run.steady.as_ref()?;
    Some(SteadyMonitor::new(
        st.quantities
            .iter()
            .map(|q| q.column().to_owned())
            .collect(),
        SteadyCriterion {
            rel_tol: st.rel_tol,
            span: st.span,
            after: st.after,
        },
    ))
}

fn steady_value(name: &str, row: &ProbeRow) -> f64 {
    let v = match name {
        "drag" => row.drag,
        "lift" => row.lift,
        "ux_A" => row.ux_a,
        "uy_A" => row.uy_a,
        _ => None,
    };
    v.unwrap_or(f64::NAN)
}

#[allow(clippy::too_many_arguments)]
fn couple(
    case: &Case,
    run_dir: &RunDir,
    mut coupler: IpcCoupler,
    params: CouplingParams,
    window: f64,
    opts: &FsiOptions,
    log: &mut fsi_reference::LogWriter,
    start: Instant,
    resume: Option<CouplerState>,
) -> Result<Summary, Failure> {
    let transport = |stage: &'static str| {
        move |source| Box::new((FsiRunError::Transport { stage, source }, None))
    };
    let plain = |e: FsiRunError| Box::new((e, None));
    coupler
        .wait_for_participants()
        .map_err(transport("waiting for the participants to connect"))?;
    let mut link = CouplerLink::new(coupler, case.hash(), ReplyTimeouts::default());
    let solid = Participant::solid_of(case);

    // Setup: the fluid's plate particles become the solid's interface points.
    let mut points = Vec::new();
    link.call(FLUID, &Command::Setup, &[], &mut points)
        .map_err(transport("setup of the fluid"))?;
    let mut solid_setup = Vec::new();
    link.call(solid.name(), &Command::Setup, &points, &mut solid_setup)
        .map_err(transport("setup of the solid"))?;
    let n = points.len() / 2;
    let solid_size = solid_setup.first().copied().unwrap_or(0.0) as u64;
    // The solid's setup reply leads with its size: free dofs of the FEM plate, particles of
    // the SPH plate.
    let solid_unit = match case.solid.as_ref().map(|s| s.model) {
        Some(fsi_cases::SolidModel::Sph) => "solid particles",
        _ => "solid dofs",
    };
    log.from(
        "fsi",
        &format!("{n} interface points, {solid_size} {solid_unit}, window {window} s"),
    )
    .map_err(|e| plain(e.into()))?;

    // Interface data: displacement (convergence-tested, drives the acceleration) and velocity
    // (relaxed with the same coefficients; not tested, like preCICE's FSI3 tutorial, since
    // it follows the displacement through the time integrator).
    let layout = InterfaceLayout::new(vec![
        Field {
            name: "displacement".into(),
            range: 0..2 * n,
            primary: true,
            abs_tol: None,
        },
        Field {
            name: "velocity".into(),
            range: 2 * n..4 * n,
            primary: false,
            abs_tol: Some(f64::INFINITY),
        },
    ])
    .map_err(|e| plain(e.into()))?;
    let mut scheme =
        CouplingLoop::new(params, layout, vec![0.0; 4 * n]).map_err(|e| plain(e.into()))?;
    // The monitors at the end of the fluid's Advance replies are [drag, lift, steps], the
    // solid's [u_x(A), u_y(A), Newton iterations] (participants module docs).
    let mut pair = RemotePair::new(link, FLUID, solid.name());

    let probes_path = run_dir.file("probes.csv");
    let coupling_path = run_dir.file("coupling.csv");
    let iterations_path = run_dir.file("coupling_iterations.csv");
    let end_time = case.run.end_time;
    let n_windows = ((end_time / window) - 1e-9).ceil().max(1.0) as u64;
    let output_every = case.run.output_interval;
    let probe_every = case.run.probe_interval;
    // Checkpoint every `checkpoint_every` windows (0: never; interrupts write one anyway).
    let checkpoint_every = if case.run.checkpoint_interval > 0.0 {
        ((case.run.checkpoint_interval / window).round() as u64).max(1)
    } else {
        0
    };
    let mut st = CouplerState {
        next_window: 0,
        t: 0.0,
        scheme: scheme.export_state(),
        next_output: 0.0,
        next_probe: 0.0,
        snapshot: 0,
        fluid_steps: 0,
        probes_len: 0,
        probes_last_t: None,
        coupling_len: 0,
        iterations_len: 0,
        steady: steady_monitor(case),
        timing: LoopTiming::default(),
        resumed: 0,
    };
    let resumed = resume.is_some();
    let (mut probes, mut coupling_log, mut iteration_log) = if let Some(saved) = resume {
        let load = Command::Load {
            window: saved.next_window,
            t: saved.t,
        };
        pair.both(load)
            .map_err(transport("loading the participants' restart files"))?;
        scheme
            .import_state(saved.scheme.clone())
            .map_err(|e| plain(e.into()))?;
        st = saved;
        st.resumed += 1;
        let writers = (
            ProbeWriter::resume(&probes_path, &[], st.probes_len, st.probes_last_t),
            CouplingLogWriter::resume(&coupling_path, st.coupling_len),
            IterationLog::resume(&iterations_path, st.iterations_len),
        );
        (
            writers.0.map_err(|e| plain(e.into()))?,
            writers.1.map_err(|e| plain(e.into()))?,
            writers.2.map_err(|e| plain(e.into()))?,
        )
    } else {
        (
            run_dir.probe_writer(&[]).map_err(|e| plain(e.into()))?,
            run_dir.coupling_writer().map_err(|e| plain(e.into()))?,
            IterationLog::create(&iterations_path).map_err(|e| plain(e.into()))?,
        )
    };
    // One `write` per interval instead of three per window (session 25: they were 10–15 % of
    // the loop's transport share); flushed before every checkpoint and at the end.
    probes.set_flush_interval(LOG_FLUSH_INTERVAL);
    coupling_log.set_flush_interval(LOG_FLUSH_INTERVAL);
    iteration_log.out.set_flush_interval(LOG_FLUSH_INTERVAL);
    let timing_before = st.timing;
    let wall_before = timing_before.wall_s;
    let t_first = st.t;
    let mut last_progress = Instant::now();

    // Link timings at the loop start and after the last completed window (a failed run keeps
    // its split too).
    let loop_start = Instant::now();
    let at_loop_start = [pair.link.timing(FLUID), pair.link.timing(solid.name())];
    let waiting_at_start = pair.link.waiting();
    let timings = std::cell::Cell::new(at_loop_start);
    // The split so far, over all segments of the run.
    let totals = |now: [LinkTiming; 2]| {
        timing_before.plus(LoopTiming::segment(
            at_loop_start,
            now,
            loop_start.elapsed(),
            start.elapsed(),
        ))
    };
    let partial = |scheme: &CouplingLoop, t: f64| {
        let mut s = Summary::new(&case.name, RunStatus::Failed);
        s.sim_time_s = t;
        s.wall_time_s = wall_before + start.elapsed().as_secs_f64();
        s.coupling = Some(coupling_summary(case, scheme));
        s.extra
            .insert("timing".into(), totals(timings.get()).to_json());
        s
    };
    let tol = 1e-9 * window;
    let mut stopped: Option<SteadyVerdict> = None;
    let mut interrupted = false;
    let mut t_reached = st.t;
    for w in st.next_window..n_windows {
        let t = w as f64 * window;
        if t + tol >= st.next_output {
            pair.both(Command::Write {
                step: st.snapshot,
                t,
            })
            .map_err(|e| {
                Box::new((
                    FsiRunError::Transport {
                        stage: "writing a snapshot",
                        source: e,
                    },
                    Some(partial(&scheme, t)),
                ))
            })?;
            st.snapshot += 1;
            st.next_output += output_every;
        }
        let dt = window.min(end_time - t);
        let record = scheme
            .advance_window(&mut pair, Window { index: w, t, dt })
            .map_err(|e| Box::new((e.into(), Some(partial(&scheme, t)))))?;
        coupling_log
            .write(&record.coupling_record())
            .map_err(|e| Box::new((e.into(), Some(partial(&scheme, t)))))?;
        iteration_log
            .write(&record)
            .map_err(|e| Box::new((e.into(), Some(partial(&scheme, t)))))?;
        timings.set([pair.link.timing(FLUID), pair.link.timing(solid.name())]);
        let t1 = t + dt;
        t_reached = t1;
        let (f, a) = pair.accepted();
        st.fluid_steps = f.get(2).copied().unwrap_or(0.0) as u64;
        if t1 + tol >= st.next_probe {
            let row = ProbeRow {
                t: t1,
                ux_a: a.first().copied(),
                uy_a: a.get(1).copied(),
                drag: f.first().copied(),
                lift: f.get(1).copied(),
            };
            probes
                .write(&row, &[])
                .map_err(|e| Box::new((e.into(), Some(partial(&scheme, t1)))))?;
            st.probes_last_t = Some(t1);
            while st.next_probe <= t1 + tol {
                st.next_probe += probe_every;
            }
            if let Some(m) = st.steady.as_mut() {
                let values: Vec<f64> = m.names().iter().map(|q| steady_value(q, &row)).collect();
                stopped = m.push(t1, &values);
            }
        }
        if opts.progress && (last_progress.elapsed().as_secs_f64() > 1.0 || w + 1 == n_windows) {
            last_progress = Instant::now();
            let elapsed = start.elapsed().as_secs_f64();
            let eta = elapsed / (t1 - t_first).max(1e-12) * (end_time - t1);
            let stats = scheme.stats();
            eprintln!(
                "fsi: t = {t1:.4} s / {end_time} s, window {} ({} it, res {:.1e}), mean {:.2} it/window, \
                 u_y(A) = {:.3} mm, {:.0} s elapsed, ETA {:.0} s",
                w + 1,
                record.iterations,
                record.residual,
                stats.iterations_mean(),
                pair.accepted().1.get(1).copied().unwrap_or(0.0) * 1e3,
                elapsed,
                eta
            );
        }
        if stopped.is_some() || w + 1 == n_windows {
            break;
        }
        interrupted = fsi_reference::signals::is_raised(opts.stop.as_ref());
        let periodic = checkpoint_every > 0 && (w + 1) % checkpoint_every == 0;
        if interrupted || periodic {
            st.next_window = w + 1;
            st.t = t1;
            st.scheme = scheme.export_state();
            let flushed = flush_logs(&mut probes, &mut coupling_log, &mut iteration_log);
            flushed.map_err(|e| Box::new((e.into(), Some(partial(&scheme, t1)))))?;
            st.probes_len = file_len(&probes_path).map_err(&plain)?;
            st.coupling_len = file_len(&coupling_path).map_err(&plain)?;
            st.iterations_len = file_len(&iterations_path).map_err(&plain)?;
            let solid_name = solid.name();
            let stamp = |pair: &RemotePair<_>| {
                totals([pair.link.timing(FLUID), pair.link.timing(solid_name)])
            };
            write_checkpoint(&mut pair, run_dir, case, &mut st, stamp, log).map_err(|e| {
                let mut s = partial(&scheme, t1);
                s.extra
                    .insert("checkpoint_error".into(), e.to_string().into());
                Box::new((e, Some(s)))
            })?;
        }
        if interrupted {
            break;
        }
    }

    let flushed = flush_logs(&mut probes, &mut coupling_log, &mut iteration_log);
    flushed.map_err(|e| Box::new((e.into(), Some(partial(&scheme, t_reached)))))?;
    // Finish: both report their sizes and flush.
    let (f, s) = pair.both(Command::Finish).map_err(|e| {
        Box::new((
            FsiRunError::Transport {
                stage: "finishing",
                source: e,
            },
            Some(partial(&scheme, t_reached)),
        ))
    })?;
    let timing = totals([pair.link.timing(FLUID), pair.link.timing(solid.name())]);
    let mut timing_json = timing.to_json();
    if let Some(o) = timing_json.as_object_mut() {
        // The coupler's side of this segment's loop (a resumed or forked run's earlier
        // segments are not in it): sending, waiting for replies, its own work.
        let (w0, w1) = (waiting_at_start, pair.link.waiting());
        let (send_s, wait_s) = (w1.send_s - w0.send_s, w1.wait_s - w0.wait_s);
        let loop_s = loop_start.elapsed().as_secs_f64();
        o.insert(
            "segment".into(),
            serde_json::json!({
                "loop_s": loop_s,
                "send_s": send_s,
                "reply_wait_s": wait_s,
                "coupler_work_s": (loop_s - send_s - wait_s).max(0.0),
            }),
        );
    }
    let mut summary = Summary::new(&case.name, RunStatus::Ok);
    summary.sim_time_s = t_reached;
    summary.threads = opts
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    summary.fluid = Some(FluidSummary {
        particles: f.first().copied().unwrap_or(0.0) as u64,
        dx: case.fluid.as_ref().map_or(0.0, |fl| fl.dx),
        steps: f.get(1).copied().unwrap_or(st.fluid_steps as f64) as u64,
    });
    summary.solid =
        Some(solid.solid_summary(s.first().copied().unwrap_or(solid_size as f64) as u64));
    summary.coupling = Some(coupling_summary(case, &scheme));
    summary.wall_time_s = timing.wall_s;
    summary.extra.insert("timing".into(), timing_json);
    if resumed {
        summary.extra.insert(
            "restart".into(),
            serde_json::json!({
                "resumed": st.resumed,
                "wall_time_before_s": wall_before,
            }),
        );
    }
    if let Some(v) = &stopped {
        summary.extra.insert("stopped_early".into(), v.to_json());
        log.from(
            "fsi",
            &format!(
                "steady at t = {} s (the means of {:?} over the last three {} s spans agree within {}): stopped before run.end_time = {end_time} s",
                v.t,
                st.steady.as_ref().map(|m| m.names().to_vec()).unwrap_or_default(),
                v.criterion.span,
                v.criterion.rel_tol
            ),
        )
        .map_err(|e| plain(e.into()))?;
    }
    if interrupted {
        summary.status = RunStatus::Interrupted;
        summary.error = Some(format!(
            "interrupted by a signal at t = {t_reached} s after window {}; checkpoint written \
             to {}; resume with: fsi run --resume {}",
            st.next_window,
            checkpoint::dir(run_dir.path()).display(),
            run_dir.path().display()
        ));
    }
    Ok(summary)
}

/// Writes the coupler's buffered log lines to their files (before a checkpoint records
/// their lengths, and at the end of the loop).
fn flush_logs(
    probes: &mut ProbeWriter,
    coupling_log: &mut CouplingLogWriter,
    iteration_log: &mut IterationLog,
) -> Result<(), fsi_reference::RunDirError> {
    probes.flush()?;
    coupling_log.flush()?;
    iteration_log.out.flush()
}

/// How often the coupler's per-window logs (probes.csv, coupling.csv,
/// coupling_iterations.csv) reach their files at most: a `kill -9` of the coupler loses at
/// most this much of them (a checkpoint and the end of the run flush them).
const LOG_FLUSH_INTERVAL: Duration = Duration::from_millis(500);

/// Writes one checkpoint generation (the state at the start of window `st.next_window`): the
/// participants' files first, then `coupler.bin` atomically (the commit), then the previous
/// generation is removed. `stamp` gives the run's timing totals once the participants have
/// saved (so that the saved totals count the save requests, as an uninterrupted run does).
fn write_checkpoint<T: crate::transport::CouplerTransport>(
    pair: &mut RemotePair<T>,
    run_dir: &RunDir,
    case: &Case,
    st: &mut CouplerState,
    stamp: impl FnOnce(&RemotePair<T>) -> LoopTiming,
    log: &mut fsi_reference::LogWriter,
) -> Result<(), FsiRunError> {
    let saved = Instant::now();
    let (f, s) = pair
        .both(Command::Save {
            window: st.next_window,
            t: st.t,
        })
        .map_err(|source| FsiRunError::Transport {
            stage: "writing the participants' restart files",
            source,
        })?;
    st.timing = stamp(pair);
    let path = checkpoint::dir(run_dir.path()).join(checkpoint::COUPLER_FILE);
    let header = checkpoint::FileHeader {
        writer: COUPLER.to_owned(),
        case_hash: case.hash(),
        window: st.next_window,
        t: st.t,
    };
    let bytes = checkpoint::write_file(&path, &header, &*st)?;
    checkpoint::remove_other_generations(run_dir.path(), st.next_window);
    log.from(
        "fsi",
        &format!(
            "checkpoint at t = {} s (window {}): fluid {} B, solid {} B, coupler {bytes} B, {:.2} s",
            // Rounded for the log (t is a sum of windows: 3.0000000000000004).
            (st.t * 1e9).round() / 1e9,
            st.next_window,
            f.first().copied().unwrap_or(0.0),
            s.first().copied().unwrap_or(0.0),
            saved.elapsed().as_secs_f64()
        ),
    )?;
    Ok(())
}

/// The window loop's wall time and its split, summed over the segments of a run (a resumed
/// run adds the totals saved in its checkpoint), as summary.json's `timing` [s]:
/// `fluid_busy_s`, `solid_busy_s`: the participants' handler times in the window loop;
/// `transport_s`: the rest of the loop's wall time `loop_s`, i.e. transport and wake-ups plus
/// the coupler's own work per window (acceleration, CSV lines): an upper bound of the transport
/// cost, except that the solid's handlers of the commands sent to both at once (Write, Save)
/// overlap the fluid's and are subtracted too, which can only lower it by that (small) handler
/// time; `coupler_s`: the time outside the loop (start-up: processes, solver set-up, `Setup`,
/// `Load`; `Finish`); `calls`: requests in the loop; `wall_s`: the run's wall time. The
/// summary adds `segment`, the coupler's side of the last segment only (not saved in
/// checkpoints): `send_s`, `reply_wait_s` ([`crate::transport::LinkWaiting`]) and
/// `coupler_work_s`, the rest of that segment's loop.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
struct LoopTiming {
    fluid_busy_s: f64,
    solid_busy_s: f64,
    loop_s: f64,
    wall_s: f64,
    calls: u64,
}

impl LoopTiming {
    /// One segment: the link counters at the loop start and now, the loop's and the segment's
    /// wall time.
    fn segment(
        at_start: [LinkTiming; 2],
        now: [LinkTiming; 2],
        loop_s: Duration,
        wall: Duration,
    ) -> Self {
        Self {
            fluid_busy_s: now[0].busy_s - at_start[0].busy_s,
            solid_busy_s: now[1].busy_s - at_start[1].busy_s,
            loop_s: loop_s.as_secs_f64(),
            wall_s: wall.as_secs_f64(),
            calls: now[0].calls + now[1].calls - at_start[0].calls - at_start[1].calls,
        }
    }

    fn plus(self, o: Self) -> Self {
        Self {
            fluid_busy_s: self.fluid_busy_s + o.fluid_busy_s,
            solid_busy_s: self.solid_busy_s + o.solid_busy_s,
            loop_s: self.loop_s + o.loop_s,
            wall_s: self.wall_s + o.wall_s,
            calls: self.calls + o.calls,
        }
    }

    fn to_json(self) -> serde_json::Value {
        serde_json::json!({
            "fluid_busy_s": self.fluid_busy_s,
            "solid_busy_s": self.solid_busy_s,
            "transport_s": (self.loop_s - self.fluid_busy_s - self.solid_busy_s).max(0.0),
            "coupler_s": (self.wall_s - self.loop_s).max(0.0),
            "loop_s": self.loop_s,
            "calls": self.calls,
            "wall_s": self.wall_s,
        })
    }
}

/// `coupling_iterations.csv`: one row per sub-iteration (`window, t, iteration, residual,
/// omega`), the residual being the relative displacement residual ‖x̃ − x‖₂/‖x̃‖₂ before
/// relaxation, so that the convergence inside each window can be studied.
struct IterationLog {
    out: fsi_reference::LineFile,
}

impl IterationLog {
    fn create(path: &std::path::Path) -> Result<Self, fsi_reference::RunDirError> {
        let file = std::fs::File::create(path).map_err(|e| io_error("creating", path, e))?;
        let mut log = Self {
            out: fsi_reference::LineFile::new(file, path),
        };
        log.out.line("window,t,iteration,residual,omega")?;
        Ok(log)
    }

    /// Continues the log of a restarted run: cut to `len` bytes, then appended.
    fn resume(path: &std::path::Path, len: u64) -> Result<Self, fsi_reference::RunDirError> {
        let file = fsi_reference::rundir::truncate_for_append(path, len)?;
        Ok(Self {
            out: fsi_reference::LineFile::new(file, path),
        })
    }

    fn write(
        &mut self,
        r: &crate::acceleration::WindowRecord,
    ) -> Result<(), fsi_reference::RunDirError> {
        for it in &r.history {
            let omega = it.omega.map_or(String::new(), |w| format!("{w:e}"));
            let line = format!(
                "{},{:e},{},{:e},{omega}",
                r.window.index,
                r.window.t + r.window.dt,
                it.iteration,
                it.max_relative
            );
            self.out.line(&line)?;
        }
        Ok(())
    }
}

/// A run-directory I/O error: `action` (a present participle, "creating") failed on `path`.
fn io_error(
    action: &'static str,
    path: &std::path::Path,
    e: std::io::Error,
) -> fsi_reference::RunDirError {
    fsi_reference::RunDirError::Io {
        action,
        path: path.to_path_buf(),
        source: e,
    }
}

fn coupling_summary(case: &Case, scheme: &CouplingLoop) -> CouplingSummary {
    let st = scheme.stats();
    CouplingSummary {
        scheme: case
            .coupling
            .as_ref()
            // The case file's spelling ("iqn-ils", …).
            .and_then(|c| serde_json::to_value(c.scheme).ok())
            .and_then(|v| v.as_str().map(str::to_owned))
            .unwrap_or_default(),
        windows: st.windows as u64,
        iterations_mean: st.iterations_mean(),
        iterations_max: st.iterations_max as u64,
        unconverged_windows: st.unconverged_windows as u64,
        staggering_residual: scheme.staggering_median(),
    }
}

/// What [`fork_checkpoint`] carried over into the new run directory.
#[derive(Debug, Clone, serde::Serialize)]
pub struct ForkStart {
    /// Time of the parent's checkpoint, where the fork starts \[s\].
    pub t: f64,
    /// The parent's window index and length there \[s\].
    pub parent_window: u64,
    /// The parent's coupling window \[s\].
    pub parent_window_s: f64,
    /// The fork's window index at `t` (t / its window).
    pub window: u64,
    /// Fluid steps the parent had made up to `t` (the fork's summary counts from the start).
    pub fluid_steps_before: u64,
    /// The parent's wall time up to `t` \[s\] (not counted in the fork's summary).
    pub parent_wall_time_s: f64,
    /// Parts of the coupler's state that were reset, with the reason.
    pub reset: Vec<String>,
}

/// Starts the run directory `run_dir` (case `case` already written) from the last checkpoint
/// of the parent run `parent` (case `parent_case`): the participants' restart files are copied
/// under the new case hash and window numbering, and the coupler's state is carried over as far
/// as it still means the same thing under the new coupling settings:
///
/// - the interface data x_n of the last window is kept (it is the physical state);
/// - the predictor history x_{n−1}, x_{n−2} is dropped when the window length changes (the
///   extrapolation assumes equal spacing), so the first windows use the lower-order predictors;
/// - the acceleration's carried state (Aitken's last ω, IQN-ILS columns) is kept only when
///   scheme, ω and window are unchanged; otherwise the acceleration starts fresh (Aitken from
///   `coupling.omega`);
/// - the totals (windows, iterations), the logs (probes.csv, coupling.csv,
///   coupling_iterations.csv), the wall time and the steady-stop samples start empty at t;
/// - snapshots continue their numbering, the first one at t.
///
/// Then run it with [`FsiOptions::resume`].
pub fn fork_checkpoint(
    parent: &std::path::Path,
    parent_case: &Case,
    case: &Case,
    run_dir: &RunDir,
) -> Result<ForkStart, FsiRunError> {
    let from = checkpoint::dir(parent).join(checkpoint::COUPLER_FILE);
    let (header, saved): (_, CouplerState) =
        checkpoint::read_file(&from, COUPLER, parent_case.hash())?;
    let (_, parent_window_s) = coupling_params(parent_case)?;
    let (params, window) = coupling_params(case)?;
    let t = header.t;
    let index = (t / window).round();
    if (index * window - t).abs() > 1e-6 * window {
        return Err(FsiRunError::Case(format!(
            "{}: the checkpoint time t = {t} s is not a multiple of coupling.window = {window} s; \
             a fork needs a window that divides it",
            from.display()
        )));
    }
    let index = index as u64;
    if t + 1e-9 * window >= case.run.end_time {
        return Err(FsiRunError::Case(format!(
            "run.end_time = {} s: the fork starts at the checkpoint time t = {t} s of {}; \
             set a later end time",
            case.run.end_time,
            parent.display()
        )));
    }
    let same_window = window.to_bits() == parent_window_s.to_bits();
    let parent_c = parent_case.coupling.as_ref();
    let c = case.coupling.as_ref();
    let same_rule = match (parent_c, c) {
        (Some(a), Some(b)) => a.scheme == b.scheme && a.omega.to_bits() == b.omega.to_bits(),
        _ => false,
    };
    let mut reset = Vec::new();
    let mut scheme = saved.scheme.clone();
    if !same_window {
        scheme.before = None;
        scheme.before2 = None;
        reset.push(format!(
            "predictor history (window {parent_window_s} s -> {window} s: unequal spacing)"
        ));
    }
    if !(same_window && same_rule) {
        scheme.acceleration = match params.acceleration {
            _ if params.scheme == Scheme::Explicit => None,
            AccelerationParams::Constant { .. } => {
                Some(crate::acceleration::AccelerationState::Stateless)
            }
            AccelerationParams::Aitken { omega_init } => {
                Some(crate::acceleration::AccelerationState::Aitken { omega: omega_init })
            }
            AccelerationParams::IqnIls { .. } => {
                Some(crate::acceleration::AccelerationState::IqnIls {
                    v: Vec::new(),
                    w: Vec::new(),
                    tag: Vec::new(),
                    window: 0,
                    filtered: 0,
                    last_omega: None,
                })
            }
        };
        reset.push("acceleration state (scheme, omega or window changed)".into());
    }
    scheme.stats = Default::default();

    // The participants' files of the checkpoint's generation, re-headed.
    let solid = Participant::solid_of(case);
    if Participant::solid_of(parent_case).name() != solid.name() {
        return Err(FsiRunError::Case(format!(
            "solid.model differs from {}'s: a fork keeps the solid's state",
            parent.display()
        )));
    }
    // (ρ0, c0 of the parent, c0 of the fork) when the fork changes the sound speed.
    let rescale = match (parent_case.fluid.as_ref(), case.fluid.as_ref()) {
        (Some(a), Some(b)) => {
            let (from, to) = (a.resolved_sound_speed(), b.resolved_sound_speed());
            (from.to_bits() != to.to_bits()).then_some((a.density, from, to))
        }
        _ => None,
    };
    for name in [FLUID, solid.name()] {
        let src = checkpoint::participant_file(parent, name, header.window);
        let dst = checkpoint::participant_file(run_dir.path(), name, index);
        let new = checkpoint::FileHeader {
            writer: name.to_owned(),
            case_hash: case.hash(),
            window: index,
            t,
        };
        match rescale {
            Some((rho0, c_from, c_to)) if name == FLUID => {
                let (_, mut state): (_, FluidRestart) =
                    checkpoint::read_file(&src, FLUID, parent_case.hash())?;
                state.rescale_sound_speed(rho0, c_from, c_to);
                checkpoint::write_file(&dst, &new, &state)?;
                reset.push(format!(
                    "fluid density field rescaled to the sound speed {c_to} m/s (parent \
                     {c_from} m/s), keeping its pressure"
                ));
            }
            _ => {
                checkpoint::copy_with_header(&src, &dst, parent_case.hash(), &new)?;
            }
        }
    }

    // Fresh logs with their headers.
    drop(run_dir.probe_writer(&[])?);
    drop(run_dir.coupling_writer()?);
    drop(IterationLog::create(
        &run_dir.file("coupling_iterations.csv"),
    )?);
    let len = |name: &str| file_len(&run_dir.file(name));
    let st = CouplerState {
        next_window: index,
        t,
        scheme,
        next_output: t,
        next_probe: t,
        snapshot: saved.snapshot,
        fluid_steps: saved.fluid_steps,
        probes_len: len("probes.csv")?,
        probes_last_t: None,
        coupling_len: len("coupling.csv")?,
        iterations_len: len("coupling_iterations.csv")?,
        steady: steady_monitor(case),
        timing: LoopTiming::default(),
        resumed: 0,
    };
    let path = checkpoint::dir(run_dir.path()).join(checkpoint::COUPLER_FILE);
    let new = checkpoint::FileHeader {
        writer: COUPLER.to_owned(),
        case_hash: case.hash(),
        window: index,
        t,
    };
    checkpoint::write_file(&path, &new, &st)?;
    Ok(ForkStart {
        t,
        parent_window: header.window,
        parent_window_s,
        window: index,
        fluid_steps_before: saved.fluid_steps,
        parent_wall_time_s: saved.timing.wall_s,
        reset,
    })
}

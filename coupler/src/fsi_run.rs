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
use fsi_reference::{ProbeRow, RunDir, RunStatus, Summary};

use crate::acceleration::{
    AccelerationParams, CapPolicy, CouplingError, CouplingLoop, CouplingParams, Field,
    InterfaceLayout, Predictor, RemotePair, Scheme, Window,
};
use crate::launch::{LaunchError, Participant, ParticipantProcess};
use crate::participants::{FLUID, INTERFACE_VALUES_PER_POINT};
use crate::protocol::Command;
use crate::transport::ipc::{
    COUPLER_PID_ENV, IpcCoupler, IpcSettings, RUN_ID_ENV, RunId, cleanup_stale_runs,
};
use crate::transport::{CouplerLink, ReplyTimeouts, TransportError};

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
}

/// Options of the coupled run that are not part of the case.
#[derive(Debug, Clone)]
pub struct FsiOptions {
    /// Rayon threads of each participant (`None`: all cores). The scheme is serial, so the
    /// fluid and the solid never compute at the same time and may both use every core.
    pub threads: Option<usize>,
    /// Print a progress line to stderr about once a second.
    pub progress: bool,
}

impl Default for FsiOptions {
    fn default() -> Self {
        Self {
            threads: None,
            progress: true,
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

/// Runs the coupled case `case` (already written to `run_dir/case.toml`) in `run_dir`.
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

    let settings = IpcSettings::for_interface(estimate_points(case), INTERFACE_VALUES_PER_POINT);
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
        case, run_dir, coupler, params, window, opts, &mut log, start,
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
            summary.wall_time_s = start.elapsed().as_secs_f64();
            summary.coupling.get_or_insert_with(|| CouplingSummary {
                scheme: scheme_name.clone(),
                windows: 0,
                iterations_mean: 0.0,
                iterations_max: 0,
                unconverged_windows: 0,
            });
            run_dir.write_summary(&summary)?;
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

/// A failure inside the window loop, with the summary of what was done so far.
type Failure = Box<(FsiRunError, Option<Summary>)>;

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
) -> Result<Summary, Failure> {
    let transport = |stage: &'static str| {
        move |source| Box::new((FsiRunError::Transport { stage, source }, None))
    };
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
    let dofs = solid_setup.first().copied().unwrap_or(0.0) as u64;
    log.from(
        "fsi",
        &format!("{n} interface points, {dofs} solid dofs, window {window} s"),
    )
    .map_err(|e| Box::new((e.into(), None)))?;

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
    .map_err(|e| Box::new((e.into(), None)))?;
    let mut scheme = CouplingLoop::new(params, layout, vec![0.0; 4 * n])
        .map_err(|e| Box::new((e.into(), None)))?;
    // The fluid's Accept reply carries [drag, lift, steps], the solid's [u_x(A), u_y(A), Newton
    // iterations] (participants module docs).
    let mut pair = RemotePair::new(link, FLUID, solid.name());

    let mut probes = run_dir
        .probe_writer(&[])
        .map_err(|e| Box::new((e.into(), None)))?;
    let mut coupling_log = run_dir
        .coupling_writer()
        .map_err(|e| Box::new((e.into(), None)))?;
    let iterations_path = run_dir.file("coupling_iterations.csv");
    let mut iteration_log =
        IterationLog::create(&iterations_path).map_err(|e| Box::new((e.into(), None)))?;
    let end_time = case.run.end_time;
    let n_windows = ((end_time / window) - 1e-9).ceil().max(1.0) as u64;
    let output_every = case.run.output_interval;
    let probe_every = case.run.probe_interval;
    let (mut next_output, mut next_probe, mut snapshot) = (0.0, 0.0, 0u64);
    let mut last_progress = Instant::now();
    let mut fluid_steps = 0u64;

    let partial = |scheme: &CouplingLoop, t: f64| {
        let mut s = Summary::new(&case.name, RunStatus::Failed);
        s.sim_time_s = t;
        s.coupling = Some(coupling_summary(case, scheme));
        s
    };
    let tol = 1e-9 * window;
    for w in 0..n_windows {
        let t = w as f64 * window;
        if t + tol >= next_output {
            pair.both(Command::Write { step: snapshot, t })
                .map_err(|e| {
                    Box::new((
                        FsiRunError::Transport {
                            stage: "writing a snapshot",
                            source: e,
                        },
                        Some(partial(&scheme, t)),
                    ))
                })?;
            snapshot += 1;
            next_output += output_every;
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
        let t1 = t + dt;
        let (f, a) = pair.accepted();
        fluid_steps = f.get(2).copied().unwrap_or(0.0) as u64;
        if t1 + tol >= next_probe {
            probes
                .write(
                    &ProbeRow {
                        t: t1,
                        ux_a: a.first().copied(),
                        uy_a: a.get(1).copied(),
                        drag: f.first().copied(),
                        lift: f.get(1).copied(),
                    },
                    &[],
                )
                .map_err(|e| Box::new((e.into(), Some(partial(&scheme, t1)))))?;
            while next_probe <= t1 + tol {
                next_probe += probe_every;
            }
        }
        if opts.progress && (last_progress.elapsed().as_secs_f64() > 1.0 || w + 1 == n_windows) {
            last_progress = Instant::now();
            let elapsed = start.elapsed().as_secs_f64();
            let eta = elapsed / t1 * (end_time - t1);
            let st = scheme.stats();
            eprintln!(
                "fsi: t = {t1:.4} s / {end_time} s, window {} ({} it, res {:.1e}), mean {:.2} it/window, \
                 u_y(A) = {:.3} mm, {:.0} s elapsed, ETA {:.0} s",
                w + 1,
                record.iterations,
                record.residual,
                st.iterations_mean(),
                pair.accepted().1.get(1).copied().unwrap_or(0.0) * 1e3,
                elapsed,
                eta
            );
        }
    }

    // Finish: both report their sizes and flush.
    let (f, s) = pair.both(Command::Finish).map_err(|e| {
        Box::new((
            FsiRunError::Transport {
                stage: "finishing",
                source: e,
            },
            Some(partial(&scheme, end_time)),
        ))
    })?;
    let fluid_timing = pair.link.timing(FLUID);
    let solid_timing = pair.link.timing(solid.name());
    let mut summary = Summary::new(&case.name, RunStatus::Ok);
    summary.sim_time_s = end_time;
    summary.threads = opts
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    summary.fluid = Some(FluidSummary {
        particles: f.first().copied().unwrap_or(0.0) as u64,
        dx: case.fluid.as_ref().map_or(0.0, |fl| fl.dx),
        steps: f.get(1).copied().unwrap_or(fluid_steps as f64) as u64,
    });
    summary.solid = Some(solid.solid_summary(s.first().copied().unwrap_or(dofs as f64) as u64));
    summary.coupling = Some(coupling_summary(case, &scheme));
    let wall = start.elapsed().as_secs_f64();
    let timing = serde_json::json!({
        "fluid_busy_s": fluid_timing.busy_s,
        "solid_busy_s": solid_timing.busy_s,
        "transport_s": fluid_timing.overhead_s() + solid_timing.overhead_s(),
        "coupler_s": (wall - fluid_timing.wall_s - solid_timing.wall_s).max(0.0),
        "wall_s": wall,
    });
    summary.extra.insert("timing".into(), timing);
    Ok(summary)
}

/// `coupling_iterations.csv`: one row per sub-iteration (`window, t, iteration, residual,
/// omega`), the residual being the relative displacement residual ‖x̃ − x‖₂/‖x̃‖₂ before
/// relaxation, so that the convergence inside each window can be studied.
struct IterationLog {
    out: std::io::BufWriter<std::fs::File>,
    path: std::path::PathBuf,
}

impl IterationLog {
    fn create(path: &std::path::Path) -> Result<Self, fsi_reference::RunDirError> {
        let file = std::fs::File::create(path).map_err(|e| io_error(path, e))?;
        let mut log = Self {
            out: std::io::BufWriter::new(file),
            path: path.to_path_buf(),
        };
        log.put("window,t,iteration,residual,omega\n")?;
        Ok(log)
    }

    fn put(&mut self, text: &str) -> Result<(), fsi_reference::RunDirError> {
        use std::io::Write;
        self.out
            .write_all(text.as_bytes())
            .map_err(|e| io_error(&self.path, e))
    }

    fn write(
        &mut self,
        r: &crate::acceleration::WindowRecord,
    ) -> Result<(), fsi_reference::RunDirError> {
        use std::io::Write;
        for it in &r.history {
            let omega = it.omega.map_or(String::new(), |w| format!("{w:e}"));
            let line = format!(
                "{},{:e},{},{:e},{omega}\n",
                r.window.index,
                r.window.t + r.window.dt,
                it.iteration,
                it.max_relative
            );
            self.put(&line)?;
        }
        self.out.flush().map_err(|e| io_error(&self.path, e))
    }
}

fn io_error(path: &std::path::Path, e: std::io::Error) -> fsi_reference::RunDirError {
    fsi_reference::RunDirError::Io {
        action: "writing",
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
            .map(|c| format!("{:?}", c.scheme).to_lowercase())
            .unwrap_or_default(),
        windows: st.windows as u64,
        iterations_mean: st.iterations_mean(),
        iterations_max: st.iterations_max as u64,
        unconverged_windows: st.unconverged_windows as u64,
    }
}

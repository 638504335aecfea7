//! The fluid run on its own (CFD1–3 and other fluid-only scenes): the entry point of the
//! `fluid-sph run` binary and of the coupler's `fsi run` for fluid-only cases.
//!
//! Writes into an existing run directory (DESIGN §9, created by the caller with `case.toml`):
//!
//! * `probes.csv` (fsi-reference's `ProbeWriter`): `t, ux_A, uy_A, drag, lift` (point A empty:
//!   the plate is rigid here) plus `NAME_ux, NAME_uy` for every `[[run.probes]]` point
//!   (Shepard-interpolated fluid velocity). Drag and lift are the fluid forces on all tracked
//!   bodies (cylinder + plate), the exact reciprocal of the fluid–wall pair forces, **averaged
//!   over each probe interval** (the time-weighted mean over the fluid steps since the last
//!   row). A row is written at the first step that reaches each probe time, with that step's
//!   time. Then, for every tracked body, `NAME_drag, NAME_lift` (the force on that body alone)
//!   and `NAME_drag_viscous, NAME_lift_viscous` (its viscous, no-slip part; the pressure part is
//!   the difference), interval means as well ([`BODY_COLUMNS`]).
//! * `vtk/fluid_NNNNNN.vtp` + `vtk/fluid.pvd` (velocity, pressure, density, vorticity, kind) and
//!   `vtk/walls.vtp` + `vtk/walls.pvd` (boundary particles with their body and the force on
//!   them) every `run.output_interval`.
//! * `summary.json`: `drag`, `lift` as numbers for steady cases (the time average over the last
//!   `steady_window_s`, by fsi-reference's `settled`) or `{mean, amplitude, frequency_hz}` for
//!   periodic ones (fsi-reference's `last_full_period` on the probe series smoothed by a centred
//!   moving average of `force_filter_s`, which removes the acoustic noise of the weakly
//!   compressible fluid; the unfiltered result is kept under `fluid_sph.unfiltered`),
//!   `fluid.particles`, `fluid.dx`, `fluid.steps`, the Featflow comparison for benchmark cases,
//!   and a `fluid_sph` object with the numerics, the cost and `bodies`: per tracked body its
//!   four force columns analysed as the totals are (steady value, or mean / amplitude /
//!   frequency of the filtered last full period).
//! * `log.txt`: start and end lines, and the error of a failed run.
//!
//! A blow-up stops the run with the time, the particle's position and the quantity, writes a
//! failed summary and returns the error; nothing non-finite is ever written.
//!
//! [`StandaloneOptions::stop`] (the binaries' SIGINT/SIGTERM flag, `fsi_reference::signals`)
//! ends the run after the current step: the outputs are flushed and the summary, with status
//! `interrupted` and the time reached, holds what the probes measured up to then (a periodic
//! analysis of the last full period found so far).
//!
//! Restart ([`run_resumable`]): with a [`RestartStore`], the loop hands a
//! [`StandaloneRestart`] (the fluid's checkpoint and the loop's own state) to the store every
//! `run.checkpoint_interval` of simulated time and when it is interrupted; given one back, it
//! continues bit for bit (`probes.csv` cut back to what it held at the checkpoint).
//! [`FileRestartStore`] keeps it in `RUN/checkpoint/fluid-sph.bin`, in the container of
//! `fsi_reference::restart`; `fluid-sph run --resume RUN` and `fsi run --resume RUN` (for
//! fluid-only cases) continue from that file, and [`extend`] lets them continue past the end
//! time the run was made with (`--resume RUN --set run.end_time=T`).

use crate::SphError;
use crate::coupling::FluidCheckpoint;
use crate::from_case::{geometry_from_case, params_from_case};
use crate::scene::Scene;
use crate::solver::FluidSolver;
use crate::vtk::{PointArray, PvdSeries, write_vtp};
use fsi_cases::Case;
use fsi_reference::restart::{self, CheckpointError, FileHeader};
use fsi_reference::summary::{Comparison, FluidSummary, ReferenceSection};
use fsi_reference::{
    LogWriter, Measured, PeriodOptions, ProbeRow, Quantity, ReferenceTable, RunDir, RunDirError,
    RunStatus, SignalKind, Summary, TimeSeries, last_full_period, settled,
};
use serde_json::json;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

/// Name this participant writes under in `log.txt`.
pub const PARTICIPANT: &str = "fluid-sph";

/// Options of [`run`] that are not part of the case.
#[derive(Debug, Clone)]
pub struct StandaloneOptions {
    /// Write the ParaView series (default true).
    pub vtk: bool,
    /// Print a progress line to stderr (default true).
    pub progress: bool,
    /// Worker threads, 0 = all cores (default 0).
    pub threads: usize,
    /// Width of the centred moving average applied to drag and lift before the periodic
    /// analysis \[s\] (default 0.02: attenuates a 4.4 Hz lift by 1.3 %, the acoustic noise
    /// above 50 Hz by more than 10×).
    pub force_filter_s: f64,
    /// Trailing window of the steady analysis \[s\] (default 1.0, at most half the run).
    pub steady_window_s: f64,
    /// Raised by a signal handler: end after the current step with an `interrupted` summary
    /// (default `None`: run to the end).
    pub stop: Option<Arc<AtomicBool>>,
    /// The command that continues an interrupted run from its checkpoint, named in the
    /// interrupted summary (default `None`: the message says only that a checkpoint was
    /// written).
    pub resume_command: Option<String>,
}

impl Default for StandaloneOptions {
    fn default() -> Self {
        Self {
            vtk: true,
            progress: true,
            threads: 0,
            force_filter_s: 0.02,
            steady_window_s: 1.0,
            stop: None,
            resume_command: None,
        }
    }
}

/// Errors of a standalone run.
#[derive(Debug, thiserror::Error)]
pub enum StandaloneError {
    /// Setup, blow-up or output of the fluid.
    #[error(transparent)]
    Fluid(#[from] SphError),
    /// Writing the run directory failed.
    #[error(transparent)]
    RunDir(#[from] RunDirError),
    /// The restart store failed, or a restart state does not fit the case.
    #[error("restart: {0}")]
    Restart(String),
}

/// What a finished run produced.
#[derive(Debug, Clone)]
pub struct StandaloneOutcome {
    /// The summary as written.
    pub summary: Summary,
    /// Fluid steps.
    pub steps: u64,
}

/// Everything the standalone loop needs to continue a run bit for bit: the fluid's state and
/// the loop's own (the probe, snapshot and checkpoint schedules, the force integral since the
/// last probe row, the series measured so far, the ParaView series, the length of
/// `probes.csv`).
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct StandaloneRestart {
    /// The fluid.
    pub fluid: FluidCheckpoint,
    /// Time of the next probe row \[s\].
    pub next_probe: f64,
    /// Time of the next ParaView snapshot \[s\].
    pub next_output: f64,
    /// Time of the next periodic checkpoint \[s\].
    pub next_checkpoint: f64,
    /// Index of the next snapshot file.
    pub snapshot: usize,
    /// `∫ F dt` since the last probe row [N s/m].
    pub impulse: [f64; 2],
    /// Duration of that integral \[s\].
    pub impulse_t: f64,
    /// Probe times of the measured series \[s\].
    pub ts: Vec<f64>,
    /// Drag at those times [N/m].
    pub drag: Vec<f64>,
    /// Lift at those times [N/m].
    pub lift: Vec<f64>,
    /// `∫ (F_x, F_y, F_x viscous, F_y viscous) dt` per tracked body since the last probe row
    /// [N s/m].
    pub body_impulse: Vec<[f64; 4]>,
    /// Those interval means per tracked body at the probe times `ts` [N/m].
    pub body_series: Vec<Vec<[f64; 4]>>,
    /// Bytes of `probes.csv` written up to the checkpoint.
    pub probes_len: u64,
    /// Time of its last row \[s\].
    pub probes_last_t: Option<f64>,
    /// Entries of `vtk/fluid.pvd`.
    pub fluid_pvd: Vec<(f64, String)>,
    /// Entries of `vtk/walls.pvd`.
    pub walls_pvd: Vec<(f64, String)>,
    /// Wall time of the run before this checkpoint, all earlier processes together \[s\].
    pub wall_time_s: f64,
}

impl StandaloneRestart {
    /// Simulated time of the checkpoint \[s\].
    pub fn time(&self) -> f64 {
        self.fluid.time()
    }
}

/// Where a standalone run puts its restart states (the caller's file container).
pub trait RestartStore: Send {
    /// Stores `restart`, replacing the previous one only once it is safely written; the error
    /// text names the file.
    fn save(&mut self, restart: &StandaloneRestart) -> Result<(), String>;
}

/// The restart file of a fluid-only run, `RUN/checkpoint/fluid-sph.bin`: one state, replaced
/// atomically at every checkpoint (there is no coupler state to commit a generation).
pub const RESTART_FILE: &str = "fluid-sph.bin";

/// `RUN/checkpoint/fluid-sph.bin`.
pub fn restart_file(run_dir: &Path) -> PathBuf {
    restart::dir(run_dir).join(RESTART_FILE)
}

/// [`RestartStore`] on [`restart_file`], in the container of `fsi_reference::restart` (writer
/// `fluid-sph`, the case hash, the window field holding the fluid's step count, the time).
#[derive(Debug, Clone)]
pub struct FileRestartStore {
    path: PathBuf,
    case_hash: u64,
}

impl FileRestartStore {
    /// The store of the run in `run_dir`, for `case` (the run directory's case.toml).
    pub fn new(run_dir: &Path, case: &Case) -> Self {
        Self {
            path: restart_file(run_dir),
            case_hash: case.hash(),
        }
    }

    /// The file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Reads the restart state, checking writer, case hash and time.
    pub fn read(&self) -> Result<StandaloneRestart, CheckpointError> {
        let (header, state): (_, StandaloneRestart) =
            restart::read_file(&self.path, PARTICIPANT, self.case_hash)?;
        if header.t.to_bits() != state.time().to_bits() {
            return Err(CheckpointError::Mismatch {
                path: self.path.clone(),
                what: format!("header time {} s, state time {} s", header.t, state.time()),
            });
        }
        Ok(state)
    }
}

impl RestartStore for FileRestartStore {
    fn save(&mut self, state: &StandaloneRestart) -> Result<(), String> {
        let header = FileHeader {
            writer: PARTICIPANT.to_string(),
            case_hash: self.case_hash,
            window: state.fluid.steps(),
            t: state.time(),
        };
        restart::write_file(&self.path, &header, state)
            .map(|_| ())
            .map_err(|e| e.to_string())
    }
}

/// Errors of [`extend`].
#[derive(Debug, thiserror::Error)]
pub enum ExtendError {
    /// The extended case differs from the run's in more than `run.end_time`.
    #[error(
        "--resume {run_dir}: `{key}` is {old} in the run's case.toml but {new} here; a resumed \
         run may only change run.end_time (to continue past it); to change {key}, start a new \
         run"
    )]
    NotOnlyEndTime {
        /// The run directory.
        run_dir: PathBuf,
        /// The dotted key.
        key: String,
        /// The run's value.
        old: String,
        /// The requested value.
        new: String,
    },
    /// The run has no restart file to continue from.
    #[error(
        "--resume {run_dir}: no restart checkpoint {path} to continue from (a fluid-only run \
         writes one every run.checkpoint_interval and when interrupted)"
    )]
    NoCheckpoint {
        /// The run directory.
        run_dir: PathBuf,
        /// The file looked for.
        path: PathBuf,
    },
    /// The new end time is not after the saved state.
    #[error(
        "--resume {run_dir} --set run.end_time={end_time}: the run's last checkpoint is at \
         t = {t} s ({path}); the new end time must be later than that"
    )]
    EndNotAfterCheckpoint {
        /// The run directory.
        run_dir: PathBuf,
        /// The requested end time \[s\].
        end_time: f64,
        /// The checkpoint's time \[s\].
        t: f64,
        /// The restart file read.
        path: PathBuf,
    },
    /// The restart file could not be read or re-stamped.
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
    /// case.toml could not be written.
    #[error(transparent)]
    RunDir(#[from] RunDirError),
}

/// Continues the fluid-only run in `run_dir` (its case `old`, as in its case.toml) under `new`,
/// the same case with a later `run.end_time`: re-stamps [`restart_file`] with `new`'s case
/// hash (payload unchanged, replaced atomically; a file already carrying it is left alone) and
/// then writes `new` as case.toml, so a stop in between is repaired by repeating the call.
/// Resume the run afterwards as usual. Returns the checkpoint's time \[s\], or `None` when
/// `new` equals `old` (nothing to do). Nothing is touched when `new` changes anything else or
/// does not end after the checkpoint.
pub fn extend(run_dir: &RunDir, old: &Case, new: &Case) -> Result<Option<f64>, ExtendError> {
    let dir = run_dir.path();
    let changes = fsi_cases::changes::case_changes(old, new);
    if changes.is_empty() {
        return Ok(None);
    }
    if let Some(c) = changes.into_iter().find(|c| c.key != "run.end_time") {
        return Err(ExtendError::NotOnlyEndTime {
            run_dir: dir.to_path_buf(),
            key: c.key,
            old: c.from,
            new: c.to,
        });
    }
    let path = restart_file(dir);
    if !path.is_file() {
        return Err(ExtendError::NoCheckpoint {
            run_dir: dir.to_path_buf(),
            path,
        });
    }
    let t = restart::read_header(&path)?.t;
    if new.run.end_time <= t {
        return Err(ExtendError::EndNotAfterCheckpoint {
            run_dir: dir.to_path_buf(),
            end_time: new.run.end_time,
            t,
            path,
        });
    }
    restart::restamp(&path, PARTICIPANT, old.hash(), new.hash())?;
    run_dir.write_case(&new.to_toml_string())?;
    Ok(Some(t))
}

fn say(log: &mut LogWriter, opts: &StandaloneOptions, text: &str) -> Result<(), RunDirError> {
    if opts.progress {
        eprintln!("{PARTICIPANT}: {text}");
    }
    log.from(PARTICIPANT, text)
}

/// Run a fluid-only case into `run_dir`.
pub fn run(
    case: &Case,
    run_dir: &RunDir,
    opts: &StandaloneOptions,
) -> Result<StandaloneOutcome, StandaloneError> {
    run_resumable(case, run_dir, opts, None, None)
}

/// [`run`] with restart states: handed to `store` every `run.checkpoint_interval` (if > 0) and
/// on interruption; with `resume`, the run continues from that state in the same `run_dir`
/// (same case) instead of starting at t = 0.
pub fn run_resumable(
    case: &Case,
    run_dir: &RunDir,
    opts: &StandaloneOptions,
    store: Option<&mut dyn RestartStore>,
    resume: Option<StandaloneRestart>,
) -> Result<StandaloneOutcome, StandaloneError> {
    let start = Instant::now();
    let mut log = run_dir.log_writer()?;
    let begin = match &resume {
        Some(r) => format!("resume {} at t = {} s", case.name, r.time()),
        None => format!("start {}", case.name),
    };
    say(&mut log, opts, &begin)?;
    match run_inner(case, run_dir, opts, &mut log, start, store, resume) {
        Ok(o) => Ok(o),
        Err((e, progress)) => {
            let text = e.to_string();
            let mut s = Summary::failed(&case.name, &text);
            s.wall_time_s = start.elapsed().as_secs_f64();
            if let Some((t, steps, particles, dx, threads)) = progress {
                s.sim_time_s = t;
                s.threads = threads;
                s.fluid = Some(FluidSummary {
                    particles: particles as u64,
                    dx,
                    steps,
                });
            }
            let _ = log.from(PARTICIPANT, &format!("error: {text}"));
            run_dir.write_summary(&s)?;
            Err(e)
        }
    }
}

type Progress = Option<(f64, u64, usize, f64, usize)>;

fn run_inner(
    case: &Case,
    run_dir: &RunDir,
    opts: &StandaloneOptions,
    log: &mut LogWriter,
    start: Instant,
    mut store: Option<&mut dyn RestartStore>,
    resume: Option<StandaloneRestart>,
) -> Result<StandaloneOutcome, (StandaloneError, Progress)> {
    let fail = |e: StandaloneError| (e, None);
    let geom = geometry_from_case(case).map_err(|e| fail(e.into()))?;
    if geom.plate.map(|p| p.motion) == Some(crate::BodyMotion::Driven) {
        return Err(fail(
            SphError::Setup(
                "the plate is elastic: a standalone fluid run needs plate.model = \"rigid\" \
                 (the coupler drives an elastic plate)"
                    .into(),
            )
            .into(),
        ));
    }
    let mut params = params_from_case(case).map_err(|e| fail(e.into()))?;
    params.threads = opts.threads;
    let scene = Scene::channel(&geom, &params).map_err(|e| fail(e.into()))?;
    let mut solver = FluidSolver::new(scene, params.clone()).map_err(|e| fail(e.into()))?;
    if let Some(r) = &resume {
        solver
            .restore_checked(&r.fluid)
            .map_err(|e| fail(e.into()))?;
    }
    let threads = solver.threads();
    let end_time = case.run.end_time;
    say(
        log,
        opts,
        &format!(
            "{} fluid + {} buffer + {} boundary particles, dx = {} m, h = {:.4} m, c0 = {} m/s, \
             {} threads, t_end = {end_time} s",
            solver.fluid_count(),
            solver.moving_count() - solver.fluid_count(),
            solver.boundary_count(),
            params.dx,
            params.h(),
            params.sound_speed,
            threads
        ),
    )
    .map_err(|e| fail(e.into()))?;

    // tracked bodies (cylinder, plate): their forces and the viscous parts, after the points
    let tracked = solver.tracked_bodies();
    let probe_names: Vec<String> = case
        .run
        .probes
        .iter()
        .flat_map(|p| [format!("{}_ux", p.name), format!("{}_uy", p.name)])
        .chain(
            tracked
                .iter()
                .flat_map(|(_, name)| BODY_COLUMNS.map(|c| format!("{name}_{c}"))),
        )
        .collect();
    let cols: Vec<&str> = probe_names.iter().map(|s| s.as_str()).collect();
    let probes_path = run_dir.file(fsi_reference::rundir::PROBES_FILE);
    let mut probes = match &resume {
        // cut back to the rows of the checkpoint, then append
        Some(r) => {
            fsi_reference::ProbeWriter::resume(&probes_path, &cols, r.probes_len, r.probes_last_t)
        }
        None => run_dir.probe_writer(&cols),
    }
    .map_err(|e| fail(e.into()))?;
    let vtk_dir = run_dir.vtk_dir();
    let (mut fluid_pvd, mut walls_pvd) = match &resume {
        Some(r) => (
            PvdSeries::with_entries(vtk_dir.join("fluid.pvd"), r.fluid_pvd.clone()),
            PvdSeries::with_entries(vtk_dir.join("walls.pvd"), r.walls_pvd.clone()),
        ),
        None => (
            PvdSeries::new(vtk_dir.join("fluid.pvd")),
            PvdSeries::new(vtk_dir.join("walls.pvd")),
        ),
    };
    if opts.vtk {
        std::fs::create_dir_all(&vtk_dir).map_err(|source| {
            fail(
                SphError::Io {
                    path: vtk_dir.display().to_string(),
                    source,
                }
                .into(),
            )
        })?;
    }

    let has_body = solver.bodies().iter().any(|b| b.track_force);
    let probe_interval = case.run.probe_interval;
    let output_interval = case.run.output_interval;
    let checkpoint_interval = case.run.checkpoint_interval;
    let tol = 1e-9;
    let mut next_probe = 0.0;
    let mut next_output = 0.0;
    let mut next_checkpoint = checkpoint_interval;
    let mut snapshot = 0usize;
    let mut impulse = [0.0f64; 2];
    let mut impulse_t = 0.0;
    let (mut ts, mut drag, mut lift) = (Vec::new(), Vec::new(), Vec::new());
    let mut body_impulse = vec![[0.0f64; 4]; tracked.len()];
    let mut body_series: Vec<Vec<[f64; 4]>> = vec![Vec::new(); tracked.len()];
    let mut wall_before = 0.0;
    if let Some(r) = resume {
        next_probe = r.next_probe;
        next_output = r.next_output;
        next_checkpoint = r.next_checkpoint;
        snapshot = r.snapshot;
        impulse = r.impulse;
        impulse_t = r.impulse_t;
        (ts, drag, lift) = (r.ts, r.drag, r.lift);
        (body_impulse, body_series) = (r.body_impulse, r.body_series);
        wall_before = r.wall_time_s;
    }
    let (t_begin, steps_begin) = (solver.time(), solver.steps());
    let mut last_progress = Instant::now();
    // `[run.steady]`: stop once drag/lift have settled (fsi-reference's steady monitor).
    let mut steady = case.run.steady.as_ref().map(|st| {
        fsi_reference::SteadyMonitor::new(
            st.quantities
                .iter()
                .map(|q| q.column().to_owned())
                .collect(),
            fsi_reference::SteadyCriterion {
                rel_tol: st.rel_tol,
                span: st.span,
                after: st.after,
            },
        )
    });
    // the monitor of a resumed run sees the rows before the checkpoint again
    let steady_values = |m: &fsi_reference::SteadyMonitor, d: f64, l: f64| -> Vec<f64> {
        m.names()
            .iter()
            .map(|q| match q.as_str() {
                "drag" => d,
                "lift" => l,
                _ => f64::NAN, // point A: no elastic plate here
            })
            .collect()
    };
    if let Some(m) = steady.as_mut() {
        for i in 0..ts.len() {
            let values = steady_values(m, drag[i], lift[i]);
            let _ = m.push(ts[i], &values);
        }
    }
    let mut stopped = None;
    let mut interrupted = false;
    let checkpointed = store.is_some();
    let progress_of = |s: &FluidSolver| -> Progress {
        Some((
            s.time(),
            s.steps(),
            s.fluid_count(),
            s.params().dx,
            s.threads(),
        ))
    };
    // all steps on the solver's pool (one entry, not one per step: `FluidSolver::in_pool`)
    solver.in_pool(|solver| {
        loop {
            let t = solver.time();
            // probes (interval means of the forces; the first row at t = 0 holds the initial force)
            if t >= next_probe - tol {
                let f = if impulse_t > 0.0 {
                    [impulse[0] / impulse_t, impulse[1] / impulse_t]
                } else {
                    solver.tracked_force()
                };
                let mut extra = Vec::with_capacity(probe_names.len());
                for p in &case.run.probes {
                    let v = solver.velocity_at(p.at).unwrap_or([0.0; 2]);
                    extra.extend_from_slice(&v);
                }
                let body_means: Vec<[f64; 4]> = tracked
                    .iter()
                    .zip(&body_impulse)
                    .map(|(&(b, _), imp)| {
                        if impulse_t > 0.0 {
                            imp.map(|x| x / impulse_t)
                        } else {
                            body_force_parts(solver, b)
                        }
                    })
                    .collect();
                for m in &body_means {
                    extra.extend_from_slice(m);
                }
                probes
                    .write(
                        &ProbeRow {
                            t,
                            ux_a: None,
                            uy_a: None,
                            drag: has_body.then_some(f[0]),
                            lift: has_body.then_some(f[1]),
                        },
                        &extra,
                    )
                    .map_err(|e| (e.into(), progress_of(solver)))?;
                if has_body && t > 0.0 {
                    ts.push(t);
                    drag.push(f[0]);
                    lift.push(f[1]);
                    for (series, m) in body_series.iter_mut().zip(&body_means) {
                        series.push(*m);
                    }
                    if let Some(m) = steady.as_mut() {
                        let values = steady_values(m, f[0], f[1]);
                        stopped = m.push(t, &values);
                    }
                }
                impulse = [0.0; 2];
                impulse_t = 0.0;
                body_impulse.iter_mut().for_each(|i| *i = [0.0; 4]);
                while next_probe <= t + tol {
                    next_probe += probe_interval;
                }
            }
            if opts.vtk && t >= next_output - tol {
                write_snapshot(solver, &vtk_dir, snapshot, &mut fluid_pvd, &mut walls_pvd)
                    .map_err(|e| (e.into(), progress_of(solver)))?;
                snapshot += 1;
                while next_output <= t + tol {
                    next_output += output_interval;
                }
            }
            if t >= end_time - tol || stopped.is_some() {
                break;
            }
            let interrupt = fsi_reference::signals::is_raised(opts.stop.as_ref());
            let periodic = checkpoint_interval > 0.0 && t >= next_checkpoint - tol;
            if let Some(store) = store.as_deref_mut()
                && (interrupt || periodic)
            {
                while next_checkpoint <= t + tol && checkpoint_interval > 0.0 {
                    next_checkpoint += checkpoint_interval;
                }
                let probes_len = std::fs::metadata(&probes_path)
                    .map(|m| m.len())
                    .map_err(|source| {
                        (
                            SphError::Io {
                                path: probes_path.display().to_string(),
                                source,
                            }
                            .into(),
                            progress_of(solver),
                        )
                    })?;
                let restart = StandaloneRestart {
                    fluid: solver.checkpoint(),
                    next_probe,
                    next_output,
                    next_checkpoint,
                    snapshot,
                    impulse,
                    impulse_t,
                    ts: ts.clone(),
                    drag: drag.clone(),
                    lift: lift.clone(),
                    body_impulse: body_impulse.clone(),
                    body_series: body_series.clone(),
                    probes_len,
                    probes_last_t: probes.last_time(),
                    fluid_pvd: fluid_pvd.entries().to_vec(),
                    walls_pvd: walls_pvd.entries().to_vec(),
                    wall_time_s: wall_before + start.elapsed().as_secs_f64(),
                };
                store
                    .save(&restart)
                    .map_err(|e| (StandaloneError::Restart(e), progress_of(solver)))?;
            }
            if interrupt {
                interrupted = true;
                break;
            }
            // probes are taken at the first step that reaches their time (steps are not shortened
            // to land on probe times, which would add steps); only the end time is hit exactly
            let dt = solver.time_step_limits().dt().min(end_time - t);
            solver
                .step_dt(dt)
                .map_err(|e| (e.into(), progress_of(solver)))?;
            let f = solver.tracked_force();
            impulse[0] += f[0] * dt;
            impulse[1] += f[1] * dt;
            impulse_t += dt;
            for (&(b, _), imp) in tracked.iter().zip(body_impulse.iter_mut()) {
                let parts = body_force_parts(solver, b);
                for (i, x) in imp.iter_mut().zip(parts) {
                    *i += x * dt;
                }
            }
            if opts.progress && last_progress.elapsed().as_secs_f64() > 2.0 {
                last_progress = Instant::now();
                let wall = start.elapsed().as_secs_f64();
                let rate = (solver.steps() - steps_begin) as f64 / wall;
                let sim_rate = (solver.time() - t_begin) / wall;
                let eta = (end_time - solver.time()) / sim_rate.max(1e-12);
                eprint!(
                    "\r{PARTICIPANT}: t = {:.4}/{end_time} s, {} steps, {:.0} steps/s, ETA {:.0} s   ",
                    solver.time(),
                    solver.steps(),
                    rate,
                    eta
                );
            }
        }
        Ok(())
    })?;
    if opts.progress {
        eprintln!();
    }

    // summary
    let status = if interrupted {
        RunStatus::Interrupted
    } else {
        RunStatus::Ok
    };
    let mut summary = Summary::new(&case.name, status);
    if interrupted {
        let restart = match (checkpointed, &opts.resume_command) {
            (true, Some(cmd)) => format!("restart checkpoint written: continue with `{cmd}`"),
            (true, None) => "restart checkpoint written".to_string(),
            (false, _) => "no restart checkpoint".to_string(),
        };
        let text = fsi_reference::signals::interrupted_message(solver.time(), end_time, &restart);
        say(log, opts, &text).map_err(|e| (e.into(), progress_of(&solver)))?;
        summary.error = Some(text);
    }
    summary.wall_time_s = wall_before + start.elapsed().as_secs_f64();
    summary.sim_time_s = solver.time();
    summary.threads = threads;
    summary.fluid = Some(FluidSummary {
        particles: solver.fluid_count() as u64,
        dx: params.dx,
        steps: solver.steps(),
    });
    let kind = fsi_reference::report::case_kind(&case.name);
    let mut notes = serde_json::Map::new();
    let mut unfiltered = serde_json::Map::new();
    if !ts.is_empty() {
        for (q, y) in [(Quantity::Drag, &drag), (Quantity::Lift, &lift)] {
            match measure(&ts, y, kind, opts) {
                Ok((m, raw)) => {
                    summary.set_measured(q, m);
                    if let Some(r) = raw {
                        unfiltered.insert(
                            q.column().to_string(),
                            serde_json::to_value(r).unwrap_or_default(),
                        );
                    }
                }
                Err(e) => {
                    notes.insert(q.column().to_string(), json!(e));
                }
            }
        }
    }
    // per tracked body: its force and the viscous part, analysed as the totals are
    let mut bodies = serde_json::Map::new();
    for ((_, name), series) in tracked.iter().zip(&body_series) {
        let mut body = serde_json::Map::new();
        for (c, column) in BODY_COLUMNS.iter().enumerate() {
            let y: Vec<f64> = series.iter().map(|row| row[c]).collect();
            let value = match measure(&ts, &y, kind, opts) {
                Ok((m, _)) => serde_json::to_value(m).unwrap_or_default(),
                Err(e) => json!({ "error": e }),
            };
            body.insert((*column).to_string(), value);
        }
        bodies.insert(name.clone(), serde_json::Value::Object(body));
    }
    if let Ok(table) = ReferenceTable::embedded() {
        let mut section = ReferenceSection::default();
        for q in [Quantity::Drag, Quantity::Lift] {
            if let (Some(m), Some(r)) = (summary.measured(q), table.finest(&case.name, q)) {
                section.set(q, Comparison::new(&m, r));
            }
        }
        summary.reference = (!section.is_empty()).then_some(section);
    }
    if let Some(v) = &stopped {
        summary
            .extra
            .insert("stopped_early".to_string(), v.to_json());
        say(
            log,
            opts,
            &format!(
                "steady at t = {} s: stopped before run.end_time = {end_time} s",
                v.t
            ),
        )
        .map_err(|e| (e.into(), progress_of(&solver)))?;
    }
    let st = solver.state();
    summary.extra.insert(
        "fluid_sph".to_string(),
        json!({
            "params": params,
            "moving_particles": solver.moving_count(),
            "boundary_particles": solver.boundary_count(),
            "threads": threads,
            "steps_per_wall_second": solver.steps() as f64 / summary.wall_time_s.max(1e-12),
            "us_per_particle_step": summary.wall_time_s * 1e6
                / (solver.steps().max(1) as f64 * solver.moving_count().max(1) as f64),
            "mass_in_kg_per_m": st.mass_in,
            "mass_out_kg_per_m": st.mass_out,
            "mass_backflow_kg_per_m": st.mass_backflow,
            "force_filter_s": opts.force_filter_s,
            "analysis_kind": match kind { Some(SignalKind::Periodic) => "periodic", _ => "steady" },
            "unfiltered": unfiltered,
            "analysis_errors": notes,
            "bodies": bodies,
        }),
    );
    run_dir
        .write_summary(&summary)
        .map_err(|e| (e.into(), progress_of(&solver)))?;
    say(
        log,
        opts,
        &format!(
            "done: t = {:.4} s, {} steps, {:.1} s wall, drag {:?}, lift {:?}",
            solver.time(),
            solver.steps(),
            summary.wall_time_s,
            summary.drag,
            summary.lift
        ),
    )
    .map_err(|e| (e.into(), progress_of(&solver)))?;
    Ok(StandaloneOutcome {
        summary,
        steps: solver.steps(),
    })
}

/// Columns of `probes.csv` per tracked body, after its name: the fluid force on it and the
/// viscous (no-slip) part of that force [N/m]; the pressure part is the difference.
pub const BODY_COLUMNS: [&str; 4] = ["drag", "lift", "drag_viscous", "lift_viscous"];

/// (F_x, F_y, F_x viscous, F_y viscous) on body `b` at the last step [N/m] (zeros before the
/// first step).
fn body_force_parts(solver: &FluidSolver, b: usize) -> [f64; 4] {
    let f = solver.body_forces()[b];
    let v = solver
        .body_forces_viscous()
        .get(b)
        .copied()
        .unwrap_or([0.0; 2]);
    [f[0], f[1], v[0], v[1]]
}

/// Centred moving average of width `w` [s] on a uniformly sampled series.
fn smooth(t: &[f64], y: &[f64], w: f64) -> Vec<f64> {
    if t.len() < 3 || w <= 0.0 {
        return y.to_vec();
    }
    let dt = (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64;
    let half = (0.5 * w / dt).round() as usize;
    let mut prefix = vec![0.0; y.len() + 1];
    for i in 0..y.len() {
        prefix[i + 1] = prefix[i] + y[i];
    }
    (0..y.len())
        .map(|i| {
            let a = i.saturating_sub(half);
            let b = (i + half + 1).min(y.len());
            (prefix[b] - prefix[a]) / (b - a) as f64
        })
        .collect()
}

#[derive(serde::Serialize)]
struct Raw {
    mean: f64,
    amplitude: f64,
    frequency_hz: f64,
}

fn measure(
    t: &[f64],
    y: &[f64],
    kind: Option<SignalKind>,
    opts: &StandaloneOptions,
) -> Result<(Measured, Option<Raw>), String> {
    match kind {
        Some(SignalKind::Periodic) => {
            let filtered = smooth(t, y, opts.force_filter_s);
            let ts = TimeSeries::new(t.to_vec(), filtered).map_err(|e| e.to_string())?;
            let p = last_full_period(&ts, &PeriodOptions::default()).map_err(|e| e.to_string())?;
            let raw = TimeSeries::new(t.to_vec(), y.to_vec())
                .ok()
                .and_then(|r| last_full_period(&r, &PeriodOptions::default()).ok())
                .map(|r| Raw {
                    mean: r.mean,
                    amplitude: r.amplitude,
                    frequency_hz: r.frequency_hz,
                });
            Ok((
                Measured::Periodic {
                    mean: p.mean,
                    amplitude: p.amplitude,
                    frequency_hz: p.frequency_hz,
                },
                raw,
            ))
        }
        _ => {
            let ts = TimeSeries::new(t.to_vec(), y.to_vec()).map_err(|e| e.to_string())?;
            let window = opts.steady_window_s.min(0.5 * ts.span());
            let s = settled(&ts, window).map_err(|e| e.to_string())?;
            Ok((Measured::Steady(s.value), None))
        }
    }
}

/// Writes snapshot `k` of the fluid (`fluid_k.vtp`: velocity, pressure, density, vorticity)
/// and of the wall particles (`walls_k.vtp`) into `dir`, and appends both to their series.
pub fn write_snapshot(
    s: &FluidSolver,
    dir: &std::path::Path,
    k: usize,
    fluid_pvd: &mut PvdSeries,
    walls_pvd: &mut PvdSeries,
) -> Result<(), SphError> {
    let st = s.state();
    let p: Vec<f64> = st.rho.iter().map(|&r| s.pressure_of(r)).collect();
    let w = s.vorticity();
    let kind: Vec<i32> = st.kind.iter().map(|&k| k as i32).collect();
    let name = format!("fluid_{k:06}.vtp");
    write_vtp(
        &dir.join(&name),
        &st.pos,
        &[
            PointArray::Vector("velocity", &st.vel),
            PointArray::Scalar("pressure", &p),
            PointArray::Scalar("density", &st.rho),
            PointArray::Scalar("vorticity", &w),
            PointArray::Int("kind", &kind),
        ],
    )?;
    fluid_pvd.push(s.time(), &name)?;
    let wname = format!("walls_{k:06}.vtp");
    let body: Vec<i32> = st.wall_body.iter().map(|&b| b as i32).collect();
    write_vtp(
        &dir.join(&wname),
        &st.wall_pos,
        &[
            PointArray::Vector("velocity", &st.wall_vel),
            PointArray::Vector("force", &st.wall_force),
            PointArray::Int("body", &body),
        ],
    )?;
    walls_pvd.push(s.time(), &wname)?;
    Ok(())
}

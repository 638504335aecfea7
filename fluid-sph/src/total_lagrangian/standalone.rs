//! The TLSPH plate run on its own (CSM1–3), the SPH counterpart of `solid_fem::standalone`:
//! the coupler's `fsi run … --solid sph` for solid-only cases calls [`run`].
//!
//! Writes into an existing run directory (DESIGN §9, created by the caller with `case.toml`):
//!
//! * `probes.csv` (fsi-reference's `ProbeWriter`): `t, ux_A, uy_A`, drag and lift empty.
//!   Dynamic runs write `t = 0` and then a row every `run.probe_interval` (at the first output
//!   step that reaches it). A static run writes one row at pseudo-time `t = 1`.
//! * `vtk/plate_NNNNNN.vtp` + `vtk/plate.pvd` ([`super::vtk_output`]): every
//!   `run.output_interval` (dynamic), or the reference and the relaxed state at pseudo-times 0
//!   and 1 (static).
//! * `summary.json`: `point_a.ux`, `point_a.uy` as numbers (static) or
//!   `{mean, amplitude, frequency_hz}` over the last full period (dynamic, fsi-reference's
//!   `last_full_period` on the series sampled every `solid.time_step`), `solid.particles`
//!   (all particles, clamped included), the Featflow comparison for benchmark cases and a
//!   `tlsph` object with the lattice, time step and cost.
//! * `log.txt`: start and end lines, and the error of a failed run (then `status = "failed"`).
//!
//! Static cases (`solid.analysis = "static"`) are solved by dynamic relaxation
//! ([`super::dynamic_relaxation`]).

use std::path::PathBuf;
use std::time::Instant;

use fsi_cases::{Analysis as CaseAnalysis, Case};
use fsi_reference::summary::{Comparison, ReferenceSection, SolidSummary};
use fsi_reference::{
    AnalysisError, LogWriter, Measured, PeriodOptions, ProbeRow, Quantity, ReferenceTable, RunDir,
    RunDirError, RunStatus, Summary, TimeSeries, last_full_period,
};
use serde_json::json;

use super::dynamic_relaxation::relax;
use super::error::TlsphError;
use super::params::{CaseConversionError, SphSolidParams};
use super::tlsph_plate::TlsphPlate;
use super::velocity_verlet::{PlateState, VelocityVerlet};
use super::vtk_output::VtpSeries;
use crate::SphError;

/// Name this participant writes under in `log.txt`.
pub const PARTICIPANT: &str = "solid-sph";

/// Options of [`run`] that are not part of the case.
#[derive(Debug, Clone)]
pub struct StandaloneOptions {
    /// Write the ParaView series (default `true`).
    pub vtk: bool,
    /// Print progress lines to stderr (default `true`).
    pub progress: bool,
    /// Raised by a signal handler (`fsi_reference::signals`): end after the current step with
    /// the outputs flushed and an `interrupted` summary of what was measured so far (default
    /// `None`: run to the end).
    pub stop: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
    /// Replace the parameters read from the case (studies of knobs outside the schema).
    pub params: Option<SphSolidParams>,
}

impl Default for StandaloneOptions {
    fn default() -> Self {
        Self {
            vtk: true,
            progress: true,
            stop: None,
            params: None,
        }
    }
}

/// Errors of a standalone run.
#[derive(Debug, thiserror::Error)]
pub enum StandaloneError {
    /// The case does not describe an elastic plate.
    #[error(transparent)]
    Case(#[from] CaseConversionError),
    /// The solver failed.
    #[error(transparent)]
    Solid(#[from] TlsphError),
    /// Writing the run directory failed.
    #[error(transparent)]
    RunDir(#[from] RunDirError),
    /// Writing ParaView files failed.
    #[error(transparent)]
    Vtk(#[from] SphError),
}

/// What a finished run produced.
#[derive(Debug, Clone)]
pub struct StandaloneOutcome {
    /// The summary as written to summary.json.
    pub summary: Summary,
    /// Point A displacement at the end of the run `(u_x, u_y)` \[m\].
    pub final_point_a: [f64; 2],
    /// Time steps taken (relaxation steps for a static run).
    pub steps: usize,
    /// Point A sampled every output step: `(t, u_x, u_y)` (dynamic runs; one entry for static).
    pub series: (Vec<f64>, Vec<f64>, Vec<f64>),
    /// Path of summary.json.
    pub summary_path: PathBuf,
}

/// Runs the TLSPH plate of `case` into `run_dir`: static or dynamic as `solid.analysis` says
/// (`solid.model` is not checked, so `--solid sph` may run an FEM case). On failure
/// summary.json says `failed` with the message, which also goes to log.txt.
pub fn run(
    case: &Case,
    run_dir: &RunDir,
    options: &StandaloneOptions,
) -> Result<StandaloneOutcome, StandaloneError> {
    let start = Instant::now();
    let mut log = run_dir.log_writer()?;
    let result = (|| {
        let params = match options.params {
            Some(p) => {
                p.validate()?;
                p
            }
            None => SphSolidParams::from_case(case)?,
        };
        let analysis = case
            .solid
            .as_ref()
            .map_or(CaseAnalysis::Dynamic, |s| s.analysis);
        let plate = TlsphPlate::new(&params)?;
        say(
            &mut log,
            options,
            &format!(
                "{} {}: TLSPH plate, {} particles across (dx = {:.4e} m, h = {:.4e} m), {} particles ({} free, {} clamped), dt_max = {:.3e} s, hourglass alpha = {}",
                match analysis {
                    CaseAnalysis::Static => "static",
                    CaseAnalysis::Dynamic => "dynamic",
                },
                case.name,
                params.discretisation.particles_across,
                plate.spacing(),
                params.smoothing_length(),
                plate.n_particles(),
                plate.n_free(),
                plate.n_particles() - plate.n_free(),
                plate.max_time_step(),
                params.hourglass.alpha,
            ),
        )?;
        match analysis {
            CaseAnalysis::Static => run_static(case, &plate, run_dir, options, &mut log, start),
            CaseAnalysis::Dynamic => run_dynamic(case, &plate, run_dir, options, &mut log, start),
        }
    })();
    match result {
        Ok(outcome) => Ok(outcome),
        Err(err) => {
            let message = err.to_string();
            let mut summary = Summary::failed(&case.name, &message);
            summary.wall_time_s = start.elapsed().as_secs_f64();
            summary.threads = 1;
            // Best effort: the original error matters more than a failure to record it.
            let _ = log.from(PARTICIPANT, &format!("error: {message}"));
            let _ = run_dir.write_summary(&summary);
            Err(err)
        }
    }
}

fn say(log: &mut LogWriter, options: &StandaloneOptions, text: &str) -> Result<(), RunDirError> {
    if options.progress {
        eprintln!("{PARTICIPANT}: {text}");
    }
    log.from(PARTICIPANT, text)
}

fn run_static(
    case: &Case,
    plate: &TlsphPlate,
    run_dir: &RunDir,
    options: &StandaloneOptions,
    log: &mut LogWriter,
    start: Instant,
) -> Result<StandaloneOutcome, StandaloneError> {
    let mut probes = run_dir.probe_writer(&[])?;
    let mut vtk = VtpSeries::new(&run_dir.vtk_dir(), "plate");
    let mut state = PlateState::at_rest(plate);
    if options.vtk {
        vtk.write(plate, &state)?;
    }
    let mut integrator = VelocityVerlet::new(plate);
    let relaxation = plate.params().relaxation;
    let check = 0.05 / plate.first_bending_frequency();
    let report = relax(
        plate,
        &mut integrator,
        &mut state,
        plate.body_forces(),
        &relaxation,
        check,
    )?;
    let a = plate.point_a_displacement(&state.u);
    probes.write(&probe_row(1.0, a), &[])?;
    if options.vtk {
        state.t = 1.0;
        vtk.write(plate, &state)?;
    }
    let mut summary = Summary::new(&case.name, RunStatus::Ok);
    summary.set_measured(Quantity::UxA, Measured::Steady(a[0]));
    summary.set_measured(Quantity::UyA, Measured::Steady(a[1]));
    finish_summary(
        &mut summary,
        case,
        plate,
        start,
        0.0,
        json!({
            "analysis": "static (dynamic relaxation)",
            "relaxation_time_s": report.time,
            "relaxation_damping_per_s": report.damping,
            "relaxation_residual": report.residual,
            "relaxation_tolerance": relaxation.tolerance,
            "steps": report.steps,
            "time_step_s": plate.max_time_step().min(check),
        }),
    );
    run_dir.write_summary(&summary)?;
    say(
        log,
        options,
        &format!(
            "done: u_A = ({:.6e}, {:.6e}) m after {:.3} s of damped dynamics ({} steps, residual {:.2e}), {:.2} s",
            a[0], a[1], report.time, report.steps, report.residual, summary.wall_time_s
        ),
    )?;
    Ok(StandaloneOutcome {
        summary,
        final_point_a: a,
        steps: report.steps,
        series: (vec![1.0], vec![a[0]], vec![a[1]]),
        summary_path: run_dir.file("summary.json"),
    })
}

fn run_dynamic(
    case: &Case,
    plate: &TlsphPlate,
    run_dir: &RunDir,
    options: &StandaloneOptions,
    log: &mut LogWriter,
    start: Instant,
) -> Result<StandaloneOutcome, StandaloneError> {
    let end_time = case.run.end_time;
    let step = plate.params().time.output_step;
    let mut integrator = VelocityVerlet::new(plate);
    let mut state = PlateState::at_rest(plate);
    let mut probes = run_dir.probe_writer(&[])?;
    let mut vtk = VtpSeries::new(&run_dir.vtk_dir(), "plate");
    let (mut t_series, mut ux, mut uy) = (vec![0.0], vec![0.0], vec![0.0]);
    probes.write(&probe_row(0.0, [0.0, 0.0]), &[])?;
    if options.vtk {
        vtk.write(plate, &state)?;
    }
    let tolerance = 1e-9 * step;
    let (probe_interval, output_interval) = (case.run.probe_interval, case.run.output_interval);
    let (mut next_probe, mut next_output) = (probe_interval, output_interval);
    let mut next_progress = 0.1 * end_time;
    let (mut steps, mut dt) = (0usize, 0.0);
    let mut k = 0u64;
    let mut interrupted = false;
    while state.t < end_time - tolerance {
        if fsi_reference::signals::is_raised(options.stop.as_ref()) {
            interrupted = true;
            break;
        }
        k += 1;
        // t_k = k Δt (the last one may be shorter): no accumulated round-off in the times.
        let t_next = (k as f64 * step).min(end_time);
        let window = t_next - state.t;
        let report = integrator.advance(plate, &mut state, window, plate.body_forces(), 0.0)?;
        state.t = t_next;
        steps += report.substeps;
        dt = report.dt;
        let a = plate.point_a_displacement(&state.u);
        t_series.push(state.t);
        ux.push(a[0]);
        uy.push(a[1]);
        if state.t >= next_probe - tolerance {
            probes.write(&probe_row(state.t, a), &[])?;
            while next_probe <= state.t + tolerance {
                next_probe += probe_interval;
            }
        }
        if options.vtk && state.t >= next_output - tolerance {
            vtk.write(plate, &state)?;
            while next_output <= state.t + tolerance {
                next_output += output_interval;
            }
        }
        if options.progress && state.t >= next_progress {
            eprintln!(
                "{PARTICIPANT}: t = {:.3} s, u_A = ({:.4e}, {:.4e}) m",
                state.t, a[0], a[1]
            );
            next_progress += 0.1 * end_time;
        }
    }
    let final_a = plate.point_a_displacement(&state.u);
    let mut summary = Summary::new(
        &case.name,
        if interrupted {
            RunStatus::Interrupted
        } else {
            RunStatus::Ok
        },
    );
    if interrupted {
        let text = fsi_reference::signals::interrupted_message(
            state.t,
            end_time,
            "a standalone run has no restart",
        );
        say(log, options, &text)?;
        summary.error = Some(text);
    }
    let mut analysis_notes = serde_json::Map::new();
    for (quantity, series) in [(Quantity::UxA, &ux), (Quantity::UyA, &uy)] {
        match measure_periodic(&t_series, series) {
            Ok(m) => summary.set_measured(quantity, m),
            Err(e) => {
                analysis_notes.insert(quantity.column().to_owned(), json!(e.to_string()));
            }
        }
    }
    finish_summary(
        &mut summary,
        case,
        plate,
        start,
        state.t,
        json!({
            "analysis": "dynamic (velocity Verlet)",
            "output_step_s": step,
            "time_step_s": dt,
            "steps": steps,
            "analysis_errors": analysis_notes,
        }),
    );
    run_dir.write_summary(&summary)?;
    say(
        log,
        options,
        &format!(
            "done: t = {:.4} s, {steps} steps of {dt:.3e} s, {:.2} s",
            state.t, summary.wall_time_s
        ),
    )?;
    Ok(StandaloneOutcome {
        summary,
        final_point_a: final_a,
        steps,
        series: (t_series, ux, uy),
        summary_path: run_dir.file("summary.json"),
    })
}

fn probe_row(t: f64, a: [f64; 2]) -> ProbeRow {
    ProbeRow {
        t,
        ux_a: Some(a[0]),
        uy_a: Some(a[1]),
        drag: None,
        lift: None,
    }
}

/// Mean ± amplitude \[frequency\] over the last full period.
pub fn measure_periodic(t: &[f64], y: &[f64]) -> Result<Measured, AnalysisError> {
    let ts = TimeSeries::new(t.to_vec(), y.to_vec())?;
    let p = last_full_period(&ts, &PeriodOptions::default())?;
    Ok(Measured::Periodic {
        mean: p.mean,
        amplitude: p.amplitude,
        frequency_hz: p.frequency_hz,
    })
}

/// Common fields: times, size, Featflow comparison of benchmark cases, solver details.
fn finish_summary(
    summary: &mut Summary,
    case: &Case,
    plate: &TlsphPlate,
    start: Instant,
    sim_time: f64,
    mut details: serde_json::Value,
) {
    summary.wall_time_s = start.elapsed().as_secs_f64();
    summary.sim_time_s = sim_time;
    summary.threads = 1;
    summary.solid = Some(SolidSummary {
        dofs: None,
        particles: Some(plate.n_particles() as u64),
    });
    if let Ok(table) = ReferenceTable::embedded() {
        let mut section = ReferenceSection::default();
        for q in [Quantity::UxA, Quantity::UyA] {
            if let (Some(m), Some(r)) = (summary.measured(q), table.finest(&case.name, q)) {
                section.set(q, Comparison::new(&m, r));
            }
        }
        summary.reference = (!section.is_empty()).then_some(section);
    }
    let p = plate.params();
    if let Some(obj) = details.as_object_mut() {
        obj.insert(
            "lattice".into(),
            json!({
                "particles_across": p.discretisation.particles_across,
                "columns": plate.lattice()[0],
                "spacing_m": plate.spacing(),
                "h_m": p.smoothing_length(),
                "particles": plate.n_particles(),
                "free": plate.n_free(),
                "clamped": plate.n_particles() - plate.n_free(),
                "surface_volumes": format!("{:?}", p.discretisation.surface_volumes),
            }),
        );
        obj.insert("hourglass_alpha".into(), json!(p.hourglass.alpha));
        obj.insert("cfl".into(), json!(p.time.cfl));
        obj.insert("max_time_step_s".into(), json!(plate.max_time_step()));
    }
    summary.extra.insert("tlsph".to_owned(), details);
}

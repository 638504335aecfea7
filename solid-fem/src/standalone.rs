//! The plate run on its own (CSM1–3): the entry point of the `solid-fem run` binary and of the
//! coupler's `fsi run` for solid-only cases.
//!
//! Writes into an existing run directory (DESIGN §9, created by the caller together with
//! `case.toml`):
//!
//! * `probes.csv` (fsi-reference's `ProbeWriter`): `t, ux_A, uy_A` with drag and lift empty.
//!   Dynamic runs write `t = 0` and then one row every `run.probe_interval` (at the first step
//!   that reaches it). A static run writes one row at the pseudo-time `t = 1`, the load factor
//!   of the full load.
//! * `vtk/plate_NNNNNN.vtu` + `vtk/plate.pvd`: every `run.output_interval` (dynamic), or the
//!   reference and the loaded state at pseudo-times 0 and 1 (static).
//! * `summary.json` (fsi-reference's `Summary`): `point_a.ux`, `point_a.uy` as numbers
//!   (static) or `{mean, amplitude, frequency_hz}` over the last full period (dynamic, by
//!   fsi-reference's `last_full_period` on every time step, each quantity with its own
//!   crossings), `solid.dofs` (free dofs, the size of the linear systems), the Featflow
//!   comparison for benchmark cases, and a `solid_fem` object with the mesh, Newton and cost
//!   statistics. A run that fails writes `status = "failed"` and the error message.
//! * `log.txt`: start and end lines, every LU fallback with its time and step, and the error
//!   of a failed run.

use std::path::PathBuf;
use std::time::Instant;

use fsi_cases::{Analysis as CaseAnalysis, Case};
use fsi_reference::summary::{Comparison, ReferenceSection, SolidSummary};
use fsi_reference::{
    AnalysisError, LogWriter, Measured, PeriodOptions, ProbeRow, ProbeWriter, Quantity,
    ReferenceTable, RunDir, RunDirError, RunStatus, Summary, TimeSeries, last_full_period,
};
use serde_json::json;

use crate::error::FemError;
use crate::from_case::CaseConversionError;
use crate::generalized_alpha::GeneralizedAlpha;
use crate::model::PlateModel;
use crate::params::FemParams;
use crate::static_solve::{solve_static, static_workspace};
use crate::vtk::{VtkError, VtkSeries};

/// Name this participant writes under in `log.txt`.
pub const PARTICIPANT: &str = "solid-fem";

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
}

impl Default for StandaloneOptions {
    fn default() -> Self {
        Self {
            vtk: true,
            progress: true,
            stop: None,
        }
    }
}

/// Errors of a standalone run.
#[derive(Debug, thiserror::Error)]
pub enum StandaloneError {
    /// The case does not describe an FEM plate.
    #[error(transparent)]
    Case(#[from] CaseConversionError),
    /// The solver failed.
    #[error(transparent)]
    Fem(#[from] FemError),
    /// Writing the run directory failed.
    #[error(transparent)]
    RunDir(#[from] RunDirError),
    /// Writing ParaView files failed.
    #[error(transparent)]
    Vtk(#[from] VtkError),
}

/// What a finished run produced.
#[derive(Debug, Clone)]
pub struct StandaloneOutcome {
    /// The summary as written to summary.json.
    pub summary: Summary,
    /// Point A displacement at the end of the run `(u_x, u_y)` \[m\].
    pub final_point_a: [f64; 2],
    /// Load or time steps taken (cutback sub-steps included).
    pub steps: usize,
    /// Newton iterations (linear solves) over the run.
    pub newton_iterations: usize,
    /// Path of summary.json.
    pub summary_path: PathBuf,
}

/// Runs the plate of `case` into `run_dir`: static or dynamic as `solid.analysis` says. On
/// failure summary.json says `failed` with the message, which also goes to log.txt.
pub fn run(
    case: &Case,
    run_dir: &RunDir,
    options: &StandaloneOptions,
) -> Result<StandaloneOutcome, StandaloneError> {
    let start = Instant::now();
    let mut log = run_dir.log_writer()?;
    let result = (|| {
        let params = FemParams::from_case(case)?;
        let analysis = case
            .solid
            .as_ref()
            .map_or(CaseAnalysis::Dynamic, |s| s.analysis);
        match analysis {
            CaseAnalysis::Static => run_static(case, &params, run_dir, options, &mut log, start),
            CaseAnalysis::Dynamic => run_dynamic(case, &params, run_dir, options, &mut log, start),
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
    params: &FemParams,
    run_dir: &RunDir,
    options: &StandaloneOptions,
    log: &mut LogWriter,
    start: Instant,
) -> Result<StandaloneOutcome, StandaloneError> {
    let model = PlateModel::new(params)?;
    say(
        log,
        options,
        &format!(
            "static {}: Q2 {} x {} mesh, {} free dofs, {} load steps",
            case.name,
            params.mesh.nx,
            params.mesh.ny,
            model.n_free(),
            params.statics.load_steps
        ),
    )?;
    let mut probes = run_dir.probe_writer(&[])?;
    let mut vtk = VtkSeries::new(&run_dir.vtk_dir(), "plate");
    let zeros = vec![0.0; model.n_full()];
    if options.vtk {
        vtk.write(&model, 0.0, &zeros, &zeros)?;
    }
    let mut workspace = static_workspace(&model)?;
    let solution = solve_static(
        &model,
        None,
        &params.statics,
        &params.newton,
        &mut workspace,
    )?;
    for (lambda, iteration, reason) in &solution.report.lu_fallbacks {
        say(
            log,
            options,
            &format!("LU fallback at load factor {lambda}, Newton iteration {iteration}: {reason}"),
        )?;
    }
    let a = model.point_a(&solution.u);
    probes.write(&probe_row(1.0, a), &[])?;
    if options.vtk {
        vtk.write(&model, 1.0, &solution.u, &zeros)?;
    }
    let newton_iterations: usize = solution.report.newton_iterations.iter().sum();
    let steps = solution.report.newton_iterations.len();
    let mut summary = Summary::new(&case.name, RunStatus::Ok);
    summary.set_measured(Quantity::UxA, Measured::Steady(a[0]));
    summary.set_measured(Quantity::UyA, Measured::Steady(a[1]));
    let timings = workspace.solver.timings();
    let assembly = workspace.assembly_timings();
    finish_summary(
        &mut summary,
        case,
        &model,
        start,
        0.0,
        json!({
            "analysis": "static",
            "mesh": {"nx": params.mesh.nx, "ny": params.mesh.ny,
                     "elements": model.mesh().n_elements(), "nodes": model.mesh().n_nodes()},
            "load_steps": steps,
            "cutbacks": solution.report.cutbacks,
            "newton_iterations": newton_iterations,
            "newton_iterations_per_step": newton_iterations as f64 / steps as f64,
            "lu_fallbacks": timings.lu_fallbacks,
            "time_assembly_s": assembly.assembly.as_secs_f64(),
            "time_factorize_s": timings.factorize.as_secs_f64(),
            "time_solve_s": timings.solve.as_secs_f64(),
        }),
    );
    run_dir.write_summary(&summary)?;
    say(
        log,
        options,
        &format!(
            "done: u_A = ({:.6e}, {:.6e}) m, {steps} load steps, {newton_iterations} Newton iterations, {:.2} s",
            a[0], a[1], summary.wall_time_s
        ),
    )?;
    Ok(StandaloneOutcome {
        summary,
        final_point_a: a,
        steps,
        newton_iterations,
        summary_path: run_dir.file("summary.json"),
    })
}

fn run_dynamic(
    case: &Case,
    params: &FemParams,
    run_dir: &RunDir,
    options: &StandaloneOptions,
    log: &mut LogWriter,
    start: Instant,
) -> Result<StandaloneOutcome, StandaloneError> {
    let model = PlateModel::new(params)?;
    let load = model.body_load().to_vec();
    let end_time = case.run.end_time;
    say(
        log,
        options,
        &format!(
            "dynamic {}: Q2 {} x {} mesh, {} free dofs, dt = {} s, rho_inf = {}, end time {} s",
            case.name,
            params.mesh.nx,
            params.mesh.ny,
            model.n_free(),
            params.time.dt,
            params.time.rho_inf,
            end_time
        ),
    )?;
    let mut integrator = GeneralizedAlpha::new(model, params.time, params.newton)?;
    let mut probes: ProbeWriter = run_dir.probe_writer(&[])?;
    let mut vtk = VtkSeries::new(&run_dir.vtk_dir(), "plate");
    let (mut t_series, mut ux, mut uy) = (vec![0.0], vec![0.0], vec![0.0]);
    probes.write(&probe_row(0.0, [0.0, 0.0]), &[])?;
    if options.vtk {
        let s = integrator.state();
        vtk.write(integrator.model(), 0.0, &s.u, &s.v)?;
    }
    let dt = params.time.dt;
    let tolerance = 1e-9 * dt;
    let (probe_interval, output_interval) = (case.run.probe_interval, case.run.output_interval);
    let (mut next_probe, mut next_output) = (probe_interval, output_interval);
    let (mut steps, mut newton_iterations, mut cutbacks) = (0usize, 0usize, 0usize);
    let mut next_progress = 0.1 * end_time;
    let mut step_index = 0u64;
    let mut interrupted = false;
    while integrator.state().t < end_time - tolerance {
        if fsi_reference::signals::is_raised(options.stop.as_ref()) {
            interrupted = true;
            break;
        }
        step_index += 1;
        // t_k = k Δt (the last step may be shorter), so times carry no accumulated round-off.
        let mut t_next = step_index as f64 * dt;
        if t_next > end_time - tolerance {
            t_next = end_time;
        }
        let report = integrator.advance_to(t_next, &load)?;
        steps += report.steps;
        newton_iterations += report.newton_iterations;
        cutbacks += report.cutbacks;
        for (t, n, iteration, reason) in &report.lu_fallbacks {
            say(
                log,
                options,
                &format!(
                    "LU fallback at t = {t:.6} s, step {n}, Newton iteration {iteration}: {reason}"
                ),
            )?;
        }
        let state = integrator.state();
        let a = integrator.model().point_a(&state.u);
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
            vtk.write(integrator.model(), state.t, &state.u, &state.v)?;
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
    let state = integrator.state();
    let final_a = integrator.model().point_a(&state.u);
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
    let timings = integrator.workspace().solver_timings();
    let assembly = integrator.workspace().assembly_timings();
    let mesh = integrator.model().mesh();
    finish_summary(
        &mut summary,
        case,
        integrator.model(),
        start,
        state.t,
        json!({
            "analysis": "dynamic",
            "mesh": {"nx": params.mesh.nx, "ny": params.mesh.ny,
                     "elements": mesh.n_elements(), "nodes": mesh.n_nodes()},
            "time_step_s": dt,
            "rho_inf": params.time.rho_inf,
            "steps": steps,
            "cutbacks": cutbacks,
            "newton_iterations": newton_iterations,
            "newton_iterations_per_step": newton_iterations as f64 / steps.max(1) as f64,
            "lu_fallbacks": timings.lu_fallbacks,
            "time_assembly_s": assembly.assembly.as_secs_f64(),
            "time_factorize_s": timings.factorize.as_secs_f64(),
            "time_solve_s": timings.solve.as_secs_f64(),
            "analysis_errors": analysis_notes,
        }),
    );
    run_dir.write_summary(&summary)?;
    say(
        log,
        options,
        &format!(
            "done: t = {:.4} s, {steps} steps, {:.2} Newton iterations/step, {cutbacks} cutbacks, {:.2} s",
            state.t,
            newton_iterations as f64 / steps.max(1) as f64,
            summary.wall_time_s
        ),
    )?;
    Ok(StandaloneOutcome {
        summary,
        final_point_a: final_a,
        steps,
        newton_iterations,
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

/// Mean ± amplitude [frequency] over the last full period of a step-resolved series.
fn measure_periodic(t: &[f64], y: &[f64]) -> Result<Measured, AnalysisError> {
    let ts = TimeSeries::new(t.to_vec(), y.to_vec())?;
    let p = last_full_period(&ts, &PeriodOptions::default())?;
    Ok(Measured::Periodic {
        mean: p.mean,
        amplitude: p.amplitude,
        frequency_hz: p.frequency_hz,
    })
}

/// Common fields: times, size, Featflow comparison of benchmark cases, solver statistics.
fn finish_summary<M: crate::material::HyperelasticMaterial>(
    summary: &mut Summary,
    case: &Case,
    model: &PlateModel<M>,
    start: Instant,
    sim_time: f64,
    details: serde_json::Value,
) {
    summary.wall_time_s = start.elapsed().as_secs_f64();
    summary.sim_time_s = sim_time;
    summary.threads = 1;
    summary.solid = Some(SolidSummary {
        dofs: Some(model.n_free() as u64),
        particles: None,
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
    summary.extra.insert("solid_fem".to_owned(), details);
}

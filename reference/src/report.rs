//! `fsi report RUN_DIR`: measure the probes of a run, compare with the Featflow finest rows,
//! update summary.json and write report.md and the plots.
//!
//! Measurement: each probe column (u_x(A), u_y(A), drag, lift) is analysed as the benchmark
//! defines it: periodic cases over the last full period ([`crate::analysis::last_full_period`],
//! each quantity with its own crossings, so u_x and drag get their own doubled frequency);
//! steady cases by the settled value over the trailing [`MeasureOptions::steady_window_fraction`]
//! of the run ([`crate::analysis::settled`]). Whether a run is steady or periodic follows from
//! the case name when it is a benchmark case (CSM1/2, CFD1/2, FSI1 steady; CSM3, CFD3, FSI2/3
//! periodic), else from the u_y(A) series ([`crate::analysis::detect_kind`]), unless fixed by
//! [`MeasureOptions::kind`].

use crate::analysis::{
    self, PeriodOptions, PeriodStats, SignalKind, SteadyStats, TimeSeries, detect_kind,
};
use crate::data::{featflow_series, featflow_series_info};
use crate::force_filter::{AppliedFilter, ForceFilterOptions, ReferenceSource, filter_force};
use crate::pictures::{PHASE_NAMES, PictureParams, PicturesOutcome, render_pictures};
use crate::plot::{Color, Figure, Line, LineStyle, PlotError};
use crate::rundir::{
    CASE_FILE, PROBES_FILE, Probes, ProbesError, REPORT_FILE, RunDir, RunDirError, SUMMARY_FILE,
    write_atomic,
};
use crate::summary::{Comparison, Deviation, Measured, ReferenceSection, Summary};
use crate::table::{Quantity, RefValue, ReferenceTable};
use serde_json::{Map, Value, json};
use std::fmt::Write;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Benchmark cases that settle to a steady state.
pub const STEADY_CASES: [&str; 5] = ["csm1", "csm2", "cfd1", "cfd2", "fsi1"];
/// Benchmark cases that oscillate periodically.
pub const PERIODIC_CASES: [&str; 4] = ["csm3", "cfd3", "fsi2", "fsi3"];

/// The kind of a benchmark case by name (case-insensitive); `None` for other scenes.
pub fn case_kind(case: &str) -> Option<SignalKind> {
    let c = case.to_ascii_lowercase();
    if STEADY_CASES.contains(&c.as_str()) {
        Some(SignalKind::Steady)
    } else if PERIODIC_CASES.contains(&c.as_str()) {
        Some(SignalKind::Periodic)
    } else {
        None
    }
}

/// How to choose between steady and periodic analysis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum KindChoice {
    /// From the case name, else detected from the u_y(A) (or first available) series.
    #[default]
    Auto,
    /// Force steady analysis.
    Steady,
    /// Force periodic analysis.
    Periodic,
}

/// Knobs of the measurement.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeasureOptions {
    /// Steady or periodic (default: auto).
    pub kind: KindChoice,
    /// Options of the last-full-period analysis.
    pub period: PeriodOptions,
    /// Trailing fraction of the run's time span over which a steady value is averaged, in
    /// (0, 1]. Default 0.1 (the last 10 %).
    pub steady_window_fraction: f64,
    /// Length of that trailing window [s], replacing the fraction when set. [`report_with`]
    /// sets it to the steady criterion's span S when the run stopped because it had settled
    /// (summary.json `stopped_early.span_s`), so the reported value is the mean over the last
    /// span the criterion accepted. Default `None`.
    pub steady_window_s: Option<f64>,
    /// Start of the steady averaging window [s]: the window runs from here to the end of the
    /// run, replacing both the fraction and `steady_window_s` (`fsi report --steady-from T`).
    /// For a steady case whose quantities wander about their mean (FSI1's plate, `docs/fsi.md`)
    /// the long average after the transient, with its standard error, is the estimate; a
    /// trailing tenth of the run is not. Default `None`.
    pub steady_from_s: Option<f64>,
    /// The low-pass of drag and lift before a periodic analysis ([`crate::force_filter`]).
    pub force_filter: ForceFilterOptions,
}

impl Default for MeasureOptions {
    fn default() -> Self {
        Self {
            kind: KindChoice::Auto,
            period: PeriodOptions::default(),
            steady_window_fraction: 0.1,
            steady_window_s: None,
            steady_from_s: None,
            force_filter: ForceFilterOptions::default(),
        }
    }
}

/// The measurement of one quantity.
#[derive(Debug, Clone, PartialEq)]
pub struct QuantityResult {
    /// Which quantity.
    pub quantity: Quantity,
    /// The probe series it was measured from (SI units).
    pub series: TimeSeries,
    /// The measured value (`None` when the analysis failed: see `error`).
    pub measured: Option<Measured>,
    /// Details of a periodic analysis.
    pub period: Option<PeriodStats>,
    /// Details of a steady analysis.
    pub steady: Option<SteadyStats>,
    /// The reference row used (Featflow finest), if the case has one for this quantity.
    pub reference: Option<RefValue>,
    /// The comparison with it.
    pub comparison: Option<Comparison>,
    /// Why the analysis failed.
    pub error: Option<String>,
    /// The filtered (and end-trimmed) series the measurement was taken on, for forces of
    /// periodic runs ([`crate::force_filter`]); `None`: measured on `series` itself.
    pub filtered: Option<TimeSeries>,
    /// The same analysis on the unfiltered series (forces of filtered runs), for comparison.
    pub unfiltered: Option<Measured>,
}

/// The measurements of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct Measurements {
    /// Case name as given.
    pub case: String,
    /// The analysis kind used.
    pub kind: SignalKind,
    /// Where the kind came from: `option`, `case` or `detected`.
    pub kind_source: &'static str,
    /// One entry per probe column present (benchmark order).
    pub quantities: Vec<QuantityResult>,
    /// Last probe time [s].
    pub sim_time_s: Option<f64>,
    /// The force filter as applied (periodic runs with forces).
    pub force_filter: Option<AppliedFilter>,
    /// Why the forces of a periodic run were not filtered.
    pub force_filter_note: Option<String>,
}

impl Measurements {
    /// Measures the probe columns of a run of `case` and compares them with the Featflow
    /// finest rows (see the module docs). Columns that are absent or empty are skipped; an
    /// analysis failure is recorded in [`QuantityResult::error`], never replaced by a value.
    pub fn from_probes(probes: &Probes, case: &str, opts: &MeasureOptions) -> Measurements {
        let series: Vec<(Quantity, TimeSeries)> = Quantity::ALL
            .iter()
            .filter_map(|q| probes.series(q.column()).map(|s| (*q, s)))
            .collect();
        let (kind, kind_source) = match opts.kind {
            KindChoice::Steady => (SignalKind::Steady, "option"),
            KindChoice::Periodic => (SignalKind::Periodic, "option"),
            KindChoice::Auto => match case_kind(case) {
                Some(k) => (k, "case"),
                None => {
                    let probe = series
                        .iter()
                        .find(|(q, _)| *q == Quantity::UyA)
                        .or(series.first());
                    let k = probe.map_or(SignalKind::Steady, |(_, s)| detect_kind(s, &opts.period));
                    (k, "detected")
                }
            },
        };
        let table = ReferenceTable::embedded().ok();
        let mut quantities: Vec<QuantityResult> = series
            .into_iter()
            .map(|(q, ts)| {
                let reference = table.and_then(|t| t.finest(case, q)).cloned();
                measure_one(q, ts, kind, reference, opts)
            })
            .collect();
        let mut m = Measurements {
            case: case.to_string(),
            kind,
            kind_source,
            quantities: Vec::new(),
            sim_time_s: probes.last_time(),
            force_filter: None,
            force_filter_note: None,
        };
        let has_forces = quantities.iter().any(|q| !q.quantity.is_displacement());
        if kind == SignalKind::Periodic && has_forces && opts.force_filter.enabled {
            match filter_reference(&quantities, case, table) {
                Some((f_ref, source)) => {
                    for q in quantities
                        .iter_mut()
                        .filter(|q| !q.quantity.is_displacement())
                    {
                        match filter_force(&q.series, f_ref, source, &opts.force_filter) {
                            Ok((filtered, applied)) => {
                                q.unfiltered = q.measured;
                                let raw_error = q.error.take();
                                let mut f = measure_one(q.quantity, filtered, kind, None, opts);
                                if f.measured.is_none() && q.unfiltered.is_none() {
                                    f.error = f.error.or(raw_error);
                                }
                                q.measured = f.measured;
                                q.period = f.period;
                                q.error = f.error;
                                q.filtered = Some(f.series);
                                q.comparison = match (&q.measured, &q.reference) {
                                    (Some(v), Some(r)) => Some(Comparison::new(v, r)),
                                    _ => None,
                                };
                                m.force_filter = Some(applied);
                            }
                            Err(e) => {
                                m.force_filter_note =
                                    Some(format!("{}: not filtered: {e}", q.quantity.label()));
                            }
                        }
                    }
                }
                None => {
                    m.force_filter_note = Some(
                        "forces not filtered: no u_y(A) frequency measured and no Featflow \
                         frequency for this case to set the cut-off"
                            .into(),
                    );
                }
            }
        }
        m.quantities = quantities;
        m
    }

    /// [`Measurements::from_probes`] on probes.csv text.
    pub fn from_probes_csv(
        text: &str,
        case: &str,
        opts: &MeasureOptions,
    ) -> Result<Measurements, ProbesError> {
        Ok(Self::from_probes(&Probes::parse(text)?, case, opts))
    }

    /// The result of `q`, if its column was present.
    pub fn get(&self, q: Quantity) -> Option<&QuantityResult> {
        self.quantities.iter().find(|r| r.quantity == q)
    }

    /// The comparisons, laid out as summary.json's `reference` key.
    pub fn reference_section(&self) -> ReferenceSection {
        let mut r = ReferenceSection::default();
        for q in &self.quantities {
            if let Some(c) = &q.comparison {
                r.set(q.quantity, c.clone());
            }
        }
        r
    }

    /// summary.json's `force_filter`: the filter as applied with the unfiltered results of
    /// drag and lift (`unfiltered.drag`, `unfiltered.lift`), or `{"applied": false, "note"}`
    /// for a periodic run whose forces could not be filtered; `None` when there is nothing to
    /// say (steady runs, no forces).
    pub fn force_filter_json(&self) -> Option<Value> {
        if let Some(f) = &self.force_filter {
            let mut v = f.to_json();
            let mut raw = Map::new();
            for q in &self.quantities {
                if let Some(u) = q.unfiltered {
                    raw.insert(
                        q.quantity.column().to_string(),
                        serde_json::to_value(u).unwrap_or(Value::Null),
                    );
                }
            }
            if let Value::Object(o) = &mut v {
                o.insert("applied".into(), json!(true));
                o.insert("unfiltered".into(), Value::Object(raw));
                if let Some(n) = &self.force_filter_note {
                    o.insert("note".into(), json!(n));
                }
            }
            Some(v)
        } else {
            self.force_filter_note
                .as_ref()
                .map(|n| json!({ "applied": false, "note": n }))
        }
    }

    /// Per-quantity analysis details for summary.json's extra key `analysis`.
    pub fn analysis_json(&self) -> Value {
        let mut per = Map::new();
        for q in &self.quantities {
            let v = if let Some(p) = &q.period {
                json!({
                    "method": "last full period between upward mid-level crossings",
                    "signal": if q.filtered.is_some() { "filtered (force_filter)" } else { "raw" },
                    "t_start": p.t_start, "t_end": p.t_end,
                    "periods_found": p.n_periods,
                    "period_spread": p.period_spread,
                    "amplitude_spread": p.amplitude_spread,
                    "level": p.level, "band": p.band,
                })
            } else if let Some(s) = &q.steady {
                json!({
                    "method": "time average over [t_start, t_end]",
                    "t_start": s.t_start, "t_end": s.t_end,
                    "samples": s.samples,
                    "rel_range": finite_or_null(s.rel_range()),
                    "rel_drift": finite_or_null(s.rel_drift()),
                    "std_error": s.uncertainty.map(|u| u.std_error),
                    "autocorrelation_time_s": s.uncertainty.map(|u| u.tau_s),
                    "std_dev": s.uncertainty.map(|u| u.std_dev),
                })
            } else {
                json!({ "error": q.error.clone().unwrap_or_default() })
            };
            per.insert(q.quantity.column().to_string(), without_nulls(v));
        }
        json!({ "kind": self.kind, "kind_source": self.kind_source, "quantities": per })
    }
}

/// f_ref of the force filter: the u_y(A) frequency measured in this run, else the Featflow
/// u_y(A) frequency of the case, else its Featflow lift frequency.
fn filter_reference(
    quantities: &[QuantityResult],
    case: &str,
    table: Option<&ReferenceTable>,
) -> Option<(f64, ReferenceSource)> {
    let measured_uy = quantities
        .iter()
        .find(|q| q.quantity == Quantity::UyA)
        .and_then(|q| q.period.as_ref())
        .map(|p| p.frequency_hz)
        .filter(|f| f.is_finite() && *f > 0.0);
    if let Some(f) = measured_uy {
        return Some((f, ReferenceSource::RunUy));
    }
    let featflow = |q: Quantity| {
        table
            .and_then(|t| t.finest(case, q))
            .and_then(|r| r.frequency_hz)
            .filter(|f| *f > 0.0)
    };
    featflow(Quantity::UyA)
        .map(|f| (f, ReferenceSource::FeatflowUy))
        .or_else(|| featflow(Quantity::Lift).map(|f| (f, ReferenceSource::FeatflowLift)))
}

/// Drops the keys of an object whose value is `null` (a spread of a single period, a non-finite
/// ratio): a missing key means "not defined", so that summary.json holds no `null` that could
/// be a NaN in disguise (serde_json writes NaN as `null`; issue 7).
fn without_nulls(v: Value) -> Value {
    match v {
        Value::Object(map) => {
            Value::Object(map.into_iter().filter(|(_, x)| !x.is_null()).collect())
        }
        other => other,
    }
}

fn finite_or_null(v: f64) -> Value {
    if v.is_finite() { json!(v) } else { Value::Null }
}

fn measure_one(
    quantity: Quantity,
    series: TimeSeries,
    kind: SignalKind,
    reference: Option<RefValue>,
    opts: &MeasureOptions,
) -> QuantityResult {
    let mut r = QuantityResult {
        quantity,
        series,
        measured: None,
        period: None,
        steady: None,
        reference,
        comparison: None,
        error: None,
        filtered: None,
        unfiltered: None,
    };
    match kind {
        SignalKind::Periodic => match analysis::last_full_period(&r.series, &opts.period) {
            Ok(p) => {
                r.measured = Some(Measured::Periodic {
                    mean: p.mean,
                    amplitude: p.amplitude,
                    frequency_hz: p.frequency_hz,
                });
                r.period = Some(p);
            }
            Err(e) => r.error = Some(e.to_string()),
        },
        SignalKind::Steady => {
            if r.series.len() == 1 {
                // A static solve writes one row: its value is the settled value.
                r.measured = Some(Measured::Steady(r.series.y[0]));
            } else {
                let span = r.series.span();
                let t_end = r.series.t[r.series.len() - 1];
                let window = match (opts.steady_from_s, opts.steady_window_s) {
                    (Some(t0), _) if t0 >= t_end => Err(format!(
                        "the steady window start {t0} s (--steady-from) is not before the last \
                         probe time {t_end} s"
                    )),
                    (Some(t0), _) => Ok((t_end - t0).min(span)),
                    (None, Some(w)) if w > 0.0 => Ok(w.min(span)),
                    _ => Ok(opts.steady_window_fraction.clamp(f64::MIN_POSITIVE, 1.0) * span),
                };
                let outcome =
                    window.and_then(|w| analysis::settled(&r.series, w).map_err(|e| e.to_string()));
                match outcome {
                    Ok(s) => {
                        r.measured = Some(Measured::Steady(s.value));
                        r.steady = Some(s);
                    }
                    Err(e) => r.error = Some(e),
                }
            }
        }
    }
    if let (Some(m), Some(rv)) = (&r.measured, &r.reference) {
        r.comparison = Some(Comparison::new(m, rv));
    }
    r
}

impl Summary {
    /// Sets `point_a`, `drag`, `lift` and `reference` from `m` (clearing values of quantities
    /// that were not measured, so a stale number never survives a re-analysis).
    pub fn set_measurements(&mut self, m: &Measurements) {
        self.point_a = None;
        self.drag = None;
        self.lift = None;
        for q in &m.quantities {
            if let Some(v) = q.measured {
                self.set_measured(q.quantity, v);
            }
        }
        let r = m.reference_section();
        self.reference = (!r.is_empty()).then_some(r);
    }
}

/// Errors of [`report`].
#[derive(Debug, Error)]
pub enum ReportError {
    /// The run directory cannot be opened.
    #[error(transparent)]
    RunDir(#[from] RunDirError),
    /// probes.csv is missing.
    #[error("no probes.csv in {0}: nothing to report")]
    NoProbes(PathBuf),
    /// probes.csv does not parse.
    #[error("{path}: {source}")]
    Probes {
        /// The file.
        path: PathBuf,
        /// The parse error.
        #[source]
        source: ProbesError,
    },
    /// Neither summary.json nor case.toml names the case.
    #[error("no case name in {0}: summary.json has no \"case\" and case.toml no name = \"…\"")]
    NoCaseName(PathBuf),
    /// case.toml does not parse.
    #[error("{path}: {message}")]
    CaseToml {
        /// The file.
        path: PathBuf,
        /// The TOML error.
        message: String,
    },
    /// summary.json exists but is not a JSON object.
    #[error("{path}: {message}")]
    SummaryJson {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A file cannot be read or written.
    #[error("{action} {path}: {source}")]
    Io {
        /// What was being done.
        action: &'static str,
        /// The file.
        path: PathBuf,
        /// The OS error.
        #[source]
        source: std::io::Error,
    },
    /// A plot failed.
    #[error(transparent)]
    Plot(#[from] PlotError),
}

/// Options of [`report_with`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReportOptions {
    /// Measurement knobs.
    pub measure: MeasureOptions,
    /// Plot width [px].
    pub plot_width: u32,
    /// Plot height [px].
    pub plot_height: u32,
    /// Render the phase pictures when the run has snapshots (`vtk/fluid.pvd`). Default true.
    pub pictures: bool,
    /// Knobs of the pictures.
    pub picture: PictureParams,
}

impl Default for ReportOptions {
    fn default() -> Self {
        Self {
            measure: MeasureOptions::default(),
            plot_width: 960,
            plot_height: 540,
            pictures: true,
            picture: PictureParams::default(),
        }
    }
}

/// What [`report`] did.
#[derive(Debug, Clone, PartialEq)]
pub struct ReportOutcome {
    /// Case name.
    pub case: String,
    /// The measurements.
    pub measurements: Measurements,
    /// summary.json (updated).
    pub summary: PathBuf,
    /// report.md.
    pub report: PathBuf,
    /// The plot files written (SVG and PNG per quantity).
    pub plots: Vec<PathBuf>,
    /// The phase pictures, when rendered.
    pub pictures: Option<PicturesOutcome>,
    /// Why the pictures were not rendered (missing or corrupt snapshot, no covered period …);
    /// the rest of the report is written regardless.
    pub picture_error: Option<String>,
}

/// `fsi report RUN_DIR` with default options: see [`report_with`].
pub fn report(run_dir: &Path) -> Result<ReportOutcome, ReportError> {
    report_with(run_dir, &ReportOptions::default())
}

/// Reads the case name (summary.json `case`, else case.toml `name` or `[case] name`) and
/// probes.csv, measures ([`Measurements::from_probes`]), updates summary.json (keeping all
/// other keys; creating it with `case` and `sim_time_s` when absent), and writes report.md and
/// one plot per quantity (`uy_A.svg`/`.png` with the Featflow series aligned on an upward
/// crossing for FSI2/FSI3; the others against the Featflow table values).
pub fn report_with(run_dir: &Path, opts: &ReportOptions) -> Result<ReportOutcome, ReportError> {
    let rd = RunDir::open(run_dir)?;
    let summary_path = rd.file(SUMMARY_FILE);
    let existing: Option<Value> = if summary_path.exists() {
        let text = read(&summary_path)?;
        let v: Value = serde_json::from_str(&text).map_err(|e| ReportError::SummaryJson {
            path: summary_path.clone(),
            message: e.to_string(),
        })?;
        if !v.is_object() {
            return Err(ReportError::SummaryJson {
                path: summary_path,
                message: "not a JSON object".into(),
            });
        }
        Some(v)
    } else {
        None
    };
    let case = match existing
        .as_ref()
        .and_then(|v| v.get("case"))
        .and_then(Value::as_str)
    {
        Some(c) => c.to_string(),
        None => case_name_from_toml(&rd.file(CASE_FILE))?
            .ok_or_else(|| ReportError::NoCaseName(run_dir.to_path_buf()))?,
    };
    let probes_path = rd.file(PROBES_FILE);
    if !probes_path.exists() {
        return Err(ReportError::NoProbes(run_dir.to_path_buf()));
    }
    let probes = Probes::parse(&read(&probes_path)?).map_err(|source| ReportError::Probes {
        path: probes_path.clone(),
        source,
    })?;
    // A run stopped by its steady criterion: its value is the mean over the criterion's last
    // span, not over a fraction of the run.
    let mut measure = opts.measure;
    if measure.steady_window_s.is_none() {
        measure.steady_window_s = existing
            .as_ref()
            .and_then(|v| v.get("stopped_early"))
            .filter(|s| s.get("reason").and_then(Value::as_str) == Some("steady"))
            .and_then(|s| s.get("span_s"))
            .and_then(Value::as_f64);
    }
    let m = Measurements::from_probes(&probes, &case, &measure);

    // summary.json: replace the measured keys, keep everything else.
    let mut obj = match existing {
        Some(Value::Object(o)) => o,
        _ => {
            let mut o = Map::new();
            o.insert("case".into(), json!(case));
            if let Some(t) = m.sim_time_s {
                o.insert("sim_time_s".into(), json!(t));
            }
            o
        }
    };
    for k in [
        "point_a",
        "drag",
        "lift",
        "reference",
        "analysis",
        "force_filter",
    ] {
        obj.remove(k);
    }
    let mut point_a = Map::new();
    for q in &m.quantities {
        let Some(v) = q.measured else { continue };
        let v = serde_json::to_value(v).unwrap_or(Value::Null);
        match q.quantity {
            Quantity::UxA => {
                point_a.insert("ux".into(), v);
            }
            Quantity::UyA => {
                point_a.insert("uy".into(), v);
            }
            Quantity::Drag => {
                obj.insert("drag".into(), v);
            }
            Quantity::Lift => {
                obj.insert("lift".into(), v);
            }
        }
    }
    if !point_a.is_empty() {
        obj.insert("point_a".into(), Value::Object(point_a));
    }
    let r = m.reference_section();
    if !r.is_empty() {
        obj.insert(
            "reference".into(),
            serde_json::to_value(&r).unwrap_or(Value::Null),
        );
    }
    obj.insert("analysis".into(), m.analysis_json());
    if let Some(ff) = m.force_filter_json() {
        obj.insert("force_filter".into(), ff);
    }
    let text = serde_json::to_string_pretty(&Value::Object(obj)).unwrap_or_default() + "\n";
    write_atomic(&summary_path, text.as_bytes())?;

    // Plots.
    let mut plots = Vec::new();
    let mut plot_names = Vec::new();
    for q in &m.quantities {
        let fig = quantity_figure(q, &m, opts.plot_width, opts.plot_height);
        let (svg, png) = fig.save(&rd.file(q.quantity.column()))?;
        plot_names.push((q.quantity, file_name(&svg), file_name(&png)));
        plots.push(svg);
        plots.push(png);
    }

    // Pictures: only where snapshots exist; a failure is reported, never fatal.
    let (mut pictures, mut picture_error) = (None, None);
    let uy = m.get(Quantity::UyA);
    if opts.pictures && uy.is_some() && rd.vtk_dir().join("fluid.pvd").exists() {
        match uy.and_then(|q| q.period.as_ref()) {
            Some(p) => match render_pictures(rd.path(), &case, &p.cycles, &opts.picture) {
                Ok(o) => pictures = Some(o),
                Err(e) => picture_error = Some(e.to_string()),
            },
            None => {
                picture_error = Some("u_y(A) has no full period to take the phases from".into())
            }
        }
    }

    // report.md.
    let mut md = report_markdown(&m, &plot_names);
    md.push_str(&pictures_markdown(
        rd.path(),
        pictures.as_ref(),
        picture_error.as_deref(),
    ));
    let report_path = rd.file(REPORT_FILE);
    write_atomic(&report_path, md.as_bytes())?;
    Ok(ReportOutcome {
        case,
        measurements: m,
        summary: summary_path,
        report: report_path,
        plots,
        pictures,
        picture_error,
    })
}

/// report.md's section on the phase pictures (empty when there are no snapshots).
fn pictures_markdown(run_dir: &Path, p: Option<&PicturesOutcome>, error: Option<&str>) -> String {
    let mut o = String::new();
    if p.is_none() && error.is_none() {
        return o;
    }
    let _ = writeln!(o, "## Pictures\n");
    if let Some(e) = error {
        let _ = writeln!(o, "Pictures not rendered: {e}\n");
    }
    if let Some(p) = p {
        let _ = writeln!(
            o,
            "Vorticity of the fluid (particles interpolated on the pixel grid with the Wendland \
             C2 kernel, Shepard-normalised; colour limits ±{} 1/s, the 99th percentile of |ω| \
             rounded up) and σ11 (Cauchy stress) in the deformed plate (limits ±{} Pa, the 95th \
             percentile of the nodal |σ11| rounded up) at the phases 0, 1/4, 1/2, 3/4 of the \
             u_y(A) period {}–{} s, each from the nearest snapshot ({} pictures in {:.2} s):\n",
            sig(p.limits.vorticity, 4, true),
            sig(p.limits.sigma, 4, true),
            sig(p.cycle.t_start, 6, true),
            sig(p.cycle.t_end, 6, true),
            p.files.len(),
            p.seconds,
        );
        let _ = writeln!(o, "| phase | target t [s] | snapshot t [s] | picture |");
        let _ = writeln!(o, "|---|---|---|---|");
        for (k, (pick, f)) in p.picks.iter().zip(&p.files).enumerate() {
            let rel = f.strip_prefix(run_dir).unwrap_or(f).display().to_string();
            let _ = writeln!(
                o,
                "| {} | {:.4} | {:.4} | [{rel}]({rel}) |",
                PHASE_NAMES[k], pick.target_t, pick.t
            );
        }
        o.push('\n');
        for (k, f) in p.files.iter().enumerate() {
            let rel = f.strip_prefix(run_dir).unwrap_or(f).display().to_string();
            let _ = writeln!(o, "![phase {}]({rel})\n", PHASE_NAMES[k]);
        }
    }
    o
}

fn file_name(p: &Path) -> String {
    p.file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}

fn read(path: &Path) -> Result<String, ReportError> {
    std::fs::read_to_string(path).map_err(|source| ReportError::Io {
        action: "reading",
        path: path.to_path_buf(),
        source,
    })
}

/// The case name in a case.toml: top-level `name = "…"` or `[case] name = "…"`; `Ok(None)`
/// when the file is absent or has neither.
pub fn case_name_from_toml(path: &Path) -> Result<Option<String>, ReportError> {
    if !path.exists() {
        return Ok(None);
    }
    let text = read(path)?;
    let table: toml::Table = toml::from_str(&text).map_err(|e| ReportError::CaseToml {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    let name = table
        .get("name")
        .and_then(|v| v.as_str())
        .or_else(|| table.get("case")?.get("name")?.as_str());
    Ok(name.map(str::to_string))
}

/// `v` with `n` significant digits (trailing zeros removed when `trim`).
fn sig(v: f64, n: usize, trim: bool) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let e = v.abs().log10().floor() as i32;
    let d = (n as i32 - 1 - e).max(0) as usize;
    let mut s = format!("{v:.d$}");
    if trim && s.contains('.') {
        while s.ends_with('0') {
            s.pop();
        }
        if s.ends_with('.') {
            s.pop();
        }
    }
    s
}

/// Display unit and factor of a quantity: displacements in mm, forces in N/m.
fn display_unit(q: Quantity) -> (&'static str, f64) {
    if q.is_displacement() {
        ("mm", 1e3)
    } else {
        ("N/m", 1.0)
    }
}

fn percent(x: f64) -> String {
    if x.is_finite() {
        format!("{:+.2} %", 100.0 * x)
    } else {
        "–".into()
    }
}

/// The comparison as a Markdown table: `quantity | this run | Featflow | rel. error`, one row
/// per component (mean, amplitude, frequency for periodic quantities; value for steady ones).
pub fn comparison_table(m: &Measurements) -> String {
    let mut o = String::new();
    let _ = writeln!(o, "| quantity | this run | Featflow | rel. error |");
    let _ = writeln!(o, "|---|---|---|---|");
    for q in &m.quantities {
        let (unit, f) = display_unit(q.quantity);
        let name = q.quantity.label();
        let Some(measured) = q.measured else {
            let why = q.error.as_deref().unwrap_or("not measured");
            let _ = writeln!(o, "| {name} | not measured: {why} | – | – |");
            continue;
        };
        let refv = q.reference.as_ref().map(RefValue::measured);
        let rel = q.comparison.as_ref().map(|c| c.rel_error);
        let cell = |v: Option<f64>, scale: f64, trim: bool| {
            v.map_or("–".to_string(), |v| sig(v * scale, 5, trim))
        };
        match measured {
            Measured::Steady(v) => {
                let r = refv.map(|r| r.mean());
                let e = match rel {
                    Some(Deviation::Steady(e)) => percent(e),
                    Some(Deviation::Periodic { mean, .. }) => percent(mean),
                    None => "–".into(),
                };
                // the standard error of a time average, where it could be estimated
                let pm = q
                    .steady
                    .and_then(|s| s.uncertainty)
                    .filter(|u| u.std_error > 0.0)
                    .map_or(String::new(), |u| {
                        format!(" ± {}", sig(u.std_error * f, 2, true))
                    });
                let _ = writeln!(
                    o,
                    "| {name} [{unit}] | {}{pm} | {} | {e} |",
                    sig(v * f, 5, false),
                    cell(r, f, true)
                );
            }
            Measured::Periodic {
                mean,
                amplitude,
                frequency_hz,
            } => {
                let (rm, ra, rf) = match refv {
                    Some(Measured::Periodic {
                        mean,
                        amplitude,
                        frequency_hz,
                    }) => (Some(mean), Some(amplitude), Some(frequency_hz)),
                    Some(Measured::Steady(v)) => (Some(v), None, None),
                    None => (None, None, None),
                };
                let (em, ea, ef) = match rel {
                    Some(Deviation::Periodic {
                        mean,
                        amplitude,
                        frequency_hz,
                    }) => (percent(mean), percent(amplitude), percent(frequency_hz)),
                    Some(Deviation::Steady(e)) => (percent(e), "–".into(), "–".into()),
                    None => ("–".into(), "–".into(), "–".into()),
                };
                let _ = writeln!(
                    o,
                    "| {name} mean [{unit}] | {} | {} | {em} |",
                    sig(mean * f, 5, false),
                    cell(rm, f, true)
                );
                let _ = writeln!(
                    o,
                    "| {name} amplitude [{unit}] | {} | {} | {ea} |",
                    sig(amplitude * f, 5, false),
                    cell(ra, f, true)
                );
                let _ = writeln!(
                    o,
                    "| {name} frequency [Hz] | {} | {} | {ef} |",
                    sig(frequency_hz, 5, false),
                    cell(rf, 1.0, true)
                );
            }
        }
    }
    o
}

fn report_markdown(m: &Measurements, plots: &[(Quantity, String, String)]) -> String {
    let mut o = String::new();
    let _ = writeln!(o, "# Report: {}\n", m.case);
    let method = match m.kind {
        SignalKind::Steady => {
            "Steady values: time average over the window given under the analysis details, \
             ± its standard error where it could be estimated (integrated autocorrelation time, \
             Sokal 1997)."
        }
        SignalKind::Periodic => {
            "Periodic values over the last full period between upward mid-level crossings: \
             mean = (max+min)/2, amplitude = (max−min)/2, frequency = 1/period \
             (Turek & Hron 2006)."
        }
    };
    let _ = writeln!(
        o,
        "Analysis: **{}** (kind from {}); simulated time {} s. {method}\n",
        match m.kind {
            SignalKind::Steady => "steady",
            SignalKind::Periodic => "periodic",
        },
        m.kind_source,
        m.sim_time_s.map_or("–".into(), |t| sig(t, 6, true)),
    );
    let _ = writeln!(o, "## Comparison with Featflow (finest level)\n");
    o.push_str(&comparison_table(m));
    o.push('\n');
    o.push_str(&force_filter_markdown(m));
    let refs: Vec<String> = m
        .quantities
        .iter()
        .filter_map(|q| {
            let r = q.reference.as_ref()?;
            let dt =
                r.dt.seconds()
                    .map_or(String::new(), |d| format!(", Δt = {d} s"));
            Some(format!(
                "- {}: `{}` level {}{dt}",
                q.quantity.label(),
                r.source,
                r.level
            ))
        })
        .collect();
    if refs.is_empty() {
        let _ = writeln!(o, "No Featflow reference exists for case `{}`.\n", m.case);
    } else {
        let _ = writeln!(o, "Reference rows used:\n\n{}\n", refs.join("\n"));
        let _ = writeln!(
            o,
            "Relative error e = (this run − Featflow)/Featflow, i.e. this run = Featflow × (1 + e). \
             Means near zero (u_y, lift in FSI2/FSI3) make large relative errors; their \
             absolute errors are in summary.json (`reference.*.abs_error`).\n"
        );
    }
    let _ = writeln!(o, "## Analysis details\n");
    for q in &m.quantities {
        let (unit, f) = display_unit(q.quantity);
        if let Some(p) = &q.period {
            let spread = |x: Option<f64>| x.map_or("–".into(), |v| format!("{:.2} %", 100.0 * v));
            let _ = writeln!(
                o,
                "- {}: last period {}–{} s, {} complete periods found, period spread {} and \
                 amplitude spread {} over the last {} periods; level {} {unit}, hysteresis ±{} {unit}.",
                q.quantity.label(),
                sig(p.t_start, 6, true),
                sig(p.t_end, 6, true),
                p.n_periods,
                spread(p.period_spread),
                spread(p.amplitude_spread),
                p.n_periods.min(4),
                sig(p.level * f, 4, true),
                sig(p.band * f, 3, true),
            );
        } else if let Some(s) = &q.steady {
            let uncertainty = match s.uncertainty {
                Some(u) => format!(
                    "standard error {} {unit} ({}; integrated autocorrelation time {} s, \
                     window = {} τ, standard deviation {} {unit})",
                    sig(u.std_error * f, 2, true),
                    if s.value != 0.0 {
                        format!("{:.1} %", 100.0 * u.std_error / s.value.abs())
                    } else {
                        "–".into()
                    },
                    sig(u.tau_s, 2, true),
                    sig(u.windows_per_tau, 2, true),
                    sig(u.std_dev * f, 2, true),
                ),
                None => "standard error not estimable (a trend, or a window shorter than a \
                         few correlation times)"
                    .into(),
            };
            let _ = writeln!(
                o,
                "- {}: mean over {}–{} s ({} samples); relative range {:.2e}, relative drift {:.2e}; {uncertainty}.",
                q.quantity.label(),
                sig(s.t_start, 6, true),
                sig(s.t_end, 6, true),
                s.samples,
                s.rel_range(),
                s.rel_drift(),
            );
        } else if let Some(e) = &q.error {
            let _ = writeln!(o, "- {}: not measured: {e}", q.quantity.label());
        } else {
            let _ = writeln!(o, "- {}: single sample (static solve).", q.quantity.label());
        }
    }
    o.push('\n');
    if !plots.is_empty() {
        let _ = writeln!(o, "## Plots\n");
        for (q, svg, png) in plots {
            let _ = writeln!(o, "![{}]({png})\n\n([SVG]({svg}))\n", q.label());
        }
    }
    o
}

/// report.md's section on the force filter: what was applied and the raw against the filtered
/// values (empty when there is nothing to say).
pub fn force_filter_markdown(m: &Measurements) -> String {
    let mut o = String::new();
    if m.force_filter.is_none() && m.force_filter_note.is_none() {
        return o;
    }
    let _ = writeln!(o, "## Forces: filtered before the analysis\n");
    if let Some(f) = &m.force_filter {
        let _ = writeln!(
            o,
            "Drag and lift from the SPH fluid carry acoustic noise; they are measured on the \
             filtered signal: {}. probes.csv keeps the raw signal.\n",
            f.describe()
        );
        let _ = writeln!(o, "| quantity | raw | filtered | Featflow |");
        let _ = writeln!(o, "|---|---|---|---|");
        for q in m
            .quantities
            .iter()
            .filter(|q| !q.quantity.is_displacement())
        {
            let parts = |v: Option<Measured>| -> [String; 3] {
                match v {
                    Some(Measured::Periodic {
                        mean,
                        amplitude,
                        frequency_hz,
                    }) => [
                        sig(mean, 5, false),
                        sig(amplitude, 5, false),
                        sig(frequency_hz, 5, false),
                    ],
                    Some(Measured::Steady(v)) => [sig(v, 5, false), "–".into(), "–".into()],
                    None => ["–".into(), "–".into(), "–".into()],
                }
            };
            let (raw, filt) = (parts(q.unfiltered), parts(q.measured));
            let refv = parts(q.reference.as_ref().map(RefValue::measured));
            for (k, what) in ["mean [N/m]", "amplitude [N/m]", "frequency [Hz]"]
                .iter()
                .enumerate()
            {
                let _ = writeln!(
                    o,
                    "| {} {what} | {} | {} | {} |",
                    q.quantity.label(),
                    raw[k],
                    filt[k],
                    refv[k]
                );
            }
        }
        o.push('\n');
    }
    if let Some(n) = &m.force_filter_note {
        let _ = writeln!(o, "Note: {n}\n");
    }
    o
}

/// The plot of one quantity over time: the run's series (last three periods for periodic
/// runs), with the Featflow u_y(A) series aligned on the last upward crossing (FSI2/FSI3), or
/// the Featflow table value (mean dashed, mean ± amplitude dotted) otherwise.
pub fn quantity_figure(q: &QuantityResult, m: &Measurements, width: u32, height: u32) -> Figure {
    let (unit, f) = display_unit(q.quantity);
    let ts = &q.series;
    let mut fig = Figure::new(width, height);
    fig.title = format!("{}: {}", m.case.to_uppercase(), q.quantity.label());
    fig.x_label = "t [s]".into();
    fig.y_label = format!("{} [{unit}]", q.quantity.label());
    if ts.is_empty() {
        return fig;
    }
    let (t0, t1) = match &q.period {
        Some(p) => {
            let k = p.cycles.len().saturating_sub(3);
            (
                p.cycles.get(k).map_or(p.t_start, |c| c.t_start),
                ts.t[ts.len() - 1],
            )
        }
        None => (ts.t[0], ts.t[ts.len() - 1]),
    };
    let shown = ts.window(t0, t1).scaled(f);
    fig.x_range = (t1 > t0).then_some((t0, t1));
    match (&q.filtered, &m.force_filter) {
        (Some(filtered), Some(ff)) => {
            fig.add_line(
                Line::new(shown.t, shown.y)
                    .label("this run, raw")
                    .color(Color::rgb(170, 200, 235))
                    .width(1.0),
            );
            let fl = filtered.window(t0, t1).scaled(f);
            fig.add_line(
                Line::new(fl.t, fl.y)
                    .label(format!("filtered (low-pass {:.1} Hz)", ff.cutoff_hz))
                    .color(Color::BLUE)
                    .width(2.0),
            );
        }
        _ => {
            fig.add_line(
                Line::new(shown.t, shown.y)
                    .label("this run")
                    .color(Color::BLUE)
                    .width(2.0),
            );
        }
    }
    let mut has_series = false;
    if q.quantity == Quantity::UyA
        && let (Some(info), Some(p)) = (featflow_series_info(&m.case), &q.period)
        && let Ok(ff) = featflow_series(info.case)
        && let Ok(ffp) = analysis::last_full_period(&ff, &PeriodOptions::default())
    {
        let shift = p.t_end - ffp.t_end;
        let aligned = ff.shifted(shift).window(t0, t1).scaled(f);
        if aligned.len() > 1 {
            has_series = true;
            fig.title = format!(
                "{}: u_y(A), aligned on the last upward crossing",
                m.case.to_uppercase()
            );
            fig.add_line(
                Line::new(aligned.t, aligned.y)
                    .label(format!(
                        "Featflow {}, Δt {} s (t shifted {:+.4} s)",
                        info.level, info.dt_s, shift
                    ))
                    .color(Color::BLACK)
                    .width(1.5)
                    .style(LineStyle::Dashed),
            );
        }
    }
    if !has_series && let Some(r) = &q.reference {
        match r.measured() {
            Measured::Steady(v) => {
                fig.add_line(
                    Line::horizontal(v * f, t0, t1)
                        .label(format!("Featflow {}: {}", r.level, sig(v * f, 5, true)))
                        .color(Color::GREY)
                        .width(1.5)
                        .style(LineStyle::Dashed),
                );
            }
            Measured::Periodic {
                mean, amplitude, ..
            } => {
                fig.add_line(
                    Line::horizontal(mean * f, t0, t1)
                        .label(format!(
                            "Featflow {}: {} ± {}",
                            r.level,
                            sig(mean * f, 5, true),
                            sig(amplitude * f, 5, true)
                        ))
                        .color(Color::GREY)
                        .width(1.5)
                        .style(LineStyle::Dashed),
                );
                for s in [-1.0, 1.0] {
                    fig.add_line(
                        Line::horizontal((mean + s * amplitude) * f, t0, t1)
                            .color(Color::GREY)
                            .width(1.5)
                            .style(LineStyle::Dotted),
                    );
                }
            }
        }
    }
    fig
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rundir::{ProbeRow, RunDir};
    use crate::summary::RunStatus;
    use crate::test_util::TempDir;
    use std::f64::consts::PI;

    /// Writes a synthetic FSI2-like run: u_y = 1.25 mm + 81.6 mm sin(2π 1.93 t), u_x at twice
    /// the frequency, drag and lift likewise, sampled every 2 ms for 6 s.
    fn synthetic_fsi2(dir: &Path) -> RunDir {
        let rd = RunDir::create(dir).unwrap();
        rd.write_case("name = \"fsi2\"\n[fluid]\ndx = 0.01\n")
            .unwrap();
        let mut w = rd.probe_writer(&[]).unwrap();
        let f = 1.93;
        for k in 0..=3000 {
            let t = k as f64 * 2e-3;
            let ph = 2.0 * PI * f * t;
            w.write(
                &ProbeRow {
                    t,
                    ux_a: Some(-0.0148 + 0.0127 * (2.0 * ph).cos()),
                    uy_a: Some(1.25e-3 + 0.0816 * ph.sin()),
                    drag: Some(215.0 + 77.6 * (2.0 * ph).sin()),
                    lift: Some(0.6 + 237.8 * ph.sin()),
                },
                &[],
            )
            .unwrap();
        }
        rd
    }

    #[test]
    fn report_on_synthetic_fsi2_run() {
        let tmp = TempDir::new("report-fsi2");
        let dir = tmp.path().join("run");
        let rd = synthetic_fsi2(&dir);
        // An existing summary with extra keys that must survive, and a stale value that must go.
        let mut s = Summary::new("fsi2", RunStatus::Ok);
        s.wall_time_s = 3.0;
        s.extra.insert("fluid_backend".into(), json!("sph"));
        s.set_measured(Quantity::UxA, Measured::Steady(99.0));
        rd.write_summary(&s).unwrap();

        let out = report(&dir).unwrap();
        assert_eq!(out.case, "fsi2");
        let m = &out.measurements;
        assert_eq!((m.kind, m.kind_source), (SignalKind::Periodic, "case"));
        let uy = m.get(Quantity::UyA).unwrap();
        let Some(Measured::Periodic {
            mean,
            amplitude,
            frequency_hz,
        }) = uy.measured
        else {
            panic!("uy not periodic: {:?}", uy.error)
        };
        assert!(
            (amplitude - 0.0816).abs() / 0.0816 < 1e-4,
            "amp {amplitude}"
        );
        assert!((mean - 1.25e-3).abs() < 1e-6, "mean {mean}");
        assert!(
            (frequency_hz - 1.93).abs() / 1.93 < 1e-4,
            "f {frequency_hz}"
        );
        let Some(Measured::Periodic { frequency_hz, .. }) = m.get(Quantity::Drag).unwrap().measured
        else {
            panic!()
        };
        assert!(
            (frequency_hz - 3.86).abs() / 3.86 < 1e-3,
            "drag f {frequency_hz}"
        );

        // summary.json: measured keys replaced, others kept, reference present.
        let v: Value =
            serde_json::from_str(&std::fs::read_to_string(&out.summary).unwrap()).unwrap();
        assert_eq!(v["fluid_backend"], "sph");
        assert_eq!(v["wall_time_s"], 3.0);
        assert!(v["point_a"]["ux"]["amplitude"].is_f64());
        assert!(v["point_a"]["uy"]["frequency_hz"].is_f64());
        let rel = v["reference"]["point_a"]["uy"]["rel_error"]["amplitude"]
            .as_f64()
            .unwrap();
        assert!(rel.abs() < 1e-3, "rel {rel}");
        assert_eq!(v["reference"]["drag"]["value"]["mean"], 215.06);
        assert!(Summary::from_json(&v.to_string()).is_ok());

        // report.md has the table with all quantities; plots exist.
        let md = std::fs::read_to_string(&out.report).unwrap();
        assert!(
            md.contains("| quantity | this run | Featflow | rel. error |"),
            "{md}"
        );
        assert!(md.contains("| u_y(A) amplitude [mm] | 81.6"), "{md}");
        assert!(md.contains("| drag mean [N/m] |"), "{md}");
        assert!(md.contains("uy_A.png"));
        for name in ["uy_A.svg", "uy_A.png", "ux_A.svg", "drag.png", "lift.svg"] {
            assert!(dir.join(name).is_file(), "{name} missing");
        }
        let svg = std::fs::read_to_string(dir.join("uy_A.svg")).unwrap();
        crate::test_util::assert_well_formed_svg(&svg);
        assert!(svg.contains("Featflow 4+0"));
        let png = std::fs::read(dir.join("uy_A.png")).unwrap();
        let pm = tiny_skia::Pixmap::decode_png(&png).unwrap();
        assert_eq!((pm.width(), pm.height()), (960, 540));
    }

    #[test]
    fn noisy_forces_are_filtered_and_both_results_reported() {
        // FSI2-like run sampled every ms for 6 s: clean u_y(A) at 1.93 Hz; drag 215 + 77.6
        // sin(2·2π f t) and lift 0.6 + 237.8 sin(2π f t) with acoustic sines at 47 and 61 Hz.
        let tmp = TempDir::new("report-filter");
        let dir = tmp.path().join("run");
        let rd = RunDir::create(&dir).unwrap();
        rd.write_case("name = \"fsi2\"\n").unwrap();
        let mut w = rd.probe_writer(&[]).unwrap();
        let f = 1.93;
        for k in 1..=6000 {
            let t = k as f64 * 1e-3;
            let ph = 2.0 * PI * f * t;
            let acoustic = (2.0 * PI * 47.0 * t).sin() + (2.0 * PI * 61.0 * t + 1.0).sin();
            w.write(
                &ProbeRow {
                    t,
                    ux_a: Some(-0.0148 + 0.0127 * (2.0 * ph).cos()),
                    uy_a: Some(1.25e-3 + 0.0816 * ph.sin()),
                    drag: Some(215.0 + 77.6 * (2.0 * ph).sin() + 30.0 * acoustic),
                    lift: Some(0.6 + 237.8 * ph.sin() + 60.0 * acoustic),
                },
                &[],
            )
            .unwrap();
        }
        drop(w);
        let out = report(&dir).unwrap();
        let m = &out.measurements;
        let ff = m.force_filter.as_ref().expect("filter applied");
        assert_eq!(ff.reference_source, ReferenceSource::RunUy);
        assert!((ff.cutoff_hz / 19.3 - 1.0).abs() < 1e-3, "{}", ff.cutoff_hz);
        let check = |q: Quantity, mean: f64, amp: f64, freq: f64| {
            let r = m.get(q).unwrap();
            let Some(Measured::Periodic {
                mean: m_,
                amplitude,
                frequency_hz,
            }) = r.measured
            else {
                panic!("{q:?}: {:?}", r.error)
            };
            // Filtered: amplitude and frequency within 0.5 %, mean within 0.5 % of the amplitude.
            assert!(
                (amplitude / amp - 1.0).abs() < 5e-3,
                "{q:?} amp {amplitude}"
            );
            assert!(
                (frequency_hz / freq - 1.0).abs() < 5e-3,
                "{q:?} f {frequency_hz}"
            );
            assert!((m_ - mean).abs() < 5e-3 * amp, "{q:?} mean {m_}");
            // Raw: the acoustic sines either widen the band (lift) or fake crossings, so that
            // a noise cycle is taken for the period (drag): off by more than 10 % either way.
            let Some(Measured::Periodic { amplitude: raw, .. }) = r.unfiltered else {
                panic!("{q:?} no raw result")
            };
            assert!((raw / amp - 1.0).abs() > 0.1, "{q:?} raw amp {raw}");
        };
        check(Quantity::Drag, 215.0, 77.6, 2.0 * f);
        check(Quantity::Lift, 0.6, 237.8, f);
        let v: Value =
            serde_json::from_str(&std::fs::read_to_string(&out.summary).unwrap()).unwrap();
        assert_eq!(v["force_filter"]["applied"], true);
        assert_eq!(v["force_filter"]["order"], 4);
        assert!(
            v["force_filter"]["unfiltered"]["lift"]["amplitude"]
                .as_f64()
                .unwrap()
                > 280.0
        );
        assert!((v["lift"]["amplitude"].as_f64().unwrap() / 237.8 - 1.0).abs() < 5e-3);
        assert_eq!(
            v["analysis"]["quantities"]["drag"]["signal"],
            "filtered (force_filter)"
        );
        let md = std::fs::read_to_string(&out.report).unwrap();
        assert!(
            md.contains("## Forces: filtered before the analysis"),
            "{md}"
        );
        assert!(md.contains("| lift amplitude [N/m] |"), "{md}");
    }

    #[test]
    fn report_without_summary_reads_case_toml_and_steady_kind() {
        let tmp = TempDir::new("report-csm1");
        let dir = tmp.path().join("run");
        let rd = RunDir::create(&dir).unwrap();
        rd.write_case("[case]\nname = \"csm1\"\n").unwrap();
        let mut w = rd.probe_writer(&[]).unwrap();
        for k in 0..=100 {
            let t = k as f64 * 0.1;
            let decay = (-t).exp();
            w.write(
                &ProbeRow {
                    t,
                    ux_a: Some(-7.18e-3 * (1.0 - decay)),
                    uy_a: Some(-66.0e-3 * (1.0 - decay)),
                    drag: None,
                    lift: None,
                },
                &[],
            )
            .unwrap();
        }
        let out = report(&dir).unwrap();
        let m = &out.measurements;
        assert_eq!(m.kind, SignalKind::Steady);
        assert_eq!(m.quantities.len(), 2, "no drag/lift columns with values");
        let uy = m.get(Quantity::UyA).unwrap();
        let v = uy.measured.unwrap().mean();
        assert!((v + 66.0e-3).abs() < 66.0e-3 * 1e-3, "uy {v}");
        let c = uy.comparison.as_ref().unwrap();
        let Deviation::Steady(rel) = c.rel_error else {
            panic!()
        };
        assert!((rel - (v + 66.1023e-3) / -66.1023e-3).abs() < 1e-12);
        let s: Value =
            serde_json::from_str(&std::fs::read_to_string(&out.summary).unwrap()).unwrap();
        assert_eq!(s["case"], "csm1");
        assert!(s["point_a"]["uy"].is_f64());
        assert!(s.get("drag").is_none());
        let md = std::fs::read_to_string(&out.report).unwrap();
        assert!(md.contains("| u_y(A) [mm] | -65.99"), "{md}");
        assert!(md.contains("| -66.102 |"), "{md}");
    }

    #[test]
    fn report_errors() {
        let tmp = TempDir::new("report-errors");
        assert!(matches!(
            report(&tmp.path().join("missing")),
            Err(ReportError::RunDir(RunDirError::Missing(_)))
        ));
        let rd = RunDir::create(tmp.path().join("a")).unwrap();
        assert!(matches!(report(rd.path()), Err(ReportError::NoCaseName(_))));
        rd.write_case("name = \"fsi3\"\n").unwrap();
        assert!(matches!(report(rd.path()), Err(ReportError::NoProbes(_))));
        std::fs::write(rd.file(PROBES_FILE), "t,uy_A\n0,1\n1,x\n").unwrap();
        assert!(matches!(report(rd.path()), Err(ReportError::Probes { .. })));
        rd.write_case("name = [\n").unwrap();
        assert!(matches!(
            report(rd.path()),
            Err(ReportError::CaseToml { .. })
        ));
    }

    #[test]
    fn failed_analysis_is_reported_not_invented() {
        // Periodic case, but the series is a ramp: no crossings.
        let csv: String = std::iter::once("t,ux_A,uy_A,drag,lift".to_string())
            .chain((0..50).map(|k| format!("{},,{},,", k as f64 * 0.01, k as f64 * 1e-4)))
            .collect::<Vec<_>>()
            .join("\n");
        let m = Measurements::from_probes_csv(&csv, "fsi3", &MeasureOptions::default()).unwrap();
        let uy = m.get(Quantity::UyA).unwrap();
        assert!(uy.measured.is_none());
        assert!(
            uy.error.as_ref().unwrap().contains("crossing"),
            "{:?}",
            uy.error
        );
        let mut s = Summary::new("fsi3", RunStatus::Ok);
        s.set_measured(Quantity::UyA, Measured::Steady(1.0));
        s.set_measurements(&m);
        assert_eq!(s.point_a, None);
        assert_eq!(s.reference, None);
        assert!(comparison_table(&m).contains("not measured"));
    }

    #[test]
    fn auto_kind_for_unknown_scene() {
        let osc: String = std::iter::once("t,ux_A,uy_A,drag,lift".to_string())
            .chain((0..2000).map(|k| {
                let t = k as f64 * 1e-3;
                format!("{t},0,{},1,0", 0.01 * (2.0 * PI * 5.0 * t).sin())
            }))
            .collect::<Vec<_>>()
            .join("\n");
        let m =
            Measurements::from_probes_csv(&osc, "my_scene", &MeasureOptions::default()).unwrap();
        assert_eq!((m.kind, m.kind_source), (SignalKind::Periodic, "detected"));
        // ux_A and drag are constant: the periodic analysis says so rather than inventing a value.
        assert!(m.get(Quantity::Drag).unwrap().error.is_some());
        assert!(m.get(Quantity::UyA).unwrap().reference.is_none());
        let forced = Measurements::from_probes_csv(
            &osc,
            "my_scene",
            &MeasureOptions {
                kind: KindChoice::Steady,
                ..Default::default()
            },
        )
        .unwrap();
        assert_eq!(forced.kind_source, "option");
        assert_eq!(
            forced.get(Quantity::Drag).unwrap().measured,
            Some(Measured::Steady(1.0))
        );
    }

    #[test]
    fn a_steady_window_in_seconds_replaces_the_fraction() {
        // drag = 10 for t < 9, 20 after, over t in [0, 10]: the last 10 % (1 s) sees 20 only,
        // a 2 s window the mean 15.
        let csv = std::iter::once("t,ux_A,uy_A,drag,lift".to_string())
            .chain((0..=1000).map(|i| {
                let t = i as f64 * 0.01;
                let d = if t < 9.0 { 10.0 } else { 20.0 };
                format!("{t},0,0,{d},0")
            }))
            .collect::<Vec<_>>()
            .join("\n");
        let steady = |w: Option<f64>| {
            let opts = MeasureOptions {
                kind: KindChoice::Steady,
                steady_window_s: w,
                ..Default::default()
            };
            let m = Measurements::from_probes_csv(&csv, "cfd1", &opts).unwrap();
            match m.get(Quantity::Drag).unwrap().measured {
                Some(Measured::Steady(v)) => v,
                ref other => panic!("{other:?}"),
            }
        };
        assert!((steady(None) - 20.0).abs() < 1e-9);
        assert!(
            (steady(Some(2.0)) - 15.0).abs() < 0.1,
            "{}",
            steady(Some(2.0))
        );
    }

    /// drag = 10 + a slow square wave of ±1 with a 1 s period, over [0, 20] s.
    fn wandering_drag_csv() -> String {
        std::iter::once("t,ux_A,uy_A,drag,lift".to_string())
            .chain((0..=2000).map(|i| {
                let t = i as f64 * 0.01;
                let d = if t.fract() < 0.5 { 11.0 } else { 9.0 };
                format!("{t},0,0,{d},0")
            }))
            .collect::<Vec<_>>()
            .join("\n")
    }

    #[test]
    fn steady_from_averages_to_the_end_and_gives_a_standard_error() {
        let csv = wandering_drag_csv();
        let opts = MeasureOptions {
            kind: KindChoice::Steady,
            steady_from_s: Some(4.0),
            // replaced by steady_from
            steady_window_s: Some(1.0),
            ..Default::default()
        };
        let m = Measurements::from_probes_csv(&csv, "cfd1", &opts).unwrap();
        let q = m.get(Quantity::Drag).unwrap();
        let s = q.steady.unwrap();
        assert!((s.t_start - 4.0).abs() < 1e-9 && (s.t_end - 20.0).abs() < 1e-9);
        assert!((s.value - 10.0).abs() < 0.01, "{}", s.value);
        // 16 periods of a ±1 square wave: the spread of the mean is well below the signal's
        // standard deviation (1) and above zero
        let u = s
            .uncertainty
            .expect("a stationary wave has a standard error");
        assert!((u.std_dev - 1.0).abs() < 0.01, "{u:?}");
        assert!(u.std_error > 0.0 && u.std_error < 0.2, "{u:?}");
        let table = comparison_table(&m);
        assert!(table.contains("| drag [N/m] | 10.000 ± 0.0"), "{table}");
        assert!(
            table.contains("| u_y(A) [mm] | 0 |"),
            "a constant carries no ± 0: {table}"
        );
    }

    #[test]
    fn steady_from_after_the_last_probe_is_an_error_naming_both_times() {
        let csv = wandering_drag_csv();
        let opts = MeasureOptions {
            kind: KindChoice::Steady,
            steady_from_s: Some(25.0),
            ..Default::default()
        };
        let m = Measurements::from_probes_csv(&csv, "cfd1", &opts).unwrap();
        let q = m.get(Quantity::Drag).unwrap();
        assert_eq!(q.measured, None);
        let e = q.error.as_deref().unwrap();
        assert!(e.contains("25 s") && e.contains("20 s"), "{e}");
    }
}

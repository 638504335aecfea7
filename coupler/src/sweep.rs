//! `fsi sweep`: the speed–accuracy study of a case over a grid of settings.
//!
//! `fsi sweep CASE --grid KEY=V1,V2,… [--grid …] --out DIR [--from RUN_DIR] [--set K=V …]`
//! runs the Cartesian product of the grid axes, each point as a normal `fsi run` (a child
//! process of the current executable, one at a time) into `DIR/points/<name>/`, with
//! `--fork-from RUN_DIR` when `--from` is given (every point then starts from that run's last
//! checkpoint, see [`crate::fork`]). It is resumable: a point whose summary.json says `ok` or
//! `failed` is a result and is not run again; an interrupted one (summary `interrupted`, or a
//! checkpoint and no summary) is resumed with `fsi run --resume`; a point directory with
//! neither is removed and run again.
//!
//! After the points (and with `--table-only` without running anything) it writes, from every
//! point directory under `DIR/points/` (so several sweeps into one DIR add up) and the full
//! runs given with `--reference`:
//!
//! - `DIR/sweep.csv`, `DIR/sweep.md`: one row per point ([`Row`]): settings, status and
//!   diagnosis, wall and CPU time, wall time per simulated second, the fluid/solid/transport
//!   split, iterations per window, fluid steps, the coupling cost, the errors of u_y(A)
//!   amplitude and frequency and of the mean drag against Featflow, and the Pareto flags;
//! - `DIR/sweep.svg`, `DIR/sweep.png`: |error| against CPU time per simulated second (the
//!   cost on a shared machine; wall time follows the other jobs' load), one panel per error
//!   metric, the Pareto front of each drawn as a line.
//!
//! The errors are the report's ([`fsi_reference::report()`]): the last full period of the run's
//! probes compared with the Featflow table, as summary.json's `reference.*.rel_error`.

use std::path::{Path, PathBuf};
use std::process::Stdio;

use anyhow::{Context, Result, bail};
use serde_json::Value;

/// Arguments of `fsi sweep`.
#[derive(Debug, Clone, clap::Args)]
pub struct SweepArgs {
    /// The case file (with --from: compared with RUN_DIR/case.toml; only the keys a fork may
    /// change may differ: coupling.*, the plate's integrator, the fluid's method knobs, run
    /// end/output settings; see `fsi run --fork-from`).
    pub case: PathBuf,
    /// A grid axis `KEY=V1,V2,…` (repeatable; the points are the Cartesian product), e.g.
    /// `--grid coupling.window=0.0005,0.001,0.002`.
    #[arg(long = "grid", value_name = "KEY=V1,V2,...")]
    pub grid: Vec<String>,
    /// The sweep directory (points/, logs/, sweep.csv, sweep.md, sweep.svg, sweep.png).
    #[arg(long)]
    pub out: PathBuf,
    /// Worker threads of each point's participants (`fsi run --threads`).
    #[arg(long)]
    pub threads: Option<usize>,
    /// A setting common to every point, e.g. `--set run.end_time=16` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Start every point from RUN_DIR's last checkpoint (`fsi run --fork-from RUN_DIR`).
    #[arg(long = "from", value_name = "RUN_DIR")]
    pub from: Option<PathBuf>,
    /// A finished run directory listed as a labelled reference row (e.g. the full run the
    /// points were forked from); not part of the Pareto front (repeatable).
    #[arg(long = "reference", value_name = "RUN_DIR")]
    pub reference: Vec<PathBuf>,
    /// Only (re)write the table and the plot from the point directories already in DIR.
    #[arg(long)]
    pub table_only: bool,
    /// A point (its name under DIR/points/, or a run directory's path) whose probes the others are compared with over
    /// their common times: the deviation columns show what a setting changes in the same
    /// trajectory, free of the period-to-period scatter of the Featflow comparison.
    #[arg(long, value_name = "POINT")]
    pub baseline: Option<String>,
}

/// What values a sweep key takes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ValueKind {
    /// A number > 0.
    Positive,
    /// An integer ≥ 1.
    Count,
    /// One of these words (written as TOML strings).
    Choice(&'static [&'static str]),
    /// `true` or `false`.
    Bool,
}

impl ValueKind {
    /// The allowed values in words.
    pub fn describe(self) -> String {
        match self {
            Self::Positive => "a number > 0".into(),
            Self::Count => "an integer >= 1".into(),
            Self::Choice(words) => format!("one of {}", words.join(", ")),
            Self::Bool => "true or false".into(),
        }
    }
}

/// The keys a grid axis may vary, with their values (any other `--set` key can be fixed for
/// all points with `--set`).
pub const SWEEP_KEYS: &[(&str, ValueKind)] = &[
    ("fluid.dx", ValueKind::Positive),
    ("fluid.cfl", ValueKind::Positive),
    ("coupling.window", ValueKind::Positive),
    ("coupling.rel_tol", ValueKind::Positive),
    ("coupling.abs_tol", ValueKind::Positive),
    ("coupling.omega", ValueKind::Positive),
    ("coupling.max_iterations", ValueKind::Count),
    (
        "coupling.scheme",
        ValueKind::Choice(&["explicit", "constant", "aitken", "iqn-ils"]),
    ),
    (
        "coupling.predictor",
        ValueKind::Choice(&["constant", "linear", "quadratic"]),
    ),
    ("coupling.strict", ValueKind::Bool),
    ("solid.model", ValueKind::Choice(&["fem", "sph"])),
    ("run.end_time", ValueKind::Positive),
];

/// Errors of the grid specification; each names the axis and what is allowed.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum GridError {
    /// Not `KEY=V1,V2,…`.
    #[error("--grid {spec:?}: expected KEY=V1,V2,... (e.g. coupling.window=0.001,0.002)")]
    Syntax {
        /// The specification.
        spec: String,
    },
    /// A key that is not a sweep key.
    #[error("--grid {key}: not a sweep key; allowed keys: {allowed}")]
    UnknownKey {
        /// The key.
        key: String,
        /// The sweep keys.
        allowed: String,
    },
    /// A value of the wrong kind.
    #[error("--grid {key}: value {value:?} is not allowed; {key} takes {allowed}")]
    BadValue {
        /// The key.
        key: String,
        /// The value.
        value: String,
        /// What it takes.
        allowed: String,
    },
    /// The same key twice, or the same value twice on one axis.
    #[error("--grid {key}: {what}")]
    Duplicate {
        /// The key.
        key: String,
        /// What is repeated.
        what: String,
    },
}

/// One grid axis: a key and its values as TOML literals (`0.001`, `"aitken"`, `true`).
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// The dotted key.
    pub key: String,
    /// Values as written (for the point names).
    pub raw: Vec<String>,
    /// Values as TOML literals (for `--set`).
    pub toml: Vec<String>,
}

/// Parses one `--grid KEY=V1,V2,…`.
pub fn parse_axis(spec: &str) -> Result<Axis, GridError> {
    let syntax = || GridError::Syntax {
        spec: spec.to_owned(),
    };
    let (key, values) = spec.split_once('=').ok_or_else(syntax)?;
    let key = key.trim();
    if key.is_empty() {
        return Err(syntax());
    }
    let Some(&(_, kind)) = SWEEP_KEYS.iter().find(|(k, _)| *k == key) else {
        return Err(GridError::UnknownKey {
            key: key.to_owned(),
            allowed: SWEEP_KEYS
                .iter()
                .map(|(k, _)| *k)
                .collect::<Vec<_>>()
                .join(", "),
        });
    };
    let mut raw = Vec::new();
    let mut toml = Vec::new();
    for v in values.split(',') {
        let v = v.trim().trim_matches('"');
        let bad = || GridError::BadValue {
            key: key.to_owned(),
            value: v.to_owned(),
            allowed: kind.describe(),
        };
        let literal = match kind {
            ValueKind::Positive => match v.parse::<f64>() {
                Ok(x) if x.is_finite() && x > 0.0 => v.to_owned(),
                _ => return Err(bad()),
            },
            ValueKind::Count => match v.parse::<u64>() {
                Ok(n) if n >= 1 => v.to_owned(),
                _ => return Err(bad()),
            },
            ValueKind::Choice(words) => {
                if !words.contains(&v) {
                    return Err(bad());
                }
                format!("\"{v}\"")
            }
            ValueKind::Bool => match v {
                "true" | "false" => v.to_owned(),
                _ => return Err(bad()),
            },
        };
        if raw.iter().any(|r| r == v) {
            return Err(GridError::Duplicate {
                key: key.to_owned(),
                what: format!("value {v} given twice"),
            });
        }
        raw.push(v.to_owned());
        toml.push(literal);
    }
    Ok(Axis {
        key: key.to_owned(),
        raw,
        toml,
    })
}

/// Parses every `--grid` (at least one; no key twice).
pub fn parse_grid(specs: &[String]) -> Result<Vec<Axis>, GridError> {
    let mut axes: Vec<Axis> = Vec::new();
    for s in specs {
        let a = parse_axis(s)?;
        if axes.iter().any(|b| b.key == a.key) {
            return Err(GridError::Duplicate {
                key: a.key,
                what: "key given in two --grid options; list all its values in one".into(),
            });
        }
        axes.push(a);
    }
    Ok(axes)
}

/// One point of the grid: its directory name and its `--set` assignments.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    /// `window-0.001_rel_tol-0.0001` (the keys' last parts, the values as written).
    pub name: String,
    /// `coupling.window=0.001`, … in the axes' order.
    pub set: Vec<String>,
}

/// The Cartesian product of `axes`, the last axis varying fastest.
pub fn points(axes: &[Axis]) -> Vec<Point> {
    let short = |key: &str| {
        let last = key.rsplit('.').next().unwrap_or(key);
        let clash = axes
            .iter()
            .filter(|a| a.key.rsplit('.').next() == Some(last))
            .count()
            > 1;
        if clash {
            key.replace('.', "-")
        } else {
            last.to_owned()
        }
    };
    let mut out = vec![Point {
        name: String::new(),
        set: Vec::new(),
    }];
    for a in axes {
        let mut next = Vec::with_capacity(out.len() * a.raw.len());
        for p in &out {
            for (raw, lit) in a.raw.iter().zip(&a.toml) {
                let clean: String = raw
                    .chars()
                    .map(|c| {
                        if c.is_ascii_alphanumeric() || "+-.".contains(c) {
                            c
                        } else {
                            '_'
                        }
                    })
                    .collect();
                let part = format!("{}-{clean}", short(&a.key));
                let name = if p.name.is_empty() {
                    part
                } else {
                    format!("{}_{part}", p.name)
                };
                let mut set = p.set.clone();
                set.push(format!("{}={lit}", a.key));
                next.push(Point { name, set });
            }
        }
        out = next;
    }
    if axes.is_empty() {
        return Vec::new();
    }
    out
}

/// The Pareto front of points (cost, error): `true` where no other point is at least as good
/// in both and better in one (minimising cost and |error|). Non-finite points are never on it
/// and never dominate.
pub fn pareto_front(points: &[(f64, f64)]) -> Vec<bool> {
    let ok = |p: &(f64, f64)| p.0.is_finite() && p.1.is_finite();
    points
        .iter()
        .map(|p| {
            ok(p)
                && !points.iter().any(|q| {
                    ok(q)
                        && q.0 <= p.0
                        && q.1.abs() <= p.1.abs()
                        && (q.0 < p.0 || q.1.abs() < p.1.abs())
                })
        })
        .collect()
}

/// The error metrics of the study: (column, summary.json path of the relative error, title).
pub const METRICS: &[(&str, &str, &str)] = &[
    (
        "err_uy_amp",
        "reference.point_a.uy.rel_error.amplitude",
        "u_y(A) amplitude",
    ),
    (
        "err_freq",
        "reference.point_a.uy.rel_error.frequency_hz",
        "u_y(A) frequency",
    ),
    (
        "err_drag_mean",
        "reference.drag.rel_error.mean",
        "drag mean",
    ),
];

/// One row of the table: a point or a reference run.
#[derive(Debug, Clone, Default)]
pub struct Row {
    /// Point name (directory), or the reference run's directory name.
    pub name: String,
    /// `fork from t = … s`, `full run`, `from t = 0`.
    pub kind: String,
    /// coupling.scheme, window \[s\], rel_tol, omega, predictor, fluid.dx \[m\], solid.model.
    pub scheme: String,
    /// coupling.window \[s\].
    pub window: f64,
    /// coupling.rel_tol.
    pub rel_tol: f64,
    /// coupling.omega.
    pub omega: f64,
    /// coupling.predictor.
    pub predictor: String,
    /// fluid.dx \[m\].
    pub dx: f64,
    /// solid.model.
    pub solid: String,
    /// summary.json status (`ok`, `failed`, `interrupted`, `not run`).
    pub status: String,
    /// The error of a failed run (summary.json `error`, or the last line of the point's log).
    pub diagnosis: String,
    /// Simulated interval [t0, t1] of this run \[s\].
    pub t0: f64,
    /// End of the simulated interval \[s\].
    pub t1: f64,
    /// Wall time of the run (this run only, not a fork's parent) \[s\].
    pub wall_s: f64,
    /// CPU time (user + system of the run and its participants) \[s\], NaN if not measured.
    pub cpu_s: f64,
    /// Fluid, solid handler times and the rest of the window loop (transport) \[s\].
    pub fluid_s: f64,
    /// See [`Row::fluid_s`].
    pub solid_s: f64,
    /// See [`Row::fluid_s`].
    pub transport_s: f64,
    /// Coupling windows and mean / max sub-iterations per window.
    pub windows: u64,
    /// Mean sub-iterations per window.
    pub it_mean: f64,
    /// Most sub-iterations in a window.
    pub it_max: u64,
    /// Windows accepted at the cap unconverged.
    pub unconverged: u64,
    /// Explicit scheme: the median staggering residual ‖x̃ − x‖₂/‖x̃‖₂ of the last 50 windows
    /// (`coupling.staggering_residual`); NaN for the implicit schemes.
    pub staggering: f64,
    /// Fluid time steps of this run (0 where the summary has none, e.g. a failed run).
    pub fluid_steps: u64,
    /// Relative errors against Featflow (see [`METRICS`]); NaN if not measured.
    pub errors: [f64; 3],
    /// Measured u_y(A) amplitude \[m\], frequency \[Hz\], drag mean [N/m].
    pub measured: [f64; 3],
    /// On the Pareto front of each metric.
    pub pareto: [bool; 3],
    /// A reference row (not on the front).
    pub reference: bool,
    /// Against the baseline point (see [`deviation`]): max |Δu_y(A)| over the common probe
    /// times / the baseline's u_y(A) amplitude, and RMS Δdrag / the baseline's mean drag;
    /// NaN without a baseline.
    pub dev: [f64; 2],
}

impl Row {
    /// Simulated seconds of this run.
    pub fn sim_s(&self) -> f64 {
        self.t1 - self.t0
    }
    /// Wall seconds per simulated second.
    pub fn wall_per_sim(&self) -> f64 {
        self.wall_s / self.sim_s()
    }
    /// CPU seconds per simulated second: the cost axis of the Pareto front (on a shared
    /// machine the wall time depends on the other jobs' load, the CPU time much less).
    pub fn cpu_per_sim(&self) -> f64 {
        self.cpu_s / self.sim_s()
    }
    /// Fluid cost of one fluid solve of a window (one sub-iteration) \[s\]:
    /// c_f = T_fluid / (N_windows · k̄).
    pub fn fluid_per_solve(&self) -> f64 {
        self.fluid_s / (self.windows as f64 * self.it_mean)
    }
    /// Coupling cost per simulated second [s/s]: k̄ · c_f · N_windows / T_sim, the fluid time
    /// the sub-iterations cost; the part above one solve per window,
    /// (k̄ − 1) · c_f · N_windows / T_sim, is what the implicit coupling adds to an explicit one.
    pub fn coupling_cost(&self) -> f64 {
        self.it_mean * self.fluid_per_solve() * self.windows as f64 / self.sim_s()
    }
    /// See [`Row::coupling_cost`].
    pub fn subiteration_cost(&self) -> f64 {
        (self.it_mean - 1.0).max(0.0) * self.fluid_per_solve() * self.windows as f64 / self.sim_s()
    }
}

/// Deviation of `point` from `base` in probe column `column` over their common times
/// (|t − t_b| < 1e-7 s): `max |q − q_b| / A_b` with `A_b = (max q_b − min q_b) / 2` when
/// `rms` is false, `sqrt(mean (q − q_b)²) / |mean q_b|` when it is true; NaN without common
/// times.
pub fn deviation(
    point: &fsi_reference::Probes,
    base: &fsi_reference::Probes,
    column: &str,
    rms: bool,
) -> f64 {
    fn col<'a>(p: &'a fsi_reference::Probes, column: &str) -> Option<&'a Vec<Option<f64>>> {
        p.columns
            .iter()
            .position(|c| c == column)
            .and_then(|i| i.checked_sub(1))
            .and_then(|i| p.values.get(i))
    }
    let (Some(q), Some(qb)) = (col(point, column), col(base, column)) else {
        return f64::NAN;
    };
    let mut pairs = Vec::new();
    let mut j = 0;
    for (i, &t) in point.t.iter().enumerate() {
        while j < base.t.len() && base.t[j] < t - 1e-7 {
            j += 1;
        }
        if j < base.t.len()
            && (base.t[j] - t).abs() < 1e-7
            && let (Some(Some(a)), Some(Some(b))) = (q.get(i), qb.get(j))
        {
            pairs.push((*a, *b));
        }
    }
    if pairs.is_empty() {
        return f64::NAN;
    }
    let n = pairs.len() as f64;
    if rms {
        let mean_b = pairs.iter().map(|p| p.1).sum::<f64>() / n;
        (pairs.iter().map(|p| (p.0 - p.1).powi(2)).sum::<f64>() / n).sqrt() / mean_b.abs()
    } else {
        let (lo, hi) = pairs
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |a, p| {
                (a.0.min(p.1), a.1.max(p.1))
            });
        let max = pairs.iter().fold(0.0f64, |a, p| a.max((p.0 - p.1).abs()));
        max / (0.5 * (hi - lo))
    }
}

fn probes_of(dir: &Path) -> Option<fsi_reference::Probes> {
    fsi_reference::Probes::parse(&std::fs::read_to_string(dir.join("probes.csv")).ok()?).ok()
}

fn get<'a>(v: &'a Value, path: &str) -> Option<&'a Value> {
    path.split('.').try_fold(v, |v, k| v.get(k))
}

fn num(v: &Value, path: &str) -> f64 {
    get(v, path).and_then(Value::as_f64).unwrap_or(f64::NAN)
}

fn read_json(path: &Path) -> Option<Value> {
    serde_json::from_str(&std::fs::read_to_string(path).ok()?).ok()
}

/// The row of run directory `dir` (a point, or a reference run with `reference`); `cpu_s` from
/// the sweep's own record, `log` the point's output (for the diagnosis of a run that wrote no
/// summary).
pub fn read_row(dir: &Path, name: &str, reference: bool, cpu_s: f64, log: Option<&Path>) -> Row {
    let mut r = Row {
        name: name.to_owned(),
        reference,
        cpu_s,
        dev: [f64::NAN; 2],
        staggering: f64::NAN,
        ..Default::default()
    };
    if let Ok(case) = fsi_cases::Case::load(&dir.join("case.toml"), &[]) {
        let c = serde_json::to_value(&case).unwrap_or(Value::Null);
        let s = |p: &str| get(&c, p).and_then(Value::as_str).unwrap_or("").to_owned();
        r.scheme = s("coupling.scheme");
        r.predictor = s("coupling.predictor");
        r.solid = s("solid.model");
        r.window = num(&c, "coupling.window");
        r.rel_tol = num(&c, "coupling.rel_tol");
        r.omega = num(&c, "coupling.omega");
        r.dx = num(&c, "fluid.dx");
    }
    let fork = read_json(&dir.join(crate::fork::FORK_FILE));
    let before_steps = fork
        .as_ref()
        .map_or(0.0, |f| num(f, "start.fluid_steps_before"));
    r.t0 = fork.as_ref().map_or(0.0, |f| num(f, "start.t"));
    r.kind = match (&fork, reference) {
        (Some(_), true) => format!("fork from t = {} s (reference)", r.t0),
        (None, true) => "full run (reference)".into(),
        (Some(_), _) => format!("fork from t = {} s", r.t0),
        (None, _) => "from t = 0".into(),
    };
    let Some(s) = read_json(&dir.join("summary.json")) else {
        r.status = "not run".into();
        r.t1 = f64::NAN;
        r.wall_s = f64::NAN;
        r.errors = [f64::NAN; 3];
        r.measured = [f64::NAN; 3];
        if let Some(text) = log.and_then(|l| std::fs::read_to_string(l).ok()) {
            r.diagnosis = text
                .lines()
                .rev()
                .find(|l| l.starts_with("error"))
                .unwrap_or("")
                .to_owned();
            if !r.diagnosis.is_empty() {
                r.status = "failed".into();
            }
        }
        return r;
    };
    r.status = get(&s, "status")
        .and_then(Value::as_str)
        .unwrap_or("?")
        .to_owned();
    r.diagnosis = get(&s, "error")
        .and_then(Value::as_str)
        .unwrap_or("")
        .to_owned();
    r.t1 = num(&s, "sim_time_s");
    r.wall_s = num(&s, "wall_time_s");
    r.fluid_s = num(&s, "timing.fluid_busy_s");
    r.solid_s = num(&s, "timing.solid_busy_s");
    r.transport_s = num(&s, "timing.transport_s");
    r.windows = num(&s, "coupling.windows").max(0.0) as u64;
    r.it_mean = num(&s, "coupling.iterations_mean");
    r.it_max = num(&s, "coupling.iterations_max").max(0.0) as u64;
    r.unconverged = num(&s, "coupling.unconverged_windows").max(0.0) as u64;
    r.staggering = num(&s, "coupling.staggering_residual");
    r.fluid_steps = (num(&s, "fluid.steps") - before_steps).max(0.0) as u64;
    for (k, (_, path, _)) in METRICS.iter().enumerate() {
        r.errors[k] = num(&s, path);
    }
    r.measured = [
        num(&s, "point_a.uy.amplitude"),
        num(&s, "point_a.uy.frequency_hz"),
        num(&s, "drag.mean"),
    ];
    r
}

/// Sets the Pareto flags of the non-reference `ok` rows (cost: CPU s per simulated s).
pub fn mark_pareto(rows: &mut [Row]) {
    for k in 0..METRICS.len() {
        let pts: Vec<(f64, f64)> = rows
            .iter()
            .map(|r| {
                if r.reference || r.status != "ok" {
                    (f64::NAN, f64::NAN)
                } else {
                    (r.cpu_per_sim(), r.errors[k])
                }
            })
            .collect();
        for (r, on) in rows.iter_mut().zip(pareto_front(&pts)) {
            r.pareto[k] = on;
        }
    }
}

fn f(x: f64, digits: usize) -> String {
    if x.is_finite() {
        format!("{x:.digits$}")
    } else {
        String::new()
    }
}

fn g(x: f64) -> String {
    if x.is_finite() {
        format!("{x}")
    } else {
        String::new()
    }
}

fn pct(x: f64) -> String {
    if x.is_finite() {
        format!("{:+.2}", 100.0 * x)
    } else {
        String::new()
    }
}

const CSV_HEADER: &str = "name,kind,scheme,window_s,rel_tol,omega,predictor,dx_m,solid,status,\
t0_s,t1_s,wall_s,cpu_s,wall_per_sim_s,cpu_per_sim_s,fluid_s,solid_s,transport_s,windows,it_mean,it_max,\
unconverged,fluid_steps,fluid_s_per_solve,coupling_cost_s_per_sim_s,subiteration_cost_s_per_sim_s,\
uy_amp_m,freq_hz,drag_mean,err_uy_amp,err_freq,err_drag_mean,dev_uy_max,dev_drag_rms,pareto_uy_amp,pareto_freq,\
pareto_drag_mean,staggering_residual,diagnosis";

/// sweep.csv (relative errors as fractions, times in seconds).
pub fn csv(rows: &[Row]) -> String {
    let mut o = String::from(CSV_HEADER);
    o.push('\n');
    for r in rows {
        let quote = |s: &str| format!("\"{}\"", s.replace('"', "'").replace('\n', " "));
        let cells = [
            r.name.clone(),
            quote(&r.kind),
            r.scheme.clone(),
            g(r.window),
            g(r.rel_tol),
            g(r.omega),
            r.predictor.clone(),
            g(r.dx),
            r.solid.clone(),
            r.status.clone(),
            g(r.t0),
            g(r.t1),
            f(r.wall_s, 1),
            f(r.cpu_s, 1),
            f(r.wall_per_sim(), 1),
            f(r.cpu_per_sim(), 1),
            f(r.fluid_s, 1),
            f(r.solid_s, 1),
            f(r.transport_s, 1),
            r.windows.to_string(),
            f(r.it_mean, 3),
            r.it_max.to_string(),
            r.unconverged.to_string(),
            r.fluid_steps.to_string(),
            f(r.fluid_per_solve(), 5),
            f(r.coupling_cost(), 1),
            f(r.subiteration_cost(), 1),
            g(r.measured[0]),
            g(r.measured[1]),
            g(r.measured[2]),
            g(r.errors[0]),
            g(r.errors[1]),
            g(r.errors[2]),
            g(r.dev[0]),
            g(r.dev[1]),
            r.pareto[0].to_string(),
            r.pareto[1].to_string(),
            r.pareto[2].to_string(),
            g(r.staggering),
            quote(&r.diagnosis),
        ];
        o.push_str(&cells.join(","));
        o.push('\n');
    }
    o
}

/// sweep.md: the table, errors in per cent.
pub fn markdown(rows: &[Row]) -> String {
    let mut o = String::from(
        "| point | kind | scheme | window [ms] | rel_tol | status | wall [s] | CPU [s] | \
         wall/sim s | CPU/sim s | fluid / solid / transport [s] | it/window mean (max) | fluid steps | \
         coupling cost [s/sim s] (sub-it. part) | u_y amp. err [%] | freq. err [%] | \
         drag mean err [%] | Δu_y vs baseline [% ampl.] | Δdrag vs baseline [% mean, RMS] | Pareto |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        let pareto: Vec<&str> = ["A", "f", "D"]
            .iter()
            .zip(r.pareto)
            .filter(|(_, on)| *on)
            .map(|(s, _)| *s)
            .collect();
        let status = if r.diagnosis.is_empty() {
            r.status.clone()
        } else {
            // Long enough for a blow-up's quantity and position (they come last); the
            // whole text is in sweep.csv.
            let d: String = r.diagnosis.chars().take(320).collect();
            format!("{}: {}", r.status, d.replace('|', "/"))
        };
        o.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} / {} / {} | {} ({}) | {} | {} ({}) | {} | {} | {} | {} | {} | {} |\n",
            r.name,
            r.kind,
            if r.scheme == "constant" {
                format!("constant ω = {}", r.omega)
            } else {
                r.scheme.clone()
            },
            g(r.window * 1e3),
            g(r.rel_tol),
            status,
            f(r.wall_s, 0),
            f(r.cpu_s, 0),
            f(r.wall_per_sim(), 0),
            f(r.cpu_per_sim(), 0),
            f(r.fluid_s, 0),
            f(r.solid_s, 0),
            f(r.transport_s, 0),
            f(r.it_mean, 2),
            if r.staggering.is_finite() {
                format!("{}; staggering residual {:.1e}", r.it_max, r.staggering)
            } else {
                r.it_max.to_string()
            },
            if r.fluid_steps == 0 && r.status != "ok" {
                String::new()
            } else {
                r.fluid_steps.to_string()
            },
            f(r.coupling_cost(), 0),
            f(r.subiteration_cost(), 0),
            pct(r.errors[0]),
            pct(r.errors[1]),
            pct(r.errors[2]),
            f(100.0 * r.dev[0], 2),
            f(100.0 * r.dev[1], 2),
            pareto.join(" "),
        ));
    }
    o.push_str(
        "\nPareto: on the front of CPU s per simulated s against |error| of u_y(A) amplitude \
         (A), frequency (f), drag mean (D), among the points with status ok (reference rows \
         excluded). Coupling cost: mean sub-iterations per window × fluid time per fluid solve \
         × windows per simulated second; in brackets the part above one solve per window.\n",
    );
    o
}

/// sweep.svg / sweep.png: |error| [%] against wall s per simulated s, one panel per metric.
pub fn plot(rows: &[Row], stem: &Path) -> Result<(), fsi_reference::plot::PlotError> {
    use fsi_reference::plot::{Color, Figure, Line, LineStyle};
    let mut figures = Vec::new();
    for (k, (_, _, title)) in METRICS.iter().enumerate() {
        let pts: Vec<(f64, f64, bool, bool)> = rows
            .iter()
            .filter(|r| r.status == "ok")
            .map(|r| {
                (
                    r.cpu_per_sim(),
                    100.0 * r.errors[k].abs(),
                    r.reference,
                    r.pareto[k],
                )
            })
            .filter(|p| p.0.is_finite() && p.1.is_finite())
            .collect();
        let mut fig = Figure::new(640, 480);
        fig.title = format!("|error| of {title} vs Featflow");
        fig.x_label = "CPU s per simulated s".into();
        fig.y_label = "|rel. error| [%]".into();
        if pts.is_empty() {
            // E.g. forks too short for a full period of u_y(A): say so instead of an empty frame.
            fig.title = format!("{title}: no point has a value (no full period?)");
            figures.push(fig);
            continue;
        }
        let (x0, x1) = pts.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, p| {
            (a.0.min(p.0), a.1.max(p.0))
        });
        let y1 = pts.iter().fold(0.0f64, |a, p| a.max(p.1));
        let (x0, x1) = (0.9 * x0, x1 * 1.1 + 1e-9);
        let y1 = y1 * 1.15 + 1e-9;
        fig.x_range = Some((x0, x1));
        fig.y_range = Some((0.0, y1));
        let (dx, dy) = (0.015 * (x1 - x0), 0.02 * y1);
        let mut front: Vec<(f64, f64)> = pts.iter().filter(|p| p.3).map(|p| (p.0, p.1)).collect();
        front.sort_by(|a, b| a.0.total_cmp(&b.0));
        if !front.is_empty() {
            // The front as a staircase: each point is the best error up to the next one.
            let (mut xs, mut ys) = (Vec::new(), Vec::new());
            for (i, p) in front.iter().enumerate() {
                if i > 0 {
                    xs.push(p.0);
                    ys.push(front[i - 1].1);
                }
                xs.push(p.0);
                ys.push(p.1);
            }
            xs.push(x1);
            ys.push(front[front.len() - 1].1);
            fig.add_line(
                Line::new(xs, ys)
                    .label("Pareto front")
                    .color(Color::RED)
                    .style(LineStyle::Dashed),
            );
        }
        let mut labelled = [false; 2];
        for p in &pts {
            // A point is a cross (a point of the sweep) or a diamond (a reference run).
            let (xs, ys) = if p.2 {
                (
                    vec![p.0 - dx, p.0, p.0 + dx, p.0, p.0 - dx],
                    vec![p.1, p.1 + dy, p.1, p.1 - dy, p.1],
                )
            } else {
                (
                    vec![p.0 - dx, p.0 + dx, f64::NAN, p.0, p.0],
                    vec![p.1, p.1, f64::NAN, p.1 - dy, p.1 + dy],
                )
            };
            let which = usize::from(p.2);
            let mut line = Line::new(xs, ys)
                .color(if p.2 { Color::BLACK } else { Color::BLUE })
                .width(2.0);
            if !labelled[which] {
                labelled[which] = true;
                line = line.label(if p.2 {
                    "full run (reference)"
                } else {
                    "sweep point"
                });
            }
            fig.add_line(line);
        }
        figures.push(fig);
    }
    fsi_reference::plot::save_row(&figures, stem).map(|_| ())
}

/// The sweep's record of a point's CPU time (`DIR/meta/<name>.json`).
#[derive(Debug, Default, serde::Serialize, serde::Deserialize)]
struct Meta {
    /// User + system CPU of the point's `fsi run` processes, over all segments [s].
    cpu_s: f64,
    /// Segments run (1 + resumes).
    segments: u32,
    /// The command line of the first segment.
    command: Vec<String>,
}

/// CPU time (user + system) of this process's waited-for children so far [s], from
/// /proc/self/stat (`cutime`, `cstime`, in USER_HZ = 100 ticks per second on Linux); NaN where
/// it cannot be read.
fn children_cpu_s() -> f64 {
    let Ok(stat) = std::fs::read_to_string("/proc/self/stat") else {
        return f64::NAN;
    };
    // Fields after the command name in parentheses; cutime and cstime are fields 16 and 17.
    let Some(rest) = stat.rsplit_once(')').map(|(_, r)| r) else {
        return f64::NAN;
    };
    let fields: Vec<&str> = rest.split_whitespace().collect();
    let tick = |i: usize| fields.get(i).and_then(|v| v.parse::<f64>().ok());
    match (tick(13), tick(14)) {
        (Some(u), Some(s)) => (u + s) / 100.0,
        _ => f64::NAN,
    }
}

/// Runs the sweep (`fsi sweep`).
pub fn run(args: &SweepArgs) -> Result<()> {
    let axes = parse_grid(&args.grid)?;
    if axes.is_empty() && !args.table_only {
        bail!("fsi sweep: give at least one --grid KEY=V1,V2,... (or --table-only)");
    }
    let pts = points(&axes);
    // Validate every point's case before running any.
    for p in &pts {
        let mut set = args.set.clone();
        set.extend(p.set.iter().cloned());
        let case = fsi_cases::Case::load(&args.case, &set)
            .with_context(|| format!("sweep point {}", p.name))?;
        if let Some(from) = &args.from {
            crate::fork::check(from, &case).with_context(|| format!("sweep point {}", p.name))?;
        }
    }
    let points_dir = args.out.join("points");
    let logs = args.out.join("logs");
    let meta_dir = args.out.join("meta");
    for d in [&points_dir, &logs, &meta_dir] {
        std::fs::create_dir_all(d).with_context(|| format!("cannot create {}", d.display()))?;
    }
    let stop = crate::signals::stop_flag().context("cannot install the signal handlers")?;
    let exe = std::env::current_exe().context("cannot find the fsi executable")?;
    if !args.table_only {
        for (i, p) in pts.iter().enumerate() {
            if stop.load(std::sync::atomic::Ordering::SeqCst) {
                break;
            }
            let dir = points_dir.join(&p.name);
            let status = read_json(&dir.join("summary.json"))
                .and_then(|s| s.get("status").and_then(Value::as_str).map(str::to_owned));
            let resumable = dir
                .join(crate::checkpoint::CHECKPOINT_DIR)
                .join(crate::checkpoint::COUPLER_FILE)
                .is_file();
            let mut cmd: Vec<String> = vec!["run".into()];
            match status.as_deref() {
                Some("ok") | Some("failed") => {
                    eprintln!(
                        "fsi sweep: [{}/{}] {}: done ({}), not rerun",
                        i + 1,
                        pts.len(),
                        p.name,
                        status.as_deref().unwrap_or("")
                    );
                    continue;
                }
                _ if resumable && dir.join("case.toml").is_file() => {
                    cmd.extend(["--resume".into(), dir.display().to_string()]);
                }
                _ => {
                    if dir.exists() {
                        std::fs::remove_dir_all(&dir).with_context(|| {
                            format!("cannot remove the unfinished point {}", dir.display())
                        })?;
                    }
                    if let Some(from) = &args.from {
                        cmd.extend(["--fork-from".into(), from.display().to_string()]);
                    }
                    cmd.push(args.case.display().to_string());
                    cmd.extend(["--out".into(), dir.display().to_string()]);
                    for s in args.set.iter().chain(&p.set) {
                        cmd.extend(["--set".into(), s.clone()]);
                    }
                }
            }
            if let Some(n) = args.threads {
                cmd.extend(["--threads".into(), n.to_string()]);
            }
            eprintln!(
                "fsi sweep: [{}/{}] {}: fsi {}",
                i + 1,
                pts.len(),
                p.name,
                cmd.join(" ")
            );
            let log_path = logs.join(format!("{}.log", p.name));
            let log = std::fs::OpenOptions::new()
                .create(true)
                .append(true)
                .open(&log_path)
                .with_context(|| format!("cannot open {}", log_path.display()))?;
            let log2 = log
                .try_clone()
                .with_context(|| format!("cannot open {}", log_path.display()))?;
            let cpu_before = children_cpu_s();
            let exit = std::process::Command::new(&exe)
                .args(&cmd)
                .stdin(Stdio::null())
                .stdout(log)
                .stderr(log2)
                .status()
                .with_context(|| format!("cannot start {}", exe.display()))?;
            let cpu = children_cpu_s() - cpu_before;
            let meta_path = meta_dir.join(format!("{}.json", p.name));
            let mut meta: Meta = std::fs::read_to_string(&meta_path)
                .ok()
                .and_then(|t| serde_json::from_str(&t).ok())
                .unwrap_or_default();
            if meta.segments == 0 || cmd.get(1).map(String::as_str) != Some("--resume") {
                meta = Meta {
                    command: cmd.clone(),
                    ..Default::default()
                };
            }
            meta.cpu_s += cpu;
            meta.segments += 1;
            let text = serde_json::to_string_pretty(&meta).unwrap_or_default();
            std::fs::write(&meta_path, text)
                .with_context(|| format!("cannot write {}", meta_path.display()))?;
            eprintln!(
                "fsi sweep: {}: {exit}, {:.0} s CPU (log {})",
                p.name,
                cpu,
                log_path.display()
            );
            if exit.code() == Some(i32::from(crate::signals::INTERRUPTED_EXIT)) {
                eprintln!("fsi sweep: interrupted; run the same command again to continue");
                break;
            }
        }
    }
    let rows = write_table(&args.out, &args.reference, args.baseline.as_deref())?;
    eprintln!(
        "fsi sweep: {} rows in {}",
        rows.len(),
        args.out.join("sweep.md").display()
    );
    Ok(())
}

/// Reads every point under `DIR/points/` (sorted by name) and the reference runs, marks the
/// Pareto fronts and writes sweep.csv, sweep.md, sweep.svg and sweep.png; returns the rows.
pub fn write_table(out: &Path, references: &[PathBuf], baseline: Option<&str>) -> Result<Vec<Row>> {
    let points_dir = out.join("points");
    let mut names: Vec<String> = std::fs::read_dir(&points_dir)
        .with_context(|| format!("cannot read {}", points_dir.display()))?
        .flatten()
        .filter(|e| e.path().is_dir())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let mut rows = Vec::new();
    for r in references {
        let name = r.file_name().map_or_else(
            || r.display().to_string(),
            |n| n.to_string_lossy().into_owned(),
        );
        rows.push(read_row(r, &name, true, f64::NAN, None));
    }
    for n in &names {
        let meta: Option<Meta> =
            std::fs::read_to_string(out.join("meta").join(format!("{n}.json")))
                .ok()
                .and_then(|t| serde_json::from_str(&t).ok());
        let cpu = meta.map_or(f64::NAN, |m| m.cpu_s);
        let log = out.join("logs").join(format!("{n}.log"));
        rows.push(read_row(&points_dir.join(n), n, false, cpu, Some(&log)));
    }
    if let Some(b) = baseline {
        let dir = if b.contains('/') {
            PathBuf::from(b)
        } else {
            points_dir.join(b)
        };
        let base = probes_of(&dir).with_context(|| {
            format!(
                "--baseline {b}: no readable {}",
                dir.join("probes.csv").display()
            )
        })?;
        for r in rows.iter_mut() {
            let dir = if r.reference {
                references.iter().find(|p| p.ends_with(&r.name)).cloned()
            } else {
                Some(points_dir.join(&r.name))
            };
            if let Some(p) = dir.as_deref().and_then(probes_of) {
                r.dev = [
                    deviation(&p, &base, "uy_A", false),
                    deviation(&p, &base, "drag", true),
                ];
            }
        }
    }
    mark_pareto(&mut rows);
    let write = |name: &str, text: String| {
        let p = out.join(name);
        std::fs::write(&p, text).with_context(|| format!("cannot write {}", p.display()))
    };
    write("sweep.csv", csv(&rows))?;
    write("sweep.md", markdown(&rows))?;
    plot(&rows, &out.join("sweep"))
        .with_context(|| format!("cannot plot into {}", out.display()))?;
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_product_names_and_sets() {
        let axes = parse_grid(&[
            "coupling.window=0.0005,0.001".into(),
            "coupling.scheme=aitken,constant".into(),
        ])
        .unwrap();
        let p = points(&axes);
        let names: Vec<&str> = p.iter().map(|p| p.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "window-0.0005_scheme-aitken",
                "window-0.0005_scheme-constant",
                "window-0.001_scheme-aitken",
                "window-0.001_scheme-constant"
            ]
        );
        assert_eq!(
            p[1].set,
            ["coupling.window=0.0005", "coupling.scheme=\"constant\""]
        );
        assert!(points(&[]).is_empty());
    }

    #[test]
    fn point_names_use_the_last_part_of_the_keys() {
        let axes = parse_grid(&["coupling.omega=0.5".into(), "fluid.dx=0.01".into()]).unwrap();
        assert_eq!(points(&axes)[0].name, "omega-0.5_dx-0.01");
        let axes = parse_grid(&["fluid.cfl=0.2".into(), "coupling.rel_tol=1e-3".into()]).unwrap();
        assert_eq!(points(&axes)[0].name, "cfl-0.2_rel_tol-1e-3");
    }

    #[test]
    fn bad_grid_specs_name_the_key_and_the_allowed_values() {
        let e = parse_axis("coupling.scheme=aitken,iqn").unwrap_err();
        let m = e.to_string();
        assert!(
            m.contains("coupling.scheme") && m.contains("\"iqn\""),
            "{m}"
        );
        assert!(m.contains("explicit, constant, aitken"), "{m}");
        let m = parse_axis("coupling.window=0.001,-1")
            .unwrap_err()
            .to_string();
        assert!(
            m.contains("coupling.window") && m.contains("a number > 0"),
            "{m}"
        );
        let m = parse_axis("coupling.windw=0.001").unwrap_err().to_string();
        assert!(
            m.contains("coupling.windw") && m.contains("coupling.window"),
            "{m}"
        );
        let m = parse_axis("coupling.max_iterations=0")
            .unwrap_err()
            .to_string();
        assert!(m.contains("an integer >= 1"), "{m}");
        assert!(matches!(
            parse_axis("coupling.window"),
            Err(GridError::Syntax { .. })
        ));
        assert!(matches!(parse_axis("=1"), Err(GridError::Syntax { .. })));
        let m = parse_axis("coupling.window=0.001,0.001")
            .unwrap_err()
            .to_string();
        assert!(m.contains("given twice"), "{m}");
        let m = parse_grid(&[
            "coupling.window=0.001".into(),
            "coupling.window=0.002".into(),
        ])
        .unwrap_err()
        .to_string();
        assert!(
            m.contains("coupling.window") && m.contains("two --grid"),
            "{m}"
        );
        assert!(matches!(
            parse_axis("coupling.strict=yes"),
            Err(GridError::BadValue { .. })
        ));
        assert_eq!(parse_axis("solid.model=\"sph\"").unwrap().toml, ["\"sph\""]);
    }

    #[test]
    fn pareto_front_keeps_the_non_dominated_points() {
        // (cost, error): b dominates d (cheaper and better); a, b, c trade off; e ties b in
        // cost and is worse; f is not finite.
        let pts = [
            (1.0, 0.10),
            (2.0, 0.05),
            (4.0, -0.01),
            (3.0, 0.06),
            (2.0, 0.07),
            (f64::NAN, 0.0),
        ];
        assert_eq!(pareto_front(&pts), [true, true, true, false, false, false]);
        // Equal points do not dominate each other.
        assert_eq!(pareto_front(&[(1.0, 0.1), (1.0, 0.1)]), [true, true]);
        // The sign of the error does not matter, its size does.
        assert_eq!(pareto_front(&[(1.0, -0.2), (2.0, 0.1)]), [true, true]);
        assert_eq!(pareto_front(&[(1.0, -0.1), (2.0, 0.1)]), [true, false]);
        assert!(pareto_front(&[]).is_empty());
    }

    #[test]
    fn deviation_compares_the_common_probe_times() {
        let base = fsi_reference::Probes::parse(
            "t,ux_A,uy_A,drag,lift\n0.001,0,1,100,0\n0.002,0,-1,100,0\n0.003,0,1,100,0\n",
        )
        .unwrap();
        // Every other time only, u_y off by 0.1 at t = 0.003 s, drag off by ±2.
        let p = fsi_reference::Probes::parse(
            "t,ux_A,uy_A,drag,lift\n0.002,0,-1,102,0\n0.003,0,1.1,98,0\n0.004,0,5,0,0\n",
        )
        .unwrap();
        // max |Δu_y| = 0.1 over the baseline's half range at the common times (1).
        assert!((deviation(&p, &base, "uy_A", false) - 0.1).abs() < 1e-12);
        // RMS Δdrag = 2 over the mean drag 100.
        assert!((deviation(&p, &base, "drag", true) - 0.02).abs() < 1e-12);
        assert!(deviation(&p, &base, "nope", false).is_nan());
    }

    #[test]
    fn an_explicit_row_shows_its_staggering_residual_and_an_implicit_one_none() {
        let explicit = Row {
            name: "scheme-explicit".into(),
            scheme: "explicit".into(),
            status: "ok".into(),
            it_mean: 1.0,
            it_max: 1,
            staggering: 4.2e-5,
            ..Default::default()
        };
        let implicit = Row {
            name: "baseline".into(),
            scheme: "aitken".into(),
            status: "ok".into(),
            staggering: f64::NAN,
            ..Default::default()
        };
        let rows = [explicit, implicit];
        let md = markdown(&rows);
        assert!(
            md.contains("| 1.00 (1; staggering residual 4.2e-5) |"),
            "{md}"
        );
        assert_eq!(md.matches("staggering residual").count(), 1, "{md}");
        let table = csv(&rows);
        let header: Vec<&str> = table.lines().next().unwrap().split(',').collect();
        let col = header
            .iter()
            .position(|h| *h == "staggering_residual")
            .unwrap();
        let cells = |line: usize| {
            table
                .lines()
                .nth(line)
                .unwrap()
                .split(',')
                .nth(col)
                .unwrap()
                .to_owned()
        };
        assert_eq!(cells(1), "0.000042");
        assert_eq!(cells(2), "");
    }

    #[test]
    fn coupling_cost_is_iterations_times_fluid_cost() {
        let r = Row {
            t0: 14.0,
            t1: 16.0,
            wall_s: 400.0,
            fluid_s: 300.0,
            windows: 2000,
            it_mean: 2.5,
            ..Default::default()
        };
        // c_f = 300 / (2000 · 2.5) = 0.06 s per solve; 2.5 · 0.06 · 1000 /s = 150 s per s.
        assert!((r.fluid_per_solve() - 0.06).abs() < 1e-12);
        assert!((r.coupling_cost() - 150.0).abs() < 1e-9);
        assert!((r.subiteration_cost() - 90.0).abs() < 1e-9);
        assert!((r.wall_per_sim() - 200.0).abs() < 1e-12);
    }
}

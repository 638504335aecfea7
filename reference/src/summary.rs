//! `summary.json`: the machine-readable result of a run (DESIGN §9).
//!
//! Keys other tools rely on (never renamed; nested objects whose dotted paths are these names):
//! `case`, `status` (`"ok"` | `"failed"` | `"interrupted"`), `wall_time_s`, `sim_time_s`, `threads`,
//! `point_a.ux`, `point_a.uy`, `drag`, `lift` (each a number for steady cases or
//! `{mean, amplitude, frequency_hz}` for periodic ones, see [`Measured`]), `fluid.particles`,
//! `fluid.dx`, `fluid.steps`, `solid.dofs` or `solid.particles`, `coupling.scheme`,
//! `coupling.windows`, `coupling.iterations_mean`, `coupling.iterations_max`,
//! `coupling.unconverged_windows`, `reference` (per quantity, mirroring the layout above:
//! `reference.point_a.uy`, `reference.drag`, … each with the reference value used and the
//! relative and absolute errors), plus `error` (the message of a failed run) and any extra
//! fields. Parts that do not exist in a run (no fluid in a CSM case) are omitted, never `null`.

use crate::table::{Quantity, RefValue};
use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};

/// Outcome of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RunStatus {
    /// The run finished.
    Ok,
    /// The run failed; `error` says why.
    Failed,
    /// The run was stopped by SIGINT/SIGTERM; `error` says at which time and, for a coupled
    /// run (which writes a restart checkpoint first), how to resume.
    Interrupted,
}

/// A measured (or reference) quantity: a number for steady cases, mean ± amplitude [frequency]
/// for periodic ones. Serialized untagged: `0.0123` or
/// `{"mean": …, "amplitude": …, "frequency_hz": …}`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Measured {
    /// The settled value.
    Steady(f64),
    /// Over the last full period: mean = (max + min)/2, amplitude = (max − min)/2,
    /// frequency = 1/period [Hz].
    Periodic {
        /// (max + min)/2.
        mean: f64,
        /// (max − min)/2.
        amplitude: f64,
        /// 1/period [Hz].
        frequency_hz: f64,
    },
}

impl Measured {
    /// The steady value or the periodic mean.
    pub fn mean(&self) -> f64 {
        match *self {
            Measured::Steady(v) => v,
            Measured::Periodic { mean, .. } => mean,
        }
    }
}

/// Deviation of a measurement from its reference, with the same shape as [`Measured`]: a
/// number (steady, or only the means comparable) or `{mean, amplitude, frequency_hz}`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Deviation {
    /// Deviation of the value (or of the means only).
    Steady(f64),
    /// Deviations of mean, amplitude and frequency.
    Periodic {
        /// Of the mean.
        mean: f64,
        /// Of the amplitude.
        amplitude: f64,
        /// Of the frequency.
        frequency_hz: f64,
    },
}

/// Point A (plate tip) displacements.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct PointA {
    /// u_x [m].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ux: Option<Measured>,
    /// u_y [m].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub uy: Option<Measured>,
}

/// The fluid participant's size and work.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FluidSummary {
    /// Number of fluid particles.
    pub particles: u64,
    /// Particle spacing [m].
    pub dx: f64,
    /// Fluid time steps taken.
    pub steps: u64,
}

/// The solid participant's size: `dofs` for the FEM plate, `particles` for the SPH solid.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct SolidSummary {
    /// Degrees of freedom (FEM).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dofs: Option<u64>,
    /// Number of solid particles (SPH solid).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub particles: Option<u64>,
}

/// The coupling loop's statistics.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CouplingSummary {
    /// Scheme name: `explicit`, `constant`, `aitken`, …
    pub scheme: String,
    /// Coupling windows completed.
    pub windows: u64,
    /// Mean sub-iterations per window.
    pub iterations_mean: f64,
    /// Most sub-iterations in one window.
    pub iterations_max: u64,
    /// Windows that hit the iteration cap without converging.
    pub unconverged_windows: u64,
    /// Explicit scheme: the median staggering residual ‖x̃ − x‖₂/‖x̃‖₂ of the last 50
    /// windows (how far the accepted interface is from the one the fluid's loads belong to;
    /// an implicit window would iterate it below `coupling.rel_tol`). Absent for the implicit
    /// schemes and for runs of fewer windows.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub staggering_residual: Option<f64>,
}

/// The comparison of one quantity with its reference row.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Comparison {
    /// Source tag of the reference row (e.g. `featflow_fsi_tests_table`).
    pub source: String,
    /// Its mesh level (`4+0`).
    pub level: String,
    /// Its time step [s]; absent for steady or unstated.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dt_s: Option<f64>,
    /// The reference value used.
    pub value: Measured,
    /// Relative error (measured − reference)/reference, per component (measured =
    /// reference × (1 + error)).
    pub rel_error: Deviation,
    /// Absolute error measured − reference, per component (useful where the reference mean is
    /// near zero, as for u_y and lift in FSI2/FSI3).
    pub abs_error: Deviation,
}

impl Comparison {
    /// Compares `measured` with the reference row `r`. A periodic measurement against a
    /// periodic reference compares all three components; any other pairing compares the
    /// steady value with the mean only.
    pub fn new(measured: &Measured, r: &RefValue) -> Comparison {
        let value = r.measured();
        let rel = |m: f64, x: f64| (m - x) / x;
        let (rel_error, abs_error) = match (measured, &value) {
            (
                Measured::Periodic {
                    mean,
                    amplitude,
                    frequency_hz,
                },
                Measured::Periodic {
                    mean: rm,
                    amplitude: ra,
                    frequency_hz: rf,
                },
            ) => (
                Deviation::Periodic {
                    mean: rel(*mean, *rm),
                    amplitude: rel(*amplitude, *ra),
                    frequency_hz: rel(*frequency_hz, *rf),
                },
                Deviation::Periodic {
                    mean: mean - rm,
                    amplitude: amplitude - ra,
                    frequency_hz: frequency_hz - rf,
                },
            ),
            (m, r) => (
                Deviation::Steady(rel(m.mean(), r.mean())),
                Deviation::Steady(m.mean() - r.mean()),
            ),
        };
        Comparison {
            source: r.source.clone(),
            level: r.level.clone(),
            dt_s: r.dt.seconds(),
            value,
            rel_error,
            abs_error,
        }
    }
}

/// Reference comparisons, laid out like the measured keys.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ReferenceSection {
    /// `reference.point_a.ux` / `.uy`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub point_a: Option<PointARef>,
    /// `reference.drag`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub drag: Option<Comparison>,
    /// `reference.lift`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lift: Option<Comparison>,
}

/// `reference.point_a`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct PointARef {
    /// Comparison of u_x.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ux: Option<Comparison>,
    /// Comparison of u_y.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub uy: Option<Comparison>,
}

impl ReferenceSection {
    /// Sets the comparison of `q`.
    pub fn set(&mut self, q: Quantity, c: Comparison) {
        match q {
            Quantity::UxA => self.point_a.get_or_insert_default().ux = Some(c),
            Quantity::UyA => self.point_a.get_or_insert_default().uy = Some(c),
            Quantity::Drag => self.drag = Some(c),
            Quantity::Lift => self.lift = Some(c),
        }
    }

    /// The comparison of `q`, if set.
    pub fn get(&self, q: Quantity) -> Option<&Comparison> {
        match q {
            Quantity::UxA => self.point_a.as_ref()?.ux.as_ref(),
            Quantity::UyA => self.point_a.as_ref()?.uy.as_ref(),
            Quantity::Drag => self.drag.as_ref(),
            Quantity::Lift => self.lift.as_ref(),
        }
    }

    /// True when no quantity has a comparison.
    pub fn is_empty(&self) -> bool {
        Quantity::ALL.iter().all(|q| self.get(*q).is_none())
    }
}

/// The content of summary.json (see the module docs for the key contract).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Case name (`fsi2`).
    pub case: String,
    /// `ok` or `failed`.
    pub status: RunStatus,
    /// Why the run failed (only for failed runs).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// Wall-clock time of the run [s].
    pub wall_time_s: f64,
    /// Simulated time reached [s].
    pub sim_time_s: f64,
    /// Worker threads used (per process).
    pub threads: usize,
    /// Point A displacements.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub point_a: Option<PointA>,
    /// Drag [N/m].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub drag: Option<Measured>,
    /// Lift [N/m].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lift: Option<Measured>,
    /// The fluid, if the scene has one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fluid: Option<FluidSummary>,
    /// The solid, if the scene has one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub solid: Option<SolidSummary>,
    /// The coupling, for FSI runs.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coupling: Option<CouplingSummary>,
    /// Reference values used and errors.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference: Option<ReferenceSection>,
    /// Any further fields (kept on read, written back).
    #[serde(flatten)]
    pub extra: Map<String, Value>,
}

impl Summary {
    /// A summary with the required fields; all optional parts absent.
    pub fn new(case: &str, status: RunStatus) -> Self {
        Summary {
            case: case.to_string(),
            status,
            error: None,
            wall_time_s: 0.0,
            sim_time_s: 0.0,
            threads: 0,
            point_a: None,
            drag: None,
            lift: None,
            fluid: None,
            solid: None,
            coupling: None,
            reference: None,
            extra: Map::new(),
        }
    }

    /// A failed run's summary with its error message.
    pub fn failed(case: &str, error: &str) -> Self {
        let mut s = Summary::new(case, RunStatus::Failed);
        s.error = Some(error.to_string());
        s
    }

    /// Sets the measured value of `q`.
    pub fn set_measured(&mut self, q: Quantity, m: Measured) {
        match q {
            Quantity::UxA => self.point_a.get_or_insert_default().ux = Some(m),
            Quantity::UyA => self.point_a.get_or_insert_default().uy = Some(m),
            Quantity::Drag => self.drag = Some(m),
            Quantity::Lift => self.lift = Some(m),
        }
    }

    /// The measured value of `q`, if present.
    pub fn measured(&self, q: Quantity) -> Option<Measured> {
        match q {
            Quantity::UxA => self.point_a?.ux,
            Quantity::UyA => self.point_a?.uy,
            Quantity::Drag => self.drag,
            Quantity::Lift => self.lift,
        }
    }

    /// Pretty JSON text.
    pub fn to_json(&self) -> Result<String, serde_json::Error> {
        serde_json::to_string_pretty(self)
    }

    /// Parses summary.json text.
    pub fn from_json(text: &str) -> Result<Self, serde_json::Error> {
        serde_json::from_str(text)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::table::ReferenceTable;

    fn get<'a>(v: &'a Value, path: &str) -> Option<&'a Value> {
        path.split('.').try_fold(v, |v, k| v.get(k))
    }

    fn full_summary() -> Summary {
        let mut s = Summary::new("fsi2", RunStatus::Ok);
        s.wall_time_s = 12.5;
        s.sim_time_s = 15.0;
        s.threads = 2;
        let uy = Measured::Periodic {
            mean: 1.2e-3,
            amplitude: 0.08,
            frequency_hz: 1.9,
        };
        s.set_measured(Quantity::UyA, uy);
        s.set_measured(
            Quantity::UxA,
            Measured::Periodic {
                mean: -0.0145,
                amplitude: 0.0125,
                frequency_hz: 3.8,
            },
        );
        s.set_measured(Quantity::Drag, Measured::Steady(215.0));
        s.set_measured(
            Quantity::Lift,
            Measured::Periodic {
                mean: 0.5,
                amplitude: 230.0,
                frequency_hz: 1.9,
            },
        );
        s.fluid = Some(FluidSummary {
            particles: 10_000,
            dx: 0.01,
            steps: 300_000,
        });
        s.solid = Some(SolidSummary {
            dofs: Some(1_000),
            particles: None,
        });
        s.coupling = Some(CouplingSummary {
            scheme: "aitken".into(),
            windows: 15_000,
            iterations_mean: 4.2,
            iterations_max: 9,
            unconverged_windows: 0,
            staggering_residual: None,
        });
        let table = ReferenceTable::embedded().unwrap();
        let mut r = ReferenceSection::default();
        r.set(
            Quantity::UyA,
            Comparison::new(&uy, table.finest("fsi2", Quantity::UyA).unwrap()),
        );
        s.reference = Some(r);
        s.extra.insert("fluid_backend".into(), Value::from("sph"));
        s
    }

    #[test]
    fn design_section_9_key_paths_and_forms() {
        let v: Value = serde_json::from_str(&full_summary().to_json().unwrap()).unwrap();
        for key in [
            "case",
            "status",
            "wall_time_s",
            "sim_time_s",
            "threads",
            "point_a.ux",
            "point_a.uy",
            "drag",
            "lift",
            "fluid.particles",
            "fluid.dx",
            "fluid.steps",
            "solid.dofs",
            "coupling.scheme",
            "coupling.windows",
            "coupling.iterations_mean",
            "coupling.iterations_max",
            "coupling.unconverged_windows",
            "reference",
        ] {
            assert!(get(&v, key).is_some(), "missing key {key} in {v:#}");
        }
        assert_eq!(v["status"], "ok");
        assert_eq!(v["case"], "fsi2");
        // Periodic form.
        for key in ["point_a.uy", "point_a.ux", "lift"] {
            let o = get(&v, key).unwrap();
            for k in ["mean", "amplitude", "frequency_hz"] {
                assert!(o[k].is_f64(), "{key}.{k} in {o}");
            }
        }
        // Steady form: a plain number.
        assert!(v["drag"].is_f64());
        // Reference: value used and errors.
        let r = get(&v, "reference.point_a.uy").unwrap();
        assert_eq!(r["value"]["amplitude"], 0.0816);
        assert_eq!(r["level"], "4+0");
        let rel = r["rel_error"]["amplitude"].as_f64().unwrap();
        assert!((rel - (0.08 - 0.0816) / 0.0816).abs() < 1e-12);
        assert!(r["abs_error"]["frequency_hz"].is_f64());
        // Extra field kept at top level; absent parts omitted, not null.
        assert_eq!(v["fluid_backend"], "sph");
        assert!(get(&v, "solid.particles").is_none());
        assert!(v.get("error").is_none());
        assert!(!v.to_string().contains("null"));
    }

    #[test]
    fn failed_and_minimal_summaries_omit_absent_parts() {
        let s = Summary::failed("csm1", "solid-fem exited with status 3 in window 7");
        let v: Value = serde_json::from_str(&s.to_json().unwrap()).unwrap();
        assert_eq!(v["status"], "failed");
        assert_eq!(v["error"], "solid-fem exited with status 3 in window 7");
        for absent in [
            "fluid",
            "solid",
            "coupling",
            "point_a",
            "drag",
            "lift",
            "reference",
        ] {
            assert!(v.get(absent).is_none(), "{absent} should be omitted");
        }
    }

    #[test]
    fn round_trip_keeps_extra_fields() {
        let s = full_summary();
        let back = Summary::from_json(&s.to_json().unwrap()).unwrap();
        assert_eq!(back, s);
        let steady: Measured = serde_json::from_str("-0.0661").unwrap();
        assert_eq!(steady, Measured::Steady(-0.0661));
    }
}

//! Typed access to `turek_hron_reference_values.csv`: case, quantity, source, level, Δt →
//! mean, amplitude, frequency.

use crate::data::{DataError, REFERENCE_VALUES_CSV};
use crate::summary::Measured;
use std::fmt;
use std::str::FromStr;
use std::sync::OnceLock;

/// A benchmark output quantity.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Quantity {
    /// Horizontal displacement u_x of point A (plate tip) [m].
    UxA,
    /// Vertical displacement u_y of point A [m].
    UyA,
    /// Drag on cylinder + plate per unit depth [N/m].
    Drag,
    /// Lift on cylinder + plate per unit depth [N/m].
    Lift,
}

impl Quantity {
    /// All four, in the benchmark's order.
    pub const ALL: [Quantity; 4] = [Quantity::UxA, Quantity::UyA, Quantity::Drag, Quantity::Lift];

    /// Column name in probes.csv and in the reference table: `ux_A`, `uy_A`, `drag`, `lift`.
    pub fn column(self) -> &'static str {
        match self {
            Quantity::UxA => "ux_A",
            Quantity::UyA => "uy_A",
            Quantity::Drag => "drag",
            Quantity::Lift => "lift",
        }
    }

    /// Dotted key path in summary.json: `point_a.ux`, `point_a.uy`, `drag`, `lift`.
    pub fn summary_path(self) -> &'static str {
        match self {
            Quantity::UxA => "point_a.ux",
            Quantity::UyA => "point_a.uy",
            Quantity::Drag => "drag",
            Quantity::Lift => "lift",
        }
    }

    /// Label for tables and plots: `u_x(A)`, `u_y(A)`, `drag`, `lift`.
    pub fn label(self) -> &'static str {
        match self {
            Quantity::UxA => "u_x(A)",
            Quantity::UyA => "u_y(A)",
            Quantity::Drag => "drag",
            Quantity::Lift => "lift",
        }
    }

    /// SI unit: `m` for displacements, `N/m` for forces.
    pub fn unit(self) -> &'static str {
        match self {
            Quantity::UxA | Quantity::UyA => "m",
            Quantity::Drag | Quantity::Lift => "N/m",
        }
    }

    /// True for the displacements of point A.
    pub fn is_displacement(self) -> bool {
        matches!(self, Quantity::UxA | Quantity::UyA)
    }
}

impl fmt::Display for Quantity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.column())
    }
}

impl FromStr for Quantity {
    type Err = String;
    /// Accepts `UxA`, `ux_A`, `ux`, `point_a.ux` (and the same for uy), `drag`, `lift`,
    /// case-insensitively.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let k: String = s
            .chars()
            .filter(|c| c.is_ascii_alphanumeric())
            .collect::<String>()
            .to_ascii_lowercase();
        match k.as_str() {
            "uxa" | "ux" | "pointaux" => Ok(Quantity::UxA),
            "uya" | "uy" | "pointauy" => Ok(Quantity::UyA),
            "drag" => Ok(Quantity::Drag),
            "lift" => Ok(Quantity::Lift),
            _ => Err(format!(
                "unknown quantity {s:?} (expected ux_A, uy_A, drag or lift)"
            )),
        }
    }
}

/// The time step column of a row.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RefTimeStep {
    /// A steady case (`steady` in the file).
    Steady,
    /// A transient run with this time step [s].
    Step(f64),
    /// The source does not state the time step (empty in the file).
    Unstated,
}

impl RefTimeStep {
    /// The step in seconds, if any.
    pub fn seconds(self) -> Option<f64> {
        match self {
            RefTimeStep::Step(s) => Some(s),
            _ => None,
        }
    }
}

/// One row of the reference table.
#[derive(Debug, Clone, PartialEq)]
pub struct RefValue {
    /// Case as in the file, upper case (`FSI2`, `CSM1`, …).
    pub case: String,
    /// Source tag, e.g. `featflow_fsi_tests_table`, `turek_hron_2006_summary`.
    pub source: String,
    /// Mesh level as printed by the source, e.g. `4+0`, `5+1`, `4 (2006)`.
    pub level: String,
    /// Time step of the run.
    pub dt: RefTimeStep,
    /// The quantity.
    pub quantity: Quantity,
    /// Mean (max + min)/2 over the last period, or the steady value [unit].
    pub mean: f64,
    /// Amplitude (max − min)/2 [unit]; `None` for steady values.
    pub amplitude: Option<f64>,
    /// Frequency [Hz]; `None` for steady values.
    pub frequency_hz: Option<f64>,
    /// Unit of mean and amplitude: `m` or `N/m`.
    pub unit: String,
    /// Free note of the source row.
    pub note: String,
}

impl RefValue {
    /// True for rows of the Featflow benchmark tables.
    pub fn is_featflow(&self) -> bool {
        self.source.starts_with("featflow")
    }

    /// The row as a summary.json value: a number for steady rows, `{mean, amplitude,
    /// frequency_hz}` for periodic rows.
    pub fn measured(&self) -> Measured {
        match (self.amplitude, self.frequency_hz) {
            (Some(amplitude), Some(frequency_hz)) => Measured::Periodic {
                mean: self.mean,
                amplitude,
                frequency_hz,
            },
            _ => Measured::Steady(self.mean),
        }
    }

    /// Numeric sort key of the level: `4+0` → (4, 0), `5+1` → (5, 1), `4 (2006)` → (4, 0).
    pub fn level_key(&self) -> (u32, u32) {
        let mut parts = self.level.split(|c: char| !c.is_ascii_digit());
        let a = parts.next().and_then(|p| p.parse().ok()).unwrap_or(0);
        let b = if self.level.contains('+') {
            parts.next().and_then(|p| p.parse().ok()).unwrap_or(0)
        } else {
            0
        };
        (a, b)
    }
}

/// A selection of rows; `None` fields match anything.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RefQuery<'a> {
    /// Case name, case-insensitive (`fsi2`).
    pub case: Option<&'a str>,
    /// Quantity.
    pub quantity: Option<Quantity>,
    /// Exact source tag.
    pub source: Option<&'a str>,
    /// Exact level string (`4+0`).
    pub level: Option<&'a str>,
    /// Time step [s], matched to a relative 1e-9.
    pub dt_s: Option<f64>,
}

/// The parsed reference table.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ReferenceTable {
    rows: Vec<RefValue>,
}

const TABLE_FILE: &str = "turek_hron_reference_values.csv";

impl ReferenceTable {
    /// The embedded table (parsed once).
    pub fn embedded() -> Result<&'static ReferenceTable, DataError> {
        static TABLE: OnceLock<Result<ReferenceTable, DataError>> = OnceLock::new();
        TABLE
            .get_or_init(|| ReferenceTable::parse(REFERENCE_VALUES_CSV))
            .as_ref()
            .map_err(Clone::clone)
    }

    /// Parses the CSV format of `turek_hron_reference_values.csv` (comment lines `#`, one header
    /// line, columns `case,source,level,dt_s,quantity,mean,amplitude,frequency_Hz,unit,note`).
    pub fn parse(text: &str) -> Result<Self, DataError> {
        let mut rows = Vec::new();
        let mut header_seen = false;
        for (i, raw) in text.lines().enumerate() {
            let line = raw.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let err = |message: String| DataError::Parse {
                file: TABLE_FILE,
                line: i + 1,
                message,
            };
            let f: Vec<&str> = line.splitn(10, ',').map(str::trim).collect();
            if !header_seen {
                header_seen = true;
                if f.first() != Some(&"case") {
                    return Err(err(format!("expected the header line, got {line:?}")));
                }
                continue;
            }
            if f.len() < 9 {
                return Err(err(format!("expected 10 fields, got {}", f.len())));
            }
            let num = |name: &str, s: &str| -> Result<f64, DataError> {
                s.parse::<f64>()
                    .map_err(|e| err(format!("{name} {s:?}: {e}")))
                    .and_then(|v| {
                        if v.is_finite() {
                            Ok(v)
                        } else {
                            Err(err(format!("{name} {s:?} is not finite")))
                        }
                    })
            };
            let opt = |name: &str, s: &str| -> Result<Option<f64>, DataError> {
                if s.is_empty() {
                    Ok(None)
                } else {
                    num(name, s).map(Some)
                }
            };
            let dt = match f[3] {
                "" => RefTimeStep::Unstated,
                "steady" => RefTimeStep::Steady,
                s => RefTimeStep::Step(num("dt_s", s)?),
            };
            rows.push(RefValue {
                case: f[0].to_string(),
                source: f[1].to_string(),
                level: f[2].to_string(),
                dt,
                quantity: f[4].parse().map_err(err)?,
                mean: num("mean", f[5])?,
                amplitude: opt("amplitude", f[6])?,
                frequency_hz: opt("frequency_Hz", f[7])?,
                unit: f[8].to_string(),
                note: f.get(9).unwrap_or(&"").to_string(),
            });
        }
        Ok(Self { rows })
    }

    /// All rows, in file order.
    pub fn rows(&self) -> &[RefValue] {
        &self.rows
    }

    /// The distinct case names, in file order (`FSI2`, `FSI3`, …).
    pub fn cases(&self) -> Vec<&str> {
        let mut out: Vec<&str> = Vec::new();
        for r in &self.rows {
            if !out.contains(&r.case.as_str()) {
                out.push(&r.case);
            }
        }
        out
    }

    /// True when the table has rows for `case` (case-insensitive).
    pub fn has_case(&self, case: &str) -> bool {
        self.rows.iter().any(|r| r.case.eq_ignore_ascii_case(case))
    }

    /// All rows matching `q`, in file order.
    pub fn select(&self, q: &RefQuery<'_>) -> Vec<&RefValue> {
        self.rows
            .iter()
            .filter(|r| q.case.is_none_or(|c| r.case.eq_ignore_ascii_case(c)))
            .filter(|r| q.quantity.is_none_or(|x| r.quantity == x))
            .filter(|r| q.source.is_none_or(|s| r.source == s))
            .filter(|r| q.level.is_none_or(|l| r.level == l))
            .filter(|r| {
                q.dt_s.is_none_or(|dt| {
                    r.dt.seconds()
                        .is_some_and(|s| (s - dt).abs() <= 1e-9 * dt.abs())
                })
            })
            .collect()
    }

    /// The one row of `case`, `quantity`, `source`, `level` and time step `dt_s` (`None` for
    /// steady or unstated), if exactly one matches.
    pub fn get(
        &self,
        case: &str,
        quantity: Quantity,
        source: &str,
        level: &str,
        dt_s: Option<f64>,
    ) -> Option<&RefValue> {
        let hits: Vec<&RefValue> = self
            .select(&RefQuery {
                case: Some(case),
                quantity: Some(quantity),
                source: Some(source),
                level: Some(level),
                dt_s,
            })
            .into_iter()
            .filter(|r| dt_s.is_some() || r.dt.seconds().is_none())
            .collect();
        match hits.as_slice() {
            [one] => Some(one),
            _ => None,
        }
    }

    /// The Featflow row used for comparison: among the Featflow rows of `case` and `quantity`,
    /// the finest level and, on it, the smallest time step (FSI2: 4+0, Δt 0.0005; FSI3: 4+0,
    /// Δt 0.00025; CSM1/2: 5+1; CFD1/2: 6+0; FSI1: 7+0; CSM3/CFD3: 4+0, Δt 0.005).
    pub fn finest(&self, case: &str, quantity: Quantity) -> Option<&RefValue> {
        self.rows
            .iter()
            .filter(|r| r.is_featflow() && r.quantity == quantity)
            .filter(|r| r.case.eq_ignore_ascii_case(case))
            .min_by(|a, b| {
                let dt = |r: &RefValue| r.dt.seconds().unwrap_or(0.0);
                b.level_key()
                    .cmp(&a.level_key())
                    .then(dt(a).total_cmp(&dt(b)))
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table() -> &'static ReferenceTable {
        ReferenceTable::embedded().unwrap()
    }

    #[test]
    fn parses_all_rows() {
        let t = table();
        // 72 Featflow FSI2/FSI3 rows + 8 2006 summary + 24 2006 FSI3 table + 4 FSI1 + 6 CSM
        // + 6 CFD rows.
        assert_eq!(t.rows().len(), 72 + 8 + 24 + 4 + 6 + 6);
        assert_eq!(
            t.cases(),
            [
                "FSI2", "FSI3", "FSI1", "CSM1", "CSM2", "CSM3", "CFD1", "CFD2", "CFD3"
            ]
        );
    }

    #[test]
    fn finest_rows() {
        let t = table();
        let r = t.finest("fsi3", Quantity::UyA).unwrap();
        assert_eq!(r.amplitude, Some(3.499e-2));
        assert_eq!(r.mean, 1.47e-3);
        assert_eq!(r.frequency_hz, Some(5.46));
        assert_eq!(
            (r.level.as_str(), r.dt),
            ("4+0", RefTimeStep::Step(0.00025))
        );
        let r = t.finest("FSI2", Quantity::Drag).unwrap();
        assert_eq!(
            (r.mean, r.amplitude, r.frequency_hz),
            (215.06, Some(77.65), Some(3.86))
        );
        assert_eq!(r.dt, RefTimeStep::Step(0.0005));
        let r = t.finest("csm1", Quantity::UyA).unwrap();
        assert_eq!(r.mean, -66.1023e-3);
        assert_eq!(r.amplitude, None);
        assert_eq!(r.measured(), Measured::Steady(-66.1023e-3));
        assert_eq!(t.finest("fsi1", Quantity::Lift).unwrap().mean, 0.763746);
        assert_eq!(t.finest("cfd2", Quantity::Drag).unwrap().mean, 136.7);
        assert_eq!(
            t.finest("cfd3", Quantity::Lift).unwrap().measured(),
            Measured::Periodic {
                mean: -11.893,
                amplitude: 437.81,
                frequency_hz: 4.3956
            }
        );
        // CFD cases have no displacement rows; unknown cases have nothing.
        assert!(t.finest("cfd1", Quantity::UxA).is_none());
        assert!(t.finest("channel", Quantity::Drag).is_none());
    }

    #[test]
    fn query_by_source_level_dt() {
        let t = table();
        let r = t
            .get(
                "fsi3",
                Quantity::UyA,
                "featflow_fsi_tests_table",
                "4+0",
                Some(0.0005),
            )
            .unwrap();
        assert_eq!(r.amplitude, Some(0.0349));
        let r = t
            .get(
                "fsi2",
                Quantity::UyA,
                "turek_hron_2006_summary",
                "4 (2006)",
                None,
            )
            .unwrap();
        assert_eq!((r.mean, r.amplitude), (0.00123, Some(0.0806)));
        let all_fsi2_uy = t.select(&RefQuery {
            case: Some("fsi2"),
            quantity: Some(Quantity::UyA),
            ..Default::default()
        });
        assert_eq!(all_fsi2_uy.len(), 10);
        assert_eq!(
            t.select(&RefQuery {
                dt_s: Some(0.02),
                ..Default::default()
            })
            .len(),
            12
        );
    }

    #[test]
    fn bad_rows_are_errors() {
        let e = ReferenceTable::parse("case,a\nFSI2,s,4+0,0.1,uy_A,x,,,m,\n").unwrap_err();
        assert!(matches!(e, DataError::Parse { line: 2, .. }), "{e}");
        let e = ReferenceTable::parse("case,a\nFSI2,s,4+0,0.1,speed,1,,,m,\n").unwrap_err();
        assert!(e.to_string().contains("speed"), "{e}");
        assert!(ReferenceTable::parse("FSI2,s\n").is_err());
    }

    #[test]
    fn quantity_names() {
        for q in Quantity::ALL {
            assert_eq!(q.column().parse::<Quantity>().unwrap(), q);
            assert_eq!(q.summary_path().parse::<Quantity>().unwrap(), q);
        }
        assert_eq!("UyA".parse::<Quantity>().unwrap(), Quantity::UyA);
        assert!("speed".parse::<Quantity>().is_err());
    }
}

//! The reference data files, compiled into the crate with `include_str!` (so the binaries work
//! from any working directory), and the Featflow u_y(A) time series.
//!
//! Provenance of every file: `reference/data/README.md` (also available as [`PROVENANCE`]).

use crate::analysis::TimeSeries;
use thiserror::Error;

/// `turek_hron_reference_values.csv`: the Featflow and Turek & Hron 2006 tables (see
/// [`crate::table::ReferenceTable`]).
pub const REFERENCE_VALUES_CSV: &str = include_str!("../data/turek_hron_reference_values.csv");

/// `featflow_fsi2_L4_dt0p0005_pointA_uy.csv`: Featflow FSI2, level 4+0, Δt = 0.0005 s,
/// u_y(A) [m] every 1 ms for t = 10.000–14.619 s.
pub const FEATFLOW_FSI2_UY_CSV: &str =
    include_str!("../data/featflow_fsi2_L4_dt0p0005_pointA_uy.csv");

/// `featflow_fsi3_L4_dt0p00025_pointA_uy.csv`: Featflow FSI3, level 4+0, Δt = 0.00025 s,
/// u_y(A) [m] every 0.5 ms for t = 5.0000–6.4420 s.
pub const FEATFLOW_FSI3_UY_CSV: &str =
    include_str!("../data/featflow_fsi3_L4_dt0p00025_pointA_uy.csv");

/// The provenance notes of the data folder (`reference/data/README.md`).
pub const PROVENANCE: &str = include_str!("../data/README.md");

/// Errors of the embedded data.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum DataError {
    /// A line of a data file does not parse.
    #[error("{file}:{line}: {message}")]
    Parse {
        /// File name.
        file: &'static str,
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// No Featflow time series exists for this case.
    #[error("no Featflow u_y(A) series for case {0:?} (available: fsi2, fsi3)")]
    NoSeries(String),
}

/// Description of one embedded Featflow series.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeriesInfo {
    /// Case name, lower case (`fsi2`, `fsi3`).
    pub case: &'static str,
    /// Featflow mesh level.
    pub level: &'static str,
    /// Featflow time step of the run [s].
    pub dt_s: f64,
    /// Sample spacing of the stored series [s].
    pub sample_spacing_s: f64,
    /// File name under `reference/data/`.
    pub file: &'static str,
    /// The embedded CSV text (`time_s,uy_m`). Note: the recorded FSI3 run reproduces the
    /// table's Δt = 0.0005 row better than its Δt = 0.00025 row (see the data README).
    pub csv: &'static str,
}

/// The two embedded Featflow u_y(A) series.
pub const FEATFLOW_SERIES: [SeriesInfo; 2] = [
    SeriesInfo {
        case: "fsi2",
        level: "4+0",
        dt_s: 0.0005,
        sample_spacing_s: 0.001,
        file: "featflow_fsi2_L4_dt0p0005_pointA_uy.csv",
        csv: FEATFLOW_FSI2_UY_CSV,
    },
    SeriesInfo {
        case: "fsi3",
        level: "4+0",
        dt_s: 0.00025,
        sample_spacing_s: 0.0005,
        file: "featflow_fsi3_L4_dt0p00025_pointA_uy.csv",
        csv: FEATFLOW_FSI3_UY_CSV,
    },
];

/// The description of the Featflow series for `case` (case-insensitive), if there is one.
pub fn featflow_series_info(case: &str) -> Option<&'static SeriesInfo> {
    FEATFLOW_SERIES
        .iter()
        .find(|s| s.case.eq_ignore_ascii_case(case))
}

/// The Featflow u_y(A) time series [m] of `case` (`fsi2` or `fsi3`, case-insensitive), on the
/// benchmark's time axis (t = 0 at the start of the inflow ramp).
pub fn featflow_series(case: &str) -> Result<TimeSeries, DataError> {
    let info = featflow_series_info(case).ok_or_else(|| DataError::NoSeries(case.to_string()))?;
    parse_two_column_csv(info.csv, info.file)
}

/// Parses a `time,value` CSV with `#` comment lines and one header line.
fn parse_two_column_csv(text: &str, file: &'static str) -> Result<TimeSeries, DataError> {
    let mut ts = TimeSeries::default();
    let mut header_seen = false;
    for (i, raw) in text.lines().enumerate() {
        let line = raw.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        if !header_seen {
            header_seen = true;
            continue;
        }
        let err = |message: String| DataError::Parse {
            file,
            line: i + 1,
            message,
        };
        let mut fields = line.split(',');
        let (Some(a), Some(b), None) = (fields.next(), fields.next(), fields.next()) else {
            return Err(err(format!("expected 2 fields in {line:?}")));
        };
        let t: f64 = a
            .trim()
            .parse()
            .map_err(|e| err(format!("time {a:?}: {e}")))?;
        let y: f64 = b
            .trim()
            .parse()
            .map_err(|e| err(format!("value {b:?}: {e}")))?;
        ts.t.push(t);
        ts.y.push(y);
    }
    ts.validate().map_err(|e| DataError::Parse {
        file,
        line: 0,
        message: e.to_string(),
    })?;
    Ok(ts)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn series_have_the_documented_size_and_range() {
        let s2 = featflow_series("FSI2").unwrap();
        assert_eq!(s2.len(), 4620);
        assert!((s2.t[0] - 10.0).abs() < 1e-12 && (s2.t[4619] - 14.619).abs() < 1e-9);
        let (lo, hi) =
            s2.y.iter()
                .fold((f64::MAX, f64::MIN), |(a, b), &y| (a.min(y), b.max(y)));
        // Data README: global range −80.41 … +82.92 mm.
        assert!((lo * 1e3 + 80.41).abs() < 0.01 && (hi * 1e3 - 82.92).abs() < 0.01);
        let s3 = featflow_series("fsi3").unwrap();
        assert_eq!(s3.len(), 2885);
        assert!((s3.t[2884] - 6.442).abs() < 1e-9);
        assert!(matches!(
            featflow_series("fsi1"),
            Err(DataError::NoSeries(_))
        ));
    }

    #[test]
    fn malformed_csv_is_reported_with_line() {
        let e = parse_two_column_csv("# c\nt,y\n0,1\n1,x\n", "f.csv").unwrap_err();
        assert!(matches!(e, DataError::Parse { line: 4, .. }), "{e}");
    }
}

//! Reference data, signal analysis, run directory, comparison reports and plots for the
//! Turek–Hron FSI benchmark.
//!
//! Modules:
//!
//! * [`data`]: the Featflow files compiled in (`include_str!`): the reference table and the
//!   FSI2/FSI3 u_y(A) time series ([`data::featflow_series`]); provenance in
//!   `reference/data/README.md` ([`data::PROVENANCE`]).
//! * [`table`]: typed access to the reference table ([`table::ReferenceTable`]: case,
//!   quantity, source, level, Δt → [`table::RefValue`]; [`table::ReferenceTable::finest`] for
//!   the Featflow row a run is compared with).
//! * [`analysis`]: [`analysis::TimeSeries`]; mean ± amplitude [frequency] over the last full
//!   period by hysteresis-guarded upward crossings ([`analysis::last_full_period`]); settled
//!   value of steady signals ([`analysis::settled`]).
//! * [`butterworth`]: zero-phase (forward–backward) Butterworth low-pass filter
//!   ([`butterworth::Butterworth`]), used on the noisy SPH force probes before their analysis.
//! * [`force_filter`]: the low-pass of the SPH drag and lift before their analysis (cut-off tied
//!   to the run's u_y(A) frequency), reported in summary.json's `force_filter`.
//! * [`rundir`]: the run directory of DESIGN §9 and its writers ([`rundir::RunDir`],
//!   [`rundir::ProbeWriter`], [`rundir::CouplingLogWriter`], [`rundir::LogWriter`]) and the
//!   probes.csv reader ([`rundir::Probes`]); the one piece of code every participant uses.
//! * [`summary`]: summary.json ([`summary::Summary`], [`summary::Measured`]) with the key
//!   contract of DESIGN §9.
//! * [`report`](mod@report): `fsi report RUN_DIR` ([`report::report`]): measure the probes, compare with
//!   Featflow, update summary.json, write report.md and plots.
//! * [`restart`]: the restart-file container (header with writer, case hash and time, CRC-32,
//!   postcard payload, atomic replacement) that every checkpoint of the project uses.
//! * [`vtk_read`]: a reader for the project's own `.vtp`/`.vtu`/`.pvd` files.
//! * [`pictures`]: vorticity of the fluid and σ11 of the plate at four phases of the last
//!   u_y(A) period, as PNG (`pictures/vorticity_phase{0..3}.png`), from the run's snapshots.
//! * [`plot`]: a small figure model rendered to SVG and PNG (tiny-skia, built-in bitmap font,
//!   no system fonts), with line plots and scalar fields with a colour bar.

#![warn(missing_docs)]
// Units are written in brackets in the docs (`[s]`, `[m]`, `[Hz]`), which rustdoc would
// otherwise read as intra-doc links.
#![allow(rustdoc::broken_intra_doc_links)]

pub mod analysis;
pub mod butterworth;
pub mod data;
pub mod force_filter;
pub mod integrated_autocorrelation;
pub mod pictures;
pub mod plot;
pub mod report;
pub mod restart;
pub mod rundir;
pub mod signals;
pub mod steady;
pub mod summary;
pub mod table;
pub mod vtk_read;

pub use analysis::{
    AnalysisError, PeriodOptions, PeriodStats, SignalKind, SteadyStats, TimeSeries,
    last_full_period, settled,
};
pub use data::{DataError, featflow_series};
pub use report::{
    KindChoice, MeasureOptions, Measurements, ReportError, ReportOptions, ReportOutcome, report,
    report_with,
};
pub use rundir::{
    CouplingLogWriter, CouplingRecord, LineFile, LogWriter, ProbeRow, ProbeWriter, Probes, RunDir,
    RunDirError, RunDirOptions,
};
pub use steady::{SteadyCriterion, SteadyMonitor, SteadyVerdict};
pub use summary::{Measured, RunStatus, Summary};
pub use table::{Quantity, RefValue, ReferenceTable};

#[cfg(test)]
pub(crate) mod test_util {
    use std::path::{Path, PathBuf};
    use std::sync::atomic::{AtomicU32, Ordering};

    /// A unique temporary directory, removed on drop.
    pub struct TempDir(PathBuf);

    impl TempDir {
        pub fn new(tag: &str) -> TempDir {
            static N: AtomicU32 = AtomicU32::new(0);
            let nanos = std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map(|d| d.subsec_nanos())
                .unwrap_or(0);
            let p = std::env::temp_dir().join(format!(
                "fsi-reference-{tag}-{}-{}-{nanos}",
                std::process::id(),
                N.fetch_add(1, Ordering::Relaxed)
            ));
            std::fs::create_dir_all(&p).unwrap();
            TempDir(p)
        }
        pub fn path(&self) -> &Path {
            &self.0
        }
    }

    impl Drop for TempDir {
        fn drop(&mut self) {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }

    /// Checks that `svg` starts with `<svg`, ends with `</svg>` and that its tags balance.
    pub fn assert_well_formed_svg(svg: &str) {
        assert!(svg.starts_with("<svg"), "does not start with <svg");
        assert!(svg.trim_end().ends_with("</svg>"));
        let mut stack: Vec<String> = Vec::new();
        let mut rest = svg;
        while let Some(i) = rest.find('<') {
            let j = rest[i..].find('>').expect("unterminated tag") + i;
            let tag = &rest[i + 1..j];
            assert!(!tag.contains('<'), "'<' inside a tag: {tag}");
            if let Some(name) = tag.strip_prefix('/') {
                let open = stack.pop().expect("closing tag without opening");
                assert_eq!(open, name.trim(), "mismatched tags");
            } else if !tag.ends_with('/') && !tag.starts_with('?') && !tag.starts_with('!') {
                let name = tag.split_whitespace().next().unwrap_or("").to_string();
                stack.push(name);
            }
            rest = &rest[j + 1..];
        }
        assert!(stack.is_empty(), "unclosed tags: {stack:?}");
    }
}

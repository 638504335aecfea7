//! The run directory (DESIGN §9), written by this one piece of code in every participant:
//!
//! ```text
//! RUN_DIR/
//!   case.toml      the case as run        (RunDir::write_case)
//!   summary.json   results                (RunDir::write_summary, atomic)
//!   probes.csv     t, ux_A, uy_A, drag, lift [, extra…]   (ProbeWriter)
//!   coupling.csv   window, t, iterations, residual, omega, converged   (CouplingLogWriter)
//!   report.md, *.svg, *.png               (crate::report)
//!   vtk/           ParaView files         (RunDir::vtk_dir)
//!   log.txt        what the processes said (LogWriter, append)
//! ```
//!
//! Every writer flushes after each record, so a run that dies leaves readable files; whole-file
//! outputs (case.toml, summary.json) are written to a temporary file and renamed into place.

use crate::analysis::TimeSeries;
use crate::summary::Summary;
use std::fs::{self, File, OpenOptions};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};
use thiserror::Error;

/// File name of the case as run.
pub const CASE_FILE: &str = "case.toml";
/// File name of the summary.
pub const SUMMARY_FILE: &str = "summary.json";
/// File name of the probe series.
pub const PROBES_FILE: &str = "probes.csv";
/// File name of the coupling log.
pub const COUPLING_FILE: &str = "coupling.csv";
/// File name of the process log.
pub const LOG_FILE: &str = "log.txt";
/// File name of the comparison report.
pub const REPORT_FILE: &str = "report.md";
/// Name of the ParaView sub-directory.
pub const VTK_DIR: &str = "vtk";
/// The fixed leading columns of probes.csv.
pub const PROBE_COLUMNS: [&str; 5] = ["t", "ux_A", "uy_A", "drag", "lift"];
/// The columns of coupling.csv.
pub const COUPLING_COLUMNS: [&str; 6] = [
    "window",
    "t",
    "iterations",
    "residual",
    "omega",
    "converged",
];

/// Errors of the run directory and its writers.
#[derive(Debug, Error)]
pub enum RunDirError {
    /// The directory exists and holds files; refusing so that nothing written is lost.
    #[error("run directory {0} exists and is not empty; choose another --out or allow reusing it")]
    NotEmpty(PathBuf),
    /// The path exists but is not a directory.
    #[error("{0} exists and is not a directory")]
    NotADirectory(PathBuf),
    /// The directory does not exist (when opening an existing run).
    #[error("run directory {0} does not exist")]
    Missing(PathBuf),
    /// A file operation failed.
    #[error("{action} {path}: {source}")]
    Io {
        /// What was being done.
        action: &'static str,
        /// On which path.
        path: PathBuf,
        /// The OS error.
        #[source]
        source: std::io::Error,
    },
    /// A probe value is NaN or infinite.
    #[error(
        "probes.csv: column {column} is {value} at t = {t}; refusing to write non-finite values"
    )]
    NonFinite {
        /// Column name.
        column: String,
        /// Time of the row.
        t: f64,
        /// The value.
        value: f64,
    },
    /// Probe times must increase strictly.
    #[error("probes.csv: time {t} does not follow the previous row's time {previous}")]
    TimeNotIncreasing {
        /// This row's time.
        t: f64,
        /// The previous row's time.
        previous: f64,
    },
    /// A probe row has the wrong number of extra values.
    #[error("probes.csv: {given} extra values given for {expected} extra columns at t = {t}")]
    ExtraCount {
        /// Values given.
        given: usize,
        /// Extra columns declared.
        expected: usize,
        /// Time of the row.
        t: f64,
    },
    /// An extra column name is empty, duplicated, or contains a comma/newline.
    #[error("probes.csv: invalid extra column name {0:?}")]
    BadColumn(String),
    /// summary.json could not be (de)serialized.
    #[error("summary.json: {0}")]
    Json(#[from] serde_json::Error),
}

fn io_err(action: &'static str, path: &Path) -> impl FnOnce(std::io::Error) -> RunDirError {
    let path = path.to_path_buf();
    move |source| RunDirError::Io {
        action,
        path,
        source,
    }
}

/// Writes `bytes` to `path` atomically: to `path.tmp` in the same directory, synced, then
/// renamed over `path` (a reader sees the old file or the new one, never half of one).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), RunDirError> {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    {
        let mut f = File::create(&tmp).map_err(io_err("creating", &tmp))?;
        f.write_all(bytes).map_err(io_err("writing", &tmp))?;
        f.sync_all().map_err(io_err("syncing", &tmp))?;
    }
    fs::rename(&tmp, path).map_err(io_err("renaming into place", path))
}

/// Opens `path` for appending after cutting it to `len` bytes; an error if it is shorter
/// (the file lost data that a checkpoint relies on).
pub fn truncate_for_append(path: &Path, len: u64) -> Result<File, RunDirError> {
    let file = OpenOptions::new()
        .write(true)
        .open(path)
        .map_err(io_err("opening", path))?;
    let have = file.metadata().map_err(io_err("reading", path))?.len();
    if have < len {
        return Err(RunDirError::Io {
            action: "resuming",
            path: path.to_path_buf(),
            source: std::io::Error::new(
                std::io::ErrorKind::UnexpectedEof,
                format!("{have} bytes, the checkpoint needs {len}"),
            ),
        });
    }
    file.set_len(len).map_err(io_err("truncating", path))?;
    drop(file);
    OpenOptions::new()
        .append(true)
        .open(path)
        .map_err(io_err("opening", path))
}

/// Options of [`RunDir::create_with`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RunDirOptions {
    /// Accept an existing non-empty directory (its files may then be overwritten). Default
    /// false: an existing non-empty directory is an error.
    pub allow_existing: bool,
}

/// A run directory.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RunDir {
    root: PathBuf,
}

impl RunDir {
    /// Creates `path` (and parents) and its `vtk/` sub-directory. Refuses an existing
    /// non-empty directory, so that nothing already written is lost.
    pub fn create(path: impl AsRef<Path>) -> Result<RunDir, RunDirError> {
        Self::create_with(path, RunDirOptions::default())
    }

    /// [`RunDir::create`] with options (`allow_existing` reuses a non-empty directory).
    pub fn create_with(path: impl AsRef<Path>, opts: RunDirOptions) -> Result<RunDir, RunDirError> {
        let root = path.as_ref().to_path_buf();
        if root.exists() {
            if !root.is_dir() {
                return Err(RunDirError::NotADirectory(root));
            }
            let mut entries = fs::read_dir(&root).map_err(io_err("reading", &root))?;
            if entries.next().is_some() && !opts.allow_existing {
                return Err(RunDirError::NotEmpty(root));
            }
        }
        fs::create_dir_all(root.join(VTK_DIR)).map_err(io_err("creating", &root))?;
        Ok(RunDir { root })
    }

    /// Opens an existing run directory (for `fsi report`, or a participant writing into the
    /// directory its coupler created).
    pub fn open(path: impl AsRef<Path>) -> Result<RunDir, RunDirError> {
        let root = path.as_ref().to_path_buf();
        if !root.exists() {
            return Err(RunDirError::Missing(root));
        }
        if !root.is_dir() {
            return Err(RunDirError::NotADirectory(root));
        }
        Ok(RunDir { root })
    }

    /// The directory.
    pub fn path(&self) -> &Path {
        &self.root
    }

    /// Path of a file in the directory.
    pub fn file(&self, name: &str) -> PathBuf {
        self.root.join(name)
    }

    /// The `vtk/` sub-directory.
    pub fn vtk_dir(&self) -> PathBuf {
        self.root.join(VTK_DIR)
    }

    /// Writes case.toml (the case as run, all defaults filled in), atomically.
    pub fn write_case(&self, toml_text: &str) -> Result<(), RunDirError> {
        write_atomic(&self.file(CASE_FILE), toml_text.as_bytes())
    }

    /// Writes summary.json (pretty JSON), atomically.
    pub fn write_summary(&self, summary: &Summary) -> Result<(), RunDirError> {
        let mut text = summary.to_json()?;
        text.push('\n');
        write_atomic(&self.file(SUMMARY_FILE), text.as_bytes())
    }

    /// Reads summary.json, if it exists.
    pub fn read_summary(&self) -> Result<Option<Summary>, RunDirError> {
        let path = self.file(SUMMARY_FILE);
        if !path.exists() {
            return Ok(None);
        }
        let text = fs::read_to_string(&path).map_err(io_err("reading", &path))?;
        Ok(Some(Summary::from_json(&text)?))
    }

    /// Starts probes.csv with the header `t,ux_A,uy_A,drag,lift` followed by `extra_columns`
    /// (truncates an existing file).
    pub fn probe_writer(&self, extra_columns: &[&str]) -> Result<ProbeWriter, RunDirError> {
        ProbeWriter::create(&self.file(PROBES_FILE), extra_columns)
    }

    /// Starts coupling.csv with its header (truncates an existing file).
    pub fn coupling_writer(&self) -> Result<CouplingLogWriter, RunDirError> {
        CouplingLogWriter::create(&self.file(COUPLING_FILE))
    }

    /// Opens log.txt for appending (several processes may append to it).
    pub fn log_writer(&self) -> Result<LogWriter, RunDirError> {
        LogWriter::open(&self.file(LOG_FILE))
    }
}

/// Formats an f64 with full precision (shortest text that parses back to the same value;
/// exponent form for very small or large magnitudes).
fn full(v: f64) -> String {
    format!("{v:?}")
}

/// One row of probes.csv. `None` leaves the cell empty (e.g. drag and lift in a CSM run, which
/// has no fluid); readers treat empty cells as "not measured".
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ProbeRow {
    /// Time [s].
    pub t: f64,
    /// u_x of point A [m].
    pub ux_a: Option<f64>,
    /// u_y of point A [m].
    pub uy_a: Option<f64>,
    /// Drag on cylinder + plate [N/m].
    pub drag: Option<f64>,
    /// Lift on cylinder + plate [N/m].
    pub lift: Option<f64>,
}

/// A line-oriented output file (probes.csv, coupling.csv, …). Each line goes into a buffer
/// that reaches the file after every line by default, so that a file read while the run goes
/// on, or after the process was killed, is complete to its last line. With
/// [`LineFile::set_flush_interval`] the buffer reaches the file at the first line written at
/// least that long (wall time) after the last flush, at [`LineFile::flush`] and when the writer
/// is dropped (also on an error return or a panic): a writer that emits a line every few
/// milliseconds then costs one `write` system call per interval instead of one per line, and a
/// `kill -9` loses at most the lines of the last interval.
#[derive(Debug)]
pub struct LineFile {
    out: BufWriter<File>,
    path: PathBuf,
    flush_interval: Duration,
    last_flush: Instant,
}

impl LineFile {
    /// Wraps `file`, opened at `path` (named in errors); flushes after every line.
    pub fn new(file: File, path: &Path) -> LineFile {
        LineFile {
            out: BufWriter::new(file),
            path: path.to_path_buf(),
            flush_interval: Duration::ZERO,
            last_flush: Instant::now(),
        }
    }

    /// Flush at most every `interval` of wall time (zero: after every line, the default).
    pub fn set_flush_interval(&mut self, interval: Duration) {
        self.flush_interval = interval;
    }

    /// Appends `text` and a newline.
    pub fn line(&mut self, text: &str) -> Result<(), RunDirError> {
        self.out
            .write_all(text.as_bytes())
            .and_then(|_| self.out.write_all(b"\n"))
            .map_err(io_err("writing", &self.path))?;
        if self.last_flush.elapsed() >= self.flush_interval {
            self.flush()?;
        }
        Ok(())
    }

    /// Writes what is buffered to the file.
    pub fn flush(&mut self) -> Result<(), RunDirError> {
        self.last_flush = Instant::now();
        self.out.flush().map_err(io_err("writing", &self.path))
    }
}

/// Writer of probes.csv: one row per output interval, flushed after every row (or at most
/// every interval, [`ProbeWriter::set_flush_interval`]), values with full precision; refuses
/// NaN/∞ (naming the column and time) and non-increasing times.
#[derive(Debug)]
pub struct ProbeWriter {
    out: LineFile,
    columns: Vec<String>,
    last_t: Option<f64>,
}

impl ProbeWriter {
    /// Creates (truncates) `path` and writes the header.
    pub fn create(path: &Path, extra_columns: &[&str]) -> Result<ProbeWriter, RunDirError> {
        let mut columns: Vec<String> = PROBE_COLUMNS.iter().map(|s| s.to_string()).collect();
        for c in extra_columns {
            let bad = c.is_empty()
                || c.contains([',', '\n', '\r', '"'])
                || columns.iter().any(|x| x == c);
            if bad {
                return Err(RunDirError::BadColumn(c.to_string()));
            }
            columns.push(c.to_string());
        }
        let file = File::create(path).map_err(io_err("creating", path))?;
        let mut w = ProbeWriter {
            out: LineFile::new(file, path),
            columns,
            last_t: None,
        };
        let header = w.columns.join(",");
        w.line(&header)?;
        Ok(w)
    }

    /// Continues an existing `path` written by [`ProbeWriter::create`] with the same columns
    /// (restart): cuts it to its first `len` bytes (what was written up to the checkpoint),
    /// then appends; `last_t` is the time of the last row kept, for the increasing-time check.
    pub fn resume(
        path: &Path,
        extra_columns: &[&str],
        len: u64,
        last_t: Option<f64>,
    ) -> Result<ProbeWriter, RunDirError> {
        let mut columns: Vec<String> = PROBE_COLUMNS.iter().map(|s| s.to_string()).collect();
        columns.extend(extra_columns.iter().map(|c| c.to_string()));
        Ok(ProbeWriter {
            out: LineFile::new(truncate_for_append(path, len)?, path),
            columns,
            last_t,
        })
    }

    /// The column names, header order.
    pub fn columns(&self) -> &[String] {
        &self.columns
    }

    /// Time of the last row written (or kept by [`ProbeWriter::resume`]) [s].
    pub fn last_time(&self) -> Option<f64> {
        self.last_t
    }

    fn line(&mut self, text: &str) -> Result<(), RunDirError> {
        self.out.line(text)
    }

    /// Flush at most every `interval` of wall time ([`LineFile::set_flush_interval`]).
    pub fn set_flush_interval(&mut self, interval: Duration) {
        self.out.set_flush_interval(interval);
    }

    /// Writes the buffered rows to the file.
    pub fn flush(&mut self) -> Result<(), RunDirError> {
        self.out.flush()
    }

    /// Appends one row: the four probe values and one value per extra column. Nothing is
    /// written when any value is invalid.
    pub fn write(&mut self, row: &ProbeRow, extra: &[f64]) -> Result<(), RunDirError> {
        let n_extra = self.columns.len() - PROBE_COLUMNS.len();
        if extra.len() != n_extra {
            return Err(RunDirError::ExtraCount {
                given: extra.len(),
                expected: n_extra,
                t: row.t,
            });
        }
        let non_finite = |column: &str, value: f64| RunDirError::NonFinite {
            column: column.to_string(),
            t: row.t,
            value,
        };
        if !row.t.is_finite() {
            return Err(non_finite("t", row.t));
        }
        if let Some(previous) = self.last_t
            && row.t <= previous
        {
            return Err(RunDirError::TimeNotIncreasing { t: row.t, previous });
        }
        let mut text = full(row.t);
        let fixed = [row.ux_a, row.uy_a, row.drag, row.lift];
        for (i, v) in fixed.iter().enumerate() {
            text.push(',');
            if let Some(v) = v {
                if !v.is_finite() {
                    return Err(non_finite(PROBE_COLUMNS[i + 1], *v));
                }
                text.push_str(&full(*v));
            }
        }
        for (i, v) in extra.iter().enumerate() {
            if !v.is_finite() {
                return Err(non_finite(&self.columns[PROBE_COLUMNS.len() + i], *v));
            }
            text.push(',');
            text.push_str(&full(*v));
        }
        self.line(&text)?;
        self.last_t = Some(row.t);
        Ok(())
    }
}

/// One coupling window's record in coupling.csv.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CouplingRecord {
    /// Window index (0-based).
    pub window: u64,
    /// Time at the end of the window [s].
    pub t: f64,
    /// Sub-iterations used.
    pub iterations: u32,
    /// Final residual norm ‖r‖₂ / ‖d̃‖₂ (non-finite values are written as NaN/inf: a diverging
    /// window is worth logging before the run fails).
    pub residual: f64,
    /// Last relaxation factor ω; `None` where none was applied (explicit scheme, quasi-Newton
    /// steps, a window converged at its first iteration), written as an empty cell so that
    /// coupling.csv holds no NaN (issue 7).
    pub omega: Option<f64>,
    /// Whether the window converged (false: it hit the iteration cap).
    pub converged: bool,
}

/// Writer of coupling.csv, flushed after every window (or at most every interval,
/// [`CouplingLogWriter::set_flush_interval`]).
#[derive(Debug)]
pub struct CouplingLogWriter {
    out: LineFile,
}

impl CouplingLogWriter {
    /// Creates (truncates) `path` and writes the header.
    pub fn create(path: &Path) -> Result<CouplingLogWriter, RunDirError> {
        let file = File::create(path).map_err(io_err("creating", path))?;
        let mut w = CouplingLogWriter {
            out: LineFile::new(file, path),
        };
        w.line(&COUPLING_COLUMNS.join(","))?;
        Ok(w)
    }

    /// Continues an existing coupling.csv (restart): cuts it to its first `len` bytes, then
    /// appends.
    pub fn resume(path: &Path, len: u64) -> Result<CouplingLogWriter, RunDirError> {
        Ok(CouplingLogWriter {
            out: LineFile::new(truncate_for_append(path, len)?, path),
        })
    }

    fn line(&mut self, text: &str) -> Result<(), RunDirError> {
        self.out.line(text)
    }

    /// Flush at most every `interval` of wall time ([`LineFile::set_flush_interval`]).
    pub fn set_flush_interval(&mut self, interval: Duration) {
        self.out.set_flush_interval(interval);
    }

    /// Writes the buffered rows to the file.
    pub fn flush(&mut self) -> Result<(), RunDirError> {
        self.out.flush()
    }

    /// Appends one window's record.
    pub fn write(&mut self, r: &CouplingRecord) -> Result<(), RunDirError> {
        let text = format!(
            "{},{},{},{},{},{}",
            r.window,
            full(r.t),
            r.iterations,
            full(r.residual),
            r.omega.map_or(String::new(), full),
            r.converged
        );
        self.line(&text)
    }
}

/// Appender of log.txt. Each line is written with one `write` call on a file opened in append
/// mode, so lines of several processes interleave but do not mix.
#[derive(Debug)]
pub struct LogWriter {
    file: File,
    path: PathBuf,
}

impl LogWriter {
    /// Opens (creates) `path` for appending.
    pub fn open(path: &Path) -> Result<LogWriter, RunDirError> {
        let file = OpenOptions::new()
            .create(true)
            .append(true)
            .open(path)
            .map_err(io_err("opening", path))?;
        Ok(LogWriter {
            file,
            path: path.to_path_buf(),
        })
    }

    /// Appends `text` as one line (a trailing newline is added when missing).
    pub fn line(&mut self, text: &str) -> Result<(), RunDirError> {
        let mut s = text.to_string();
        if !s.ends_with('\n') {
            s.push('\n');
        }
        let path = self.path.clone();
        self.file
            .write_all(s.as_bytes())
            .map_err(io_err("appending to", &path))
    }

    /// Appends each line of `text` prefixed with `[who] ` (e.g. `[solid-fem] Newton converged`).
    pub fn from(&mut self, who: &str, text: &str) -> Result<(), RunDirError> {
        let mut s = String::new();
        for l in text.lines() {
            s.push_str(&format!("[{who}] {l}\n"));
        }
        if s.is_empty() {
            s = format!("[{who}]\n");
        }
        self.line(&s)
    }
}

/// Errors of reading probes.csv.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ProbesError {
    /// The file has no header line.
    #[error("probes.csv is empty (no header line)")]
    Empty,
    /// The header lacks the `t` column first.
    #[error("probes.csv header must start with 't', got {0:?}")]
    BadHeader(String),
    /// A cell does not parse.
    #[error("probes.csv line {line}, column {column}: {message}")]
    Cell {
        /// 1-based line number.
        line: usize,
        /// Column name.
        column: String,
        /// What is wrong.
        message: String,
    },
}

/// The content of probes.csv: columns of optional values (empty cells are `None`).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Probes {
    /// Column names, header order (first is `t`).
    pub columns: Vec<String>,
    /// Times [s].
    pub t: Vec<f64>,
    /// Values per column after `t`, `values[c][row]`.
    pub values: Vec<Vec<Option<f64>>>,
}

impl Probes {
    /// Parses probes.csv text. Rows with fewer cells than the header (a row cut off by a crash)
    /// are accepted only as the last line and then ignored.
    pub fn parse(text: &str) -> Result<Probes, ProbesError> {
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty());
        let (_, header) = lines.next().ok_or(ProbesError::Empty)?;
        let columns: Vec<String> = header.split(',').map(|s| s.trim().to_string()).collect();
        if columns.first().map(String::as_str) != Some("t") {
            return Err(ProbesError::BadHeader(header.to_string()));
        }
        let mut p = Probes {
            values: vec![Vec::new(); columns.len() - 1],
            columns,
            t: Vec::new(),
        };
        let rows: Vec<(usize, &str)> = lines.collect();
        for (k, (i, line)) in rows.iter().enumerate() {
            let cells: Vec<&str> = line.split(',').map(str::trim).collect();
            if cells.len() != p.columns.len() {
                if k + 1 == rows.len() && cells.len() < p.columns.len() {
                    break; // truncated last line of an interrupted run
                }
                return Err(ProbesError::Cell {
                    line: i + 1,
                    column: "*".into(),
                    message: format!("{} cells for {} columns", cells.len(), p.columns.len()),
                });
            }
            let parse = |c: usize| -> Result<Option<f64>, ProbesError> {
                if cells[c].is_empty() {
                    return Ok(None);
                }
                let v: f64 = cells[c].parse().map_err(|e| ProbesError::Cell {
                    line: i + 1,
                    column: p.columns[c].clone(),
                    message: format!("{:?}: {e}", cells[c]),
                })?;
                if !v.is_finite() {
                    return Err(ProbesError::Cell {
                        line: i + 1,
                        column: p.columns[c].clone(),
                        message: format!("non-finite value {v}"),
                    });
                }
                Ok(Some(v))
            };
            let t = parse(0)?.ok_or_else(|| ProbesError::Cell {
                line: i + 1,
                column: "t".into(),
                message: "empty time".into(),
            })?;
            let row: Vec<Option<f64>> =
                (1..p.columns.len()).map(parse).collect::<Result<_, _>>()?;
            p.t.push(t);
            for (c, v) in row.into_iter().enumerate() {
                p.values[c].push(v);
            }
        }
        Ok(p)
    }

    /// The samples of column `name` that have a value, as a time series (`None` when the
    /// column does not exist or is entirely empty).
    pub fn series(&self, name: &str) -> Option<TimeSeries> {
        let c = self.columns.iter().position(|x| x == name)?;
        if c == 0 {
            return None;
        }
        let mut ts = TimeSeries::default();
        for (t, v) in self.t.iter().zip(&self.values[c - 1]) {
            if let Some(v) = v {
                ts.t.push(*t);
                ts.y.push(*v);
            }
        }
        (!ts.is_empty()).then_some(ts)
    }

    /// Last time in the file [s].
    pub fn last_time(&self) -> Option<f64> {
        self.t.last().copied()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::summary::RunStatus;
    use crate::test_util::TempDir;

    #[test]
    fn line_file_flushes_every_line_by_default_and_at_most_every_interval_when_asked() {
        let tmp = TempDir::new("rundir-linefile");
        let read = |p: &Path| fs::read_to_string(p).unwrap();
        let every = tmp.path().join("every.csv");
        let mut w = LineFile::new(File::create(&every).unwrap(), &every);
        w.line("a").unwrap();
        w.line("b").unwrap();
        assert_eq!(read(&every), "a\nb\n", "each line reaches the file at once");
        let batched = tmp.path().join("batched.csv");
        let mut w = LineFile::new(File::create(&batched).unwrap(), &batched);
        w.set_flush_interval(Duration::from_secs(3600));
        w.line("a").unwrap();
        w.line("b").unwrap();
        assert_eq!(read(&batched), "", "buffered within the interval");
        w.flush().unwrap();
        assert_eq!(read(&batched), "a\nb\n");
        w.line("c").unwrap();
        assert_eq!(read(&batched), "a\nb\n");
        drop(w);
        assert_eq!(read(&batched), "a\nb\nc\n", "dropping the writer flushes");
        // An interval that has passed flushes at the next line.
        let mut w = LineFile::new(
            OpenOptions::new().append(true).open(&batched).unwrap(),
            &batched,
        );
        w.set_flush_interval(Duration::from_millis(20));
        std::thread::sleep(Duration::from_millis(30));
        w.line("d").unwrap();
        assert_eq!(read(&batched), "a\nb\nc\nd\n");
    }

    #[test]
    fn create_refuses_non_empty_dir() {
        let tmp = TempDir::new("rundir-refuse");
        let dir = tmp.path().join("run");
        let rd = RunDir::create(&dir).unwrap();
        assert!(rd.vtk_dir().is_dir());
        // Exists with vtk/ inside: not empty any more.
        let e = RunDir::create(&dir).unwrap_err();
        assert!(matches!(e, RunDirError::NotEmpty(_)), "{e}");
        assert!(e.to_string().contains("not empty"));
        RunDir::create_with(
            &dir,
            RunDirOptions {
                allow_existing: true,
            },
        )
        .unwrap();
        // An existing empty directory is fine.
        let empty = tmp.path().join("empty");
        fs::create_dir(&empty).unwrap();
        RunDir::create(&empty).unwrap();
        // A file is not a directory.
        let f = tmp.path().join("file");
        fs::write(&f, "x").unwrap();
        assert!(matches!(
            RunDir::create(&f),
            Err(RunDirError::NotADirectory(_))
        ));
        assert!(matches!(
            RunDir::open(tmp.path().join("nope")),
            Err(RunDirError::Missing(_))
        ));
    }

    #[test]
    fn probes_writer_rejects_nan_and_keeps_precision() {
        let tmp = TempDir::new("rundir-probes");
        let rd = RunDir::create(tmp.path().join("run")).unwrap();
        let mut w = rd.probe_writer(&["p_front"]).unwrap();
        let x = 0.1f64 + 0.2; // 0.30000000000000004: needs 17 digits
        w.write(
            &ProbeRow {
                t: 0.0,
                ux_a: Some(1e-20),
                uy_a: Some(x),
                drag: None,
                lift: None,
            },
            &[101325.5],
        )
        .unwrap();
        let e = w
            .write(
                &ProbeRow {
                    t: 0.5,
                    ux_a: Some(0.0),
                    uy_a: Some(0.0),
                    drag: Some(f64::NAN),
                    lift: Some(1.0),
                },
                &[0.0],
            )
            .unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains("drag") && msg.contains("0.5"), "{msg}");
        let e = w
            .write(
                &ProbeRow {
                    t: 0.6,
                    ..Default::default()
                },
                &[f64::INFINITY],
            )
            .unwrap_err();
        assert!(e.to_string().contains("p_front"), "{e}");
        assert!(matches!(
            w.write(
                &ProbeRow {
                    t: 0.0,
                    ..Default::default()
                },
                &[1.0]
            ),
            Err(RunDirError::TimeNotIncreasing { .. })
        ));
        assert!(matches!(
            w.write(
                &ProbeRow {
                    t: 1.0,
                    ..Default::default()
                },
                &[]
            ),
            Err(RunDirError::ExtraCount { .. })
        ));
        // Flushed after each row: readable without dropping the writer.
        let text = fs::read_to_string(rd.file(PROBES_FILE)).unwrap();
        assert_eq!(
            text,
            "t,ux_A,uy_A,drag,lift,p_front\n0.0,1e-20,0.30000000000000004,,,101325.5\n"
        );
        let p = Probes::parse(&text).unwrap();
        assert_eq!(p.series("uy_A").unwrap().y, vec![x]);
        assert!(p.series("drag").is_none());
        assert_eq!(p.series("p_front").unwrap().y, vec![101325.5]);
        assert!(matches!(
            rd.probe_writer(&["drag"]),
            Err(RunDirError::BadColumn(_))
        ));
    }

    #[test]
    fn probes_parser_errors_and_truncated_last_line() {
        let p = Probes::parse("t,ux_A,uy_A,drag,lift\n0,1,2,3,4\n1,1,2,3,4\n2,1,2").unwrap();
        assert_eq!(p.t, vec![0.0, 1.0]);
        assert!(matches!(Probes::parse(""), Err(ProbesError::Empty)));
        assert!(matches!(
            Probes::parse("x,y\n"),
            Err(ProbesError::BadHeader(_))
        ));
        let e = Probes::parse("t,ux_A\n0,abc\n").unwrap_err();
        assert!(matches!(e, ProbesError::Cell { line: 2, ref column, .. } if column == "ux_A"));
        assert!(Probes::parse("t,ux_A\n0,NaN\n").is_err());
        assert!(Probes::parse("t,ux_A\n0\n1,2\n").is_err());
    }

    #[test]
    fn coupling_log_case_summary_and_log() {
        let tmp = TempDir::new("rundir-files");
        let rd = RunDir::create(tmp.path().join("run")).unwrap();
        let mut c = rd.coupling_writer().unwrap();
        c.write(&CouplingRecord {
            window: 3,
            t: 0.004,
            iterations: 5,
            residual: 2.5e-7,
            omega: Some(0.35),
            converged: true,
        })
        .unwrap();
        c.write(&CouplingRecord {
            window: 4,
            t: 0.005,
            iterations: 1,
            residual: 1.0,
            omega: None,
            converged: true,
        })
        .unwrap();
        let text = fs::read_to_string(rd.file(COUPLING_FILE)).unwrap();
        assert_eq!(
            text,
            "window,t,iterations,residual,omega,converged\n3,0.004,5,2.5e-7,0.35,true\n4,0.005,1,1.0,,true\n"
        );
        rd.write_case("name = \"fsi2\"\n").unwrap();
        assert_eq!(
            fs::read_to_string(rd.file(CASE_FILE)).unwrap(),
            "name = \"fsi2\"\n"
        );
        assert!(!rd.file("case.toml.tmp").exists());
        let s = Summary::new("fsi2", RunStatus::Ok);
        rd.write_summary(&s).unwrap();
        assert_eq!(rd.read_summary().unwrap().unwrap(), s);
        let mut log = rd.log_writer().unwrap();
        log.line("started").unwrap();
        let mut log2 = rd.log_writer().unwrap();
        log2.from("solid-fem", "a\nb").unwrap();
        assert_eq!(
            fs::read_to_string(rd.file(LOG_FILE)).unwrap(),
            "started\n[solid-fem] a\n[solid-fem] b\n"
        );
    }
}

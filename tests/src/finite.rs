//! Non-finite numbers (NaN, ±inf) in the outputs of a run directory.
//!
//! A run must complete or stop with a diagnosis, never leave NaN or inf in what it wrote
//! (issue 7). [`scan_run_dir`] reads every output a run writes (DESIGN.md §9): `summary.json`,
//! the CSV logs (`probes.csv`, `coupling.csv`, `coupling_iterations.csv`, …) and the ParaView
//! files under `vtk/` (`.pvd` collections, `.vtp`/`.vtu` pieces with `ascii` or raw `appended`
//! data arrays), and lists each non-finite value it finds with the file and where in it.
//!
//! What counts as non-finite:
//! * CSV: a cell that parses as an `f64` that is not finite (`NaN`, `inf`, `-inf`, …); empty
//!   cells (a quantity that does not apply) and words (`true`) are not numbers and pass.
//! * JSON: serde_json writes a non-finite `f64` as `null`, so every `null` is reported, as is
//!   a literal `NaN`/`Infinity` token (not JSON, but a hand-written writer could produce it).
//! * VTK: every value of every `Float32`/`Float64` data array, and the `timestep` attributes
//!   of a `.pvd` collection.

use std::fmt;
use std::path::{Path, PathBuf};

/// One non-finite value: the file and a human-readable place in it.
#[derive(Debug, Clone, PartialEq)]
pub struct NonFinite {
    /// The file it was found in.
    pub file: PathBuf,
    /// Where in the file: `line 12, column omega`, `data array pressure, value 3 of 10502`, …
    pub place: String,
    /// The offending text or value (`NaN`, `inf`, `null`).
    pub value: String,
}

impl fmt::Display for NonFinite {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}: {}", self.file.display(), self.place, self.value)
    }
}

/// Why a file could not be scanned.
#[derive(Debug, thiserror::Error)]
pub enum ScanError {
    /// The file or directory cannot be read.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The file or directory.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The file is not what its extension says (bad JSON, a VTK layout this scanner does not
    /// read).
    #[error("{path}: {reason}")]
    Format {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> ScanError + '_ {
    move |source| ScanError::Io {
        path: path.to_path_buf(),
        source,
    }
}

fn format_err(path: &Path, reason: impl Into<String>) -> ScanError {
    ScanError::Format {
        path: path.to_path_buf(),
        reason: reason.into(),
    }
}

/// What [`scan_run_dir`] looked at and found.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ScanReport {
    /// Files scanned.
    pub files: usize,
    /// Numbers checked (CSV cells that are numbers, JSON numbers, VTK floating-point values).
    pub values: u64,
    /// Every non-finite value, in file order.
    pub non_finite: Vec<NonFinite>,
}

impl ScanReport {
    /// True when no non-finite value was found.
    pub fn is_clean(&self) -> bool {
        self.non_finite.is_empty()
    }

    /// A short description: the count and the first few findings.
    pub fn describe(&self, max: usize) -> String {
        let mut s = format!(
            "{} non-finite value(s) in {} file(s) ({} values checked)",
            self.non_finite.len(),
            self.files,
            self.values
        );
        for n in self.non_finite.iter().take(max) {
            s.push_str(&format!("\n  {n}"));
        }
        if self.non_finite.len() > max {
            s.push_str(&format!("\n  … {} more", self.non_finite.len() - max));
        }
        s
    }

    fn merge(&mut self, other: ScanReport) {
        self.files += other.files;
        self.values += other.values;
        self.non_finite.extend(other.non_finite);
    }
}

/// Scans the outputs of a run directory: `*.json` and `*.csv` at its top level and
/// `vtk/*.{pvd,vtp,vtu}`. A directory without outputs gives an empty, clean report.
pub fn scan_run_dir(dir: &Path) -> Result<ScanReport, ScanError> {
    let mut report = ScanReport::default();
    for path in sorted_files(dir)? {
        match extension(&path) {
            "json" => report.merge(scan_json(&path)?),
            "csv" => report.merge(scan_csv(&path)?),
            _ => {}
        }
    }
    let vtk = dir.join("vtk");
    if vtk.is_dir() {
        for path in sorted_files(&vtk)? {
            if matches!(extension(&path), "pvd" | "vtp" | "vtu") {
                report.merge(scan_vtk(&path)?);
            }
        }
    }
    Ok(report)
}

fn extension(path: &Path) -> &str {
    path.extension().and_then(|e| e.to_str()).unwrap_or("")
}

fn sorted_files(dir: &Path) -> Result<Vec<PathBuf>, ScanError> {
    let mut files = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(io(dir))? {
        let entry = entry.map_err(io(dir))?;
        let path = entry.path();
        if path.is_file() {
            files.push(path);
        }
    }
    files.sort();
    Ok(files)
}

/// A CSV file with a header line: every cell that is a number must be finite.
pub fn scan_csv(path: &Path) -> Result<ScanReport, ScanError> {
    let text = std::fs::read_to_string(path).map_err(io(path))?;
    let mut report = ScanReport {
        files: 1,
        ..ScanReport::default()
    };
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
    for (i, line) in lines.enumerate() {
        for (j, cell) in line.split(',').enumerate() {
            let cell = cell.trim();
            if let Ok(v) = cell.parse::<f64>() {
                report.values += 1;
                if !v.is_finite() {
                    report.non_finite.push(NonFinite {
                        file: path.to_path_buf(),
                        place: format!(
                            "line {}, column {}",
                            i + 2,
                            header.get(j).copied().unwrap_or("?")
                        ),
                        value: cell.to_owned(),
                    });
                }
            }
        }
    }
    Ok(report)
}

/// A JSON file: `null` anywhere (serde_json's spelling of a non-finite number) and literal
/// `NaN`/`Infinity` tokens are reported with their JSON path.
pub fn scan_json(path: &Path) -> Result<ScanReport, ScanError> {
    let text = std::fs::read_to_string(path).map_err(io(path))?;
    let mut report = ScanReport {
        files: 1,
        ..ScanReport::default()
    };
    match serde_json::from_str::<serde_json::Value>(&text) {
        Ok(value) => walk_json(path, "$", &value, &mut report),
        Err(e) => {
            // Not valid JSON: a literal NaN/Infinity is the likely cause; report those tokens,
            // anything else is a format error.
            let tokens = ["NaN", "Infinity"];
            let found: Vec<_> = text
                .lines()
                .enumerate()
                .filter(|(_, l)| tokens.iter().any(|t| l.contains(t)))
                .collect();
            if found.is_empty() {
                return Err(format_err(path, format!("not JSON: {e}")));
            }
            for (i, l) in found {
                report.non_finite.push(NonFinite {
                    file: path.to_path_buf(),
                    place: format!("line {}", i + 1),
                    value: l.trim().to_owned(),
                });
            }
        }
    }
    Ok(report)
}

fn walk_json(path: &Path, at: &str, v: &serde_json::Value, report: &mut ScanReport) {
    use serde_json::Value;
    match v {
        Value::Null => report.non_finite.push(NonFinite {
            file: path.to_path_buf(),
            place: at.to_owned(),
            value: "null".to_owned(),
        }),
        Value::Number(n) => {
            report.values += 1;
            if n.as_f64().is_some_and(|x| !x.is_finite()) {
                report.non_finite.push(NonFinite {
                    file: path.to_path_buf(),
                    place: at.to_owned(),
                    value: n.to_string(),
                });
            }
        }
        Value::Array(items) => {
            for (i, item) in items.iter().enumerate() {
                walk_json(path, &format!("{at}[{i}]"), item, report);
            }
        }
        Value::Object(map) => {
            for (k, item) in map {
                walk_json(path, &format!("{at}.{k}"), item, report);
            }
        }
        Value::Bool(_) | Value::String(_) => {}
    }
}

/// The attributes of one XML start tag, `name="value"` pairs.
fn attributes(tag: &str) -> Vec<(&str, &str)> {
    let mut out = Vec::new();
    let mut rest = tag;
    while let Some(eq) = rest.find("=\"") {
        let name = rest[..eq]
            .rsplit(|c: char| c.is_whitespace())
            .next()
            .unwrap_or("");
        let after = &rest[eq + 2..];
        let Some(end) = after.find('"') else { break };
        out.push((name, &after[..end]));
        rest = &after[end + 1..];
    }
    out
}

fn attribute<'a>(attrs: &[(&'a str, &'a str)], name: &str) -> Option<&'a str> {
    attrs.iter().find(|(k, _)| *k == name).map(|(_, v)| *v)
}

/// A VTK XML file (`.pvd`, `.vtp`, `.vtu`) with `ascii` or raw `appended` data arrays.
pub fn scan_vtk(path: &Path) -> Result<ScanReport, ScanError> {
    let bytes = std::fs::read(path).map_err(io(path))?;
    let mut report = ScanReport {
        files: 1,
        ..ScanReport::default()
    };
    // The XML part ends where the raw appended block starts ("_" after <AppendedData ...>).
    let appended_tag = find(&bytes, b"<AppendedData");
    let xml_end = appended_tag.unwrap_or(bytes.len());
    let xml = std::str::from_utf8(&bytes[..xml_end])
        .map_err(|e| format_err(path, format!("XML header is not UTF-8: {e}")))?;
    let header_type = find_tag(xml, "VTKFile")
        .and_then(|t| attribute(&attributes(t), "header_type").map(str::to_owned))
        .unwrap_or_else(|| "UInt32".to_owned());
    let base = match appended_tag {
        Some(at) => {
            let tag_end = find(&bytes[at..], b">")
                .map(|i| at + i + 1)
                .ok_or_else(|| format_err(path, "unterminated <AppendedData> tag"))?;
            let tag = String::from_utf8_lossy(&bytes[at..tag_end]).into_owned();
            if attribute(&attributes(&tag), "encoding") != Some("raw") {
                return Err(format_err(
                    path,
                    "appended data is not raw (only encoding=\"raw\" is read)",
                ));
            }
            let underscore = find(&bytes[tag_end..], b"_")
                .ok_or_else(|| format_err(path, "no `_` starts the appended data"))?;
            Some(tag_end + underscore + 1)
        }
        None => None,
    };
    // .pvd collections: the time of each data set.
    let mut pos = 0;
    while let Some(i) = xml[pos..].find("<DataSet") {
        let start = pos + i;
        let end = xml[start..].find('>').map_or(xml.len(), |e| start + e);
        let attrs = attributes(&xml[start..end]);
        if let Some(ts) = attribute(&attrs, "timestep") {
            report.values += 1;
            if ts.parse::<f64>().map_or(true, |v| !v.is_finite()) {
                report.non_finite.push(NonFinite {
                    file: path.to_path_buf(),
                    place: format!(
                        "DataSet {} timestep",
                        attribute(&attrs, "file").unwrap_or("?")
                    ),
                    value: ts.to_owned(),
                });
            }
        }
        pos = end;
    }
    // Data arrays.
    let mut pos = 0;
    while let Some(i) = xml[pos..].find("<DataArray") {
        let start = pos + i;
        let end = xml[start..]
            .find('>')
            .map(|e| start + e)
            .ok_or_else(|| format_err(path, "unterminated <DataArray> tag"))?;
        let tag = &xml[start..end];
        let attrs = attributes(tag);
        let ty = attribute(&attrs, "type").unwrap_or("");
        let name = attribute(&attrs, "Name").unwrap_or("Points");
        let width = match ty {
            "Float64" => 8,
            "Float32" => 4,
            _ => {
                pos = end;
                continue;
            }
        };
        match attribute(&attrs, "format").unwrap_or("ascii") {
            "ascii" => {
                let body_end = xml[end..]
                    .find("</DataArray>")
                    .map(|e| end + e)
                    .ok_or_else(|| format_err(path, format!("data array {name} not closed")))?;
                for (k, tok) in xml[end + 1..body_end].split_whitespace().enumerate() {
                    report.values += 1;
                    if tok.parse::<f64>().map_or(true, |v| !v.is_finite()) {
                        report.non_finite.push(NonFinite {
                            file: path.to_path_buf(),
                            place: format!("data array {name}, value {k}"),
                            value: tok.to_owned(),
                        });
                    }
                }
                pos = body_end;
            }
            "appended" => {
                let base = base.ok_or_else(|| {
                    format_err(path, format!("data array {name} is appended but no data"))
                })?;
                let offset: usize = attribute(&attrs, "offset")
                    .and_then(|o| o.parse().ok())
                    .ok_or_else(|| format_err(path, format!("data array {name}: no offset")))?;
                let at = base + offset;
                let (len, head) = match header_type.as_str() {
                    "UInt64" => (read_u64(&bytes, at), 8),
                    _ => (read_u32(&bytes, at).map(u64::from), 4),
                };
                let len = len.ok_or_else(|| {
                    format_err(
                        path,
                        format!("data array {name}: block header past the end"),
                    )
                })? as usize;
                let data = bytes.get(at + head..at + head + len).ok_or_else(|| {
                    format_err(path, format!("data array {name}: block past the end"))
                })?;
                let count = len / width;
                for (k, chunk) in data.chunks_exact(width).enumerate() {
                    let v = if width == 8 {
                        f64::from_le_bytes(chunk.try_into().unwrap_or([0; 8]))
                    } else {
                        f64::from(f32::from_le_bytes(chunk.try_into().unwrap_or([0; 4])))
                    };
                    report.values += 1;
                    if !v.is_finite() {
                        report.non_finite.push(NonFinite {
                            file: path.to_path_buf(),
                            place: format!("data array {name}, value {k} of {count}"),
                            value: v.to_string(),
                        });
                    }
                }
                pos = end;
            }
            other => {
                return Err(format_err(
                    path,
                    format!("data array {name}: format {other:?} is not read (ascii, appended)"),
                ));
            }
        }
    }
    Ok(report)
}

fn find(hay: &[u8], needle: &[u8]) -> Option<usize> {
    hay.windows(needle.len()).position(|w| w == needle)
}

fn find_tag<'a>(xml: &'a str, name: &str) -> Option<&'a str> {
    let start = xml.find(&format!("<{name}"))?;
    let end = xml[start..].find('>')? + start;
    Some(&xml[start..end])
}

fn read_u64(bytes: &[u8], at: usize) -> Option<u64> {
    Some(u64::from_le_bytes(bytes.get(at..at + 8)?.try_into().ok()?))
}

fn read_u32(bytes: &[u8], at: usize) -> Option<u32> {
    Some(u32::from_le_bytes(bytes.get(at..at + 4)?.try_into().ok()?))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmp(name: &str, content: &[u8]) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("finite-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join(name);
        std::fs::write(&p, content).unwrap();
        p
    }

    #[test]
    fn csv_cells_nan_inf_are_found_empty_and_words_pass() {
        let p = tmp("a.csv", b"t,x,omega,ok\n0.1,1.5,,true\n0.2,NaN,inf,false\n");
        let r = scan_csv(&p).unwrap();
        assert_eq!(r.values, 5);
        assert_eq!(r.non_finite.len(), 2);
        assert_eq!(r.non_finite[0].place, "line 3, column x");
        assert_eq!(r.non_finite[1].place, "line 3, column omega");
    }

    #[test]
    fn json_nulls_and_nan_tokens_are_found() {
        let p = tmp("a.json", br#"{"a": 1.0, "b": {"c": [2, null]}}"#);
        let r = scan_json(&p).unwrap();
        assert_eq!(r.values, 2);
        assert_eq!(r.non_finite.len(), 1);
        assert_eq!(r.non_finite[0].place, "$.b.c[1]");
        let p = tmp("b.json", b"{\"a\": NaN}");
        assert_eq!(scan_json(&p).unwrap().non_finite.len(), 1);
    }

    fn appended_vtp(values: &[f64]) -> Vec<u8> {
        let mut v = format!(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" header_type=\"UInt64\">\n\
             <PolyData><Piece NumberOfPoints=\"{n}\"><PointData>\n\
             <DataArray type=\"Int32\" Name=\"kind\" format=\"appended\" offset=\"0\"/>\n\
             <DataArray type=\"Float64\" Name=\"pressure\" format=\"appended\" offset=\"{o}\"/>\n\
             </PointData></Piece></PolyData>\n<AppendedData encoding=\"raw\">\n_",
            n = values.len(),
            o = 8 + 4 * values.len()
        )
        .into_bytes();
        v.extend((4 * values.len() as u64).to_le_bytes());
        for _ in values {
            v.extend(7i32.to_le_bytes());
        }
        v.extend((8 * values.len() as u64).to_le_bytes());
        for x in values {
            v.extend(x.to_le_bytes());
        }
        v.extend(b"\n</AppendedData></VTKFile>\n");
        v
    }

    #[test]
    fn vtk_appended_raw_and_ascii_arrays_are_read() {
        let p = tmp("a.vtp", &appended_vtp(&[1.0, 2.0, 3.0]));
        let r = scan_vtk(&p).unwrap();
        assert_eq!((r.values, r.non_finite.len()), (3, 0));
        let p = tmp("b.vtp", &appended_vtp(&[1.0, f64::NAN, f64::NEG_INFINITY]));
        let r = scan_vtk(&p).unwrap();
        assert_eq!(r.non_finite.len(), 2, "{}", r.describe(5));
        assert_eq!(r.non_finite[0].place, "data array pressure, value 1 of 3");
        let p = tmp(
            "c.vtu",
            b"<VTKFile><FieldData><DataArray type=\"Float64\" Name=\"TimeValue\" format=\"ascii\">0.5</DataArray></FieldData>\
              <DataArray type=\"Float64\" Name=\"u\" format=\"ascii\">\n0e0 1 nan\n</DataArray></VTKFile>",
        );
        let r = scan_vtk(&p).unwrap();
        assert_eq!(r.values, 4);
        assert_eq!(r.non_finite[0].place, "data array u, value 2");
        let p = tmp(
            "d.pvd",
            b"<VTKFile><Collection><DataSet timestep=\"0e0\" file=\"a\"/><DataSet timestep=\"NaN\" file=\"b\"/></Collection></VTKFile>",
        );
        let r = scan_vtk(&p).unwrap();
        assert_eq!(r.non_finite.len(), 1);
        assert_eq!(r.non_finite[0].place, "DataSet b timestep");
    }
}

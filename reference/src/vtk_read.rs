//! A reader for the project's own ParaView files: VTK XML `PolyData` (`.vtp`, the fluid's
//! particles, appended raw binary) and `UnstructuredGrid` (`.vtu`, the plate, ASCII), and
//! `.pvd` collections ("VTK File Formats", Kitware, VTK User's Guide: XML formats).
//!
//! Only what the writers in `fluid-sph` and `solid-fem` produce is supported: one `Piece`,
//! `DataArray`s of type Float32/Float64/Int8…Int64/UInt8…UInt64 in `ascii` or `appended`
//! format with `encoding="raw"` and a UInt32 or UInt64 block header, little endian. Anything
//! else is refused with an error naming the file and what was found.

use std::path::{Path, PathBuf};

/// Why a VTK file could not be read; always names the file.
#[derive(Debug, thiserror::Error)]
pub enum VtkReadError {
    /// The file cannot be read.
    #[error("reading {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        #[source]
        source: std::io::Error,
    },
    /// The file is not what the reader expects (truncated, corrupt, unsupported).
    #[error("{path}: {message}")]
    Format {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
}

/// One named array: `components` values per point (or cell), `values.len() = n × components`.
#[derive(Debug, Clone, PartialEq)]
pub struct VtkArray {
    /// `Name` attribute.
    pub name: String,
    /// `NumberOfComponents` (1 when absent).
    pub components: usize,
    /// The values, converted to f64.
    pub values: Vec<f64>,
}

/// The content of one `.vtp` or `.vtu` file.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct VtkData {
    /// Point positions (x, y; z dropped).
    pub points: Vec<[f64; 2]>,
    /// Point data arrays.
    pub point_data: Vec<VtkArray>,
    /// Cell connectivity (`.vtu` `Cells`; `.vtp` `Verts`).
    pub connectivity: Vec<usize>,
    /// Cell offsets (end of each cell in `connectivity`).
    pub offsets: Vec<usize>,
    /// Cell types (`.vtu`).
    pub types: Vec<u8>,
    /// `FieldData` `TimeValue`, if present.
    pub time: Option<f64>,
}

impl VtkData {
    /// The point array `name` with one component, checked to have one value per point.
    pub fn scalar(&self, name: &str, path: &Path) -> Result<&[f64], VtkReadError> {
        let a = self
            .point_data
            .iter()
            .find(|a| a.name == name)
            .ok_or_else(|| format_error(path, format!("no point array `{name}`")))?;
        if a.components != 1 || a.values.len() != self.points.len() {
            return Err(format_error(
                path,
                format!(
                    "point array `{name}` has {} values of {} components for {} points",
                    a.values.len(),
                    a.components,
                    self.points.len()
                ),
            ));
        }
        Ok(&a.values)
    }

    /// The cells as slices of point indices, checked against the point count.
    pub fn cells(&self, path: &Path) -> Result<Vec<&[usize]>, VtkReadError> {
        let mut out = Vec::with_capacity(self.offsets.len());
        let mut start = 0;
        for &end in &self.offsets {
            if end < start || end > self.connectivity.len() {
                return Err(format_error(
                    path,
                    format!("cell offset {end} out of range"),
                ));
            }
            let c = &self.connectivity[start..end];
            if let Some(&bad) = c.iter().find(|&&i| i >= self.points.len()) {
                return Err(format_error(
                    path,
                    format!("cell refers to point {bad} of {}", self.points.len()),
                ));
            }
            out.push(c);
            start = end;
        }
        Ok(out)
    }
}

fn format_error(path: &Path, message: String) -> VtkReadError {
    VtkReadError::Format {
        path: path.to_path_buf(),
        message,
    }
}

/// The `(timestep, file)` entries of a `.pvd` collection, files resolved against its folder,
/// sorted by time.
pub fn read_pvd(path: &Path) -> Result<Vec<(f64, PathBuf)>, VtkReadError> {
    let text = std::fs::read_to_string(path).map_err(|source| VtkReadError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let mut out = Vec::new();
    for tag in tags(text.as_bytes()) {
        if tag.name != "DataSet" {
            continue;
        }
        let t = tag
            .attr("timestep")
            .and_then(|v| v.trim().parse::<f64>().ok())
            .filter(|t| t.is_finite())
            .ok_or_else(|| format_error(path, "a DataSet without a numeric timestep".into()))?;
        let file = tag
            .attr("file")
            .ok_or_else(|| format_error(path, "a DataSet without a file".into()))?;
        out.push((t, dir.join(file)));
    }
    if out.is_empty() {
        return Err(format_error(path, "no DataSet entries".into()));
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(out)
}

/// Reads a `.vtp` or `.vtu` file (module docs for what is supported).
pub fn read_vtk(path: &Path) -> Result<VtkData, VtkReadError> {
    let bytes = std::fs::read(path).map_err(|source| VtkReadError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_vtk(&bytes).map_err(|message| format_error(path, message))
}

/// Parses the bytes of a `.vtp` or `.vtu` file.
pub fn parse_vtk(bytes: &[u8]) -> Result<VtkData, String> {
    // The XML part ends where the appended block starts; raw bytes follow its '_'.
    let (xml, appended) = match find(bytes, b"<AppendedData") {
        Some(i) => {
            let rest = &bytes[i..];
            let close = find(rest, b">").ok_or("unterminated <AppendedData> tag")?;
            let head = std::str::from_utf8(&rest[..close]).map_err(|_| "bad AppendedData tag")?;
            if !head.contains("encoding=\"raw\"") {
                return Err(format!(
                    "unsupported appended encoding in `{head}>` (only raw)"
                ));
            }
            let data = &rest[close + 1..];
            let underscore = data
                .iter()
                .position(|&b| b == b'_')
                .ok_or("no '_' starting the appended data")?;
            (&bytes[..i], Some(&data[underscore + 1..]))
        }
        None => (bytes, None),
    };
    let all = tags(xml);
    let root = all
        .iter()
        .find(|t| t.name == "VTKFile")
        .ok_or("not a VTK XML file (no <VTKFile>)")?;
    if root.attr("byte_order").is_some_and(|b| b != "LittleEndian") {
        return Err("only little-endian files are supported".into());
    }
    let header64 = match root.attr("header_type") {
        None | Some("UInt32") => false,
        Some("UInt64") => true,
        Some(other) => return Err(format!("unsupported header_type {other}")),
    };
    let mut data = VtkData::default();
    let mut section: Vec<&str> = Vec::new();
    let mut saw_piece = false;
    for tag in &all {
        match tag.name.as_str() {
            "Piece" => saw_piece = true,
            n @ ("PointData" | "Points" | "Cells" | "Verts" | "FieldData" | "CellData") => {
                if tag.closing {
                    section.pop();
                } else if !tag.self_closing {
                    section.push(n);
                }
            }
            "DataArray" if !tag.closing => {
                let name = tag.attr("Name").unwrap_or("").to_string();
                let components: usize = tag
                    .attr("NumberOfComponents")
                    .map_or(Ok(1), |v| v.trim().parse())
                    .map_err(|_| format!("DataArray `{name}`: bad NumberOfComponents"))?;
                let ty = tag
                    .attr("type")
                    .ok_or(format!("DataArray `{name}` without type"))?;
                let values = match tag.attr("format") {
                    Some("appended") => {
                        let block = appended.ok_or(format!(
                            "DataArray `{name}` is appended but no AppendedData"
                        ))?;
                        let offset: usize = tag
                            .attr("offset")
                            .and_then(|v| v.trim().parse().ok())
                            .ok_or(format!("DataArray `{name}`: bad offset"))?;
                        decode_appended(block, offset, header64, ty)
                            .map_err(|e| format!("DataArray `{name}`: {e}"))?
                    }
                    Some("ascii") => {
                        let text = std::str::from_utf8(&xml[tag.content.clone()])
                            .map_err(|_| format!("DataArray `{name}`: not text"))?;
                        text.split_ascii_whitespace()
                            .map(|v| v.parse::<f64>())
                            .collect::<Result<Vec<_>, _>>()
                            .map_err(|_| format!("DataArray `{name}`: a value is not a number"))?
                    }
                    other => {
                        return Err(format!(
                            "DataArray `{name}`: unsupported format {other:?} (ascii or appended)"
                        ));
                    }
                };
                if components == 0 || values.len() % components != 0 {
                    return Err(format!(
                        "DataArray `{name}`: {} values do not make whole tuples of {components}",
                        values.len()
                    ));
                }
                let to_index = |v: &[f64]| -> Result<Vec<usize>, String> {
                    v.iter()
                        .map(|&x| {
                            (x >= 0.0 && x.fract() == 0.0)
                                .then_some(x as usize)
                                .ok_or(format!("DataArray `{name}`: bad index {x}"))
                        })
                        .collect()
                };
                match section.last().copied() {
                    Some("Points") => {
                        if components != 3 {
                            return Err(format!("Points have {components} components, not 3"));
                        }
                        data.points = values.chunks_exact(3).map(|p| [p[0], p[1]]).collect();
                    }
                    Some("PointData") => data.point_data.push(VtkArray {
                        name,
                        components,
                        values,
                    }),
                    Some("Cells") | Some("Verts") => match name.as_str() {
                        "connectivity" => data.connectivity = to_index(&values)?,
                        "offsets" => data.offsets = to_index(&values)?,
                        "types" => {
                            data.types = to_index(&values)?.iter().map(|&t| t as u8).collect()
                        }
                        _ => {}
                    },
                    Some("FieldData") if name == "TimeValue" => {
                        data.time = values.first().copied();
                    }
                    _ => {}
                }
            }
            _ => {}
        }
    }
    if !saw_piece {
        return Err("no <Piece>".into());
    }
    for a in &data.point_data {
        if a.values.len() != a.components * data.points.len() {
            return Err(format!(
                "point array `{}` has {} values for {} points × {} components",
                a.name,
                a.values.len(),
                data.points.len(),
                a.components
            ));
        }
    }
    Ok(data)
}

/// Decodes the appended block at `offset`: a UInt32/UInt64 byte count, then the values.
fn decode_appended(
    block: &[u8],
    offset: usize,
    header64: bool,
    ty: &str,
) -> Result<Vec<f64>, String> {
    let hlen = if header64 { 8 } else { 4 };
    let head = block.get(offset..offset + hlen).ok_or(format!(
        "offset {offset} beyond the appended data (file truncated?)"
    ))?;
    let nbytes = if header64 {
        u64::from_le_bytes(head.try_into().map_err(|_| "bad header")?) as usize
    } else {
        u32::from_le_bytes(head.try_into().map_err(|_| "bad header")?) as usize
    };
    let body = block
        .get(offset + hlen..offset + hlen + nbytes)
        .ok_or(format!(
            "{nbytes} bytes announced at offset {offset}, only {} present (file truncated?)",
            block.len().saturating_sub(offset + hlen)
        ))?;
    macro_rules! conv {
        ($t:ty) => {{
            const N: usize = std::mem::size_of::<$t>();
            if !body.len().is_multiple_of(N) {
                return Err(format!("{} bytes are not whole {}", body.len(), ty));
            }
            body.chunks_exact(N)
                .map(|c| <$t>::from_le_bytes(c.try_into().unwrap_or([0; N])) as f64)
                .collect()
        }};
    }
    Ok(match ty {
        "Float64" => conv!(f64),
        "Float32" => conv!(f32),
        "Int8" => conv!(i8),
        "UInt8" => conv!(u8),
        "Int16" => conv!(i16),
        "UInt16" => conv!(u16),
        "Int32" => conv!(i32),
        "UInt32" => conv!(u32),
        "Int64" => conv!(i64),
        "UInt64" => conv!(u64),
        other => return Err(format!("unsupported type {other}")),
    })
}

fn find(hay: &[u8], needle: &[u8]) -> Option<usize> {
    hay.windows(needle.len()).position(|w| w == needle)
}

/// One XML tag with its attributes and, for an opening tag, the byte range of the text up to
/// the next tag.
struct Tag {
    name: String,
    closing: bool,
    self_closing: bool,
    attrs: Vec<(String, String)>,
    content: std::ops::Range<usize>,
}

impl Tag {
    fn attr(&self, key: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }
}

/// The tags of `xml` in order (no comments, CDATA or entities: the project's files have none).
fn tags(xml: &[u8]) -> Vec<Tag> {
    let mut out = Vec::new();
    let mut i = 0;
    while let Some(lt) = xml[i..].iter().position(|&b| b == b'<').map(|p| p + i) {
        let Some(gt) = xml[lt..].iter().position(|&b| b == b'>').map(|p| p + lt) else {
            break;
        };
        let inner = String::from_utf8_lossy(&xml[lt + 1..gt]).into_owned();
        i = gt + 1;
        if inner.starts_with('?') || inner.starts_with('!') {
            continue;
        }
        let closing = inner.starts_with('/');
        let self_closing = inner.ends_with('/');
        let body = inner.trim_start_matches('/').trim_end_matches('/');
        let mut parts = body.splitn(2, char::is_whitespace);
        let name = parts.next().unwrap_or("").to_string();
        let mut attrs = Vec::new();
        let mut rest = parts.next().unwrap_or("");
        while let Some(eq) = rest.find('=') {
            let key = rest[..eq].trim().to_string();
            let after = rest[eq + 1..].trim_start();
            let Some(q) = after.chars().next().filter(|c| *c == '"' || *c == '\'') else {
                break;
            };
            let Some(end) = after[1..].find(q) else { break };
            attrs.push((key, after[1..1 + end].to_string()));
            rest = &after[end + 2..];
        }
        let next = xml[i..]
            .iter()
            .position(|&b| b == b'<')
            .map_or(xml.len(), |p| p + i);
        out.push(Tag {
            name,
            closing,
            self_closing,
            attrs,
            content: i..next,
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A .vtp as the fluid writes it: appended raw, UInt64 headers, Float64 and Int32 arrays.
    pub(crate) fn vtp_bytes(points: &[[f64; 2]], vorticity: &[f64]) -> Vec<u8> {
        let n = points.len();
        let blocks: Vec<Vec<u8>> = vec![
            vorticity.iter().flat_map(|v| v.to_le_bytes()).collect(),
            (0..n as i32).flat_map(|v| (v % 3).to_le_bytes()).collect(),
            points
                .iter()
                .flat_map(|p| [p[0], p[1], 0.0])
                .flat_map(|v| v.to_le_bytes())
                .collect(),
        ];
        let mut offs = Vec::new();
        let mut o = 0;
        for b in &blocks {
            offs.push(o);
            o += 8 + b.len();
        }
        let mut s = format!(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n<PolyData>\n<Piece NumberOfPoints=\"{n}\" NumberOfVerts=\"0\">\n<PointData>\n\
             <DataArray type=\"Float64\" Name=\"vorticity\" NumberOfComponents=\"1\" format=\"appended\" offset=\"{}\"/>\n\
             <DataArray type=\"Int32\" Name=\"kind\" NumberOfComponents=\"1\" format=\"appended\" offset=\"{}\"/>\n</PointData>\n<Points>\n\
             <DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"appended\" offset=\"{}\"/>\n</Points>\n</Piece>\n</PolyData>\n<AppendedData encoding=\"raw\">\n_",
            offs[0], offs[1], offs[2]
        )
        .into_bytes();
        for b in &blocks {
            s.extend_from_slice(&(b.len() as u64).to_le_bytes());
            s.extend_from_slice(b);
        }
        s.extend_from_slice(b"\n</AppendedData>\n</VTKFile>\n");
        s
    }

    #[test]
    fn appended_vtp_round_trip_and_truncation() {
        let pts = [[0.1, 0.2], [0.3, 0.4], [0.5, 0.6]];
        let w = [1.5, -2.0, 3.25];
        let bytes = vtp_bytes(&pts, &w);
        let d = parse_vtk(&bytes).unwrap();
        assert_eq!(d.points, pts.to_vec());
        assert_eq!(d.scalar("vorticity", Path::new("x")).unwrap(), &w);
        assert_eq!(d.scalar("kind", Path::new("x")).unwrap(), &[0.0, 1.0, 2.0]);
        let cut = &bytes[..bytes.len() - 40];
        let e = parse_vtk(cut).unwrap_err();
        assert!(e.contains("truncated"), "{e}");
        let e = read_vtk(Path::new("/nonexistent/fluid_000001.vtp")).unwrap_err();
        assert!(e.to_string().contains("fluid_000001.vtp"), "{e}");
    }

    #[test]
    fn ascii_vtu_with_cells_and_time() {
        let text = r#"<?xml version="1.0"?>
<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" header_type="UInt64">
<UnstructuredGrid>
<FieldData><DataArray type="Float64" Name="TimeValue" NumberOfTuples="1" format="ascii">1.25e0</DataArray></FieldData>
<Piece NumberOfPoints="3" NumberOfCells="1">
<PointData Vectors="displacement">
<DataArray type="Float64" Name="sigma_xx" format="ascii">
1e3
-2e3
0
</DataArray>
</PointData>
<Points>
<DataArray type="Float64" Name="Points" NumberOfComponents="3" format="ascii">
0 0 0
1 0 0
0 1 0
</DataArray>
</Points>
<Cells>
<DataArray type="Int64" Name="connectivity" format="ascii">0 1 2</DataArray>
<DataArray type="Int64" Name="offsets" format="ascii">3</DataArray>
<DataArray type="UInt8" Name="types" format="ascii">5</DataArray>
</Cells>
</Piece>
</UnstructuredGrid>
</VTKFile>
"#;
        let d = parse_vtk(text.as_bytes()).unwrap();
        assert_eq!(d.time, Some(1.25));
        assert_eq!(d.points.len(), 3);
        assert_eq!(
            d.scalar("sigma_xx", Path::new("p")).unwrap(),
            &[1e3, -2e3, 0.0]
        );
        assert_eq!(d.cells(Path::new("p")).unwrap(), vec![&[0usize, 1, 2][..]]);
        assert_eq!(d.types, vec![5]);
        let bad = text.replace("-2e3", "oops");
        assert!(parse_vtk(bad.as_bytes()).unwrap_err().contains("sigma_xx"));
        assert!(parse_vtk(b"hello").unwrap_err().contains("not a VTK"));
    }

    #[test]
    fn pvd_entries_sorted_and_resolved() {
        let dir = crate::test_util::TempDir::new("pvd");
        let p = dir.path().join("fluid.pvd");
        std::fs::write(
            &p,
            "<VTKFile type=\"Collection\"><Collection>\n<DataSet timestep=\"0.5\" file=\"b.vtp\"/>\n<DataSet timestep=\"0.0\" group=\"\" part=\"0\" file=\"a.vtp\"/>\n</Collection></VTKFile>\n",
        )
        .unwrap();
        let e = read_pvd(&p).unwrap();
        assert_eq!(
            e,
            vec![
                (0.0, dir.path().join("a.vtp")),
                (0.5, dir.path().join("b.vtp"))
            ]
        );
        std::fs::write(&p, "<VTKFile><Collection></Collection></VTKFile>").unwrap();
        assert!(read_pvd(&p).unwrap_err().to_string().contains("fluid.pvd"));
    }
}

//! ParaView output written by hand: VTK XML PolyData (`.vtp`, appended raw binary, UInt64
//! headers, little endian) and a `.pvd` collection (VTK file formats, Kitware, "VTK XML
//! formats").

use crate::SphError;
use std::io::Write;
use std::path::{Path, PathBuf};

/// A named point array: scalars (1 component) or vectors (3 components, z = 0 in 2D).
pub enum PointArray<'a> {
    /// One value per point.
    Scalar(&'a str, &'a [f64]),
    /// A 2D vector per point (written with z = 0).
    Vector(&'a str, &'a [[f64; 2]]),
    /// An integer per point.
    Int(&'a str, &'a [i32]),
}

fn io(path: &Path) -> impl Fn(std::io::Error) -> SphError + '_ {
    move |source| SphError::Io {
        path: path.display().to_string(),
        source,
    }
}

/// Write points with arrays as a `.vtp` file (vertices only). Non-finite values are refused.
pub fn write_vtp(path: &Path, points: &[[f64; 2]], arrays: &[PointArray]) -> Result<(), SphError> {
    let n = points.len();
    let mut blocks: Vec<Vec<u8>> = Vec::new();
    let mut xml = String::new();
    xml.push_str(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n<PolyData>\n",
    );
    xml.push_str(&format!(
        "<Piece NumberOfPoints=\"{n}\" NumberOfVerts=\"{n}\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n"
    ));
    let mut offset = 0u64;
    let mut add = |blocks: &mut Vec<Vec<u8>>, data: Vec<u8>| -> u64 {
        let o = offset;
        offset += 8 + data.len() as u64;
        blocks.push(data);
        o
    };
    let finite = |name: &str, v: f64| -> Result<(), SphError> {
        if v.is_finite() {
            Ok(())
        } else {
            Err(SphError::Setup(format!(
                "refusing to write non-finite {name} to {}",
                path.display()
            )))
        }
    };
    xml.push_str("<PointData>\n");
    for a in arrays {
        let (name, ty, comps, data) = match a {
            PointArray::Scalar(name, v) => {
                let mut d = Vec::with_capacity(8 * n);
                for &x in v.iter() {
                    finite(name, x)?;
                    d.extend_from_slice(&x.to_le_bytes());
                }
                (*name, "Float64", 1, d)
            }
            PointArray::Vector(name, v) => {
                let mut d = Vec::with_capacity(24 * n);
                for x in v.iter() {
                    finite(name, x[0])?;
                    finite(name, x[1])?;
                    for c in [x[0], x[1], 0.0] {
                        d.extend_from_slice(&c.to_le_bytes());
                    }
                }
                (*name, "Float64", 3, d)
            }
            PointArray::Int(name, v) => {
                let mut d = Vec::with_capacity(4 * n);
                for &x in v.iter() {
                    d.extend_from_slice(&x.to_le_bytes());
                }
                (*name, "Int32", 1, d)
            }
        };
        let o = add(&mut blocks, data);
        xml.push_str(&format!(
            "<DataArray type=\"{ty}\" Name=\"{name}\" NumberOfComponents=\"{comps}\" format=\"appended\" offset=\"{o}\"/>\n"
        ));
    }
    xml.push_str("</PointData>\n<Points>\n");
    let mut d = Vec::with_capacity(24 * n);
    for p in points {
        finite("position", p[0])?;
        finite("position", p[1])?;
        for c in [p[0], p[1], 0.0] {
            d.extend_from_slice(&c.to_le_bytes());
        }
    }
    let o = add(&mut blocks, d);
    xml.push_str(&format!(
        "<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"appended\" offset=\"{o}\"/>\n</Points>\n"
    ));
    let conn: Vec<u8> = (0..n as i64).flat_map(|i| i.to_le_bytes()).collect();
    let offs: Vec<u8> = (1..=n as i64).flat_map(|i| i.to_le_bytes()).collect();
    let oc = add(&mut blocks, conn);
    let oo = add(&mut blocks, offs);
    xml.push_str(&format!(
        "<Verts>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"appended\" offset=\"{oc}\"/>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"appended\" offset=\"{oo}\"/>\n</Verts>\n"
    ));
    xml.push_str("</Piece>\n</PolyData>\n<AppendedData encoding=\"raw\">\n_");
    let mut out = Vec::with_capacity(xml.len() + blocks.iter().map(|b| b.len() + 8).sum::<usize>());
    out.extend_from_slice(xml.as_bytes());
    for b in &blocks {
        out.extend_from_slice(&(b.len() as u64).to_le_bytes());
        out.extend_from_slice(b);
    }
    out.extend_from_slice(b"\n</AppendedData>\n</VTKFile>\n");
    let mut f = std::fs::File::create(path).map_err(io(path))?;
    f.write_all(&out).map_err(io(path))
}

/// A `.pvd` time series, rewritten after every snapshot so it is valid at any time.
pub struct PvdSeries {
    path: PathBuf,
    entries: Vec<(f64, String)>,
}

impl PvdSeries {
    /// A series written to `path` (files are referenced relative to its directory).
    pub fn new(path: PathBuf) -> Self {
        Self {
            path,
            entries: Vec::new(),
        }
    }
    /// A series that continues the snapshots `entries` (`(time, file)`) already written
    /// (restart). Entries whose file is not next to `path` are dropped, so that the series
    /// lists only files ParaView can open: a run forked from another run's checkpoint starts
    /// in a new directory, and its parent's snapshots stay in the parent's.
    pub fn with_entries(path: PathBuf, mut entries: Vec<(f64, String)>) -> Self {
        let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        entries.retain(|(_, file)| dir.join(file).is_file());
        Self { path, entries }
    }

    /// Snapshots so far: `(time, relative file name)`.
    pub fn entries(&self) -> &[(f64, String)] {
        &self.entries
    }

    /// Add a snapshot file (relative name) at time `t` and rewrite the collection.
    pub fn push(&mut self, t: f64, file: &str) -> Result<(), SphError> {
        self.entries.push((t, file.to_string()));
        let mut s = String::from(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n<Collection>\n",
        );
        for (t, f) in &self.entries {
            s.push_str(&format!(
                "<DataSet timestep=\"{t:?}\" group=\"\" part=\"0\" file=\"{f}\"/>\n"
            ));
        }
        s.push_str("</Collection>\n</VTKFile>\n");
        std::fs::write(&self.path, s).map_err(io(&self.path))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vtp_layout_and_nan_refused() {
        let dir = std::env::temp_dir().join(format!("fluid_sph_vtk_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("a.vtp");
        let pts = [[0.0, 1.0], [2.0, 3.0]];
        write_vtp(
            &p,
            &pts,
            &[
                PointArray::Scalar("pressure", &[1.0, 2.0]),
                PointArray::Vector("velocity", &[[1.0, 0.0], [0.0, 1.0]]),
            ],
        )
        .unwrap();
        let bytes = std::fs::read(&p).unwrap();
        let text = String::from_utf8_lossy(&bytes);
        assert!(text.contains("NumberOfPoints=\"2\""));
        assert!(text.contains("Name=\"velocity\" NumberOfComponents=\"3\""));
        // appended block sizes: 16 (pressure) + 48 (velocity) + 48 (points) + 16 + 16 + 5 headers
        let marker = b"encoding=\"raw\">\n_";
        let start = bytes
            .windows(marker.len())
            .position(|w| w == marker)
            .unwrap()
            + marker.len();
        let first = u64::from_le_bytes(bytes[start..start + 8].try_into().unwrap());
        assert_eq!(first, 16);
        assert!(
            write_vtp(
                &p,
                &pts,
                &[PointArray::Scalar("pressure", &[1.0, f64::NAN])]
            )
            .is_err()
        );
        let mut pvd = PvdSeries::new(dir.join("s.pvd"));
        pvd.push(0.5, "a.vtp").unwrap();
        let s = std::fs::read_to_string(dir.join("s.pvd")).unwrap();
        assert!(s.contains("timestep=\"0.5\""));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

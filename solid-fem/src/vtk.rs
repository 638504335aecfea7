//! ParaView output of the plate: VTK XML unstructured grids (`.vtu`, ASCII) with one
//! `VTK_BIQUADRATIC_QUAD` (type 28) cell per Q2 element, and a `.pvd` collection that lists
//! the snapshots with their times.
//!
//! Points are written in the **current** configuration `x = X + u`, so the plate overlays the
//! fluid particles of the same run; the point data carry `displacement` (so "Warp By Vector"
//! with −1 recovers the reference shape), `velocity`, the nodal Cauchy stress `sigma_xx`
//! (σ₁₁), `sigma_yy`, `sigma_xy`, `sigma_zz` (plane strain) and `von_mises`, averaged over
//! the elements sharing each node. Format: "VTK File Formats", Kitware, VTK User's Guide
//! (XML `UnstructuredGrid`, `Collection`); cell type 28 node order in [`crate::q2::VTK_ORDER`].

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::material::HyperelasticMaterial;
use crate::model::PlateModel;
use crate::q2;

/// `VTK_BIQUADRATIC_QUAD`.
pub const VTK_BIQUADRATIC_QUAD: u8 = 28;

/// I/O failure while writing ParaView files.
#[derive(Debug, thiserror::Error)]
#[error("writing {path}: {source}")]
pub struct VtkError {
    /// The file.
    pub path: PathBuf,
    /// The OS error.
    #[source]
    pub source: std::io::Error,
}

/// The `.vtu` text of the plate with displacement `u` and velocity `v` (all dofs) at time `t`.
pub fn plate_vtu<M: HyperelasticMaterial>(
    model: &PlateModel<M>,
    t: f64,
    u: &[f64],
    v: &[f64],
) -> String {
    let mesh = model.mesh();
    let stress = model.nodal_cauchy_stress(u);
    let von_mises = PlateModel::<M>::von_mises(&stress);
    let mut s = String::new();
    let n_points = mesh.n_nodes();
    let n_cells = mesh.n_elements();
    let _ = writeln!(s, r#"<?xml version="1.0"?>"#);
    let _ = writeln!(
        s,
        r#"<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" header_type="UInt64">"#
    );
    let _ = writeln!(s, "<UnstructuredGrid>");
    let _ = writeln!(
        s,
        r#"<FieldData><DataArray type="Float64" Name="TimeValue" NumberOfTuples="1" format="ascii">{t:e}</DataArray></FieldData>"#
    );
    let _ = writeln!(
        s,
        r#"<Piece NumberOfPoints="{n_points}" NumberOfCells="{n_cells}">"#
    );
    let _ = writeln!(
        s,
        r#"<PointData Vectors="displacement" Scalars="von_mises">"#
    );
    vector_array(&mut s, "displacement", u);
    vector_array(&mut s, "velocity", v);
    for (k, name) in ["sigma_xx", "sigma_yy", "sigma_xy", "sigma_zz"]
        .iter()
        .enumerate()
    {
        scalar_array(&mut s, name, stress.iter().map(|x| x[k]));
    }
    scalar_array(&mut s, "von_mises", von_mises.iter().copied());
    let _ = writeln!(s, "</PointData>");
    let _ = writeln!(s, "<Points>");
    let current: Vec<f64> = mesh
        .nodes
        .iter()
        .enumerate()
        .flat_map(|(k, x)| [x[0] + u[2 * k], x[1] + u[2 * k + 1]])
        .collect();
    vector_array(&mut s, "Points", &current);
    let _ = writeln!(s, "</Points>");
    let _ = writeln!(s, "<Cells>");
    let _ = writeln!(
        s,
        r#"<DataArray type="Int64" Name="connectivity" format="ascii">"#
    );
    for nodes in &mesh.elements {
        let line: Vec<String> = q2::VTK_ORDER
            .iter()
            .map(|&a| nodes[a].to_string())
            .collect();
        let _ = writeln!(s, "{}", line.join(" "));
    }
    let _ = writeln!(s, "</DataArray>");
    let _ = writeln!(
        s,
        r#"<DataArray type="Int64" Name="offsets" format="ascii">"#
    );
    let offsets: Vec<String> = (1..=n_cells).map(|c| (c * q2::NODES).to_string()).collect();
    let _ = writeln!(s, "{}", offsets.join(" "));
    let _ = writeln!(s, "</DataArray>");
    let _ = writeln!(s, r#"<DataArray type="UInt8" Name="types" format="ascii">"#);
    let types = vec![VTK_BIQUADRATIC_QUAD.to_string(); n_cells];
    let _ = writeln!(s, "{}", types.join(" "));
    let _ = writeln!(s, "</DataArray>");
    let _ = writeln!(s, "</Cells>");
    let _ = writeln!(s, "</Piece>");
    let _ = writeln!(s, "</UnstructuredGrid>");
    let _ = writeln!(s, "</VTKFile>");
    s
}

fn vector_array(s: &mut String, name: &str, xy: &[f64]) {
    let _ = writeln!(
        s,
        r#"<DataArray type="Float64" Name="{name}" NumberOfComponents="3" format="ascii">"#
    );
    for p in xy.chunks_exact(2) {
        let _ = writeln!(s, "{:e} {:e} 0", p[0], p[1]);
    }
    let _ = writeln!(s, "</DataArray>");
}

fn scalar_array(s: &mut String, name: &str, values: impl Iterator<Item = f64>) {
    let _ = writeln!(
        s,
        r#"<DataArray type="Float64" Name="{name}" format="ascii">"#
    );
    for v in values {
        let _ = writeln!(s, "{v:e}");
    }
    let _ = writeln!(s, "</DataArray>");
}

/// The `.pvd` collection text for `(time, file name)` entries.
pub fn pvd(entries: &[(f64, String)]) -> String {
    let mut s = String::new();
    let _ = writeln!(s, r#"<?xml version="1.0"?>"#);
    let _ = writeln!(
        s,
        r#"<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">"#
    );
    let _ = writeln!(s, "<Collection>");
    for (t, file) in entries {
        let _ = writeln!(
            s,
            r#"<DataSet timestep="{t:e}" group="" part="0" file="{file}"/>"#
        );
    }
    let _ = writeln!(s, "</Collection>");
    let _ = writeln!(s, "</VTKFile>");
    s
}

/// A growing series `NAME_000000.vtu`, `NAME_000001.vtu`, … with `NAME.pvd` rewritten after
/// every snapshot (so an interrupted run leaves a readable series).
#[derive(Debug, Clone)]
pub struct VtkSeries {
    dir: PathBuf,
    name: String,
    entries: Vec<(f64, String)>,
    /// Index of the next file (continues after a restart even where entries were dropped).
    next: usize,
}

impl VtkSeries {
    /// A series of files named `name` in `dir` (which must exist).
    pub fn new(dir: &Path, name: &str) -> Self {
        Self {
            dir: dir.to_path_buf(),
            name: name.to_owned(),
            entries: Vec::new(),
            next: 0,
        }
    }

    /// A series in `dir` that continues the snapshots `entries` already written (restart).
    /// The numbering continues after them; entries whose file is not in `dir` are left out
    /// of the `.pvd` (a run forked from another run's checkpoint starts in a new directory,
    /// and its parent's snapshots stay in the parent's).
    pub fn with_entries(dir: &Path, name: &str, mut entries: Vec<(f64, String)>) -> Self {
        let next = entries.len();
        entries.retain(|(_, file)| dir.join(file).is_file());
        Self {
            dir: dir.to_path_buf(),
            name: name.to_owned(),
            entries,
            next,
        }
    }

    /// Snapshots written so far: `(time, file name)`.
    pub fn entries(&self) -> &[(f64, String)] {
        &self.entries
    }

    /// Path of the `.pvd` collection.
    pub fn pvd_path(&self) -> PathBuf {
        self.dir.join(format!("{}.pvd", self.name))
    }

    /// Writes the snapshot at time `t` and rewrites the collection; returns the `.vtu` path.
    pub fn write<M: HyperelasticMaterial>(
        &mut self,
        model: &PlateModel<M>,
        t: f64,
        u: &[f64],
        v: &[f64],
    ) -> Result<PathBuf, VtkError> {
        let file = format!("{}_{:06}.vtu", self.name, self.next);
        let path = self.dir.join(&file);
        write_file(&path, &plate_vtu(model, t, u, v))?;
        self.entries.push((t, file));
        self.next += 1;
        write_file(&self.pvd_path(), &pvd(&self.entries))?;
        Ok(path)
    }
}

fn write_file(path: &Path, text: &str) -> Result<(), VtkError> {
    let tmp = path.with_extension("tmp");
    std::fs::write(&tmp, text)
        .and_then(|()| std::fs::rename(&tmp, path))
        .map_err(|source| VtkError {
            path: path.to_path_buf(),
            source,
        })
}

//! ParaView output of the TLSPH plate: one `.vtp` (VTK XML PolyData, vertices) per snapshot
//! with the particles in the **current** configuration and a `.pvd` collection, written with
//! the fluid's hand-written writer ([`crate::vtk`]).
//!
//! Point data: `displacement` (so "Warp By Vector" with −1 recovers the reference lattice),
//! `velocity`, the Cauchy stress `sigma_xx`, `sigma_yy`, `sigma_xy`, `sigma_zz` (plane
//! strain), `von_mises`, `volume` (reference V0) and `clamped` (1 inside the cylinder).

use std::path::{Path, PathBuf};

use super::st_venant_kirchhoff::{Material, von_mises};
use super::tlsph_plate::TlsphPlate;
use super::velocity_verlet::PlateState;
use crate::SphError;
use crate::kernel::Kernel;
use crate::vtk::{PointArray, PvdSeries, write_vtp};

/// A numbered `.vtp` series `NAME_NNNNNN.vtp` with its `NAME.pvd` in one directory.
pub struct VtpSeries {
    dir: PathBuf,
    name: String,
    pvd: PvdSeries,
    count: usize,
}

impl VtpSeries {
    /// A series `name` in `dir` (created on the first write).
    pub fn new(dir: &Path, name: &str) -> Self {
        Self {
            dir: dir.to_path_buf(),
            name: name.to_owned(),
            pvd: PvdSeries::new(dir.join(format!("{name}.pvd"))),
            count: 0,
        }
    }

    /// A series continuing after `entries` (time, file name) were written (restart). The
    /// numbering continues after them; entries whose file is not in `dir` (a forked run's
    /// parent snapshots) are left out of the `.pvd`.
    pub fn with_entries(dir: &Path, name: &str, entries: Vec<(f64, String)>) -> Self {
        let count = entries.len();
        Self {
            dir: dir.to_path_buf(),
            name: name.to_owned(),
            pvd: PvdSeries::with_entries(dir.join(format!("{name}.pvd")), entries),
            count,
        }
    }

    /// The snapshots written so far (time, file name), as the `.pvd` lists them.
    pub fn entries(&self) -> &[(f64, String)] {
        self.pvd.entries()
    }

    /// Snapshots written so far.
    pub fn len(&self) -> usize {
        self.count
    }

    /// Whether nothing has been written.
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// Writes the plate in `state` as the next snapshot and rewrites the `.pvd`.
    pub fn write<K: Kernel, M: Material>(
        &mut self,
        plate: &TlsphPlate<K, M>,
        state: &PlateState,
    ) -> Result<(), SphError> {
        std::fs::create_dir_all(&self.dir).map_err(|source| SphError::Io {
            path: self.dir.display().to_string(),
            source,
        })?;
        let file = format!("{}_{:06}.vtp", self.name, self.count);
        let x = state.positions(plate);
        let stress = plate.cauchy_stresses(&state.u);
        let column = |k: usize| stress.iter().map(|s| s[k]).collect::<Vec<f64>>();
        let (sxx, syy, sxy, szz) = (column(0), column(1), column(2), column(3));
        let vm: Vec<f64> = stress.iter().map(|s| von_mises(*s)).collect();
        let clamped: Vec<i32> = (0..plate.n_particles())
            .map(|a| i32::from(plate.is_clamped(a)))
            .collect();
        write_vtp(
            &self.dir.join(&file),
            &x,
            &[
                PointArray::Vector("displacement", &state.u),
                PointArray::Vector("velocity", &state.v),
                PointArray::Scalar("sigma_xx", &sxx),
                PointArray::Scalar("sigma_yy", &syy),
                PointArray::Scalar("sigma_xy", &sxy),
                PointArray::Scalar("sigma_zz", &szz),
                PointArray::Scalar("von_mises", &vm),
                PointArray::Scalar("volume", plate.volumes()),
                PointArray::Int("clamped", &clamped),
            ],
        )?;
        self.pvd.push(state.t, &file)?;
        self.count += 1;
        Ok(())
    }
}

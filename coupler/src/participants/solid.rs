//! The FEM plate as a coupling participant (server side of the protocol),
//! `fsi participant solid-fem --serve`: [`super::solid_server`] serving
//! [`solid_fem::coupling::FemSolid`] (free dofs at `Setup`/`Finish`, Newton iterations of the
//! window among the monitors that end each `Advance` reply, `.vtu` snapshots, restart files `solid-fem-W.bin`).

use std::path::Path;

use fsi_cases::Case;
use fsi_reference::RunDir;
use solid_fem::coupling::FemSolid;
use solid_fem::params::FemParams;

use super::RestartFiles;
use super::solid_server::serve_solid;
use crate::transport::{ParticipantTransport, ServeEnd};

/// Errors before serving starts.
#[derive(Debug, thiserror::Error)]
pub enum SolidServeError {
    /// The case could not be turned into FEM parameters or a plate.
    #[error("solid-fem: {0}")]
    Setup(String),
    /// The transport failed.
    #[error(transparent)]
    Transport(#[from] crate::transport::TransportError),
}

/// Serves the FEM plate of `case` over `transport` until the coupler sends `Finish`.
pub fn serve<T: ParticipantTransport>(
    case: &Case,
    run_dir: &Path,
    transport: T,
) -> Result<ServeEnd, SolidServeError> {
    let params = FemParams::from_case(case).map_err(|e| SolidServeError::Setup(e.to_string()))?;
    let solid = FemSolid::new(&params).map_err(|e| SolidServeError::Setup(e.to_string()))?;
    let vtk_dir = RunDir::open(run_dir).ok().map(|d| d.vtk_dir());
    let restart = RestartFiles {
        run_dir: run_dir.to_path_buf(),
        name: super::SOLID.to_owned(),
        case_hash: case.hash(),
    };
    Ok(serve_solid(
        solid,
        case.hash(),
        vtk_dir.as_deref(),
        restart,
        transport,
    )?)
}

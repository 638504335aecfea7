//! The total-Lagrangian SPH plate as a coupling participant (server side of the protocol),
//! `fsi participant solid-sph --serve`: the same payloads as the FEM plate
//! ([`super::solid_server`]), with the particle count where the FEM plate reports its dofs and
//! the explicit sub-steps where it reports Newton iterations.

use std::path::Path;

use fluid_sph::total_lagrangian::{SphSolidParams, TlsphSolid};
use fsi_cases::Case;
use fsi_reference::RunDir;

use super::solid_server::serve_solid;
use crate::transport::{ParticipantTransport, ServeEnd};

/// Errors before or while serving.
#[derive(Debug, thiserror::Error)]
pub enum SolidSphServeError {
    /// The case could not be turned into TLSPH parameters or a plate.
    #[error("solid-sph: {0}")]
    Setup(String),
    /// The transport failed.
    #[error(transparent)]
    Transport(#[from] crate::transport::TransportError),
}

/// Serves the TLSPH plate of `case` over `transport` until the coupler sends `Finish`.
pub fn serve<T: ParticipantTransport>(
    case: &Case,
    run_dir: &Path,
    transport: T,
) -> Result<ServeEnd, SolidSphServeError> {
    let params =
        SphSolidParams::from_case(case).map_err(|e| SolidSphServeError::Setup(e.to_string()))?;
    let solid = TlsphSolid::new(&params).map_err(|e| SolidSphServeError::Setup(e.to_string()))?;
    let vtk_dir = RunDir::open(run_dir).ok().map(|d| d.vtk_dir());
    let restart = super::RestartFiles {
        run_dir: run_dir.to_path_buf(),
        name: super::SOLID_SPH.to_owned(),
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

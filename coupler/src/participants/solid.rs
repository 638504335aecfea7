//! The FEM plate as a coupling participant (server side of the protocol).

use std::path::Path;

use fsi_cases::Case;
use fsi_reference::RunDir;
use solid_fem::coupling::{FemSolid, InterfaceKinematics, SolidParticipant};
use solid_fem::params::FemParams;
use solid_fem::vtk::VtkSeries;

use super::{DiskCheckpoint, RestartFiles, push_pairs, to_pairs};
use crate::protocol::Command;
use crate::transport::{HandlerError, ParticipantServer, ParticipantTransport, ServeEnd};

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

/// The plate's coupling state between commands.
struct SolidServer {
    solid: FemSolid,
    window_start: Option<(u64, <FemSolid as SolidParticipant>::Checkpoint)>,
    kinematics: InterfaceKinematics,
    vtk: Option<VtkSeries>,
    vtk_dir: std::path::PathBuf,
    newton_in_window: usize,
    restart: RestartFiles,
}

/// The plate's restart state between windows.
#[derive(serde::Serialize, serde::Deserialize)]
pub struct SolidRestart {
    state: solid_fem::generalized_alpha::DynamicState,
    vtk: Vec<(f64, String)>,
}

impl DiskCheckpoint for SolidServer {
    type State = SolidRestart;

    fn save_state(&self) -> Result<SolidRestart, HandlerError> {
        if let Some((w, _)) = &self.window_start {
            return Err(HandlerError::solver(format!(
                "save requested inside window {w} (only between windows)"
            )));
        }
        Ok(SolidRestart {
            state: self.solid.checkpoint(),
            vtk: self
                .vtk
                .as_ref()
                .map(|v| v.entries().to_vec())
                .unwrap_or_default(),
        })
    }

    fn load_state(&mut self, restart: SolidRestart) -> Result<(), HandlerError> {
        let own = self.solid.integrator().state();
        let n = own.u.len();
        let s = &restart.state;
        let lengths = [
            s.u.len(),
            s.v.len(),
            s.a.len(),
            s.f_ext.len(),
            s.f_int.len(),
        ];
        if lengths.iter().any(|&l| l != n) {
            return Err(HandlerError::solver(format!(
                "restart file: state vectors of {lengths:?} dofs, this plate has {n}"
            )));
        }
        self.solid.restore(s);
        self.window_start = None;
        if let Some(v) = self.vtk.as_mut() {
            *v = VtkSeries::with_entries(&self.vtk_dir, "plate", restart.vtk);
        }
        Ok(())
    }
}

impl SolidServer {
    fn handle(
        &mut self,
        cmd: &Command,
        input: &[f64],
        output: &mut Vec<f64>,
    ) -> Result<(), HandlerError> {
        let fail = |e: solid_fem::FemError| HandlerError::solver(e.to_string());
        match *cmd {
            Command::Setup => {
                let points = to_pairs(input)?;
                self.solid.setup(&points).map_err(fail)?;
                output.push(self.solid.integrator().model().n_free() as f64);
            }
            Command::Advance { window, dt, t, .. } => {
                match &self.window_start {
                    Some((w, _)) if *w == window => {}
                    _ => {
                        let now = self.solid.time();
                        if (now - t).abs() > 1e-9 * t.abs().max(1.0) {
                            return Err(HandlerError::solver(format!(
                                "window {window} starts at t = {t} s but the plate is at {now} s"
                            )));
                        }
                        self.window_start = Some((window, self.solid.checkpoint()));
                        self.newton_in_window = 0;
                    }
                }
                let forces = to_pairs(input)?;
                self.solid.advance(dt, &forces).map_err(fail)?;
                self.newton_in_window += self.solid.last_report().newton_iterations;
                self.solid
                    .interface_kinematics(&mut self.kinematics)
                    .map_err(fail)?;
                push_pairs(&self.kinematics.displacement, output);
                push_pairs(&self.kinematics.velocity, output);
            }
            Command::Restore { window } => match &self.window_start {
                Some((w, cp)) if *w == window => self.solid.restore(cp),
                _ => {
                    return Err(HandlerError::solver(format!(
                        "restore of window {window}, which was never advanced"
                    )));
                }
            },
            Command::Accept { .. } => {
                self.window_start = None;
                let model = self.solid.integrator().model();
                let a = model.point_a(&self.solid.integrator().state().u);
                output.extend_from_slice(&[a[0], a[1], self.newton_in_window as f64]);
            }
            Command::Write { .. } => {
                if let Some(vtk) = self.vtk.as_mut() {
                    let integ = self.solid.integrator();
                    let st = integ.state();
                    vtk.write(integ.model(), st.t, &st.u, &st.v)
                        .map_err(|e| HandlerError::solver(e.to_string()))?;
                }
            }
            Command::Finish => {
                output.push(self.solid.integrator().model().n_free() as f64);
            }
            Command::Save { window, t } => self.restart.save(&*self, window, t, output)?,
            Command::Load { window, t } => self.restart.clone().load(self, window, t)?,
        }
        Ok(())
    }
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
    let vtk = vtk_dir.as_ref().map(|d| VtkSeries::new(d, "plate"));
    let mut server = SolidServer {
        solid,
        window_start: None,
        kinematics: InterfaceKinematics::default(),
        vtk,
        vtk_dir: vtk_dir.unwrap_or_default(),
        newton_in_window: 0,
        restart: RestartFiles {
            run_dir: run_dir.to_path_buf(),
            name: super::SOLID.to_owned(),
            case_hash: case.hash(),
        },
    };
    let mut ps = ParticipantServer::new(transport, case.hash());
    Ok(ps.serve(|cmd, input, output| server.handle(cmd, input, output))?)
}

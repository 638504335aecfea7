//! The SPH fluid as a coupling participant (server side of the protocol): the elastic plate
//! is a driven body whose boundary particles follow the solid's interface kinematics.

use std::path::{Path, PathBuf};

use fluid_sph::coupling::{BodyKinematics, FluidCheckpoint};
use fluid_sph::from_case::{geometry_from_case, params_from_case};
use fluid_sph::vtk::PvdSeries;
use fluid_sph::{FluidSolver, Scene};
use fsi_cases::Case;

use super::{DiskCheckpoint, RestartFiles, push_pairs, to_pairs};
use crate::protocol::Command;
use crate::transport::{HandlerError, ParticipantServer, ParticipantTransport, ServeEnd};

/// Errors before serving starts.
#[derive(Debug, thiserror::Error)]
pub enum FluidServeError {
    /// The case could not be turned into a fluid scene.
    #[error("fluid-sph: {0}")]
    Setup(String),
    /// The transport failed.
    #[error(transparent)]
    Transport(#[from] crate::transport::TransportError),
}

/// The fluid's coupling state between commands.
struct FluidServer {
    solver: FluidSolver,
    /// Index of the driven (elastic) body.
    body: usize,
    /// Material coordinates X_p of the driven body's particles.
    reference: Vec<[f64; 2]>,
    /// Bodies whose forces make up drag and lift.
    tracked: Vec<usize>,
    /// Kinematics at the start of the current window (the end of the last accepted one).
    start: BodyKinematics,
    /// Kinematics at the end of the current window (last `Advance`).
    end: BodyKinematics,
    window_start: super::WindowStart<FluidCheckpoint>,
    /// Drag and lift of the last `Advance` (window averages) [N/m].
    force: [f64; 2],
    vtk_dir: PathBuf,
    fluid_pvd: PvdSeries,
    walls_pvd: PvdSeries,
    snapshots: usize,
    restart: RestartFiles,
}

/// The fluid's restart state between windows.
#[derive(serde::Serialize, serde::Deserialize)]
pub struct FluidRestart {
    solver: FluidCheckpoint,
    /// Kinematics at the start of the next window.
    start: BodyKinematics,
    snapshots: usize,
    fluid_pvd: Vec<(f64, String)>,
    walls_pvd: Vec<(f64, String)>,
}

impl FluidRestart {
    /// The same state for the sound speed `c0_to` instead of `c0_from` [m/s], its pressure
    /// field kept ([`FluidCheckpoint::rescale_sound_speed`]).
    pub fn rescale_sound_speed(&mut self, rho0: f64, c0_from: f64, c0_to: f64) {
        self.solver.rescale_sound_speed(rho0, c0_from, c0_to);
    }
}

impl DiskCheckpoint for FluidServer {
    type State = FluidRestart;

    fn save_state(&self) -> Result<FluidRestart, HandlerError> {
        self.window_start.check_between_windows()?;
        Ok(FluidRestart {
            solver: self.solver.checkpoint(),
            start: self.start.clone(),
            snapshots: self.snapshots,
            fluid_pvd: self.fluid_pvd.entries().to_vec(),
            walls_pvd: self.walls_pvd.entries().to_vec(),
        })
    }

    fn load_state(&mut self, state: FluidRestart) -> Result<(), HandlerError> {
        let n = self.reference.len();
        let k = &state.start;
        if k.pos.len() != n || k.vel.len() != n || k.acc.len() != n {
            return Err(HandlerError::solver(format!(
                "restart file: {} interface kinematics, this scene has {n} plate particles",
                k.pos.len()
            )));
        }
        self.solver
            .restore_checked(&state.solver)
            .map_err(|e| HandlerError::solver(e.to_string()))?;
        self.end = state.start.clone();
        self.start = state.start;
        self.window_start.close();
        self.snapshots = state.snapshots;
        self.fluid_pvd = PvdSeries::with_entries(self.vtk_dir.join("fluid.pvd"), state.fluid_pvd);
        self.walls_pvd = PvdSeries::with_entries(self.vtk_dir.join("walls.pvd"), state.walls_pvd);
        Ok(())
    }
}

impl FluidServer {
    /// Commits the open window: its end kinematics become the next window's start.
    fn commit_window(&mut self) {
        self.window_start.close();
        std::mem::swap(&mut self.start, &mut self.end);
        self.end = self.start.clone();
    }

    /// The monitor values `[drag, lift, fluid steps]` of the window as advanced so far.
    fn push_monitors(&self, output: &mut Vec<f64>) {
        output.extend_from_slice(&[self.force[0], self.force[1], self.solver.steps() as f64]);
    }

    fn handle(
        &mut self,
        cmd: &Command,
        input: &[f64],
        output: &mut Vec<f64>,
    ) -> Result<(), HandlerError> {
        let fail = |e: fluid_sph::SphError| HandlerError::solver(e.to_string());
        if self.window_start.open_other_than(cmd).is_some() {
            self.commit_window();
        }
        match *cmd {
            Command::Setup => push_pairs(&self.reference, output),
            Command::Advance {
                window,
                t,
                dt,
                iteration,
            } => {
                let now = self.solver.time();
                if let Some(cp) =
                    self.window_start
                        .begin(window, iteration, t, now, "fluid", || {
                            self.solver.checkpoint()
                        })?
                {
                    self.solver.restore(cp);
                }
                let n = self.reference.len();
                if input.len() != 4 * n {
                    return Err(HandlerError::solver(format!(
                        "interface data has {} values, expected 4 × {n} (u, v per point)",
                        input.len()
                    )));
                }
                let u = to_pairs(&input[..2 * n])?;
                let v = to_pairs(&input[2 * n..])?;
                // x_p = X_p + u_p at the window end; velocity linear in time over the window,
                // so the acceleration is constant: a = (v₁ − v₀)/Δt.
                for p in 0..n {
                    let x = self.reference[p];
                    self.end.pos[p] = [x[0] + u[p][0], x[1] + u[p][1]];
                    self.end.vel[p] = v[p];
                    let v0 = self.start.vel[p];
                    let a = [(v[p][0] - v0[0]) / dt, (v[p][1] - v0[1]) / dt];
                    self.end.acc[p] = a;
                    self.start.acc[p] = a;
                }
                self.solver
                    .set_body_kinematics(self.body, t, self.start.clone(), t + dt, self.end.clone())
                    .map_err(fail)?;
                let forces = self.solver.advance_window(self.body, dt).map_err(fail)?;
                self.force = self.tracked.iter().fold([0.0; 2], |a, &b| {
                    [a[0] + forces.bodies[b][0], a[1] + forces.bodies[b][1]]
                });
                push_pairs(&forces.per_particle, output);
                self.push_monitors(output);
            }
            // Committed above (or already, by an earlier request).
            Command::Accept { .. } => self.push_monitors(output),
            Command::Write { .. } => {
                fluid_sph::standalone::write_snapshot(
                    &self.solver,
                    &self.vtk_dir,
                    self.snapshots,
                    &mut self.fluid_pvd,
                    &mut self.walls_pvd,
                )
                .map_err(fail)?;
                self.snapshots += 1;
            }
            Command::Finish => {
                output.extend_from_slice(&[
                    self.solver.fluid_count() as f64,
                    self.solver.steps() as f64,
                ]);
            }
            Command::Save { window, t } => self.restart.save(&*self, window, t, output)?,
            Command::Load { window, t } => self.restart.clone().load(self, window, t)?,
        }
        Ok(())
    }
}

/// Serves the fluid of `case` over `transport` until the coupler sends `Finish`.
/// `threads`: rayon threads of the fluid (0: all cores).
pub fn serve<T: ParticipantTransport>(
    case: &Case,
    run_dir: &Path,
    threads: usize,
    transport: T,
) -> Result<ServeEnd, FluidServeError> {
    let setup = |e: fluid_sph::SphError| FluidServeError::Setup(e.to_string());
    let geom = geometry_from_case(case).map_err(setup)?;
    let mut params = params_from_case(case).map_err(setup)?;
    params.threads = threads;
    let scene = Scene::channel(&geom, &params).map_err(setup)?;
    let solver = FluidSolver::new(scene, params).map_err(setup)?;
    let body = (0..solver.bodies().len())
        .find(|&b| solver.is_driven(b))
        .ok_or_else(|| FluidServeError::Setup("the scene has no elastic (driven) body".into()))?;
    let points = solver.interface_points(body).map_err(setup)?;
    let reference: Vec<[f64; 2]> = points.iter().map(|p| p.x).collect();
    let tracked = (0..solver.bodies().len())
        .filter(|&b| solver.bodies()[b].track_force)
        .collect();
    let n = reference.len();
    let start = BodyKinematics {
        pos: reference.clone(),
        vel: vec![[0.0; 2]; n],
        acc: vec![[0.0; 2]; n],
    };
    let vtk_dir = run_dir.join("vtk");
    std::fs::create_dir_all(&vtk_dir)
        .map_err(|e| FluidServeError::Setup(format!("{}: {e}", vtk_dir.display())))?;
    let mut server = FluidServer {
        solver,
        body,
        reference,
        tracked,
        end: start.clone(),
        start,
        window_start: Default::default(),
        force: [0.0; 2],
        fluid_pvd: PvdSeries::new(vtk_dir.join("fluid.pvd")),
        walls_pvd: PvdSeries::new(vtk_dir.join("walls.pvd")),
        vtk_dir,
        snapshots: 0,
        restart: RestartFiles {
            run_dir: run_dir.to_path_buf(),
            name: super::FLUID.to_owned(),
            case_hash: case.hash(),
        },
    };
    let mut ps = ParticipantServer::new(transport, case.hash());
    Ok(ps.serve(|cmd, input, output| server.handle(cmd, input, output))?)
}

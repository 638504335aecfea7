//! The solid side of the coupling protocol, generic over the plate model: any
//! [`SolidParticipant`] that also says its size, its point A, the work of its last advance and
//! how to write a snapshot ([`ServedSolid`]) is served with the payloads of the
//! [participants table](super): `Setup` points → `[size]`, `Advance` forces → `[u, v]` and the
//! monitors `[u_x(A), u_y(A), work]` (also the reply of an explicit `Accept`), `Finish` →
//! `[size]`. The coupler cannot tell two such
//! solids apart except by their transport name and what `size` and `work` count.
//!
//! Implemented for the FEM plate ([`FemSolid`]: size = free dofs, work = Newton iterations)
//! and the total-Lagrangian SPH plate ([`TlsphSolid`]: size = particles, work = explicit
//! sub-steps).

use std::path::{Path, PathBuf};

use serde::Serialize;
use serde::de::DeserializeOwned;

use fluid_sph::total_lagrangian::TlsphSolid;
use fluid_sph::total_lagrangian::vtk_output::VtpSeries;
use solid_fem::coupling::{FemSolid, InterfaceKinematics, SolidParticipant};
use solid_fem::vtk::VtkSeries;

use super::{DiskCheckpoint, RestartFiles, push_pairs, to_pairs};
use crate::protocol::Command;
use crate::transport::{
    HandlerError, ParticipantServer, ParticipantTransport, ServeEnd, TransportError,
};

/// What the protocol server needs of a solid beyond the [`SolidParticipant`] contract.
pub trait ServedSolid: SolidParticipant {
    /// The ParaView series the `Write` command appends to.
    type Snapshots;

    /// The size reported at `Setup` and `Finish` (FEM: free dofs; SPH: particles).
    fn size(&self) -> usize;

    /// Displacement of point A (tip, mid-thickness) \[m\].
    fn point_a(&self) -> [f64; 2];

    /// Work of the last `advance` (FEM: Newton iterations; SPH: explicit sub-steps).
    fn work_of_last_advance(&self) -> usize;

    /// A snapshot series named `plate` in `vtk_dir`.
    fn snapshots(&self, vtk_dir: &Path) -> Self::Snapshots;

    /// Appends the current state to `series`.
    fn write_snapshot(&self, series: &mut Self::Snapshots) -> Result<(), String>;

    /// The snapshots of `series` written so far (time, file name): restart data.
    fn snapshot_entries(series: &Self::Snapshots) -> Vec<(f64, String)>;

    /// A series named `plate` in `vtk_dir` that continues after `entries` (restart).
    fn snapshots_after(&self, vtk_dir: &Path, entries: Vec<(f64, String)>) -> Self::Snapshots;

    /// Whether a saved checkpoint fits this solid (vector lengths); the message says what
    /// does not.
    fn check_checkpoint(&self, checkpoint: &Self::Checkpoint) -> Result<(), String>;
}

impl ServedSolid for FemSolid {
    type Snapshots = VtkSeries;

    fn size(&self) -> usize {
        self.integrator().model().n_free()
    }

    fn point_a(&self) -> [f64; 2] {
        let integ = self.integrator();
        integ.model().point_a(&integ.state().u)
    }

    fn work_of_last_advance(&self) -> usize {
        self.last_report().newton_iterations
    }

    fn snapshots(&self, vtk_dir: &Path) -> VtkSeries {
        VtkSeries::new(vtk_dir, "plate")
    }

    fn write_snapshot(&self, series: &mut VtkSeries) -> Result<(), String> {
        let integ = self.integrator();
        let st = integ.state();
        series
            .write(integ.model(), st.t, &st.u, &st.v)
            .map(|_| ())
            .map_err(|e| e.to_string())
    }

    fn snapshot_entries(series: &VtkSeries) -> Vec<(f64, String)> {
        series.entries().to_vec()
    }

    fn snapshots_after(&self, vtk_dir: &Path, entries: Vec<(f64, String)>) -> VtkSeries {
        VtkSeries::with_entries(vtk_dir, "plate", entries)
    }

    fn check_checkpoint(&self, cp: &Self::Checkpoint) -> Result<(), String> {
        let n = self.integrator().state().u.len();
        let lengths = [
            cp.u.len(),
            cp.v.len(),
            cp.a.len(),
            cp.f_ext.len(),
            cp.f_int.len(),
        ];
        if lengths.iter().any(|&l| l != n) {
            return Err(format!(
                "state vectors of {lengths:?} dofs, this plate has {n}"
            ));
        }
        Ok(())
    }
}

impl ServedSolid for TlsphSolid {
    type Snapshots = VtpSeries;

    fn size(&self) -> usize {
        self.plate().n_particles()
    }

    fn point_a(&self) -> [f64; 2] {
        TlsphSolid::point_a(self)
    }

    fn work_of_last_advance(&self) -> usize {
        self.last_report().substeps
    }

    fn snapshots(&self, vtk_dir: &Path) -> VtpSeries {
        VtpSeries::new(vtk_dir, "plate")
    }

    fn write_snapshot(&self, series: &mut VtpSeries) -> Result<(), String> {
        series
            .write(self.plate(), self.state())
            .map_err(|e| e.to_string())
    }

    fn snapshot_entries(series: &VtpSeries) -> Vec<(f64, String)> {
        series.entries().to_vec()
    }

    fn snapshots_after(&self, vtk_dir: &Path, entries: Vec<(f64, String)>) -> VtpSeries {
        VtpSeries::with_entries(vtk_dir, "plate", entries)
    }

    fn check_checkpoint(&self, cp: &Self::Checkpoint) -> Result<(), String> {
        let n = self.plate().n_particles();
        let lengths = [cp.u.len(), cp.v.len(), cp.a.len()];
        if lengths.iter().any(|&l| l != n) {
            return Err(format!(
                "particle vectors of {lengths:?} entries, this plate has {n} particles"
            ));
        }
        Ok(())
    }
}

/// A served solid's restart state between windows: its checkpoint and its snapshot series.
#[derive(Serialize, serde::Deserialize)]
pub struct ServedRestart<C> {
    state: C,
    vtk: Vec<(f64, String)>,
}

/// A solid's coupling state between commands.
pub struct SolidServer<S: ServedSolid> {
    solid: S,
    /// The window being iterated and the state at its start (taken at its first `Advance`).
    window_start: super::WindowStart<S::Checkpoint>,
    kinematics: InterfaceKinematics,
    snapshots: Option<S::Snapshots>,
    vtk_dir: Option<PathBuf>,
    /// Work summed over the sub-iterations of the current window.
    work_in_window: usize,
    /// Where `Save`/`Load` write and read (none: the commands are refused).
    restart: Option<RestartFiles>,
}

impl<S: ServedSolid> DiskCheckpoint for SolidServer<S>
where
    S::Checkpoint: Serialize + DeserializeOwned,
{
    type State = ServedRestart<S::Checkpoint>;

    fn save_state(&self) -> Result<Self::State, HandlerError> {
        self.window_start.check_between_windows()?;
        Ok(ServedRestart {
            state: self.solid.checkpoint(),
            vtk: self
                .snapshots
                .as_ref()
                .map(S::snapshot_entries)
                .unwrap_or_default(),
        })
    }

    fn load_state(&mut self, restart: Self::State) -> Result<(), HandlerError> {
        self.solid
            .check_checkpoint(&restart.state)
            .map_err(|e| HandlerError::solver(format!("restart file: {e}")))?;
        self.solid.restore(&restart.state);
        self.window_start.close();
        if let (Some(dir), Some(_)) = (&self.vtk_dir, &self.snapshots) {
            self.snapshots = Some(self.solid.snapshots_after(dir, restart.vtk));
        }
        Ok(())
    }
}

impl<S: ServedSolid> SolidServer<S>
where
    S::Checkpoint: Serialize + DeserializeOwned,
{
    /// Serves `solid`, writing snapshots into `vtk_dir` (none if `None`).
    pub fn new(solid: S, vtk_dir: Option<&Path>) -> Self {
        let snapshots = vtk_dir.map(|d| solid.snapshots(d));
        Self {
            solid,
            window_start: Default::default(),
            kinematics: InterfaceKinematics::default(),
            snapshots,
            vtk_dir: vtk_dir.map(Path::to_path_buf),
            work_in_window: 0,
            restart: None,
        }
    }

    /// Answers `Save`/`Load` with the restart files `files`.
    pub fn with_restart(mut self, files: RestartFiles) -> Self {
        self.restart = Some(files);
        self
    }

    /// The solid.
    pub fn solid(&self) -> &S {
        &self.solid
    }

    /// The monitor values `[u_x(A), u_y(A), solver work]` of the window as advanced so far.
    fn push_monitors(&self, output: &mut Vec<f64>) {
        let a = self.solid.point_a();
        output.extend_from_slice(&[a[0], a[1], self.work_in_window as f64]);
    }

    /// Handles one command (the payloads of the participants table).
    pub fn handle(
        &mut self,
        cmd: &Command,
        input: &[f64],
        output: &mut Vec<f64>,
    ) -> Result<(), HandlerError> {
        let fail = |e: S::Error| HandlerError::solver(e.to_string());
        if self.window_start.open_other_than(cmd).is_some() {
            // Implicit accept: the state reached is the next window's start.
            self.window_start.close();
        }
        match *cmd {
            Command::Setup => {
                let points = to_pairs(input)?;
                self.solid.setup(&points).map_err(fail)?;
                output.push(self.solid.size() as f64);
            }
            Command::Advance {
                window,
                dt,
                t,
                iteration,
            } => {
                let now = self.solid.time();
                match self
                    .window_start
                    .begin(window, iteration, t, now, "plate", || {
                        self.solid.checkpoint()
                    })? {
                    Some(cp) => self.solid.restore(cp),
                    None => self.work_in_window = 0,
                }
                let forces = to_pairs(input)?;
                self.solid.advance(dt, &forces).map_err(fail)?;
                self.work_in_window += self.solid.work_of_last_advance();
                self.solid
                    .interface_kinematics(&mut self.kinematics)
                    .map_err(fail)?;
                push_pairs(&self.kinematics.displacement, output);
                push_pairs(&self.kinematics.velocity, output);
                self.push_monitors(output);
            }
            // Committed above (or already, by an earlier request).
            Command::Accept { .. } => self.push_monitors(output),
            Command::Write { .. } => {
                if let Some(series) = self.snapshots.as_mut() {
                    self.solid
                        .write_snapshot(series)
                        .map_err(HandlerError::solver)?;
                }
            }
            Command::Finish => output.push(self.solid.size() as f64),
            Command::Save { window, t } => match self.restart.clone() {
                Some(files) => files.save(&*self, window, t, output)?,
                None => return Err(no_restart()),
            },
            Command::Load { window, t } => match self.restart.clone() {
                Some(files) => files.load(self, window, t)?,
                None => return Err(no_restart()),
            },
        }
        Ok(())
    }
}

fn no_restart() -> HandlerError {
    HandlerError::solver("this solid server was started without restart files".to_owned())
}

/// Serves `solid` over `transport` (checking the coupler's case hash `case_hash`) until the
/// coupler sends `Finish`; `Save`/`Load` use `restart`.
pub fn serve_solid<S: ServedSolid, T: ParticipantTransport>(
    solid: S,
    case_hash: u64,
    vtk_dir: Option<&Path>,
    restart: RestartFiles,
    transport: T,
) -> Result<ServeEnd, TransportError>
where
    S::Checkpoint: Serialize + DeserializeOwned,
{
    let mut server = SolidServer::new(solid, vtk_dir).with_restart(restart);
    let mut ps = ParticipantServer::new(transport, case_hash);
    ps.serve(|cmd, input, output| server.handle(cmd, input, output))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::protocol::ADVANCE_MONITORS;
    use fluid_sph::total_lagrangian::SphSolidParams;
    use fsi_cases::{Case, bundled_case_path};
    use solid_fem::params::FemParams;

    fn csm3() -> Case {
        Case::load(&bundled_case_path("csm3"), &[]).unwrap()
    }

    /// Interface points in material coordinates: the fluid's plate particles at Δx = 0.01 m
    /// (cell centres `(i + ½) Δx` over the plate, two rows).
    fn points() -> Vec<f64> {
        let mut p = Vec::new();
        for i in 0..35 {
            for y in [0.195, 0.205] {
                p.extend([0.255 + 0.01 * i as f64, y]);
            }
        }
        p
    }

    fn advance(window: u64, t: f64, dt: f64) -> Command {
        advance_k(window, t, dt, 0)
    }

    fn advance_k(window: u64, t: f64, dt: f64, iteration: u64) -> Command {
        Command::Advance {
            window,
            t,
            dt,
            iteration,
        }
    }

    /// The protocol seen from the coupler, identical for both solids: payload sizes, a
    /// sub-iteration k ≥ 1 starts again from the window's start (a repeated advance with the
    /// same forces is bit-identical), errors for a window that starts at the wrong time, a
    /// repeated advance with k = 0 and a k ≥ 1 of a window never advanced. Returns u_y(A) after `windows`
    /// windows of `dt` under gravity alone and the work reported by the first Accept.
    fn exercise<S: ServedSolid>(solid: S, windows: u64, dt: f64) -> (f64, f64)
    where
        S::Checkpoint: Serialize + DeserializeOwned,
    {
        let mut server = SolidServer::new(solid, None);
        let pts = points();
        let n = pts.len() / 2;
        let mut out = Vec::new();
        server.handle(&Command::Setup, &pts, &mut out).unwrap();
        assert_eq!(out, vec![server.solid().size() as f64]);
        let zero = vec![0.0; 2 * n];
        let push: Vec<f64> = (0..2 * n).map(|k| (k % 2) as f64 * 1e-3).collect();
        let mut first = Vec::new();
        server
            .handle(&advance(0, 0.0, dt), &zero, &mut first)
            .unwrap();
        assert_eq!(first.len(), 4 * n + ADVANCE_MONITORS);
        let err = server
            .handle(&advance(0, 0.0, dt), &zero, &mut out)
            .unwrap_err();
        assert!(format!("{err:?}").contains("already advanced"), "{err:?}");
        let mut pushed = Vec::new();
        server
            .handle(&advance_k(0, 0.0, dt, 1), &push, &mut pushed)
            .unwrap();
        assert_ne!(first, pushed, "the point forces must act");
        let mut again = Vec::new();
        server
            .handle(&advance_k(0, 0.0, dt, 2), &zero, &mut again)
            .unwrap();
        // The work monitor counts the window's sub-iterations together.
        assert_eq!(
            first[..4 * n],
            again[..4 * n],
            "k ≥ 1 restarts the window: bit-identical"
        );
        let mut accepted = Vec::new();
        server
            .handle(&Command::Accept { window: 0 }, &[], &mut accepted)
            .unwrap();
        assert_eq!(accepted.len(), 3);
        assert_eq!(
            accepted[..],
            again[4 * n..],
            "Accept replies the last Advance's monitors"
        );
        let work = accepted[2];
        let err = server
            .handle(&advance(1, 2.0 * dt, dt), &zero, &mut out)
            .unwrap_err();
        assert!(format!("{err:?}").contains("starts at"), "{err:?}");
        let err = server
            .handle(&advance_k(1, dt, dt, 1), &zero, &mut out)
            .unwrap_err();
        assert!(format!("{err:?}").contains("never advanced"), "{err:?}");
        // Odd windows end with an explicit Accept, even ones are committed by the next
        // window's Advance (and the last by Finish): the same trajectory either way.
        let mut monitors = Vec::new();
        for w in 1..windows {
            out.clear();
            server
                .handle(&advance(w, w as f64 * dt, dt), &zero, &mut out)
                .unwrap();
            monitors = out.split_off(4 * n);
            if w % 2 == 1 {
                accepted.clear();
                server
                    .handle(&Command::Accept { window: w }, &[], &mut accepted)
                    .unwrap();
                assert_eq!(accepted, monitors);
            }
        }
        out.clear();
        server.handle(&Command::Finish, &[], &mut out).unwrap();
        assert_eq!(out, vec![server.solid().size() as f64]);
        (monitors[1], work)
    }

    /// Both plates behind the same server: CSM3 from rest for 0.1 s (20 windows of 5 ms),
    /// u_y(A) of the SPH plate within 3 % of the FEM plate's (the free fall of the tip,
    /// −½ g t² = −10 mm, plus the first bending; CSM3 tests in fluid-sph and solid-fem check
    /// the full oscillation).
    #[test]
    fn fem_and_sph_plates_serve_the_same_protocol() {
        let case = csm3();
        let fem = FemSolid::new(&FemParams::from_case(&case).unwrap()).unwrap();
        let sph = TlsphSolid::new(&SphSolidParams::from_case(&case).unwrap()).unwrap();
        let sub_steps = (5e-3 / sph.plate().max_time_step()).ceil();
        let (uy_fem, newton) = exercise(fem, 20, 5e-3);
        let (uy_sph, work) = exercise(sph, 20, 5e-3);
        assert!(
            newton >= 3.0,
            "three advances of window 0: {newton} Newton iterations"
        );
        assert_eq!(work, 3.0 * sub_steps, "three advances of window 0");
        assert!(uy_fem < -5e-3, "u_y(A) = {uy_fem}");
        assert!(
            (uy_sph / uy_fem - 1.0).abs() < 0.03,
            "u_y(A): SPH {uy_sph}, FEM {uy_fem}"
        );
    }
}

//! The participant side of a coupled run: the FEM plate (or the SPH plate) and the SPH fluid as
//! servers of the coupling protocol, each in its own process
//! (`fsi participant solid-fem|solid-sph|fluid-sph --serve`).
//!
//! Payload conventions of the FSI protocol (all flat `f64` slices, n interface points):
//!
//! | command | to the fluid: input → reply | to the solid: input → reply |
//! |---|---|---|
//! | `Setup` | – → points `[X₀, Y₀, X₁, Y₁, …]` (2n, material coordinates) | points (2n) → `[dofs]` |
//! | `Advance` | interface data `[u (2n), v (2n)]` at the window end → window-averaged point forces (2n), then `[drag, lift, fluid steps]` | point forces (2n) → `[u (2n), v (2n)]`, then `[u_x(A), u_y(A), Newton iterations]` |
//! | `Accept` (optional, see below) | – → `[drag, lift, fluid steps]` | – → `[u_x(A), u_y(A), Newton iterations]` |
//! | `Write` | – → – (a `.vtp` snapshot) | – → – (a `.vtu` snapshot) |
//! | `Finish` | – → `[fluid particles, fluid steps]` | – → `[dofs]` |
//!
//! Both keep the state at the start of the window (taken at its first `Advance`, iteration 0)
//! and go back to it, bit for bit, when an `Advance` of the same window with iteration k ≥ 1
//! arrives: a sub-iteration is one request to each participant. The three values after the
//! interface data of an `Advance` reply are the window's monitors as of that iteration; the
//! coupler keeps those of the iteration it accepts. The window is committed by the next
//! request that is not an `Advance` of it ([`WindowStart::open_other_than`]), so a window of
//! k sub-iterations costs 2k requests (protocol version 4; 2k + 2 with the `Accept` round
//! trips of version 3).
//!
//! Restart (`Save`/`Load`, reply `[bytes written]` / `[]`): every participant implements
//! [`DiskCheckpoint`] (its state between windows as one serde type) and answers the two
//! commands with [`RestartFiles::save`] and [`RestartFiles::load`], which write and read
//! `RUN/checkpoint/NAME-WINDOW.bin` in the container of [`crate::checkpoint`].
//!
//! The SPH plate (`solid-sph`, [`solid_sph`]) answers with the same payloads
//! ([`solid_server`]): its particle count where the FEM plate gives `[dofs]`, its explicit
//! sub-steps of the window where the FEM plate gives Newton iterations, a `.vtp` snapshot.

pub mod fluid;
pub mod solid;
pub mod solid_server;

pub mod solid_sph;

use std::path::PathBuf;

use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::transport::HandlerError;

/// The state a participant keeps at the start of the window it is advancing, and the
/// protocol's rule around it (protocol version 4): iteration 0 of a new window saves the
/// state, iteration k ≥ 1 of the same window goes back to it, and any other request (the next
/// window's iteration 0, `Accept`, `Write`, `Save`, `Load`, `Finish`) first commits it
/// ([`Self::open_other_than`]). Shared by the fluid and the solid servers.
#[derive(Debug)]
pub struct WindowStart<C>(Option<(u64, C)>);

impl<C> Default for WindowStart<C> {
    fn default() -> Self {
        Self(None)
    }
}

impl<C> WindowStart<C> {
    /// Before the `Advance` of `window`, `iteration`, starting at `t` (s): for k = 0 of a new
    /// window, checks that the participant (`who`) is at `now` = t and keeps `checkpoint()`,
    /// returning `None`; for k ≥ 1 of the open window returns the kept state, to be restored.
    /// A repeated k = 0, or k ≥ 1 of a window never advanced, is an error.
    pub fn begin(
        &mut self,
        window: u64,
        iteration: u64,
        t: f64,
        now: f64,
        who: &str,
        checkpoint: impl FnOnce() -> C,
    ) -> Result<Option<&C>, HandlerError> {
        match self.0 {
            Some((w, _)) if w == window => {
                if iteration == 0 {
                    return Err(HandlerError::solver(format!(
                        "window {window} was already advanced: a repeated `advance` must carry \
                         iteration ≥ 1 (which starts again from the window's start)"
                    )));
                }
                Ok(self.0.as_ref().map(|(_, c)| c))
            }
            _ if iteration > 0 => Err(HandlerError::solver(format!(
                "iteration {iteration} of window {window}, which was never advanced (iteration 0 comes first)"
            ))),
            _ => {
                if (now - t).abs() > 1e-9 * t.abs().max(1.0) {
                    return Err(HandlerError::solver(format!(
                        "window {window} starts at t = {t} s but the {who} is at {now} s"
                    )));
                }
                self.0 = Some((window, checkpoint()));
                Ok(None)
            }
        }
    }

    /// The open window, if `cmd` is anything but an `Advance` of it: the window the
    /// participant must commit (implicit accept) before it handles `cmd`.
    pub fn open_other_than(&self, cmd: &crate::protocol::Command) -> Option<u64> {
        use crate::protocol::Command;
        match (self.0.as_ref(), cmd) {
            (Some((w, _)), Command::Advance { window, .. }) if window == w => None,
            (Some((w, _)), _) => Some(*w),
            (None, _) => None,
        }
    }

    /// The window is over (committed) or the state was replaced (restart load).
    pub fn close(&mut self) {
        self.0 = None;
    }

    /// An error if a window is open: restart files are written only between windows.
    pub fn check_between_windows(&self) -> Result<(), HandlerError> {
        match &self.0 {
            Some((w, _)) => Err(HandlerError::solver(format!(
                "save requested inside window {w} (only between windows)"
            ))),
            None => Ok(()),
        }
    }
}

/// A participant's state between windows on disk (restart). `save_state` is called only
/// between windows (after the window is committed, before the next `Advance`); `load_state`
/// after `Setup`.
/// The state must hold everything the participant's next window depends on (solver state,
/// the interface kinematics it interpolates from, output counters and series), so that a
/// resumed run continues bit for bit.
pub trait DiskCheckpoint {
    /// The serialized state.
    type State: Serialize + DeserializeOwned;

    /// The state now.
    fn save_state(&self) -> Result<Self::State, HandlerError>;

    /// Replaces the state (check that it fits, e.g. particle counts; error otherwise).
    fn load_state(&mut self, state: Self::State) -> Result<(), HandlerError>;
}

/// Where and under which name and case a participant keeps its restart files.
#[derive(Debug, Clone)]
pub struct RestartFiles {
    /// The run directory.
    pub run_dir: PathBuf,
    /// The participant's name (file prefix and writer tag).
    pub name: String,
    /// Hash of the case it runs.
    pub case_hash: u64,
}

impl RestartFiles {
    /// Answers `Save { window, t }`: writes `p`'s state atomically and replies its size.
    pub fn save<P: DiskCheckpoint>(
        &self,
        p: &P,
        window: u64,
        t: f64,
        output: &mut Vec<f64>,
    ) -> Result<(), HandlerError> {
        let state = p.save_state()?;
        let path = crate::checkpoint::participant_file(&self.run_dir, &self.name, window);
        let header = crate::checkpoint::FileHeader {
            writer: self.name.clone(),
            case_hash: self.case_hash,
            window,
            t,
        };
        let bytes = crate::checkpoint::write_file(&path, &header, &state)
            .map_err(|e| HandlerError::solver(e.to_string()))?;
        output.push(bytes as f64);
        Ok(())
    }

    /// Answers `Load { window, t }`: reads the restart file of that window into `p`.
    pub fn load<P: DiskCheckpoint>(
        &self,
        p: &mut P,
        window: u64,
        t: f64,
    ) -> Result<(), HandlerError> {
        let state = crate::checkpoint::read_participant(
            &self.run_dir,
            &self.name,
            self.case_hash,
            window,
            t,
        )
        .map_err(|e| HandlerError::solver(e.to_string()))?;
        p.load_state(state)
    }
}

/// The participant names used on the transport.
pub const FLUID: &str = "fluid-sph";
/// See [`FLUID`].
pub const SOLID: &str = "solid-fem";
/// The total-Lagrangian SPH plate, in place of [`SOLID`] (`--solid sph`, `solid.model = "sph"`).
pub const SOLID_SPH: &str = "solid-sph";

/// Values per interface point in the interface vector (u_x, u_y, v_x, v_y).
pub const INTERFACE_VALUES_PER_POINT: usize = 4;

/// Pairs `[a, b, c, d, …]` → `[[a, b], [c, d], …]`.
pub(crate) fn to_pairs(flat: &[f64]) -> Result<Vec<[f64; 2]>, HandlerError> {
    if !flat.len().is_multiple_of(2) {
        return Err(HandlerError::solver(format!(
            "payload of {} values is not a list of 2D vectors",
            flat.len()
        )));
    }
    Ok(flat.chunks_exact(2).map(|c| [c[0], c[1]]).collect())
}

/// `[[a, b], …]` appended to `out` as `[a, b, …]`.
pub(crate) fn push_pairs(pairs: &[[f64; 2]], out: &mut Vec<f64>) {
    out.reserve(2 * pairs.len());
    for p in pairs {
        out.extend_from_slice(p);
    }
}

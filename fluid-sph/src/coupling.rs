//! Driven bodies for partitioned coupling (DESIGN §4–5): the boundary particles of a body are
//! moved from outside, the fluid advances a coupling window in its own steps with the body
//! kinematics interpolated linearly in time between the window's start and end states, and
//! returns window-averaged forces per particle, F̄_p = (1/Δt_w) ∫ F_p dt. The whole fluid state
//! can be checkpointed and restored in memory for implicit sub-iterations.

use crate::SphError;
use crate::geometry::BodyMotion;
use crate::kernel::Kernel;
use crate::solver::{Accumulator, FluidSolver, FluidState};

/// A boundary particle of a driven body in material (reference) coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InterfacePoint {
    /// Material position X \[m\].
    pub x: [f64; 2],
    /// Volume (area per unit depth) \[m²\].
    pub volume: f64,
}

/// Positions, velocities and accelerations of a driven body's particles, in the order of
/// [`FluidSolver::interface_points`].
#[derive(Clone, Debug, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct BodyKinematics {
    /// Positions x \[m\].
    pub pos: Vec<[f64; 2]>,
    /// Velocities [m/s].
    pub vel: Vec<[f64; 2]>,
    /// Accelerations [m/s²].
    pub acc: Vec<[f64; 2]>,
}

/// Window-averaged fluid forces on a driven body.
#[derive(Clone, Debug, PartialEq)]
pub struct WindowForces {
    /// Per particle, interface-point order [N/m].
    pub per_particle: Vec<[f64; 2]>,
    /// The viscous part of `per_particle` (the pair viscous force of the fluid–wall pairs; the
    /// rest is the pressure part) [N/m]. For diagnostics that split the fluid's work on a body.
    pub per_particle_viscous: Vec<[f64; 2]>,
    /// Their sum [N/m].
    pub total: [f64; 2],
    /// Window-averaged force on every body, in the order of `bodies()` [N/m] (drag and lift
    /// of the whole obstacle are the sum over the tracked bodies).
    pub bodies: Vec<[f64; 2]>,
    /// Fluid steps taken in the window.
    pub steps: u64,
}

#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
struct Window {
    t0: f64,
    t1: f64,
    start: BodyKinematics,
    end: BodyKinematics,
}

/// Kinematics windows of the driven bodies.
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
pub(crate) struct DrivenBodies {
    windows: Vec<Option<Window>>,
}

impl DrivenBodies {
    pub(crate) fn new(n_bodies: usize) -> Self {
        Self {
            windows: vec![None; n_bodies],
        }
    }

    /// Number of bodies it has a slot for.
    pub(crate) fn n_bodies(&self) -> usize {
        self.windows.len()
    }

    /// Set the boundary particles of every driven body to its kinematics at time `t`.
    /// Returns whether anything moved.
    pub(crate) fn apply(
        &self,
        st: &mut FluidState,
        ranges: &[std::ops::Range<usize>],
        t: f64,
    ) -> bool {
        if self.windows.iter().all(|w| w.is_none()) {
            return false;
        }
        for k in 0..st.wall_pos.len() {
            let b = st.wall_body[k] as usize;
            let Some(w) = &self.windows[b] else { continue };
            let s = if w.t1 > w.t0 {
                ((t - w.t0) / (w.t1 - w.t0)).clamp(0.0, 1.0)
            } else {
                1.0
            };
            let q = st.wall_original[k] as usize - ranges[b].start;
            let lerp =
                |a: [f64; 2], b: [f64; 2]| [a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1])];
            st.wall_pos[k] = lerp(w.start.pos[q], w.end.pos[q]);
            st.wall_vel[k] = lerp(w.start.vel[q], w.end.vel[q]);
            st.wall_acc[k] = lerp(w.start.acc[q], w.end.acc[q]);
        }
        true
    }
}

/// An in-memory copy of the whole fluid state (serializable for restart files, see
/// [`crate::checkpoint_io`]).
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct FluidCheckpoint {
    pub(crate) state: FluidState,
    pub(crate) driven: DrivenBodies,
}

impl FluidCheckpoint {
    /// Re-expresses the saved state for the sound speed `c0_to` [m/s] instead of `c0_from`,
    /// keeping its pressure field.
    ///
    /// With the linear equation of state p = c0² (ρ − ρ0) + p_b, the same pressure at the new
    /// sound speed c0' needs ρ' − ρ0 = (c0 / c0')² (ρ − ρ0); dρ/dt is scaled by the same factor
    /// (at a given flow the continuity pass' ∇·u falls as 1/c0²). Velocities, positions and
    /// boundary kinematics are unchanged. Without this a changed c0 would turn the saved
    /// density field into a pressure (c0'/c0)² times the flow's, an acoustic shock at the
    /// first step. Used by `fsi run --fork-from` with another `fluid.sound_speed`.
    pub fn rescale_sound_speed(&mut self, rho0: f64, c0_from: f64, c0_to: f64) {
        let factor = (c0_from / c0_to).powi(2);
        for (rho, drho) in self.state.rho.iter_mut().zip(&mut self.state.drho) {
            *rho = rho0 + (*rho - rho0) * factor;
            *drho *= factor;
        }
    }
}

impl<K: Kernel> FluidSolver<K> {
    fn driven_body(&self, body: usize) -> Result<std::ops::Range<usize>, SphError> {
        match self.bodies.get(body) {
            Some(b) if b.motion == BodyMotion::Driven => Ok(self.body_ranges[body].clone()),
            Some(b) => Err(SphError::Interface(format!(
                "body {body} ({}) is not driven",
                b.name
            ))),
            None => Err(SphError::Interface(format!("no body {body}"))),
        }
    }

    /// Index of the first body with the given name.
    pub fn body_index(&self, name: &str) -> Option<usize> {
        self.bodies.iter().position(|b| b.name == name)
    }

    /// The driven body's boundary particles in material coordinates with their volumes (the
    /// positions at construction), in a fixed order used by all other interface calls.
    pub fn interface_points(&self, body: usize) -> Result<Vec<InterfacePoint>, SphError> {
        let range = self.driven_body(body)?;
        let st = &self.state;
        let mut pts = vec![
            InterfacePoint {
                x: [0.0; 2],
                volume: 0.0
            };
            range.len()
        ];
        for k in 0..st.wall_pos.len() {
            let o = st.wall_original[k] as usize;
            if range.contains(&o) {
                pts[o - range.start] = InterfacePoint {
                    x: self.wall_reference[o],
                    volume: st.wall_vol[k],
                };
            }
        }
        Ok(pts)
    }

    /// Set the kinematics of a driven body at the start (`t0`, normally the current time) and
    /// end (`t1`) of the next window; in between they are interpolated linearly in time.
    pub fn set_body_kinematics(
        &mut self,
        body: usize,
        t0: f64,
        start: BodyKinematics,
        t1: f64,
        end: BodyKinematics,
    ) -> Result<(), SphError> {
        let range = self.driven_body(body)?;
        let n = range.len();
        for (what, k) in [("start", &start), ("end", &end)] {
            if k.pos.len() != n || k.vel.len() != n || k.acc.len() != n {
                return Err(SphError::Interface(format!(
                    "{what} kinematics of body {body} have {}/{}/{} entries, expected {n}",
                    k.pos.len(),
                    k.vel.len(),
                    k.acc.len()
                )));
            }
            if k.pos
                .iter()
                .chain(&k.vel)
                .chain(&k.acc)
                .any(|v| !(v[0].is_finite() && v[1].is_finite()))
            {
                return Err(SphError::Interface(format!(
                    "{what} kinematics of body {body} are not finite"
                )));
            }
        }
        if t1.is_nan() || t0.is_nan() || t1 < t0 {
            return Err(SphError::Interface(format!(
                "window end {t1} before start {t0}"
            )));
        }
        self.driven.windows[body] = Some(Window { t0, t1, start, end });
        // apply at the current time so the state is consistent before the first step
        let t = self.state.t;
        self.driven.apply(&mut self.state, &self.body_ranges, t);
        self.resort_walls();
        Ok(())
    }

    /// Advance one coupling window of length `dt_window` \[s\] with stable sub-steps and return
    /// the window-averaged forces on `body`.
    pub fn advance_window(
        &mut self,
        body: usize,
        dt_window: f64,
    ) -> Result<WindowForces, SphError> {
        let range = self.driven_body(body)?;
        if !(dt_window.is_finite() && dt_window > 0.0) {
            return Err(SphError::Interface(format!(
                "window length {dt_window} must be positive"
            )));
        }
        let nw = self.state.wall_pos.len();
        self.accumulator = Some(Accumulator {
            duration: 0.0,
            wall_impulse: vec![[0.0; 2]; nw],
            wall_impulse_viscous: vec![[0.0; 2]; nw],
            body_impulse: vec![[0.0; 2]; self.bodies.len()],
        });
        let steps0 = self.state.step;
        let t_end = self.state.t + dt_window;
        let result = self.advance_to(t_end);
        let acc = self.accumulator.take().unwrap_or_default();
        result?;
        let inv = if acc.duration > 0.0 {
            1.0 / acc.duration
        } else {
            0.0
        };
        // the body's slice of a per-boundary-particle impulse, divided by the window's duration
        let window_average = |impulse: &[[f64; 2]]| -> Vec<[f64; 2]> {
            impulse[range.clone()]
                .iter()
                .map(|f| [f[0] * inv, f[1] * inv])
                .collect()
        };
        let per_particle = window_average(&acc.wall_impulse);
        let per_particle_viscous = window_average(&acc.wall_impulse_viscous);
        let total = [
            acc.body_impulse[body][0] * inv,
            acc.body_impulse[body][1] * inv,
        ];
        let bodies = acc
            .body_impulse
            .iter()
            .map(|f| [f[0] * inv, f[1] * inv])
            .collect();
        Ok(WindowForces {
            per_particle,
            per_particle_viscous,
            total,
            bodies,
            steps: self.state.step - steps0,
        })
    }

    /// Gauge weights q_p of a driven body's particles on the current state, in interface-point
    /// order: the force that a uniform unit pressure added to the whole fluid would add to each
    /// (`View::wall_gauge_weights` in `delta_plus_sph`) [N/m per Pa]. Σ_p q_p · Δx_p over a
    /// cycle is the work per pascal of gauge that the discrete wall force does on a moving
    /// body, which the continuum does not (∮ n dS = 0 and the plate keeps its area).
    pub fn gauge_weights(&self, body: usize) -> Result<Vec<[f64; 2]>, SphError> {
        let range = self.driven_body(body)?;
        let nw = self.state.wall_pos.len();
        let tracked: Vec<bool> = (0..nw)
            .map(|k| range.contains(&(self.state.wall_original[k] as usize)))
            .collect();
        let mut q = vec![[0.0; 2]; nw];
        self.install(|| self.view().wall_gauge_weights(&tracked, &mut q));
        let mut out = vec![[0.0; 2]; range.len()];
        for (k, qk) in q.iter().enumerate() {
            let o = self.state.wall_original[k] as usize;
            if range.contains(&o) {
                out[o - range.start] = *qk;
            }
        }
        Ok(out)
    }

    /// Copy the whole fluid state (particles, buffers, boundary kinematics, counters).
    pub fn checkpoint(&self) -> FluidCheckpoint {
        FluidCheckpoint {
            state: self.state.clone(),
            driven: self.driven.clone(),
        }
    }

    /// Go back to a checkpoint.
    pub fn restore(&mut self, cp: &FluidCheckpoint) {
        self.state = cp.state.clone();
        self.driven = cp.driven.clone();
    }
}

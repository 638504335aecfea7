//! Explicit kick–drift–kick (velocity Verlet / leapfrog) sub-stepping of the plate across a
//! window with the external forces held constant.
//!
//! ```text
//! v ← e^{−c Δt/2} v;  v ← v + ½Δt a(x);  x ← x + Δt v;  a ← (f^int(x) + f^ext)/m;
//! v ← v + ½Δt a;      v ← e^{−c Δt/2} v
//! ```
//!
//! Second order and symplectic for `c = 0` (Verlet 1967; Hairer, Lubich & Wanner, Acta
//! Numerica 12 (2003) 399), the scheme of SPHinXsys' and TrixiParticles' solids. `c > 0` is the
//! mass-proportional damping of [`super::dynamic_relaxation`] (applied exactly, symmetric
//! split). A window of length `T` takes `n = ⌈T/Δt_max⌉` equal sub-steps. The acceleration is
//! recomputed at the start of every window with that window's forces, so a window's result
//! depends only on the state and the forces given to it (restart and restore are
//! bit-identical).

use super::error::TlsphError;
use super::st_venant_kirchhoff::Material;
use super::tlsph_plate::{ForceWorkspace, TlsphPlate};
use crate::kernel::Kernel;

/// The plate's dynamic state (all particles; clamped ones stay at `X` with zero velocity).
/// Displacements rather than positions are stored, so that the differences `u_b − u_a` in `F`
/// carry no round-off of the absolute coordinates.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PlateState {
    /// Time \[s\].
    pub t: f64,
    /// Displacements `u_a = x_a − X_a` \[m\].
    pub u: Vec<[f64; 2]>,
    /// Velocities [m/s].
    pub v: Vec<[f64; 2]>,
    /// Accelerations at `t` under the last window's forces [m/s²].
    pub a: Vec<[f64; 2]>,
}

impl PlateState {
    /// At rest in the reference configuration at `t = 0`, with `a = g` on the free particles
    /// (the undeformed plate carries no stress).
    pub fn at_rest<K: Kernel, M: Material>(plate: &TlsphPlate<K, M>) -> Self {
        let g = plate.params().material.gravity;
        Self {
            t: 0.0,
            u: vec![[0.0; 2]; plate.n_particles()],
            v: vec![[0.0; 2]; plate.n_particles()],
            a: (0..plate.n_particles())
                .map(|a| if plate.is_clamped(a) { [0.0; 2] } else { g })
                .collect(),
        }
    }

    /// Current positions `x_a = X_a + u_a` \[m\].
    pub fn positions<K: Kernel, M: Material>(&self, plate: &TlsphPlate<K, M>) -> Vec<[f64; 2]> {
        self.u
            .iter()
            .zip(plate.reference_positions())
            .map(|(u, x0)| [x0[0] + u[0], x0[1] + u[1]])
            .collect()
    }

    /// Kinetic energy `½ Σ m_a |v_a|²` [J/m].
    pub fn kinetic_energy<K: Kernel, M: Material>(&self, plate: &TlsphPlate<K, M>) -> f64 {
        0.5 * self
            .v
            .iter()
            .zip(plate.masses())
            .map(|(v, m)| m * (v[0] * v[0] + v[1] * v[1]))
            .sum::<f64>()
    }
}

/// Counters of one `advance`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AdvanceReport {
    /// Sub-steps taken.
    pub substeps: usize,
    /// Their length \[s\].
    pub dt: f64,
}

/// The integrator's scratch space.
#[derive(Debug, Clone)]
pub struct VelocityVerlet {
    workspace: ForceWorkspace,
    force: Vec<[f64; 2]>,
}

impl VelocityVerlet {
    /// Scratch sized for `plate`.
    pub fn new<K: Kernel, M: Material>(plate: &TlsphPlate<K, M>) -> Self {
        Self {
            workspace: plate.workspace(),
            force: vec![[0.0; 2]; plate.n_particles()],
        }
    }

    /// `F_a`, `P_a` of the last force evaluation.
    pub fn workspace(&self) -> &ForceWorkspace {
        &self.workspace
    }

    /// `a = (f^int(u) + f^ext)/m` on free particles, 0 on clamped ones.
    pub fn accelerations<K: Kernel, M: Material>(
        &mut self,
        plate: &TlsphPlate<K, M>,
        u: &[[f64; 2]],
        external: &[[f64; 2]],
        a: &mut [[f64; 2]],
    ) {
        plate.internal_forces(u, &mut self.workspace, &mut self.force);
        let m = plate.masses();
        for i in 0..plate.n_free() {
            a[i] = [
                (self.force[i][0] + external[i][0]) / m[i],
                (self.force[i][1] + external[i][1]) / m[i],
            ];
        }
        for ai in a.iter_mut().skip(plate.n_free()) {
            *ai = [0.0; 2];
        }
    }

    /// Advances `state` by `window` \[s\] under the per-particle external forces `external`
    /// [N/m] (body forces included) with damping `damping` [1/s] (0 for dynamics).
    pub fn advance<K: Kernel, M: Material>(
        &mut self,
        plate: &TlsphPlate<K, M>,
        state: &mut PlateState,
        window: f64,
        external: &[[f64; 2]],
        damping: f64,
    ) -> Result<AdvanceReport, TlsphError> {
        if !(window.is_finite() && window > 0.0) {
            return Err(TlsphError::InvalidWindow(window));
        }
        let n_sub = ((window / plate.max_time_step()) * (1.0 - 1e-12))
            .ceil()
            .max(1.0) as usize;
        let dt = window / n_sub as f64;
        let half = 0.5 * dt;
        let decay = (-damping * half).exp();
        let nf = plate.n_free();
        let t0 = state.t;
        self.accelerations(plate, &state.u, external, &mut state.a);
        for _ in 0..n_sub {
            for i in 0..nf {
                let (v, a) = (&mut state.v[i], state.a[i]);
                v[0] = decay * v[0] + half * a[0];
                v[1] = decay * v[1] + half * a[1];
                state.u[i][0] += dt * v[0];
                state.u[i][1] += dt * v[1];
            }
            self.accelerations(plate, &state.u, external, &mut state.a);
            for i in 0..nf {
                let (v, a) = (&mut state.v[i], state.a[i]);
                v[0] = decay * (v[0] + half * a[0]);
                v[1] = decay * (v[1] + half * a[1]);
            }
        }
        state.t = t0 + window;
        check_state(plate, state)?;
        Ok(AdvanceReport {
            substeps: n_sub,
            dt,
        })
    }
}

/// Non-finite values, or a particle farther than the plate length from its reference
/// position, are a blow-up.
fn check_state<K: Kernel, M: Material>(
    plate: &TlsphPlate<K, M>,
    state: &PlateState,
) -> Result<(), TlsphError> {
    let limit = plate.params().geometry.length;
    let x0 = plate.reference_positions();
    let nf = plate.n_free();
    for (i, (&u, &v)) in state.u[..nf].iter().zip(&state.v[..nf]).enumerate() {
        let what =
            if !(u[0].is_finite() && u[1].is_finite() && v[0].is_finite() && v[1].is_finite()) {
                Some("non-finite position or velocity".to_owned())
            } else if u[0].hypot(u[1]) > limit {
                Some(format!(
                    "displacement {:.3e} m exceeds the plate length",
                    u[0].hypot(u[1])
                ))
            } else {
                None
            };
        if let Some(what) = what {
            return Err(TlsphError::BlowUp {
                t: state.t,
                index: i,
                x: x0[i][0],
                y: x0[i][1],
                what,
            });
        }
    }
    Ok(())
}

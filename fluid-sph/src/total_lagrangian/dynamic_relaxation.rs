//! Static equilibrium by damped dynamics (dynamic relaxation: Otter, *Computations for
//! prestressed concrete reactor pressure vessels using dynamic relaxation*, Nucl. Struct. Eng.
//! 1 (1965) 61; Underwood, in *Computational Methods for Transient Analysis*, North-Holland
//! 1983, ch. 5).
//!
//! The plate is integrated from rest with the full load and mass-proportional damping
//! `c = 2 ζ ω₁` ([`super::params::RelaxationParams`]; ζ = 1 damps the first bending mode
//! critically, every other mode decays at the same rate `c/2`) until the residual
//! acceleration `r = RMS_a |(f_a^int + f_a^ext)/m_a|` over the free particles is below
//! `tolerance · |g|`. At that point the undamped residual force is the static imbalance, so the
//! state is the discrete static solution to that tolerance, independent of the damping path
//! (St.Venant–Kirchhoff under a dead load has a unique equilibrium at these loads).

use super::error::TlsphError;
use super::params::RelaxationParams;
use super::st_venant_kirchhoff::Material;
use super::tlsph_plate::TlsphPlate;
use super::velocity_verlet::{PlateState, VelocityVerlet};
use crate::kernel::Kernel;

/// What a relaxation did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RelaxationReport {
    /// Simulated relaxation time \[s\].
    pub time: f64,
    /// Time steps taken.
    pub steps: usize,
    /// Final residual `r / |g|` (dimensionless).
    pub residual: f64,
    /// Damping `c` [1/s].
    pub damping: f64,
}

/// Relaxes `state` under the per-particle external forces `external` [N/m] (body forces
/// included), checking the residual every `check_interval` \[s\].
pub fn relax<K: Kernel, M: Material>(
    plate: &TlsphPlate<K, M>,
    integrator: &mut VelocityVerlet,
    state: &mut PlateState,
    external: &[[f64; 2]],
    params: &RelaxationParams,
    check_interval: f64,
) -> Result<RelaxationReport, TlsphError> {
    let damping = 2.0 * params.damping_ratio * plate.first_bending_frequency();
    let nf = plate.n_free();
    let m = plate.masses();
    let g = plate.params().material.gravity;
    let mut scale = g[0].hypot(g[1]);
    if scale == 0.0 {
        let s: f64 = (0..nf)
            .map(|i| (external[i][0] / m[i]).powi(2) + (external[i][1] / m[i]).powi(2))
            .sum();
        scale = (s / nf.max(1) as f64).sqrt();
    }
    if scale == 0.0 {
        return Ok(RelaxationReport {
            time: 0.0,
            steps: 0,
            residual: 0.0,
            damping,
        });
    }
    let t0 = state.t;
    let mut steps = 0;
    loop {
        let report = integrator.advance(plate, state, check_interval, external, damping)?;
        steps += report.substeps;
        let r2: f64 = state.a[..nf]
            .iter()
            .map(|a| a[0] * a[0] + a[1] * a[1])
            .sum();
        let residual = (r2 / nf as f64).sqrt() / scale;
        let time = state.t - t0;
        if residual <= params.tolerance {
            return Ok(RelaxationReport {
                time,
                steps,
                residual,
                damping,
            });
        }
        if time >= params.max_time {
            return Err(TlsphError::NotConverged {
                time,
                residual,
                tolerance: params.tolerance,
            });
        }
    }
}

//! Time-step limits of weakly compressible SPH (Monaghan 1992; Morris, Fox & Zhu 1997):
//!
//! Δt = min( C_a h/(c0 + |v|max),  C_ν h²/ν,  C_f √(h/|a|max) ).

use crate::params::FluidParams;

/// The three limits \[s\] and their minimum.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimeStepLimits {
    /// Acoustic limit \[s\].
    pub acoustic: f64,
    /// Viscous limit \[s\] (∞ for ν = 0).
    pub viscous: f64,
    /// Force limit \[s\] (∞ for a = 0).
    pub force: f64,
}

impl TimeStepLimits {
    /// Limits for the current maximum speed and acceleration.
    pub fn new(p: &FluidParams, max_speed: f64, max_acc: f64) -> Self {
        let h = p.h();
        Self {
            acoustic: p.cfl_acoustic * h / (p.sound_speed + max_speed),
            viscous: if p.nu > 0.0 {
                p.cfl_viscous * h * h / p.nu
            } else {
                f64::INFINITY
            },
            force: if max_acc > 0.0 {
                p.cfl_force * (h / max_acc).sqrt()
            } else {
                f64::INFINITY
            },
        }
    }
    /// The step: the smallest limit.
    pub fn dt(&self) -> f64 {
        self.acoustic.min(self.viscous).min(self.force)
    }
}

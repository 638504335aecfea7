//! Constant under-relaxation of the coupling fixed point.
//!
//! `x_{k+1} = x_k + ω r_k = ω x̃_k + (1 − ω) x_k`, with `r_k = x̃_k − x_k`. For a linear
//! H(x) = A x + b with the eigenvalues λᵢ of A real and below 1, the iteration matrix
//! (1 − ω) I + ω A has eigenvalues 1 − ω (1 − λᵢ); the best constant is
//! ω_opt = 2 / (μ_min + μ_max) with μ = 1 − λ, giving the contraction
//! (μ_max − μ_min)/(μ_max + μ_min) (standard Richardson analysis; for the added-mass case see
//! Causin, Gerbeau & Nobile 2005, CMAME 194:4506).

use super::{Acceleration, CouplingError};

/// Constant relaxation with factor ω.
#[derive(Debug, Clone)]
pub struct ConstantRelaxation {
    omega: f64,
}

impl ConstantRelaxation {
    /// Relaxation with factor `omega`.
    pub fn new(omega: f64) -> Self {
        Self { omega }
    }
}

impl Acceleration for ConstantRelaxation {
    fn name(&self) -> &'static str {
        "constant"
    }

    fn next(
        &mut self,
        _k: usize,
        x: &[f64],
        x_tilde: &[f64],
        x_next: &mut [f64],
    ) -> Result<(), CouplingError> {
        let w = self.omega;
        for ((n, &xi), &ti) in x_next.iter_mut().zip(x).zip(x_tilde) {
            *n = xi + w * (ti - xi);
        }
        Ok(())
    }

    fn accept_window(&mut self) {}

    fn export_state(&self) -> super::AccelerationState {
        super::AccelerationState::Stateless
    }

    fn import_state(&mut self, state: super::AccelerationState) -> Result<(), CouplingError> {
        match state {
            super::AccelerationState::Stateless => Ok(()),
            other => Err(other.mismatch("constant relaxation")),
        }
    }

    fn last_omega(&self) -> Option<f64> {
        Some(self.omega)
    }
}

//! Aitken Δ² dynamic relaxation, exactly as preCICE's `AitkenAcceleration` (coupling.md §1).
//!
//! Vector form of Irons & Tuck (1969, IJNME 1:275) as used for FSI by Küttler & Wall (2008,
//! Comput. Mech. 43:61–72). With `r_k = x̃_k − x_k` over the primary fields:
//!
//! * k = 0: `ω_0 = sign(ω_last) · min(ω_init, |ω_last|)`, where ω_last is the last factor of
//!   the previous window (ω_init in the first window): ω is carried from window to window, its
//!   magnitude capped at ω_init, its sign kept;
//! * k ≥ 1: `ω_k = −ω_{k−1} · r_{k−1}ᵀ (r_k − r_{k−1}) / ‖r_k − r_{k−1}‖²`;
//! * update `x_{k+1} = x_k + ω_k r_k` on the whole vector (secondary fields too).
//!
//! No other bounds on ω (it may turn negative or exceed 1). Two guards that preCICE lacks,
//! both only for degenerate input: if `‖r_k − r_{k−1}‖ = 0` (the residual did not change) ω
//! is kept instead of dividing by zero; if the carried ω is zero or not finite, the window
//! starts again from ω_init (a zero ω would freeze the iteration for good).

use std::ops::Range;

use super::{Acceleration, AccelerationState, CouplingError, InterfaceLayout, gather};

/// Aitken relaxation state.
#[derive(Debug, Clone)]
pub struct Aitken {
    omega_init: f64,
    omega: f64,
    iteration: usize,
    primary: Vec<Range<usize>>,
    r_old: Vec<f64>,
    r_new: Vec<f64>,
    x_p: Vec<f64>,
    t_p: Vec<f64>,
}

impl Aitken {
    /// Aitken with initial factor `omega_init` for an interface of `layout`.
    pub fn new(omega_init: f64, layout: &InterfaceLayout) -> Self {
        Self {
            omega_init,
            omega: omega_init,
            iteration: 0,
            primary: layout.primary_ranges(),
            r_old: Vec::new(),
            r_new: Vec::new(),
            x_p: Vec::new(),
            t_p: Vec::new(),
        }
    }

    /// The current factor (the last one used, or ω_init before the first iteration).
    pub fn omega(&self) -> f64 {
        self.omega
    }
}

impl Acceleration for Aitken {
    fn name(&self) -> &'static str {
        "aitken"
    }

    fn next(
        &mut self,
        _k: usize,
        x: &[f64],
        x_tilde: &[f64],
        x_next: &mut [f64],
    ) -> Result<(), CouplingError> {
        gather(&self.primary, x, &mut self.x_p);
        gather(&self.primary, x_tilde, &mut self.t_p);
        self.r_new.clear();
        self.r_new
            .extend(self.t_p.iter().zip(&self.x_p).map(|(t, x)| t - x));
        if self.iteration == 0 {
            let last = self.omega;
            self.omega = if last.is_finite() && last != 0.0 {
                last.signum() * self.omega_init.min(last.abs())
            } else {
                self.omega_init
            };
        } else {
            // Δr = r_k − r_{k−1}; ω_k = −ω_{k−1} r_{k−1}·Δr / Δr·Δr.
            let mut num = 0.0;
            let mut den = 0.0;
            for (rn, ro) in self.r_new.iter().zip(&self.r_old) {
                let d = rn - ro;
                num += ro * d;
                den += d * d;
            }
            if den > 0.0 {
                self.omega = -self.omega * num / den;
            }
        }
        if !self.omega.is_finite() {
            return Err(CouplingError::NonFinite(format!(
                "Aitken factor ω = {} at iteration {}",
                self.omega, self.iteration
            )));
        }
        let w = self.omega;
        for ((n, &xi), &ti) in x_next.iter_mut().zip(x).zip(x_tilde) {
            *n = xi + w * (ti - xi);
        }
        std::mem::swap(&mut self.r_old, &mut self.r_new);
        self.iteration += 1;
        Ok(())
    }

    fn accept_window(&mut self) {
        self.iteration = 0;
    }

    fn last_omega(&self) -> Option<f64> {
        Some(self.omega)
    }

    fn export_state(&self) -> AccelerationState {
        AccelerationState::Aitken { omega: self.omega }
    }

    fn import_state(&mut self, state: AccelerationState) -> Result<(), CouplingError> {
        match state {
            AccelerationState::Aitken { omega } => {
                self.omega = omega;
                self.iteration = 0;
                Ok(())
            }
            other => Err(other.mismatch("Aitken")),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ω follows the formula inside a window and carries over, capped, with its sign.
    #[test]
    fn omega_rule_matches_precice() {
        let layout = InterfaceLayout::single(2);
        let mut a = Aitken::new(0.5, &layout);
        let mut next = [0.0; 2];
        // k = 0 of window 0: ω_init.
        a.next(0, &[0.0, 0.0], &[1.0, 2.0], &mut next).unwrap();
        assert_eq!(a.omega(), 0.5);
        assert_eq!(next, [0.5, 1.0]);
        // k = 1: r_0 = (1, 2), r_1 = x̃ − x.
        let x1 = next;
        let t1 = [0.2, 1.0];
        let r0 = [1.0, 2.0];
        let r1 = [t1[0] - x1[0], t1[1] - x1[1]];
        let d = [r1[0] - r0[0], r1[1] - r0[1]];
        let expect = -0.5 * (r0[0] * d[0] + r0[1] * d[1]) / (d[0] * d[0] + d[1] * d[1]);
        a.next(1, &x1, &t1, &mut next).unwrap();
        assert!((a.omega() - expect).abs() < 1e-15);
        // A factor above ω_init is capped at the next window's start...
        a.omega = 1.7;
        a.accept_window();
        a.next(0, &[0.0, 0.0], &[1.0, 1.0], &mut next).unwrap();
        assert_eq!(a.omega(), 0.5);
        // ... a small one is kept, and a negative one keeps its sign.
        a.omega = 0.03;
        a.accept_window();
        a.next(0, &[0.0, 0.0], &[1.0, 1.0], &mut next).unwrap();
        assert_eq!(a.omega(), 0.03);
        a.omega = -0.8;
        a.accept_window();
        a.next(0, &[0.0, 0.0], &[1.0, 1.0], &mut next).unwrap();
        assert_eq!(a.omega(), -0.5);
        assert_eq!(next, [-0.5, -0.5]);
    }

    /// Only the primary field enters ω; every field is relaxed with it.
    #[test]
    fn secondary_fields_follow_the_primary_factor() {
        let layout = InterfaceLayout::new(vec![
            super::super::Field {
                name: "d".into(),
                range: 0..1,
                primary: true,
                abs_tol: None,
            },
            super::super::Field {
                name: "v".into(),
                range: 1..2,
                primary: false,
                abs_tol: None,
            },
        ])
        .unwrap();
        let mut a = Aitken::new(0.5, &layout);
        let mut next = [0.0; 2];
        a.next(0, &[0.0, 0.0], &[1.0, 100.0], &mut next).unwrap();
        a.next(1, &next.clone(), &[0.8, -50.0], &mut next).unwrap();
        // Scalar primary: the Aitken step is the secant step, ω = −0.5·1·(0.3−1)/0.49.
        let expect = -0.5 * (1.0 * (0.3 - 1.0)) / ((0.3f64 - 1.0) * (0.3 - 1.0));
        assert!((a.omega() - expect).abs() < 1e-14);
        assert!((next[1] - (50.0 + expect * (-50.0 - 50.0))).abs() < 1e-12);
    }
}

//! Full Newton–Raphson on a discrete balance `R(x) = 0` over the free dofs, with the consistent
//! Jacobian refactorised at every iteration.
//!
//! Convergence (after at least one update, so that `x = 0` with `R = 0` is handled):
//!
//! * `‖R‖₂ ≤ rtol · scale`, where `scale = max(‖f_ext‖₂, ‖f_int‖₂, ‖M a‖₂)` is supplied by the
//!   system (the terms whose sum is R, so the test measures the cancellation), **or**
//! * `‖Δx‖∞ ≤ du_rtol · max(‖x‖∞, length)`, with `length` a characteristic length (the plate
//!   thickness), which also works when `x` and the load are zero.
//!
//! The first iterate may overshoot (the residual can grow by 10³ before collapsing), so there is
//! no "residual must decrease" guard.

use std::time::{Duration, Instant};

use faer::sparse::SparseColMat;

use crate::linear_solver::{CholeskyVariant, Factorization, LinearSolverError, TangentSolver};
use crate::params::NewtonParams;

/// A nonlinear system on a fixed sparsity pattern.
pub trait NewtonSystem {
    /// Writes `R(x)` into `residual` and, if `jacobian` is given, overwrites the values of
    /// `∂R/∂x` on the fixed pattern. Returns the force scale of the relative test.
    fn evaluate(&mut self, x: &[f64], residual: &mut [f64], jacobian: Option<&mut [f64]>) -> f64;

    /// Characteristic length for the increment test at `x = 0` \[m\].
    fn length_scale(&self) -> f64;
}

/// Outcome of a converged solve.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct NewtonReport {
    /// Linear solves performed.
    pub iterations: usize,
    /// `‖R‖₂ / scale` at each evaluation (NaN-free).
    pub residual_history: Vec<f64>,
    /// Reasons of the Cholesky failures that fell back to LU, by iteration.
    pub lu_fallbacks: Vec<(usize, String)>,
}

/// Why Newton stopped without converging.
#[derive(Debug, Clone, PartialEq)]
pub enum NewtonFailure {
    /// Iteration limit reached, or the residual became non-finite.
    NotConverged {
        /// `‖R‖₂ / scale` at each evaluation.
        residual_history: Vec<f64>,
    },
    /// The Jacobian could not be factorised or gave a non-finite solution.
    Singular {
        /// `‖R‖₂ / scale` at each evaluation.
        residual_history: Vec<f64>,
        /// The solver's message.
        source: LinearSolverError,
    },
}

impl NewtonFailure {
    /// The residual history of the failed solve.
    pub fn residual_history(&self) -> &[f64] {
        match self {
            Self::NotConverged { residual_history }
            | Self::Singular {
                residual_history, ..
            } => residual_history,
        }
    }
}

/// Cumulated time spent evaluating the system (assembly).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct AssemblyTimings {
    /// Residual + Jacobian evaluations.
    pub assembly: Duration,
    /// Number of evaluations.
    pub evaluations: usize,
}

/// Buffers and the factorisation reused across all Newton solves on one pattern.
#[derive(Debug)]
pub struct NewtonWorkspace {
    /// The Jacobian on the fixed pattern.
    pub jacobian: SparseColMat<usize, f64>,
    /// The sparse solver (symbolic factorisation done once).
    pub solver: TangentSolver,
    residual: Vec<f64>,
    delta: Vec<f64>,
    timings: AssemblyTimings,
}

impl NewtonWorkspace {
    /// Analyses the pattern of `jacobian` once (default Cholesky kernel).
    pub fn new(jacobian: SparseColMat<usize, f64>) -> Result<Self, LinearSolverError> {
        Self::with_variant(jacobian, CholeskyVariant::default())
    }

    /// [`Self::new`] with a chosen Cholesky kernel.
    pub fn with_variant(
        jacobian: SparseColMat<usize, f64>,
        variant: CholeskyVariant,
    ) -> Result<Self, LinearSolverError> {
        let solver = TangentSolver::with_variant(jacobian.symbolic(), variant)?;
        let n = jacobian.ncols();
        Ok(Self {
            jacobian,
            solver,
            residual: vec![0.0; n],
            delta: vec![0.0; n],
            timings: AssemblyTimings::default(),
        })
    }

    /// Cumulated assembly time.
    pub fn assembly_timings(&self) -> AssemblyTimings {
        self.timings
    }

    /// Solves `R(x) = 0` from the initial guess in `x` (overwritten with the solution, also on
    /// failure).
    pub fn solve<S: NewtonSystem>(
        &mut self,
        system: &mut S,
        x: &mut [f64],
        params: &NewtonParams,
    ) -> Result<NewtonReport, NewtonFailure> {
        let mut report = NewtonReport::default();
        let length = system.length_scale();
        loop {
            let start = Instant::now();
            let scale = system.evaluate(x, &mut self.residual, Some(self.jacobian.val_mut()));
            self.timings.assembly += start.elapsed();
            self.timings.evaluations += 1;
            let norm = norm2(&self.residual);
            let relative = if scale > 0.0 { norm / scale } else { norm };
            report.residual_history.push(relative);
            if !norm.is_finite() {
                return Err(NewtonFailure::NotConverged {
                    residual_history: report.residual_history,
                });
            }
            if report.iterations > 0 && norm <= params.rtol * scale {
                return Ok(report);
            }
            if report.iterations >= params.max_iter {
                return Err(NewtonFailure::NotConverged {
                    residual_history: report.residual_history,
                });
            }
            let factor = self.solver.factorize(self.jacobian.as_ref());
            let solved = factor.and_then(|kind| {
                if let Factorization::LuFallback(reason) = kind {
                    report.lu_fallbacks.push((report.iterations + 1, reason));
                }
                self.delta
                    .iter_mut()
                    .zip(&self.residual)
                    .for_each(|(d, r)| *d = -r);
                self.solver.solve_in_place(&mut self.delta)
            });
            if let Err(source) = solved {
                return Err(NewtonFailure::Singular {
                    residual_history: report.residual_history,
                    source,
                });
            }
            report.iterations += 1;
            x.iter_mut().zip(&self.delta).for_each(|(xi, d)| *xi += d);
            let dx = norm_inf(&self.delta);
            if dx <= params.du_rtol * norm_inf(x).max(length) {
                return Ok(report);
            }
        }
    }
}

/// `‖v‖₂`.
pub fn norm2(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// `‖v‖∞`.
pub fn norm_inf(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::sparse::Triplet;

    /// `R_i(x) = k x_i + c x_i³ − b_i`, diagonal Jacobian `k + 3 c x_i²`.
    struct Cubic {
        k: f64,
        c: f64,
        b: Vec<f64>,
    }

    impl NewtonSystem for Cubic {
        fn evaluate(&mut self, x: &[f64], r: &mut [f64], j: Option<&mut [f64]>) -> f64 {
            for i in 0..x.len() {
                r[i] = self.k * x[i] + self.c * x[i].powi(3) - self.b[i];
            }
            if let Some(j) = j {
                for i in 0..x.len() {
                    j[i] = self.k + 3.0 * self.c * x[i] * x[i];
                }
            }
            norm2(&self.b)
        }
        fn length_scale(&self) -> f64 {
            1.0
        }
    }

    fn diagonal(n: usize) -> SparseColMat<usize, f64> {
        let t: Vec<_> = (0..n).map(|i| Triplet::new(i, i, 1.0)).collect();
        SparseColMat::try_new_from_triplets(n, n, &t).unwrap()
    }

    #[test]
    fn converges_quadratically() {
        let mut sys = Cubic {
            k: 1.0,
            c: 1.0,
            b: vec![2.0, 10.0, -3.0],
        };
        let mut ws = NewtonWorkspace::new(diagonal(3)).unwrap();
        let mut x = vec![0.0; 3];
        let report = ws
            .solve(&mut sys, &mut x, &NewtonParams::default())
            .unwrap();
        assert!((x[0] - 1.0).abs() < 1e-12);
        assert!(report.iterations <= 12, "{report:?}");
    }

    #[test]
    fn zero_load_at_zero_state_converges_in_one_iteration() {
        let mut sys = Cubic {
            k: 1.0,
            c: 1.0,
            b: vec![0.0; 4],
        };
        let mut ws = NewtonWorkspace::new(diagonal(4)).unwrap();
        let mut x = vec![0.0; 4];
        let report = ws
            .solve(&mut sys, &mut x, &NewtonParams::default())
            .unwrap();
        assert_eq!(report.iterations, 1);
        assert!(x.iter().all(|&v| v == 0.0));
    }

    #[test]
    fn iteration_limit_reports_the_history() {
        let mut sys = Cubic {
            k: 1.0,
            c: 1.0,
            b: vec![1e3],
        };
        let mut ws = NewtonWorkspace::new(diagonal(1)).unwrap();
        let params = NewtonParams {
            max_iter: 3,
            ..NewtonParams::default()
        };
        let err = ws.solve(&mut sys, &mut [0.0], &params).unwrap_err();
        let NewtonFailure::NotConverged { residual_history } = err else {
            panic!("{err:?}")
        };
        assert_eq!(residual_history.len(), 4);
    }

    #[test]
    fn singular_jacobian_is_reported() {
        // R = c x³ − b has a zero Jacobian at x = 0.
        let mut sys = Cubic {
            k: 0.0,
            c: 1.0,
            b: vec![1.0],
        };
        let mut ws = NewtonWorkspace::new(diagonal(1)).unwrap();
        let err = ws
            .solve(&mut sys, &mut [0.0], &NewtonParams::default())
            .unwrap_err();
        assert!(matches!(err, NewtonFailure::Singular { .. }), "{err:?}");
    }
}

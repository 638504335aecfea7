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
//!
//! Repeated solves from the same start ([`NewtonWorkspace::solve_from`]): an implicit coupling
//! repeats every time step of a window from the same state with other loads, and the Jacobian
//! at the start iterate depends only on that state, not on the load. The caller names what the
//! first Jacobian is a function of (a key: the step size and the start displacement); when
//! the key is bitwise the one of the previous solve, the first iteration evaluates the residual
//! only and reuses that factorisation, kept in a second solver. Every number is the same as
//! with a fresh factorisation of the same matrix.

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
    /// The solve ended on the residual test: the system's last evaluation was at the
    /// returned `x` (its internal force is that of the solution).
    pub converged_on_residual: bool,
    /// The first iteration reused the factorisation of the previous solve's first Jacobian
    /// ([`NewtonWorkspace::solve_from`]).
    pub reused_start_tangent: bool,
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
    variant: CholeskyVariant,
    start: Option<StartTangent>,
}

/// The factorised first Jacobian of the last keyed solve, and its key.
#[derive(Debug)]
struct StartTangent {
    solver: TangentSolver,
    key: Vec<u64>,
    valid: bool,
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
            variant,
            start: None,
        })
    }

    /// Factorisation timings of both solvers (the iteration one and, for keyed solves, the
    /// start one).
    pub fn solver_timings(&self) -> crate::linear_solver::SolverTimings {
        let mut t = self.solver.timings();
        if let Some(s) = &self.start {
            let u = s.solver.timings();
            t.factorize += u.factorize;
            t.solve += u.solve;
            t.factorizations += u.factorizations;
            t.lu_fallbacks += u.lu_fallbacks;
        }
        t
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
        self.solve_from(system, x, params, None)
    }

    /// [`Self::solve`]; with `start_key`, the caller's guarantee that the Jacobian at the
    /// initial `x` is a function of these values alone: if they are bitwise those of the
    /// previous keyed solve, its factorisation is reused for the first iteration.
    pub fn solve_from<S: NewtonSystem>(
        &mut self,
        system: &mut S,
        x: &mut [f64],
        params: &NewtonParams,
        start_key: Option<&[f64]>,
    ) -> Result<NewtonReport, NewtonFailure> {
        let mut report = NewtonReport::default();
        let length = system.length_scale();
        if let Some(key) = start_key
            && self.start.is_none()
        {
            let solver = TangentSolver::with_variant(self.jacobian.symbolic(), self.variant)
                .map_err(|source| NewtonFailure::Singular {
                    residual_history: Vec::new(),
                    source,
                })?;
            self.start = Some(StartTangent {
                solver,
                key: Vec::with_capacity(key.len()),
                valid: false,
            });
        }
        let reuse = match (start_key, self.start.as_ref()) {
            (Some(key), Some(st)) => {
                st.valid && st.key.iter().copied().eq(key.iter().map(|v| v.to_bits()))
            }
            _ => false,
        };
        loop {
            let first = report.iterations == 0;
            let start = Instant::now();
            let jacobian = if first && reuse {
                None
            } else {
                Some(self.jacobian.val_mut())
            };
            let scale = system.evaluate(x, &mut self.residual, jacobian);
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
                report.converged_on_residual = true;
                return Ok(report);
            }
            if report.iterations >= params.max_iter {
                return Err(NewtonFailure::NotConverged {
                    residual_history: report.residual_history,
                });
            }
            self.delta
                .iter_mut()
                .zip(&self.residual)
                .for_each(|(d, r)| *d = -r);
            let keyed_start = if first {
                start_key.zip(self.start.as_mut())
            } else {
                None
            };
            let iteration = report.iterations + 1;
            let fallbacks = &mut report.lu_fallbacks;
            let solved = match keyed_start {
                Some((_, st)) if reuse => {
                    report.reused_start_tangent = true;
                    st.solver.solve_in_place(&mut self.delta)
                }
                Some((key, st)) => {
                    // a new start: factorise into the start solver and remember the key
                    st.valid = false;
                    factorize_and_solve(
                        &mut st.solver,
                        &self.jacobian,
                        &mut self.delta,
                        iteration,
                        fallbacks,
                    )
                    .map(|()| {
                        st.key.clear();
                        st.key.extend(key.iter().map(|v| v.to_bits()));
                        st.valid = true;
                    })
                }
                None => factorize_and_solve(
                    &mut self.solver,
                    &self.jacobian,
                    &mut self.delta,
                    iteration,
                    fallbacks,
                ),
            };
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

/// Factorises `jacobian` into `solver` (a Cholesky failure that fell back to LU is recorded
/// under `iteration`) and solves `solver · d = delta` in place.
fn factorize_and_solve(
    solver: &mut TangentSolver,
    jacobian: &SparseColMat<usize, f64>,
    delta: &mut [f64],
    iteration: usize,
    lu_fallbacks: &mut Vec<(usize, String)>,
) -> Result<(), LinearSolverError> {
    if let Factorization::LuFallback(reason) = solver.factorize(jacobian.as_ref())? {
        lu_fallbacks.push((iteration, reason));
    }
    solver.solve_in_place(delta)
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
    fn a_keyed_solve_from_the_same_start_reuses_the_factorisation_bit_for_bit() {
        // The Jacobian at x0 = 0.5 is k + 3 c x0², whatever b: the key is x0.
        let solve = |ws: &mut NewtonWorkspace, b: Vec<f64>, key: Option<&[f64]>| {
            let mut sys = Cubic { k: 1.0, c: 1.0, b };
            let mut x = vec![0.5; 3];
            let r = ws
                .solve_from(&mut sys, &mut x, &NewtonParams::default(), key)
                .unwrap();
            (x, r)
        };
        let mut keyed = NewtonWorkspace::new(diagonal(3)).unwrap();
        let mut plain = NewtonWorkspace::new(diagonal(3)).unwrap();
        let key = [0.5];
        for (i, b) in [
            vec![2.0, 10.0, -3.0],
            vec![1.0, 4.0, 0.2],
            vec![3.0, -1.0, 2.0],
        ]
        .into_iter()
        .enumerate()
        {
            let (xk, rk) = solve(&mut keyed, b.clone(), Some(&key));
            let (xp, rp) = solve(&mut plain, b, None);
            assert_eq!(rk.reused_start_tangent, i > 0);
            assert!(!rp.reused_start_tangent);
            assert_eq!(xk, xp);
            assert_eq!(rk.residual_history, rp.residual_history);
        }
        // another start: factorised anew
        let (_, r) = solve(&mut keyed, vec![1.0; 3], Some(&[0.25]));
        assert!(!r.reused_start_tangent);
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

//! Sparse direct solver for the Newton systems: faer supernodal/simplicial Cholesky with the
//! symbolic analysis (AMD ordering, elimination tree, supernodes) done once for the fixed
//! pattern, a numeric refactorisation per Newton step into reused buffers, and a partially
//! pivoted sparse LU as the fallback when Cholesky meets a non-positive pivot (an indefinite
//! tangent, e.g. near buckling under load stepping).
//!
//! The unpivoted LDLᵀ is deliberately not used: it is not backward stable on indefinite
//! matrices.

use std::time::{Duration, Instant};

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::linalg::cholesky::{
    CholeskySymbolicParams, LltRef, SymbolicCholesky, SymbolicCholeskyRaw, SymmetricOrdering,
    factorize_symbolic_cholesky,
};
use faer::sparse::linalg::lu::{LuRef, NumericLu, SymbolicLu, factorize_symbolic_lu};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side};

/// Failures of the linear solver.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LinearSolverError {
    /// The symbolic analysis failed (out of memory or index overflow).
    #[error("symbolic analysis failed: {0}")]
    Symbolic(String),
    /// Neither Cholesky nor pivoted LU could factorise the matrix, or the solution was not
    /// finite: the matrix is singular (or contains NaN).
    #[error("singular matrix: {0}")]
    Singular(String),
    /// `solve` was called before a successful `factorize`.
    #[error("no factorisation available")]
    NotFactorized,
}

/// Kernel of the numeric Cholesky factorisation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CholeskyVariant {
    /// faer's choice from the flop count per factor entry (it picks simplicial for the
    /// plate at every mesh size tried, which is 2.4× slower at 320 × 16).
    Auto,
    /// Up-looking simplicial (column by column).
    Simplicial,
    /// Supernodal (dense blocks); the default: equal at 60 × 2 and 2–2.4× faster from
    /// 160 × 8 on (`docs/validation.md`, cost table).
    #[default]
    Supernodal,
}

/// Which factorisation the last successful `factorize` produced.
#[derive(Debug, Clone, PartialEq)]
pub enum Factorization {
    /// Cholesky `L Lᵀ` (the matrix is symmetric positive definite).
    Cholesky,
    /// Cholesky failed with the given reason; pivoted LU was used instead.
    LuFallback(String),
}

/// Cumulated wall time per phase, for the cost benchmark.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SolverTimings {
    /// Numeric factorisations (Cholesky attempts plus LU fallbacks).
    pub factorize: Duration,
    /// Triangular solves.
    pub solve: Duration,
    /// Number of numeric factorisations.
    pub factorizations: usize,
    /// How many of them fell back to LU.
    pub lu_fallbacks: usize,
}

struct LuFallback {
    symbolic: SymbolicLu<usize>,
    numeric: NumericLu<usize, f64>,
    factor_stack: MemBuffer,
    solve_stack: MemBuffer,
}

enum Active {
    None,
    Cholesky,
    Lu,
}

/// Cholesky with a reused symbolic factorisation, pivoted-LU fallback.
pub struct TangentSolver {
    n: usize,
    symbolic: SymbolicCholesky<usize>,
    l_values: Vec<f64>,
    factor_stack: MemBuffer,
    solve_stack: MemBuffer,
    lu: Option<LuFallback>,
    active: Active,
    timings: SolverTimings,
}

impl std::fmt::Debug for TangentSolver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TangentSolver")
            .field("n", &self.n)
            .field("l_nnz", &self.l_values.len())
            .field("timings", &self.timings)
            .finish_non_exhaustive()
    }
}

const PAR: Par = Par::Seq;

impl TangentSolver {
    /// Symbolic Cholesky analysis of the (full, symmetric) pattern with the default
    /// [`CholeskyVariant`]; only the lower triangle is read.
    pub fn new(pattern: SymbolicSparseColMatRef<'_, usize>) -> Result<Self, LinearSolverError> {
        Self::with_variant(pattern, CholeskyVariant::default())
    }

    /// [`Self::new`] with a chosen factorisation kernel.
    pub fn with_variant(
        pattern: SymbolicSparseColMatRef<'_, usize>,
        variant: CholeskyVariant,
    ) -> Result<Self, LinearSolverError> {
        let symbolic = factorize_symbolic_cholesky(
            pattern,
            Side::Lower,
            SymmetricOrdering::Amd,
            CholeskySymbolicParams {
                supernodal_flop_ratio_threshold: match variant {
                    CholeskyVariant::Auto => SupernodalThreshold::AUTO,
                    CholeskyVariant::Simplicial => SupernodalThreshold::FORCE_SIMPLICIAL,
                    CholeskyVariant::Supernodal => SupernodalThreshold::FORCE_SUPERNODAL,
                },
                ..Default::default()
            },
        )
        .map_err(|e| LinearSolverError::Symbolic(format!("{e:?}")))?;
        let factor_stack =
            MemBuffer::new(symbolic.factorize_numeric_llt_scratch::<f64>(PAR, Default::default()));
        let solve_stack = MemBuffer::new(symbolic.solve_in_place_scratch::<f64>(1, PAR));
        Ok(Self {
            n: pattern.nrows(),
            l_values: vec![0.0; symbolic.len_val()],
            symbolic,
            factor_stack,
            solve_stack,
            lu: None,
            active: Active::None,
            timings: SolverTimings::default(),
        })
    }

    /// Size of the systems.
    pub fn n(&self) -> usize {
        self.n
    }

    /// `true` if the supernodal kernel was chosen.
    pub fn is_supernodal(&self) -> bool {
        matches!(self.symbolic.raw(), SymbolicCholeskyRaw::Supernodal(_))
    }

    /// Non-zeros of the Cholesky factor.
    pub fn factor_nnz(&self) -> usize {
        self.l_values.len()
    }

    /// Cumulated timings.
    pub fn timings(&self) -> SolverTimings {
        self.timings
    }

    /// Numeric factorisation of `matrix` (same pattern as at construction): Cholesky first,
    /// pivoted LU if Cholesky meets a non-positive pivot.
    pub fn factorize(
        &mut self,
        matrix: SparseColMatRef<'_, usize, f64>,
    ) -> Result<Factorization, LinearSolverError> {
        let start = Instant::now();
        self.timings.factorizations += 1;
        self.active = Active::None;
        let llt = self.symbolic.factorize_numeric_llt(
            &mut self.l_values,
            matrix,
            Side::Lower,
            LltRegularization::default(),
            PAR,
            MemStack::new(&mut self.factor_stack),
            Default::default(),
        );
        let result = match llt {
            Ok(_) => {
                self.active = Active::Cholesky;
                Ok(Factorization::Cholesky)
            }
            Err(err) => {
                let reason = format!("Cholesky: {err:?}");
                self.timings.lu_fallbacks += 1;
                self.factorize_lu(matrix).map(|()| {
                    self.active = Active::Lu;
                    Factorization::LuFallback(reason)
                })
            }
        };
        self.timings.factorize += start.elapsed();
        result
    }

    fn factorize_lu(
        &mut self,
        matrix: SparseColMatRef<'_, usize, f64>,
    ) -> Result<(), LinearSolverError> {
        if self.lu.is_none() {
            let symbolic = factorize_symbolic_lu(matrix.symbolic(), Default::default())
                .map_err(|e| LinearSolverError::Symbolic(format!("LU: {e:?}")))?;
            let factor_stack = MemBuffer::new(
                symbolic.factorize_numeric_lu_scratch::<f64>(PAR, Default::default()),
            );
            let solve_stack = MemBuffer::new(symbolic.solve_in_place_scratch::<f64>(1, PAR));
            self.lu = Some(LuFallback {
                symbolic,
                numeric: NumericLu::new(),
                factor_stack,
                solve_stack,
            });
        }
        let lu = self.lu.as_mut().ok_or(LinearSolverError::NotFactorized)?;
        lu.symbolic
            .factorize_numeric_lu(
                &mut lu.numeric,
                matrix,
                PAR,
                MemStack::new(&mut lu.factor_stack),
                Default::default(),
            )
            .map(|_| ())
            .map_err(|e| LinearSolverError::Singular(format!("LU: {e:?}")))
    }

    /// Solves `A x = rhs` in place with the last factorisation; fails if the solution is not
    /// finite (a numerically singular matrix).
    pub fn solve_in_place(&mut self, rhs: &mut [f64]) -> Result<(), LinearSolverError> {
        let start = Instant::now();
        let x = MatMut::from_column_major_slice_mut(rhs, self.n, 1);
        match self.active {
            Active::None => return Err(LinearSolverError::NotFactorized),
            Active::Cholesky => LltRef::new(&self.symbolic, &self.l_values)
                .solve_in_place_with_conj(Conj::No, x, PAR, MemStack::new(&mut self.solve_stack)),
            Active::Lu => {
                let lu = self.lu.as_mut().ok_or(LinearSolverError::NotFactorized)?;
                let factor = LuRef::new_unchecked(&lu.symbolic, &lu.numeric);
                factor.solve_in_place_with_conj(
                    Conj::No,
                    x,
                    PAR,
                    MemStack::new(&mut lu.solve_stack),
                )
            }
        }
        self.timings.solve += start.elapsed();
        if rhs.iter().all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err(LinearSolverError::Singular(
                "the solution is not finite".to_owned(),
            ))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::sparse::{SparseColMat, Triplet};

    fn tridiagonal(n: usize, diag: f64, off: f64) -> SparseColMat<usize, f64> {
        let mut t = Vec::new();
        for i in 0..n {
            t.push(Triplet::new(i, i, diag));
            if i + 1 < n {
                t.push(Triplet::new(i, i + 1, off));
                t.push(Triplet::new(i + 1, i, off));
            }
        }
        SparseColMat::try_new_from_triplets(n, n, &t).unwrap()
    }

    fn residual(a: &SparseColMat<usize, f64>, x: &[f64], b: &[f64]) -> f64 {
        let mut r = b.to_vec();
        let (sym, val) = a.parts();
        for j in 0..a.ncols() {
            for pos in sym.col_ptr()[j]..sym.col_ptr()[j + 1] {
                r[sym.row_idx()[pos]] -= val[pos] * x[j];
            }
        }
        r.iter().map(|v| v * v).sum::<f64>().sqrt()
    }

    #[test]
    fn spd_matrix_uses_cholesky_and_refactorises_on_the_same_pattern() {
        for variant in [
            CholeskyVariant::Auto,
            CholeskyVariant::Simplicial,
            CholeskyVariant::Supernodal,
        ] {
            spd_case(variant);
        }
    }

    fn spd_case(variant: CholeskyVariant) {
        let a = tridiagonal(50, 4.0, -1.0);
        let mut solver = TangentSolver::with_variant(a.symbolic(), variant).unwrap();
        assert_eq!(
            solver.is_supernodal(),
            variant == CholeskyVariant::Supernodal
        );
        for scale in [1.0, 3.0] {
            let mut a2 = a.clone();
            a2.val_mut().iter_mut().for_each(|v| *v *= scale);
            assert_eq!(
                solver.factorize(a2.as_ref()).unwrap(),
                Factorization::Cholesky
            );
            let b: Vec<f64> = (0..50).map(|i| (i as f64).sin()).collect();
            let mut x = b.clone();
            solver.solve_in_place(&mut x).unwrap();
            assert!(residual(&a2, &x, &b) < 1e-13);
        }
        assert_eq!(solver.timings().factorizations, 2);
    }

    #[test]
    fn indefinite_matrix_falls_back_to_lu() {
        // Symmetric, indefinite (eigenvalues of both signs), nonsingular.
        let a = tridiagonal(40, 0.5, -1.0);
        let mut solver = TangentSolver::new(a.symbolic()).unwrap();
        let kind = solver.factorize(a.as_ref()).unwrap();
        assert!(matches!(kind, Factorization::LuFallback(_)), "{kind:?}");
        let b: Vec<f64> = (0..40).map(|i| 1.0 + i as f64).collect();
        let mut x = b.clone();
        solver.solve_in_place(&mut x).unwrap();
        assert!(residual(&a, &x, &b) < 1e-10 * b.iter().map(|v| v * v).sum::<f64>().sqrt());
        assert_eq!(solver.timings().lu_fallbacks, 1);
    }

    #[test]
    fn singular_matrix_is_an_error() {
        // Graph Laplacian of a path: singular (constant null vector).
        let mut a = tridiagonal(10, 2.0, -1.0);
        let n = 10;
        let (sym, _) = a.parts();
        let (col_ptr, row_idx) = (sym.col_ptr().to_vec(), sym.row_idx().to_vec());
        let val = a.val_mut();
        for j in [0, n - 1] {
            for pos in col_ptr[j]..col_ptr[j + 1] {
                if row_idx[pos] == j {
                    val[pos] = 1.0;
                }
            }
        }
        let mut solver = TangentSolver::new(a.symbolic()).unwrap();
        let outcome = solver.factorize(a.as_ref()).and_then(|_| {
            let mut x = vec![1.0; n];
            solver.solve_in_place(&mut x)
        });
        assert!(
            matches!(outcome, Err(LinearSolverError::Singular(_))),
            "{outcome:?}"
        );
        let zero = tridiagonal(10, 0.0, 0.0);
        let mut solver = TangentSolver::new(zero.symbolic()).unwrap();
        let outcome = solver.factorize(zero.as_ref()).and_then(|_| {
            let mut x = vec![1.0; n];
            solver.solve_in_place(&mut x)
        });
        assert!(matches!(outcome, Err(LinearSolverError::Singular(_))));
    }
}

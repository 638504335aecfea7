//! Typed errors of the FEM plate.

use std::fmt;

use crate::linear_solver::LinearSolverError;

/// Everything that can go wrong in the FEM plate.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum FemError {
    /// The mesh must have at least one element in each direction.
    #[error("invalid mesh {nx} × {ny}: nx and ny must both be at least 1")]
    InvalidMesh {
        /// Elements along the plate.
        nx: usize,
        /// Elements across the plate.
        ny: usize,
    },
    /// A parameter is out of its range.
    #[error("invalid parameter {name} = {value}: {reason}")]
    InvalidParameter {
        /// Dotted parameter name, e.g. `time.rho_inf`.
        name: &'static str,
        /// The rejected value (NaN when not a number).
        value: f64,
        /// What the value must satisfy.
        reason: &'static str,
    },
    /// An interface point does not lie in the reference plate.
    #[error(
        "interface point {index} at ({x}, {y}) lies outside the plate (reference configuration)"
    )]
    PointOutsidePlate {
        /// Index of the point in the list given at setup.
        index: usize,
        /// Reference x \[m\].
        x: f64,
        /// Reference y \[m\].
        y: f64,
    },
    /// A point array has the wrong length.
    #[error("{what}: expected {expected} points, got {got}")]
    InterfaceSize {
        /// Which array.
        what: &'static str,
        /// Number of interface points set up.
        expected: usize,
        /// Length given.
        got: usize,
    },
    /// `advance` or `interface_kinematics` was called before `setup`.
    #[error("the interface has not been set up")]
    NotSetUp,
    /// A linear-solver failure outside a Newton step (setup, initial acceleration).
    #[error("linear solver failed while {during}: {source}")]
    LinearSolver {
        /// What was being solved.
        during: &'static str,
        /// The solver error.
        source: LinearSolverError,
    },
    /// A load or time step failed even after the allowed cutbacks.
    #[error("{0}")]
    StepFailed(Box<StepFailure>),
}

impl FemError {
    pub(crate) fn invalid(name: &'static str, value: f64, reason: &'static str) -> Self {
        Self::InvalidParameter {
            name,
            value,
            reason,
        }
    }
}

/// Which analysis a failed step belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Analysis {
    /// Load stepping; "time" is the load factor in [0, 1].
    Static,
    /// Time stepping; "time" is in seconds.
    Dynamic,
}

/// Why the last attempt of a step failed.
#[derive(Debug, Clone, PartialEq)]
pub enum StepFailureCause {
    /// Newton reached its iteration limit or produced a non-finite residual.
    NotConverged,
    /// The tangent could be factorised neither by Cholesky nor by pivoted LU (or the
    /// solution was not finite).
    SingularTangent(String),
}

/// Full account of a failed step: where, with what step size, and the residual history.
#[derive(Debug, Clone, PartialEq)]
pub struct StepFailure {
    /// Static or dynamic.
    pub analysis: Analysis,
    /// Step counter (1-based) of the step that failed.
    pub step: usize,
    /// Load factor (static) or time \[s\] (dynamic) at the start of the failed attempt.
    pub start: f64,
    /// Load increment or Δt \[s\] of the last (smallest) attempt.
    pub step_size: f64,
    /// How many times the step was halved before giving up.
    pub cutbacks: usize,
    /// `‖R‖₂ / scale` at every Newton iteration of the last attempt.
    pub residual_history: Vec<f64>,
    /// Why the last attempt failed.
    pub cause: StepFailureCause,
}

impl fmt::Display for StepFailure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (what, unit, size) = match self.analysis {
            Analysis::Static => ("load step", "load factor", "increment"),
            Analysis::Dynamic => ("time step", "t [s]", "dt [s]"),
        };
        write!(
            f,
            "{what} {} failed at {unit} = {:.6e} with {size} = {:.3e} after {} cutback(s): ",
            self.step, self.start, self.step_size, self.cutbacks
        )?;
        match &self.cause {
            StepFailureCause::NotConverged => write!(f, "Newton did not converge")?,
            StepFailureCause::SingularTangent(why) => write!(f, "singular tangent ({why})")?,
        }
        write!(f, "; relative residual history [")?;
        for (i, r) in self.residual_history.iter().enumerate() {
            if i > 0 {
                write!(f, ", ")?;
            }
            write!(f, "{r:.3e}")?;
        }
        write!(f, "]")
    }
}

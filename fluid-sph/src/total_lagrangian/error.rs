//! Typed errors of the TLSPH plate.

/// Errors of the TLSPH plate.
#[derive(Debug, thiserror::Error)]
pub enum TlsphError {
    /// A parameter is out of range.
    #[error("TLSPH parameter {name} = {value}: {reason}")]
    InvalidParameter {
        /// Field path in [`crate::total_lagrangian::SphSolidParams`].
        name: &'static str,
        /// The offending value.
        value: f64,
        /// The allowed range.
        reason: &'static str,
    },
    /// A particle's reference neighbourhood does not span the plane, so the correction matrix
    /// `M_a` cannot be inverted.
    #[error(
        "TLSPH particle {index} at ({x:.6}, {y:.6}) m: correction matrix singular (det M = {det:e}); \
         raise h_over_dx"
    )]
    DegenerateNeighbourhood {
        /// Particle index.
        index: usize,
        /// Reference x \[m\].
        x: f64,
        /// Reference y \[m\].
        y: f64,
        /// det M_a (dimensionless).
        det: f64,
    },
    /// An interface point lies outside the plate.
    #[error("interface point {index} at ({x}, {y}) m is outside the TLSPH plate")]
    PointOutsidePlate {
        /// Point index.
        index: usize,
        /// x \[m\].
        x: f64,
        /// y \[m\].
        y: f64,
    },
    /// An interface point has too few particles around it for the linear MLS fit.
    #[error(
        "interface point {index} at ({x}, {y}) m: moving-least-squares moment matrix singular \
         ({neighbours} particles within the support)"
    )]
    SingularInterpolation {
        /// Point index.
        index: usize,
        /// x \[m\].
        x: f64,
        /// y \[m\].
        y: f64,
        /// Particles within the support.
        neighbours: usize,
    },
    /// `advance` or `interface_kinematics` before `setup`.
    #[error("the TLSPH plate has no interface points yet (call setup first)")]
    NotSetUp,
    /// An array has the wrong length.
    #[error("{what}: expected {expected} entries, got {got}")]
    InterfaceSize {
        /// Which array.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Actual length.
        got: usize,
    },
    /// A window length that is not a positive finite number.
    #[error("TLSPH window length {0} s is not positive and finite")]
    InvalidWindow(f64),
    /// A non-finite input force.
    #[error("interface force {index} is not finite: ({fx}, {fy}) N/m")]
    NonFiniteForce {
        /// Point index.
        index: usize,
        /// f_x [N/m].
        fx: f64,
        /// f_y [N/m].
        fy: f64,
    },
    /// The state became non-finite or implausibly large.
    #[error("TLSPH plate blew up at t = {t:.6} s: {what} at particle {index} ({x:.5}, {y:.5}) m")]
    BlowUp {
        /// Time \[s\].
        t: f64,
        /// Particle index.
        index: usize,
        /// Reference x \[m\].
        x: f64,
        /// Reference y \[m\].
        y: f64,
        /// What went wrong.
        what: String,
    },
    /// The dynamic relaxation did not reach the tolerance in the allowed time.
    #[error(
        "TLSPH dynamic relaxation not converged after {time:.3} s: residual {residual:e} > tolerance {tolerance:e}"
    )]
    NotConverged {
        /// Simulated relaxation time \[s\].
        time: f64,
        /// Final relative residual.
        residual: f64,
        /// Requested tolerance.
        tolerance: f64,
    },
}

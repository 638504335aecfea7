//! Typed errors of the fluid library.

use thiserror::Error;

/// Errors of the SPH fluid.
#[derive(Debug, Error)]
pub enum SphError {
    /// Inconsistent parameters or geometry, found before the run starts.
    #[error("invalid fluid setup: {0}")]
    Setup(String),
    /// The run became unstable; the state that triggered the check is described.
    #[error(
        "fluid blow-up at t = {time:.6} s (step {step}): {quantity} at particle ({x:.5}, {y:.5}) m"
    )]
    BlowUp {
        /// Simulated time of the failed step \[s\].
        time: f64,
        /// Step number.
        step: u64,
        /// Particle position x \[m\].
        x: f64,
        /// Particle position y \[m\].
        y: f64,
        /// What went out of bounds, with its value and limit.
        quantity: String,
    },
    /// A coupling call that does not fit the solver's state.
    #[error("coupling interface: {0}")]
    Interface(String),
    /// Writing output failed.
    #[error("fluid output {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
}

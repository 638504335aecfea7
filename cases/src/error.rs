//! Typed errors of reading, validating and overriding a case.

use std::path::PathBuf;

/// Everything that can be wrong with a case. Every message starts with where the case came
/// from (the file name, or `--set KEY=VALUE` for an override) and names the key.
#[derive(Debug, thiserror::Error)]
pub enum CaseError {
    /// The case file could not be read.
    #[error("{}: cannot read case file: {error}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating-system error (part of the message, so not exposed as `source()`).
        error: std::io::Error,
    },
    /// TOML syntax error, unknown key, missing key or wrong type. `message` is the TOML
    /// parser's, with line and column where it knows them.
    #[error("{origin}: {message}")]
    Parse {
        /// File name (or other origin) of the text.
        origin: String,
        /// The parser's message.
        message: String,
    },
    /// A value outside its allowed range.
    #[error("{origin}: {key} = {value} is out of range: {allowed}")]
    Invalid {
        /// File name (or other origin) of the case.
        origin: String,
        /// Dotted key, e.g. `fluid.viscosity`.
        key: String,
        /// The offending value as written in messages.
        value: String,
        /// The allowed range and what the quantity is, e.g. `must be > 0 (kinematic
        /// viscosity, m²/s)`.
        allowed: String,
    },
    /// A table or key that this scene needs is absent.
    #[error("{origin}: missing {key}: {reason}")]
    Missing {
        /// File name (or other origin) of the case.
        origin: String,
        /// The missing table (`[solid]`) or key (`solid.youngs_modulus`).
        key: String,
        /// Why it is needed.
        reason: String,
    },
    /// Keys that contradict each other (e.g. both E and μ given).
    #[error("{origin}: {key}: {problem}")]
    Inconsistent {
        /// File name (or other origin) of the case.
        origin: String,
        /// The key or keys concerned.
        key: String,
        /// What is wrong and what is allowed.
        problem: String,
    },
    /// A `--set KEY=VALUE` that is not of that form.
    #[error("--set {assignment}: {reason}")]
    BadAssignment {
        /// The text after `--set`.
        assignment: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A `--set KEY=VALUE` that made the case invalid; `source` says why.
    #[error("--set {assignment}: {error}")]
    Override {
        /// The text after `--set`.
        assignment: String,
        /// The error of the case with the override applied.
        error: Box<CaseError>,
    },
}

impl CaseError {
    /// The dotted key the error is about, where there is one.
    pub fn key(&self) -> Option<&str> {
        match self {
            CaseError::Invalid { key, .. }
            | CaseError::Missing { key, .. }
            | CaseError::Inconsistent { key, .. } => Some(key),
            CaseError::Override { error, .. } => error.key(),
            _ => None,
        }
    }
}

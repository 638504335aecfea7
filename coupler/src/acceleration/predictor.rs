//! First iterate of a coupling window from the converged values of earlier windows
//! (coupling.md §4): constant extrapolation `x₀ = x_n` (preCICE v3) or linear
//! `x₀ = 2 x_n − x_{n−1}` (preCICE v2 `extrapolation-order 1`).

use super::Predictor;

/// The converged interface values of the last two windows.
#[derive(Debug, Clone, Default)]
pub struct History {
    last: Vec<f64>,
    before: Option<Vec<f64>>,
}

impl History {
    /// Starts from the interface state at t = 0.
    pub fn new(initial: Vec<f64>) -> Self {
        Self {
            last: initial,
            before: None,
        }
    }

    /// The last converged value x_n.
    pub fn last(&self) -> &[f64] {
        &self.last
    }

    /// x_{n−1}, once two windows are known.
    pub fn before(&self) -> Option<&[f64]> {
        self.before.as_deref()
    }

    /// A history from its parts (restart).
    pub fn from_parts(last: Vec<f64>, before: Option<Vec<f64>>) -> Self {
        Self { last, before }
    }

    /// Records the value x_{n+1} a window ended with.
    pub fn push(&mut self, value: &[f64]) {
        let old = std::mem::replace(&mut self.last, value.to_vec());
        self.before = Some(old);
    }

    /// Writes the predictor's x₀ into `out` (resized to the interface length).
    pub fn predict(&self, predictor: Predictor, out: &mut Vec<f64>) {
        out.clear();
        match (predictor, &self.before) {
            (Predictor::Linear, Some(before)) => {
                out.extend(self.last.iter().zip(before).map(|(a, b)| 2.0 * a - b));
            }
            _ => out.extend_from_slice(&self.last),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_extrapolation_is_exact_for_linear_motion() {
        let mut h = History::new(vec![0.0, 1.0]);
        let mut out = Vec::new();
        h.predict(Predictor::Linear, &mut out);
        assert_eq!(out, [0.0, 1.0]); // one value known: constant
        h.push(&[0.5, 1.5]);
        h.predict(Predictor::Linear, &mut out);
        assert_eq!(out, [1.0, 2.0]);
        h.predict(Predictor::Constant, &mut out);
        assert_eq!(out, [0.5, 1.5]);
    }
}

//! First iterate of a coupling window from the converged values of earlier windows
//! (coupling.md §4): constant extrapolation `x₀ = x_n` (preCICE v3), linear
//! `x₀ = 2 x_n − x_{n−1}` (preCICE v2 `extrapolation-order 1`) or quadratic
//! `x₀ = 3 x_n − 3 x_{n−1} + x_{n−2}` (the Lagrange extrapolation through the last three
//! window ends; preCICE v2 `extrapolation-order 2` used a different, second-order formula).
//! A better first guess lets a window pass the convergence test at its first iteration.

use super::Predictor;

/// The converged interface values of the last three windows.
#[derive(Debug, Clone, Default)]
pub struct History {
    last: Vec<f64>,
    before: Option<Vec<f64>>,
    before2: Option<Vec<f64>>,
}

impl History {
    /// Starts from the interface state at t = 0.
    pub fn new(initial: Vec<f64>) -> Self {
        Self {
            last: initial,
            before: None,
            before2: None,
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

    /// x_{n−2}, once three windows are known.
    pub fn before2(&self) -> Option<&[f64]> {
        self.before2.as_deref()
    }

    /// A history from its parts (restart).
    pub fn from_parts(last: Vec<f64>, before: Option<Vec<f64>>, before2: Option<Vec<f64>>) -> Self {
        Self {
            last,
            before,
            before2,
        }
    }

    /// Records the value x_{n+1} a window ended with.
    pub fn push(&mut self, value: &[f64]) {
        let old = std::mem::replace(&mut self.last, value.to_vec());
        self.before2 = self.before.replace(old);
    }

    /// Writes the predictor's x₀ into `out` (resized to the interface length).
    pub fn predict(&self, predictor: Predictor, out: &mut Vec<f64>) {
        out.clear();
        match (predictor, &self.before, &self.before2) {
            (Predictor::Quadratic, Some(before), Some(before2)) => out.extend(
                self.last
                    .iter()
                    .zip(before)
                    .zip(before2)
                    .map(|((a, b), c)| 3.0 * a - 3.0 * b + c),
            ),
            (Predictor::Linear | Predictor::Quadratic, Some(before), _) => {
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

    #[test]
    fn quadratic_extrapolation_is_exact_for_quadratic_motion() {
        // x(t) = 1 + 2 t − 3 t² at t = 0, 1, 2, predicted at t = 3: 1 + 6 − 27 = −20.
        let x = |t: f64| 1.0 + 2.0 * t - 3.0 * t * t;
        let mut h = History::new(vec![x(0.0)]);
        let mut out = Vec::new();
        h.push(&[x(1.0)]);
        h.predict(Predictor::Quadratic, &mut out);
        assert_eq!(out, [2.0 * x(1.0) - x(0.0)], "two values known: linear");
        h.push(&[x(2.0)]);
        h.predict(Predictor::Quadratic, &mut out);
        assert_eq!(out, [x(3.0)]);
        h.predict(Predictor::Linear, &mut out);
        assert_eq!(out, [2.0 * x(2.0) - x(1.0)]);
    }
}

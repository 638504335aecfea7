//! Convergence measure of a coupling iteration (coupling.md §3, preCICE's
//! `absolute-or-relative-convergence-measure`).
//!
//! Per field f, on the raw solver output before any relaxation:
//! converged_f ⇔ ‖x̃_f − x_f‖₂ ≤ ε_rel ‖x̃_f‖₂  or  ‖x̃_f − x_f‖₂ ≤ ε_abs,f.
//! The iteration has converged when every field has.

use super::InterfaceLayout;

/// The measure of one field at one iteration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FieldResidual {
    /// ‖x̃ − x‖₂ over the field (units of the field).
    pub residual: f64,
    /// ‖x̃‖₂ over the field.
    pub output_norm: f64,
    /// Whether the field passed the test.
    pub converged: bool,
    /// Whether it is a primary field (the ones [`Measurement::max_relative`] reports).
    pub primary: bool,
}

impl FieldResidual {
    /// ‖x̃ − x‖₂ / ‖x̃‖₂ (infinite when x̃ = 0 and x ≠ x̃, zero when both vanish).
    pub fn relative(&self) -> f64 {
        if self.output_norm > 0.0 {
            self.residual / self.output_norm
        } else if self.residual > 0.0 {
            f64::INFINITY
        } else {
            0.0
        }
    }
}

/// The measure of all fields at one iteration.
#[derive(Debug, Clone, PartialEq)]
pub struct Measurement {
    /// One entry per field of the layout, in order.
    pub fields: Vec<FieldResidual>,
    /// Whether every field converged.
    pub converged: bool,
}

impl Measurement {
    /// The largest relative residual over the primary fields (the data the accelerations
    /// work on; secondary fields such as the velocity follow it and would only blur the
    /// logged residual).
    pub fn max_relative(&self) -> f64 {
        self.fields
            .iter()
            .filter(|f| f.primary)
            .map(FieldResidual::relative)
            .fold(0.0, f64::max)
    }

    /// Whether every norm is finite.
    pub fn is_finite(&self) -> bool {
        self.fields
            .iter()
            .all(|f| f.residual.is_finite() && f.output_norm.is_finite())
    }
}

/// Measures `x_tilde` against `x` field by field with tolerances `rel_tol` and, where the
/// field sets none, `abs_tol`.
pub fn measure(
    layout: &InterfaceLayout,
    x: &[f64],
    x_tilde: &[f64],
    rel_tol: f64,
    abs_tol: f64,
) -> Measurement {
    let fields: Vec<FieldResidual> = layout
        .fields()
        .iter()
        .map(|f| {
            let (mut rr, mut tt) = (0.0, 0.0);
            for (xi, ti) in x[f.range.clone()].iter().zip(&x_tilde[f.range.clone()]) {
                rr += (ti - xi) * (ti - xi);
                tt += ti * ti;
            }
            let (residual, output_norm) = (rr.sqrt(), tt.sqrt());
            let floor = f.abs_tol.unwrap_or(abs_tol);
            FieldResidual {
                residual,
                output_norm,
                converged: residual <= rel_tol * output_norm || residual <= floor,
                primary: f.primary,
            }
        })
        .collect();
    let converged = fields.iter().all(|f| f.converged);
    Measurement { fields, converged }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::acceleration::Field;

    #[test]
    fn relative_test_with_absolute_floor_per_field() {
        let layout = InterfaceLayout::new(vec![
            Field {
                name: "d".into(),
                range: 0..2,
                primary: true,
                abs_tol: None,
            },
            Field {
                name: "v".into(),
                range: 2..3,
                primary: false,
                abs_tol: Some(1e-3),
            },
        ])
        .unwrap();
        // d: residual (3e-5, 4e-5) → 5e-5 against ‖x̃‖ = 1 → relative 5e-5 ≤ 1e-4.
        // v: residual 5e-4 against ‖x̃‖ = 1e-3: relative 0.5, but under the floor 1e-3.
        let x = [0.6 - 3e-5, 0.8 - 4e-5, 5e-4];
        let xt = [0.6, 0.8, 1e-3];
        let m = measure(&layout, &x, &xt, 1e-4, 0.0);
        assert!(m.converged, "{m:?}");
        assert!((m.fields[0].relative() - 5e-5).abs() < 1e-12);
        // Without the floor v fails.
        let strict = InterfaceLayout::new(vec![
            Field {
                name: "d".into(),
                range: 0..2,
                primary: true,
                abs_tol: None,
            },
            Field {
                name: "v".into(),
                range: 2..3,
                primary: false,
                abs_tol: Some(0.0),
            },
        ])
        .unwrap();
        let m = measure(&strict, &x, &xt, 1e-4, 0.0);
        assert!(!m.converged && m.fields[0].converged && !m.fields[1].converged);
        // The reported residual is that of the primary field; v's 0.5 does not enter it.
        assert!((m.max_relative() - 5e-5).abs() < 1e-12);
        assert!((m.fields[1].relative() - 0.5).abs() < 1e-12);
    }
}

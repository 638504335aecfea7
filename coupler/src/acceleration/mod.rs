//! Coupling schemes: the serial Dirichlet–Neumann window loop and the accelerations that
//! relax its fixed-point iteration (DESIGN §5, `notes/coupling.md` §0–3).
//!
//! Notation per coupling window n and sub-iteration k (coupling.md §0): `x_k` is the interface
//! data fed to the fluid at iteration k (after relaxation), `x̃_k = H(x_k)` what the solid
//! returns after the fluid has advanced with `x_k` and the solid with the fluid's loads, and
//! `r_k = x̃_k − x_k` the residual.
//!
//! * [`Acceleration`]: the trait of an update rule `x_{k+1} = A(x_k, x̃_k, history)`, with
//!   [`constant_relaxation`], [`aitken`] (ω carried from window to window exactly as preCICE)
//!   and [`iqn_ils`] (interface quasi-Newton, least-squares inverse Jacobian);
//! * [`convergence`]: the relative residual test with an absolute floor, per field;
//! * [`predictor`]: the first iterate of a window (constant, linear or quadratic
//!   extrapolation);
//! * [`staggering`]: the staggering residual of explicit windows and the watch that stops an
//!   explicit run whose staggering has become unstable;
//! * [`coupling_loop`]: the driver [`CouplingLoop`] over a pair of participants behind the
//!   [`Partitioned`] trait (fluid: x → loads, solid: loads → x̃), with the sub-iteration and Accept logic, the
//!   iteration cap (strict or lenient) and a [`WindowRecord`] per window.
//!
//! The interface vector is one flat `f64` slice whose layout (named fields: displacement,
//! velocity …) is described by an [`InterfaceLayout`]; convergence is measured per field and
//! the accelerations compute their coefficients from the *primary* fields and apply them to
//! the whole vector (preCICE's primary / secondary data).

pub mod aitken;
pub mod constant_relaxation;
pub mod convergence;
pub mod coupling_loop;
pub mod iqn_ils;
pub mod predictor;
pub mod staggering;

use std::ops::Range;

use serde::{Deserialize, Serialize};

pub use coupling_loop::{
    CouplingError, CouplingLoop, CouplingLoopState, CouplingStats, IterationRecord, Partitioned,
    RemotePair, ResidualTrend, Window, WindowRecord, WindowStatus,
};
pub use staggering::{StaggeringParams, StaggeringRise, StaggeringWatch};

/// One named block of the interface vector.
#[derive(Debug, Clone, PartialEq)]
pub struct Field {
    /// Name for logs (`displacement`, `velocity` …).
    pub name: String,
    /// Index range in the interface vector.
    pub range: Range<usize>,
    /// Whether the accelerations compute their coefficients (ω, least-squares weights) from
    /// this field. Non-primary fields are relaxed with the same coefficients.
    pub primary: bool,
    /// Absolute floor of the convergence test of this field, ‖r‖₂ ≤ abs_tol, in the field's
    /// units; `None`: [`CouplingParams::abs_tol`].
    pub abs_tol: Option<f64>,
}

/// The layout of the interface vector: fields covering `0..len` without overlap.
#[derive(Debug, Clone, PartialEq)]
pub struct InterfaceLayout {
    fields: Vec<Field>,
    len: usize,
}

impl InterfaceLayout {
    /// One primary field `interface` of length `len`.
    pub fn single(len: usize) -> Self {
        Self {
            fields: vec![Field {
                name: "interface".to_owned(),
                range: 0..len,
                primary: true,
                abs_tol: None,
            }],
            len,
        }
    }

    /// A layout from fields that must tile `0..len` in order, with at least one primary field.
    pub fn new(fields: Vec<Field>) -> Result<Self, CouplingError> {
        let mut end = 0;
        for f in &fields {
            if f.range.start != end || f.range.end < f.range.start {
                return Err(CouplingError::Layout(format!(
                    "field `{}` covers {:?}, expected to start at {end}",
                    f.name, f.range
                )));
            }
            end = f.range.end;
        }
        if !fields.iter().any(|f| f.primary) {
            return Err(CouplingError::Layout("no primary field".to_owned()));
        }
        Ok(Self { fields, len: end })
    }

    /// The fields, in order.
    pub fn fields(&self) -> &[Field] {
        &self.fields
    }

    /// Length of the interface vector.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether the interface vector is empty.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Index ranges of the primary fields.
    pub fn primary_ranges(&self) -> Vec<Range<usize>> {
        self.fields
            .iter()
            .filter(|f| f.primary)
            .map(|f| f.range.clone())
            .collect()
    }
}

/// Gathers the entries of `x` in `ranges` into `out` (cleared first).
pub(crate) fn gather(ranges: &[Range<usize>], x: &[f64], out: &mut Vec<f64>) {
    out.clear();
    for r in ranges {
        out.extend_from_slice(&x[r.clone()]);
    }
}

/// Σ aᵢ bᵢ.
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// An update rule of the coupling fixed point x = H(x) inside a window.
pub trait Acceleration {
    /// Name for logs (`constant`, `aitken`, `iqn-ils`).
    fn name(&self) -> &'static str;

    /// Sub-iteration `k` (0 = first of the window) gave `x_tilde` = H(`x`) without converging:
    /// writes the next iterate `x_{k+1}` into `x_next`. All three have the interface length.
    fn next(
        &mut self,
        k: usize,
        x: &[f64],
        x_tilde: &[f64],
        x_next: &mut [f64],
    ) -> Result<(), CouplingError>;

    /// The window ended (converged, or accepted at the cap): forget the window's iterates,
    /// keep what carries over (Aitken's ω, quasi-Newton columns).
    fn accept_window(&mut self);

    /// The relaxation factor of the last [`Acceleration::next`], for rules that have one.
    fn last_omega(&self) -> Option<f64>;

    /// What carries over to the next window (for restart files); called between windows.
    fn export_state(&self) -> AccelerationState;

    /// Takes over a state from [`Acceleration::export_state`] of the same rule and interface
    /// layout (restart); an error if it belongs to another rule or does not fit.
    fn import_state(&mut self, state: AccelerationState) -> Result<(), CouplingError>;
}

/// The state of an [`Acceleration`] that carries from window to window (restart files).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum AccelerationState {
    /// Nothing carries over (constant relaxation).
    Stateless,
    /// Aitken: the last factor ω (the next window starts from it, capped at ω_init).
    Aitken {
        /// Last ω.
        omega: f64,
    },
    /// IQN-ILS: the columns kept from past windows.
    IqnIls {
        /// Columns Δr (primary length), newest first.
        v: Vec<Vec<f64>>,
        /// Columns Δx̃ (full length), newest first.
        w: Vec<Vec<f64>>,
        /// Window of each column.
        tag: Vec<u64>,
        /// Windows accepted so far.
        window: u64,
        /// Columns removed by the filter so far.
        filtered: usize,
        /// Last relaxation factor (None after a quasi-Newton step).
        last_omega: Option<f64>,
    },
}

impl AccelerationState {
    pub(crate) fn mismatch(&self, rule: &str) -> CouplingError {
        let found = match self {
            Self::Stateless => "constant relaxation",
            Self::Aitken { .. } => "Aitken",
            Self::IqnIls { .. } => "IQN-ILS",
        };
        CouplingError::Parameter(format!(
            "restart: the saved state is of {found}, the case uses {rule}"
        ))
    }
}

/// Explicit (one pass per window) or implicit (sub-iterations until convergence).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Scheme {
    /// Conventional serial staggered: fluid with the predicted x, solid with its loads, accept.
    Explicit,
    /// Serial implicit: iterate fluid → solid → relax until converged.
    Implicit,
}

/// The acceleration of the implicit scheme, with its parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "method", rename_all = "snake_case", deny_unknown_fields)]
pub enum AccelerationParams {
    /// x_{k+1} = x_k + ω r_k with a fixed ω.
    Constant {
        /// Relaxation factor ω (dimensionless, 0 < ω ≤ 1 typical; ≈ 1/(1 + M_a/M_s) is the
        /// optimum for an added-mass dominated problem, coupling.md §8.3).
        omega: f64,
    },
    /// Aitken Δ² dynamic relaxation (Irons & Tuck 1969; Küttler & Wall 2008), preCICE's rule.
    Aitken {
        /// ω of the first iteration of the first window, and cap |ω| of every window's first
        /// iteration (dimensionless, 0 < ω_init ≤ 1). preCICE's default 0.5; its docs
        /// recommend 0.1 for strongly coupled cases.
        omega_init: f64,
    },
    /// Interface quasi-Newton with an inverse Jacobian from a least-squares model
    /// (Degroote, Bathe & Vierendeels 2009).
    IqnIls {
        /// Constant relaxation of the very first iteration (no columns yet); default 0.1.
        omega_init: f64,
        /// Most columns kept in the least-squares model; default 100.
        max_columns: usize,
        /// Past windows whose columns are reused; default 10.
        windows_reused: usize,
        /// QR2 filter: a column whose part orthogonal to the newer ones is below
        /// `filter · ‖column‖` is dropped; default 1e-2.
        filter: f64,
    },
}

impl AccelerationParams {
    /// Builds the acceleration for an interface of `layout`.
    pub fn build(&self, layout: &InterfaceLayout) -> Result<Box<dyn Acceleration>, CouplingError> {
        let bad = |what: &str| Err(CouplingError::Parameter(what.to_owned()));
        match *self {
            Self::Constant { omega } => {
                if !(omega.is_finite() && omega > 0.0) {
                    return bad("constant relaxation needs ω > 0");
                }
                Ok(Box::new(constant_relaxation::ConstantRelaxation::new(
                    omega,
                )))
            }
            Self::Aitken { omega_init } => {
                if !(omega_init > 0.0 && omega_init <= 1.0) {
                    return bad("Aitken needs 0 < ω_init ≤ 1");
                }
                Ok(Box::new(aitken::Aitken::new(omega_init, layout)))
            }
            Self::IqnIls {
                omega_init,
                max_columns,
                windows_reused,
                filter,
            } => {
                if !(omega_init > 0.0 && omega_init <= 1.0) {
                    return bad("IQN-ILS needs 0 < ω_init ≤ 1");
                }
                if max_columns == 0 || !(0.0..1.0).contains(&filter) {
                    return bad("IQN-ILS needs max_columns ≥ 1 and 0 ≤ filter < 1");
                }
                Ok(Box::new(iqn_ils::IqnIls::new(
                    iqn_ils::IqnIlsParams {
                        omega_init,
                        max_columns,
                        windows_reused,
                        filter,
                    },
                    layout,
                )))
            }
        }
    }

    /// preCICE-like IQN-ILS defaults (coupling.md §2.3).
    pub fn iqn_ils_default() -> Self {
        Self::iqn_ils(0.1)
    }

    /// IQN-ILS with the first iteration relaxed by `omega_init` and preCICE-like defaults
    /// otherwise: 100 columns, 10 windows reused, QR2 filter 1e-2 (coupling.md §2.3).
    pub fn iqn_ils(omega_init: f64) -> Self {
        Self::IqnIls {
            omega_init,
            max_columns: 100,
            windows_reused: 10,
            filter: 1e-2,
        }
    }
}

/// What to do when a window reaches [`CouplingParams::max_iterations`] unconverged.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CapPolicy {
    /// Stop the run with [`CouplingError::NotConverged`] (preCICE `strict="true"`).
    Strict,
    /// Accept the last iterate, mark the window [`WindowStatus::CapReached`] and go on
    /// (preCICE's default behaviour).
    Lenient,
}

/// The first iterate x₀ of a window, from the converged values of earlier windows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Predictor {
    /// x₀ = x_n, the last converged value (preCICE v3).
    Constant,
    /// x₀ = 2 x_n − x_{n−1} (preCICE v2 `extrapolation-order 1`); constant in the first window.
    Linear,
    /// x₀ = 3 x_n − 3 x_{n−1} + x_{n−2}, exact for motion quadratic in time (the error of the
    /// linear one is Δt² ẍ, of this one Δt³ x⃛); linear in the second window, constant in the
    /// first.
    Quadratic,
}

/// Every knob of the coupling scheme (units in the field docs; defaults in `Default`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CouplingParams {
    /// Explicit or implicit; default implicit.
    pub scheme: Scheme,
    /// Acceleration of the implicit scheme; default Aitken with ω_init = 0.1.
    pub acceleration: AccelerationParams,
    /// Relative tolerance ε_rel of the test ‖x̃ − x‖₂ ≤ ε_rel ‖x̃‖₂ per field; default 1e-4
    /// (preCICE FSI3 tutorial).
    pub rel_tol: f64,
    /// Absolute floor ε_abs (units of the interface data, ℓ₂ over the field): a field also
    /// counts as converged when ‖x̃ − x‖₂ ≤ ε_abs, which matters in the first windows when the
    /// data is near zero. Default 1e-10.
    pub abs_tol: f64,
    /// Most sub-iterations per window (≥ 1); default 50.
    pub max_iterations: usize,
    /// What a window that reaches the cap does; default lenient.
    pub on_cap: CapPolicy,
    /// First iterate of each window; default constant.
    pub predictor: Predictor,
    /// The watch over the staggering residual of the explicit scheme (unused by the implicit
    /// one); default on, limit 3e-2 over 50 windows.
    pub staggering: StaggeringParams,
}

impl Default for CouplingParams {
    fn default() -> Self {
        Self {
            scheme: Scheme::Implicit,
            acceleration: AccelerationParams::Aitken { omega_init: 0.1 },
            rel_tol: 1e-4,
            abs_tol: 1e-10,
            max_iterations: 50,
            on_cap: CapPolicy::Lenient,
            predictor: Predictor::Constant,
            staggering: StaggeringParams::default(),
        }
    }
}

impl CouplingParams {
    /// Checks the ranges of the knobs.
    pub fn validate(&self) -> Result<(), CouplingError> {
        if !(self.rel_tol > 0.0 && self.rel_tol <= 1.0) {
            return Err(CouplingError::Parameter(format!(
                "rel_tol = {} must be in (0, 1]",
                self.rel_tol
            )));
        }
        if self.abs_tol.is_nan() || self.abs_tol < 0.0 {
            return Err(CouplingError::Parameter(format!(
                "abs_tol = {} must be ≥ 0",
                self.abs_tol
            )));
        }
        if self.max_iterations == 0 {
            return Err(CouplingError::Parameter(
                "max_iterations must be ≥ 1".to_owned(),
            ));
        }
        self.staggering.check().map_err(CouplingError::Parameter)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn params_read_from_text_with_defaults_and_reject_unknown_keys() {
        let p: CouplingParams = serde_json::from_str(
            r#"{"acceleration": {"method": "iqn_ils", "omega_init": 0.2, "max_columns": 40,
                "windows_reused": 5, "filter": 0.001}, "max_iterations": 30, "on_cap": "strict"}"#,
        )
        .unwrap();
        assert_eq!(p.max_iterations, 30);
        assert_eq!(p.on_cap, CapPolicy::Strict);
        assert_eq!(p.rel_tol, CouplingParams::default().rel_tol);
        assert!(matches!(
            p.acceleration,
            AccelerationParams::IqnIls {
                max_columns: 40,
                ..
            }
        ));
        p.validate().unwrap();
        let bad = serde_json::from_str::<CouplingParams>(
            r#"{"acceleration": {"method": "aitken", "omega": 0.2}}"#,
        );
        assert!(bad.is_err());
        let bad = serde_json::from_str::<CouplingParams>(r#"{"max_iteration": 3}"#);
        assert!(bad.is_err());
        let p = CouplingParams {
            rel_tol: 0.0,
            ..CouplingParams::default()
        };
        assert!(p.validate().is_err());
        assert!(
            AccelerationParams::Aitken { omega_init: 1.5 }
                .build(&InterfaceLayout::single(3))
                .is_err()
        );
    }
}

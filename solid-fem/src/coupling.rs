//! The solid side of a partitioned coupling, behind a small trait that a coupler drives either
//! in-process (tests) or over the inter-process protocol.
//!
//! Call order (as in preCICE's participant loop): `setup(points)` once; then per window
//! `checkpoint()`, `advance(window, forces)`, `interface_kinematics(..)`, and either accept
//! (do nothing) or `restore(&checkpoint)` and advance the same window again with new forces.

use crate::error::FemError;
use crate::generalized_alpha::{AdvanceReport, DynamicState, GeneralizedAlpha};
use crate::interface::InterfaceOperator;
use crate::material::{HyperelasticMaterial, StVenantKirchhoff};
use crate::model::PlateModel;
use crate::params::FemParams;

/// Point kinematics at the end of a window, one entry per interface point.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct InterfaceKinematics {
    /// Displacement `u_p = Σ_a H_pa u_a` \[m\] (current position `x_p = X_p + u_p`).
    pub displacement: Vec<[f64; 2]>,
    /// Velocity `v_p = Σ_a H_pa v_a` \[m/s\].
    pub velocity: Vec<[f64; 2]>,
    /// Acceleration `a_p = Σ_a H_pa a_a` \[m/s²\].
    pub acceleration: Vec<[f64; 2]>,
}

impl InterfaceKinematics {
    /// Zeroed arrays for `n` points.
    pub fn with_points(n: usize) -> Self {
        Self {
            displacement: vec![[0.0; 2]; n],
            velocity: vec![[0.0; 2]; n],
            acceleration: vec![[0.0; 2]; n],
        }
    }
}

/// What a coupler needs from a solid participant.
pub trait SolidParticipant {
    /// Error type of the participant.
    type Error: std::error::Error + Send + Sync + 'static;
    /// Full state for implicit coupling (restoring it makes the next `advance` bit-identical).
    type Checkpoint: Clone;

    /// Registers the interface points in material coordinates \[m\]; fails if a point is
    /// outside the body. May be called again to replace the points.
    fn setup(&mut self, points: &[[f64; 2]]) -> Result<(), Self::Error>;

    /// Number of interface points registered.
    fn n_points(&self) -> usize;

    /// Current time \[s\].
    fn time(&self) -> f64;

    /// Advances by `window` \[s\] with the point forces `forces` \[N/m\] (one per point, held
    /// constant over the window).
    fn advance(&mut self, window: f64, forces: &[[f64; 2]]) -> Result<(), Self::Error>;

    /// Writes the point kinematics of the current state into `out` (resized as needed).
    fn interface_kinematics(&self, out: &mut InterfaceKinematics) -> Result<(), Self::Error>;

    /// Saves the full state.
    fn checkpoint(&self) -> Self::Checkpoint;

    /// Returns to a saved state.
    fn restore(&mut self, checkpoint: &Self::Checkpoint);
}

/// The FEM plate as a coupling participant: generalized-α in time, `H` from the Q2 shape
/// functions.
#[derive(Debug)]
pub struct FemSolid<M: HyperelasticMaterial = StVenantKirchhoff> {
    integrator: GeneralizedAlpha<M>,
    interface: Option<InterfaceOperator>,
    load: Vec<f64>,
    last_report: AdvanceReport,
}

impl FemSolid<StVenantKirchhoff> {
    /// The plate of `params`, at rest at `t = 0`, equilibrated acceleration under its body
    /// load.
    pub fn new(params: &FemParams) -> Result<Self, FemError> {
        let model = PlateModel::new(params)?;
        Self::from_integrator(GeneralizedAlpha::new(model, params.time, params.newton)?)
    }
}

impl<M: HyperelasticMaterial> FemSolid<M> {
    /// Wraps an integrator, which from now on keeps the first Newton factorisation of a
    /// window for its repetitions ([`GeneralizedAlpha::set_reuse_start_tangent`]).
    pub fn from_integrator(mut integrator: GeneralizedAlpha<M>) -> Result<Self, FemError> {
        integrator.set_reuse_start_tangent(true);
        let load = vec![0.0; integrator.model().n_full()];
        Ok(Self {
            integrator,
            interface: None,
            load,
            last_report: AdvanceReport::default(),
        })
    }

    /// The time integrator (state, model, timings).
    pub fn integrator(&self) -> &GeneralizedAlpha<M> {
        &self.integrator
    }

    /// Turns the reuse of a window's start factorisation off (or on again), for benchmarks:
    /// the results are the same either way.
    pub fn set_reuse_start_tangent(&mut self, on: bool) {
        self.integrator.set_reuse_start_tangent(on);
    }

    /// The interface operator, once set up.
    pub fn interface(&self) -> Option<&InterfaceOperator> {
        self.interface.as_ref()
    }

    /// Counters of the last `advance`.
    pub fn last_report(&self) -> &AdvanceReport {
        &self.last_report
    }

    /// The nodal load `f_ext = f_body + Hᵀ forces` of the last `advance` (all dofs).
    pub fn nodal_load(&self) -> &[f64] {
        &self.load
    }
}

impl<M: HyperelasticMaterial> SolidParticipant for FemSolid<M> {
    type Error = FemError;
    type Checkpoint = DynamicState;

    fn setup(&mut self, points: &[[f64; 2]]) -> Result<(), FemError> {
        self.interface = Some(InterfaceOperator::new(
            self.integrator.model().mesh(),
            points,
        )?);
        Ok(())
    }

    fn n_points(&self) -> usize {
        self.interface.as_ref().map_or(0, |h| h.n_points())
    }

    fn time(&self) -> f64 {
        self.integrator.state().t
    }

    fn advance(&mut self, window: f64, forces: &[[f64; 2]]) -> Result<(), FemError> {
        let h = self.interface.as_ref().ok_or(FemError::NotSetUp)?;
        if forces.len() != h.n_points() {
            return Err(FemError::InterfaceSize {
                what: "point forces",
                expected: h.n_points(),
                got: forces.len(),
            });
        }
        self.load
            .copy_from_slice(self.integrator.model().body_load());
        h.add_nodal_forces(forces, &mut self.load);
        self.last_report = self.integrator.advance(window, &self.load)?;
        Ok(())
    }

    fn interface_kinematics(&self, out: &mut InterfaceKinematics) -> Result<(), FemError> {
        let h = self.interface.as_ref().ok_or(FemError::NotSetUp)?;
        let n = h.n_points();
        out.displacement.resize(n, [0.0; 2]);
        out.velocity.resize(n, [0.0; 2]);
        out.acceleration.resize(n, [0.0; 2]);
        let state = self.integrator.state();
        h.interpolate(&state.u, &mut out.displacement);
        h.interpolate(&state.v, &mut out.velocity);
        h.interpolate(&state.a, &mut out.acceleration);
        Ok(())
    }

    fn checkpoint(&self) -> DynamicState {
        self.integrator.state().clone()
    }

    fn restore(&mut self, checkpoint: &DynamicState) {
        self.integrator.set_state(checkpoint);
    }
}

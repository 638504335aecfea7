//! The TLSPH plate as a coupling participant, behind the FEM plate's
//! [`SolidParticipant`] contract (`solid_fem::coupling`): interface points in material
//! coordinates, kinematics `H u`, `H v`, `H a` at those points, point forces spread by `Hᵀ`
//! ([`super::mls_interface`]), checkpoint/restore of the full state.
//!
//! The reported velocity is by default the window mean `v̄ = (u(t_n + Δt_c) − u(t_n))/Δt_c`
//! ([`super::params::InterfaceVelocity`]), the velocity of the straight path on which the
//! fluid moves its dummy particles over the window.

use solid_fem::coupling::{InterfaceKinematics, SolidParticipant};

use super::error::TlsphError;
use super::mls_interface::MlsInterpolation;
use super::params::{InterfaceVelocity, SphSolidParams};
use super::st_venant_kirchhoff::{Material, StVenantKirchhoff};
use super::tlsph_plate::TlsphPlate;
use super::velocity_verlet::{AdvanceReport, PlateState, VelocityVerlet};
use crate::kernel::Kernel;
use crate::wendland_c2::WendlandC2;

/// The TLSPH plate with its state, integrator and interface operator.
#[derive(Debug, Clone)]
pub struct TlsphSolid<K: Kernel = WendlandC2, M: Material = StVenantKirchhoff> {
    plate: TlsphPlate<K, M>,
    integrator: VelocityVerlet,
    state: PlateState,
    interface: Option<MlsInterpolation>,
    external: Vec<[f64; 2]>,
    last_report: AdvanceReport,
    /// `v̄ = (u(t_n + Δt_c) − u(t_n))/Δt_c` of the last `advance` [m/s]; `None` before the
    /// first one and after a `restore`.
    window_mean_velocity: Option<Vec<[f64; 2]>>,
}

impl TlsphSolid<WendlandC2, StVenantKirchhoff> {
    /// The plate of `params` at rest at `t = 0` (acceleration `g`).
    pub fn new(params: &SphSolidParams) -> Result<Self, TlsphError> {
        Ok(Self::from_plate(TlsphPlate::new(params)?))
    }
}

impl<K: Kernel, M: Material> TlsphSolid<K, M> {
    /// Wraps a plate, at rest at `t = 0`.
    pub fn from_plate(plate: TlsphPlate<K, M>) -> Self {
        Self {
            integrator: VelocityVerlet::new(&plate),
            state: PlateState::at_rest(&plate),
            external: plate.body_forces().to_vec(),
            interface: None,
            plate,
            last_report: AdvanceReport::default(),
            window_mean_velocity: None,
        }
    }

    /// The plate model.
    pub fn plate(&self) -> &TlsphPlate<K, M> {
        &self.plate
    }

    /// The current state.
    pub fn state(&self) -> &PlateState {
        &self.state
    }

    /// The interface operator, once set up.
    pub fn interface(&self) -> Option<&MlsInterpolation> {
        self.interface.as_ref()
    }

    /// Sub-steps of the last `advance`.
    pub fn last_report(&self) -> AdvanceReport {
        self.last_report
    }

    /// Per-particle external forces `m g + Hᵀ f` [N/m] of the last `advance`.
    pub fn particle_loads(&self) -> &[[f64; 2]] {
        &self.external
    }

    /// Displacement of point A \[m\].
    pub fn point_a(&self) -> [f64; 2] {
        self.plate.point_a_displacement(&self.state.u)
    }
}

impl<K: Kernel, M: Material> SolidParticipant for TlsphSolid<K, M> {
    type Error = TlsphError;
    type Checkpoint = PlateState;

    fn setup(&mut self, points: &[[f64; 2]]) -> Result<(), TlsphError> {
        let plate = &self.plate;
        self.interface = Some(MlsInterpolation::new(
            plate.kernel(),
            plate.reference_positions(),
            plate.volumes(),
            points,
            |x| plate.contains(x),
        )?);
        Ok(())
    }

    fn n_points(&self) -> usize {
        self.interface.as_ref().map_or(0, |h| h.n_points())
    }

    fn time(&self) -> f64 {
        self.state.t
    }

    fn advance(&mut self, window: f64, forces: &[[f64; 2]]) -> Result<(), TlsphError> {
        let h = self.interface.as_ref().ok_or(TlsphError::NotSetUp)?;
        if forces.len() != h.n_points() {
            return Err(TlsphError::InterfaceSize {
                what: "point forces",
                expected: h.n_points(),
                got: forces.len(),
            });
        }
        if let Some((index, f)) = forces
            .iter()
            .enumerate()
            .find(|(_, f)| !(f[0].is_finite() && f[1].is_finite()))
        {
            return Err(TlsphError::NonFiniteForce {
                index,
                fx: f[0],
                fy: f[1],
            });
        }
        self.external.copy_from_slice(self.plate.body_forces());
        h.spread(forces, &mut self.external);
        // The buffer holds u(t_n) during the advance, then becomes v̄.
        let mut mean = self.window_mean_velocity.take().unwrap_or_default();
        mean.clone_from(&self.state.u);
        self.last_report =
            self.integrator
                .advance(&self.plate, &mut self.state, window, &self.external, 0.0)?;
        // window > 0 here: the integrator refuses anything else
        let inv_dt = 1.0 / window;
        for (m, u) in mean.iter_mut().zip(&self.state.u) {
            *m = [(u[0] - m[0]) * inv_dt, (u[1] - m[1]) * inv_dt];
        }
        self.window_mean_velocity = Some(mean);
        Ok(())
    }

    fn interface_kinematics(&self, out: &mut InterfaceKinematics) -> Result<(), TlsphError> {
        let h = self.interface.as_ref().ok_or(TlsphError::NotSetUp)?;
        let n = h.n_points();
        out.displacement.resize(n, [0.0; 2]);
        out.velocity.resize(n, [0.0; 2]);
        out.acceleration.resize(n, [0.0; 2]);
        h.interpolate(&self.state.u, &mut out.displacement);
        let velocity = match (
            self.plate.params().interface.velocity,
            &self.window_mean_velocity,
        ) {
            (InterfaceVelocity::WindowMean, Some(mean)) => mean,
            _ => &self.state.v,
        };
        h.interpolate(velocity, &mut out.velocity);
        h.interpolate(&self.state.a, &mut out.acceleration);
        Ok(())
    }

    fn checkpoint(&self) -> PlateState {
        self.state.clone()
    }

    fn restore(&mut self, checkpoint: &PlateState) {
        self.state.clone_from(checkpoint);
        self.window_mean_velocity = None;
    }
}

//! A cylinder oscillating inside a fixed concentric cylinder: the added mass and the damping
//! that the fluid gives a moving body, for comparison with the exact solution of the linearised
//! (unsteady Stokes) problem (Stokes 1851 for the unbounded case; confined: Chen, Wambsganss &
//! Jendrzejczyk, J. Appl. Mech. 43 (1976) 325; evaluated by `docs/scripts/oscillating_cylinder.py`).
//!
//! The inner cylinder of a [`Scene::annulus`] (radius a, outer fixed wall b) is driven along x
//! with
//!
//!   X(t) = X0 s(t) sin ωt,  s = (1 − cos(πt/T))/2 over the first period T, then 1,
//!
//! in fluid at rest, one coupling window of [`WINDOW`] at a time through the driven-body
//! interface ([`FluidSolver::set_body_kinematics`], [`FluidSolver::advance_window`]). The
//! window-averaged force on the cylinder is fitted over whole periods to
//! F_x = F̄ + F_s sin ωt + F_c cos ωt and written as
//!
//!   F_x = −m_d (k_a dU/dt + k_d ω U),  m_d = ρ0 π a²,  U = dX/dt,
//!
//! so that k_a = F_s / (m_d X0 ω²) is the added-mass coefficient and k_d = −F_c / (m_d X0 ω²)
//! the damping coefficient (the part of the force in phase with −U, the part that does work).

use crate::coupling::BodyKinematics;
use crate::geometry::Shape;
use crate::params::FluidParams;
use crate::scene::{AnnulusWall, Scene};
use crate::{FluidSolver, SphError};
use std::f64::consts::PI;

/// Coupling window \[s\]; the period must be a whole number of windows.
pub const WINDOW: f64 = 1e-3;

/// The oscillation and the annulus it happens in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OscillatingCylinder {
    /// Radius a of the oscillating inner cylinder \[m\].
    pub inner_radius: f64,
    /// Radius b of the fixed outer cylinder \[m\].
    pub outer_radius: f64,
    /// Amplitude X0 \[m\].
    pub amplitude: f64,
    /// Frequency f = ω/2π \[Hz\].
    pub frequency: f64,
}

impl Default for OscillatingCylinder {
    /// The Turek–Hron cylinder (a = 0.05 m) in b = 0.15 m, X0 = 0.005 m (KC = πX0/a = 0.31),
    /// f = 2 Hz (near FSI2's flapping frequency, so that the Stokes layer √(2ν/ω) at ν = 1e-3
    /// m²/s is the plate's, 0.0126 m).
    fn default() -> Self {
        Self {
            inner_radius: 0.05,
            outer_radius: 0.15,
            amplitude: 0.005,
            frequency: 2.0,
        }
    }
}

/// One window's record.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WindowRecord {
    /// Middle of the window \[s\].
    pub t: f64,
    /// Displacement X there \[m\].
    pub x: f64,
    /// Velocity U [m/s].
    pub u: f64,
    /// Window-averaged force on the cylinder [N/m].
    pub force: [f64; 2],
    /// Its viscous part (the fluid–wall pairs' viscous force), x component [N/m].
    pub force_x_viscous: f64,
}

/// The coefficients of one fit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Coefficients {
    /// Added-mass coefficient k_a [-].
    pub added_mass: f64,
    /// Damping coefficient k_d [-].
    pub damping: f64,
    /// Mean force F̄ [N/m].
    pub mean_force: f64,
}

/// The fit of the force and of its pressure and viscous parts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fit {
    /// Total force.
    pub total: Coefficients,
    /// Pressure part (total − viscous).
    pub pressure: Coefficients,
    /// Viscous part.
    pub viscous: Coefficients,
}

impl OscillatingCylinder {
    /// ω [rad/s].
    pub fn omega(&self) -> f64 {
        2.0 * PI * self.frequency
    }

    /// X, dX/dt, d²X/dt² of the ramped motion at time t.
    pub fn motion(&self, t: f64) -> [f64; 3] {
        let period = 1.0 / self.frequency;
        let (omega, x0) = (self.omega(), self.amplitude);
        let (s, ds, dds) = if t < period {
            let k = PI / period;
            (
                0.5 * (1.0 - (k * t).cos()),
                0.5 * k * (k * t).sin(),
                0.5 * k * k * (k * t).cos(),
            )
        } else {
            (1.0, 0.0, 0.0)
        };
        let (sn, cs) = (omega * t).sin_cos();
        [
            x0 * s * sn,
            x0 * (ds * sn + s * omega * cs),
            x0 * (dds * sn + 2.0 * ds * omega * cs - s * omega * omega * sn),
        ]
    }

    /// Windows per period.
    pub fn windows_per_period(&self) -> Result<usize, SphError> {
        let period = 1.0 / self.frequency;
        let n = (period / WINDOW).round();
        if self.frequency.is_finite()
            && self.frequency > 0.0
            && n >= 1.0
            && (n * WINDOW - period).abs() <= 1e-9
        {
            Ok(n as usize)
        } else {
            Err(SphError::Setup(format!(
                "oscillating cylinder: the period 1/f = {period} s must be a whole number of \
                 {WINDOW} s windows"
            )))
        }
    }

    /// Run `periods` periods in the fluid of `params` and return every window's record;
    /// `progress` is called after each period with its index and that period's own fit.
    pub fn run(
        &self,
        params: &FluidParams,
        periods: usize,
        mut progress: impl FnMut(usize, &Fit),
    ) -> Result<Vec<WindowRecord>, SphError> {
        let per_period = self.windows_per_period()?;
        let mut scene = Scene::annulus(
            self.inner_radius,
            self.outer_radius,
            AnnulusWall::Inner,
            params,
        )?;
        // the inner cylinder moves: only the outer wall bounds the fluid
        scene
            .confinement
            .obstacles
            .retain(|o| matches!(o, Shape::Exterior { .. }));
        let mut fluid = FluidSolver::new(scene, params.clone())?;
        let body = fluid
            .body_index("inner")
            .ok_or_else(|| SphError::Setup("annulus without an inner body".into()))?;
        let points = fluid.interface_points(body)?;
        let kinematics = |t: f64| {
            let [x, u, a] = self.motion(t);
            BodyKinematics {
                pos: points.iter().map(|q| [q.x[0] + x, q.x[1]]).collect(),
                vel: vec![[u, 0.0]; points.len()],
                acc: vec![[a, 0.0]; points.len()],
            }
        };
        let mut records = Vec::with_capacity(periods * per_period);
        for n in 0..periods * per_period {
            let t0 = n as f64 * WINDOW;
            let t1 = t0 + WINDOW;
            fluid.set_body_kinematics(body, t0, kinematics(t0), t1, kinematics(t1))?;
            let f = fluid.advance_window(body, WINDOW)?;
            let t = 0.5 * (t0 + t1);
            let [x, u, _] = self.motion(t);
            records.push(WindowRecord {
                t,
                x,
                u,
                force: f.total,
                force_x_viscous: f.per_particle_viscous.iter().map(|v| v[0]).sum(),
            });
            if (n + 1) % per_period == 0 {
                let first = n + 1 - per_period;
                progress(n / per_period, &self.fit(&records[first..], params.rho0));
            }
        }
        Ok(records)
    }

    /// Least-squares fit over `records` (whole periods): F̄ = ⟨F⟩, F_s = 2⟨F sin ωt⟩,
    /// F_c = 2⟨F cos ωt⟩, then k_a = F_s / (m_d X0 ω²), k_d = −F_c / (m_d X0 ω²).
    pub fn fit(&self, records: &[WindowRecord], rho0: f64) -> Fit {
        let omega = self.omega();
        let scale = rho0 * PI * self.inner_radius.powi(2) * self.amplitude * omega * omega;
        let n = records.len().max(1) as f64;
        let coefficients = |value: &dyn Fn(&WindowRecord) -> f64| {
            let (mut m, mut s, mut c) = (0.0, 0.0, 0.0);
            for r in records {
                let (sn, cs) = (omega * r.t).sin_cos();
                let f = value(r);
                m += f;
                s += f * sn;
                c += f * cs;
            }
            Coefficients {
                added_mass: 2.0 * s / n / scale,
                damping: -2.0 * c / n / scale,
                mean_force: m / n,
            }
        };
        Fit {
            total: coefficients(&|r| r.force[0]),
            pressure: coefficients(&|r| r.force[0] - r.force_x_viscous),
            viscous: coefficients(&|r| r.force_x_viscous),
        }
    }
}

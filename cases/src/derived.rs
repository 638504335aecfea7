//! Numbers that follow from a case: dimensionless groups, elastic constants, plate geometry,
//! particle counts and time-step estimates.
//!
//! Formulas: Re = Ū D / ν_f with D = 2r, β = ρ_s/ρ_f, Ae = E / (ρ_f Ū²),
//! μ_s = E / (2(1 + ν_s)), λ_s = ν_s E / ((1 + ν_s)(1 − 2ν_s)) (Turek & Hron 2006, §2);
//! acoustic step Δt_c = CFL · h / c0 and viscous step Δt_ν = 0.125 h² / ν (Morris, Fox & Zhu,
//! JCP 136 (1997) 214; Monaghan 1992).

use crate::schema::{Case, Cylinder, Fluid, Plate, PlateModel, Solid, SolidModel};

/// Floor of the default sound speed, m/s: c0 = max(10 · 1.5 Ū, `MIN_SOUND_SPEED`), so that a
/// case without inflow (Ū = 0) still gets a usable equation of state. Such cases should set
/// `fluid.sound_speed` from their own velocity scale (e.g. 10 √(g H) for a tank under gravity).
pub const MIN_SOUND_SPEED: f64 = 1.0;

/// Factor of the default sound speed over the peak inflow velocity (weakly compressible SPH:
/// Mach ≤ 0.1 keeps density fluctuations ≤ 1 %; Monaghan 1994, Sun et al. 2017).
pub const SOUND_SPEED_FACTOR: f64 = 10.0;

/// Which participants a case needs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Scene {
    /// The SPH fluid runs: `[fluid]` is present.
    pub fluid: bool,
    /// The solid runs: the plate is elastic and `[solid]` is present.
    pub solid: bool,
}

/// What kind of run a case is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum CaseKind {
    /// Solid alone (CSM1–3): an elastic plate, no fluid.
    SolidOnly,
    /// Fluid alone (CFD1–3, empty channel, cylinder only): rigid bodies.
    FluidOnly,
    /// Fluid, solid and coupler (FSI1–3).
    Fsi,
}

impl CaseKind {
    /// `"solid"`, `"fluid"` or `"fsi"`.
    pub fn as_str(self) -> &'static str {
        match self {
            CaseKind::SolidOnly => "solid",
            CaseKind::FluidOnly => "fluid",
            CaseKind::Fsi => "fsi",
        }
    }
}

impl std::fmt::Display for CaseKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            CaseKind::SolidOnly => "solid only (CSM: the solid participant alone)",
            CaseKind::FluidOnly => "fluid only (CFD: the fluid participant alone)",
            CaseKind::Fsi => "FSI (fluid + solid + coupler)",
        })
    }
}

/// Elastic constants of a St.Venant–Kirchhoff material, all in Pa except ν.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Elastic {
    /// Young's modulus E = 2 μ (1 + ν).
    pub youngs_modulus: f64,
    /// Shear modulus (Lamé μ) μ = E / (2 (1 + ν)).
    pub shear_modulus: f64,
    /// Lamé λ = ν E / ((1 + ν)(1 − 2ν)).
    pub lambda: f64,
    /// Poisson ratio ν.
    pub poisson_ratio: f64,
}

impl Solid {
    /// E, μ and λ from whichever of E, μ the case gives (E wins if both are, which validation
    /// rejects; NaN if neither is).
    pub fn elastic(&self) -> Elastic {
        let nu = self.poisson_ratio;
        let (e, mu) = match (self.youngs_modulus, self.shear_modulus) {
            (Some(e), _) => (e, e / (2.0 * (1.0 + nu))),
            (None, Some(mu)) => (2.0 * mu * (1.0 + nu), mu),
            (None, None) => (f64::NAN, f64::NAN),
        };
        Elastic {
            youngs_modulus: e,
            shear_modulus: mu,
            lambda: nu * e / ((1.0 + nu) * (1.0 - 2.0 * nu)),
            poisson_ratio: nu,
        }
    }

    /// Plane-strain P-wave speed c_p = √((λ + 2μ) / ρ_s), m/s: bounds the explicit (SPH-solid)
    /// time step.
    pub fn wave_speed(&self) -> f64 {
        let m = self.elastic();
        ((m.lambda + 2.0 * m.shear_modulus) / self.density).sqrt()
    }
}

impl Fluid {
    /// Peak of the parabolic inflow, 1.5 Ū, m/s.
    pub fn peak_inflow(&self) -> f64 {
        1.5 * self.mean_inflow
    }

    /// c0: `sound_speed` if given, else max(10 · 1.5 Ū, [`MIN_SOUND_SPEED`]), m/s.
    pub fn resolved_sound_speed(&self) -> f64 {
        self.sound_speed
            .unwrap_or_else(|| (SOUND_SPEED_FACTOR * self.peak_inflow()).max(MIN_SOUND_SPEED))
    }

    /// Smoothing length h = h_over_dx · Δx, m.
    pub fn smoothing_length(&self) -> f64 {
        self.h_over_dx * self.dx
    }

    /// Start-up factor (1 − cos(π t / T)) / 2 for t < T, 1 after (T = `ramp_time`; Turek &
    /// Hron 2006). T = 0 means no ramp.
    pub fn ramp(&self, t: f64) -> f64 {
        if t >= self.ramp_time {
            1.0
        } else if t <= 0.0 {
            0.0
        } else {
            0.5 * (1.0 - (std::f64::consts::PI * t / self.ramp_time).cos())
        }
    }

    /// Inflow velocity u(0, y, t) = 1.5 Ū · 4 y (H − y) / H² · ramp(t), m/s, for a channel of
    /// height H (0 outside [0, H]).
    pub fn inflow_velocity(&self, y: f64, height: f64, t: f64) -> f64 {
        if !(0.0..=height).contains(&y) {
            return 0.0;
        }
        self.peak_inflow() * 4.0 * y * (height - y) / (height * height) * self.ramp(t)
    }
}

/// Where the plate is, in the reference configuration (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlateGeometry {
    /// x where the centreline meets the cylinder: cx + √(r² − offset²).
    pub root_x: f64,
    /// x where the lower edge meets the cylinder: cx + √(r² − (offset − t/2)²).
    pub root_x_bottom: f64,
    /// x where the upper edge meets the cylinder: cx + √(r² − (offset + t/2)²).
    pub root_x_top: f64,
    /// Tip x = root_x + length.
    pub tip_x: f64,
    /// Centreline y = cy + offset.
    pub centre_y: f64,
    /// Lower edge y = centre_y − t/2.
    pub bottom_y: f64,
    /// Upper edge y = centre_y + t/2.
    pub top_y: f64,
}

impl PlateGeometry {
    /// Point A of the benchmark: the tip at mid-thickness, (tip_x, centre_y).
    pub fn point_a(&self) -> [f64; 2] {
        [self.tip_x, self.centre_y]
    }
}

/// Geometry of `plate` clamped to `cylinder` (the plate's left end lies inside the disc; its
/// free length is measured on the centreline from the disc surface).
pub fn plate_geometry(plate: &Plate, cylinder: &Cylinder) -> PlateGeometry {
    let [cx, cy] = cylinder.centre;
    let r = cylinder.radius;
    let half = 0.5 * plate.thickness;
    let arc_x = |dy: f64| cx + (r * r - dy * dy).max(0.0).sqrt();
    let root_x = arc_x(plate.offset);
    let centre_y = cy + plate.offset;
    PlateGeometry {
        root_x,
        root_x_bottom: arc_x(plate.offset - half),
        root_x_top: arc_x(plate.offset + half),
        tip_x: root_x + plate.length,
        centre_y,
        bottom_y: centre_y - half,
        top_y: centre_y + half,
    }
}

/// Numbers derived from a case by [`Case::derived`]. `None` where the case lacks what the
/// number needs (e.g. no Reynolds number without a fluid and a cylinder).
#[derive(Debug, Clone, PartialEq)]
pub struct Derived {
    /// What kind of run the case is.
    pub kind: CaseKind,
    /// Which participants it needs.
    pub scene: Scene,
    /// Re = Ū D / ν_f, D = 2r (fluid and cylinder).
    pub reynolds: Option<f64>,
    /// β = ρ_s / ρ_f (fluid and solid).
    pub density_ratio: Option<f64>,
    /// E, μ_s, λ_s of the solid (solid).
    pub elastic: Option<Elastic>,
    /// Ae = E / (ρ_f Ū²) (fluid with Ū > 0 and solid).
    pub aeroelastic: Option<f64>,
    /// Point A, the plate tip at mid-thickness, m (plate).
    pub point_a: Option<[f64; 2]>,
    /// Point B, the upstream end of the cylinder (cx − r, cy), m (cylinder).
    pub point_b: Option<[f64; 2]>,
    /// Plate geometry (plate).
    pub plate: Option<PlateGeometry>,
    /// Peak inflow 1.5 Ū, m/s (fluid).
    pub peak_inflow: Option<f64>,
    /// Resolved sound speed c0, m/s (fluid).
    pub sound_speed: Option<f64>,
    /// Mach number 1.5 Ū / c0 (fluid).
    pub mach: Option<f64>,
    /// Smoothing length h = h_over_dx · Δx, m (fluid).
    pub smoothing_length: Option<f64>,
    /// Fluid spacings through the plate, thickness / Δx (fluid and plate).
    pub plate_spacings: Option<f64>,
    /// Estimated fluid particles: (channel area − disc − plate) / Δx², walls and buffers not
    /// included (fluid).
    pub fluid_particles: Option<usize>,
    /// Acoustic time-step estimate CFL · h / c0, s (fluid).
    pub dt_acoustic: Option<f64>,
    /// Viscous time-step limit 0.125 h² / ν, s (fluid).
    pub dt_viscous: Option<f64>,
    /// Estimated fluid steps: end_time / min(Δt_acoustic, Δt_viscous) (fluid).
    pub fluid_steps: Option<u64>,
    /// FEM degrees of freedom 2 (2nx + 1)(2ny + 1) of the Q2 plate mesh (elastic plate solved
    /// with `model = "fem"`).
    pub solid_dofs: Option<usize>,
    /// SPH-solid particles of the plate: n · (round(length / Δx) + 1) with Δx = thickness /
    /// (n − 1) (outer rows on the surfaces), n = particles_across (elastic plate solved with
    /// `model = "sph"`); 355 for the default n = 5.
    pub solid_particles: Option<usize>,
    /// Plane-strain P-wave speed of the solid, m/s (solid).
    pub solid_wave_speed: Option<f64>,
    /// Coupling windows: ⌈end_time / window⌉ (FSI).
    pub coupling_windows: Option<u64>,
}

impl Case {
    /// Which participants the case needs: fluid if `[fluid]` is present, solid if the plate is
    /// elastic and `[solid]` is present.
    pub fn scene(&self) -> Scene {
        let elastic = self
            .plate
            .as_ref()
            .is_some_and(|p| p.model == PlateModel::Elastic);
        Scene {
            fluid: self.fluid.is_some(),
            solid: elastic && self.solid.is_some(),
        }
    }

    /// Solid only, fluid only or FSI (validation rejects scenes with neither participant;
    /// such a scene reads as [`CaseKind::SolidOnly`] here).
    pub fn kind(&self) -> CaseKind {
        match self.scene() {
            Scene {
                fluid: true,
                solid: true,
            } => CaseKind::Fsi,
            Scene {
                fluid: true,
                solid: false,
            } => CaseKind::FluidOnly,
            Scene { fluid: false, .. } => CaseKind::SolidOnly,
        }
    }

    /// Geometry of the plate, if the case has a plate and a cylinder.
    pub fn plate_geometry(&self) -> Option<PlateGeometry> {
        match (&self.plate, &self.cylinder) {
            (Some(p), Some(c)) => Some(plate_geometry(p, c)),
            _ => None,
        }
    }

    /// Point A (plate tip at mid-thickness), m; (0.6, 0.2) for Turek–Hron.
    pub fn point_a(&self) -> Option<[f64; 2]> {
        self.plate_geometry().map(|g| g.point_a())
    }

    /// All derived numbers; see [`Derived`].
    pub fn derived(&self) -> Derived {
        let scene = self.scene();
        let fluid = self.fluid.as_ref();
        let solid = self.solid.as_ref();
        let elastic_plate = scene.solid;
        let plate = self.plate_geometry();
        let elastic = solid.map(Solid::elastic);

        let reynolds = match (fluid, &self.cylinder) {
            (Some(f), Some(c)) => Some(f.mean_inflow * 2.0 * c.radius / f.viscosity),
            _ => None,
        };
        let density_ratio = match (fluid, solid) {
            (Some(f), Some(s)) => Some(s.density / f.density),
            _ => None,
        };
        let aeroelastic = match (fluid, elastic) {
            (Some(f), Some(m)) if f.mean_inflow > 0.0 => {
                Some(m.youngs_modulus / (f.density * f.mean_inflow * f.mean_inflow))
            }
            _ => None,
        };

        let sound_speed = fluid.map(Fluid::resolved_sound_speed);
        let h = fluid.map(Fluid::smoothing_length);
        let dt_acoustic = fluid.map(|f| f.cfl * f.smoothing_length() / f.resolved_sound_speed());
        let dt_viscous = fluid.map(|f| 0.125 * f.smoothing_length().powi(2) / f.viscosity);
        let fluid_steps = match (dt_acoustic, dt_viscous) {
            (Some(a), Some(v)) => Some((self.run.end_time / a.min(v)).ceil() as u64),
            _ => None,
        };
        let fluid_particles = fluid.map(|f| {
            let mut area = self.channel.length * self.channel.height;
            if let Some(c) = &self.cylinder {
                area -= std::f64::consts::PI * c.radius * c.radius;
            }
            if let (Some(p), Some(_)) = (&self.plate, &self.cylinder) {
                area -= p.length * p.thickness;
            }
            (area.max(0.0) / (f.dx * f.dx)).round() as usize
        });
        let plate_spacings = match (fluid, &self.plate) {
            (Some(f), Some(p)) => Some(p.thickness / f.dx),
            _ => None,
        };

        let (solid_dofs, solid_particles) = match (solid, &self.plate) {
            (Some(s), Some(p)) if elastic_plate => match s.model {
                SolidModel::Fem => (Some(2 * (2 * s.fem.nx + 1) * (2 * s.fem.ny + 1)), None),
                SolidModel::Sph => {
                    // Outer rows on the surfaces: spacing t/(n − 1), columns from the
                    // clamp arc to the tip inclusive.
                    let n = s.sph.particles_across.max(2);
                    let spacing = p.thickness / (n - 1) as f64;
                    (None, Some(n * ((p.length / spacing).round() as usize + 1)))
                }
            },
            _ => (None, None),
        };
        let coupling_windows = match &self.coupling {
            Some(c) if scene.fluid && scene.solid => {
                Some((self.run.end_time / c.window - 1e-9).ceil() as u64)
            }
            _ => None,
        };

        Derived {
            kind: self.kind(),
            scene,
            reynolds,
            density_ratio,
            elastic,
            aeroelastic,
            point_a: plate.map(|g| g.point_a()),
            point_b: self
                .cylinder
                .as_ref()
                .map(|c| [c.centre[0] - c.radius, c.centre[1]]),
            plate,
            peak_inflow: fluid.map(Fluid::peak_inflow),
            sound_speed,
            mach: fluid.map(|f| f.peak_inflow() / f.resolved_sound_speed()),
            smoothing_length: h,
            plate_spacings,
            fluid_particles,
            dt_acoustic,
            dt_viscous,
            fluid_steps,
            solid_dofs,
            solid_particles,
            solid_wave_speed: solid.map(Solid::wave_speed),
            coupling_windows,
        }
    }
}

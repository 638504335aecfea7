//! Every numerical knob of the TLSPH plate, with units and defaults, and the conversion from a
//! case file.
//!
//! | case key | parameter |
//! |---|---|
//! | `cylinder.centre`, `cylinder.radius`, `plate.length`, `plate.thickness`, `plate.offset` | [`PlateGeometry`] |
//! | `solid.density`, `solid.gravity`, `solid.shear_modulus` or `solid.youngs_modulus`, `solid.poisson_ratio` | [`SolidMaterial`] |
//! | `solid.sph.particles_across` | [`Discretisation::particles_across`] |
//! | `solid.sph.interface_velocity` | [`InterfaceParams::velocity`] |
//! | `solid.time_step` | [`TimeParams::output_step`] |
//!
//! The other knobs are not in the case schema and keep the defaults documented on each field.

use fsi_cases::{Case, PlateModel as CasePlateModel};

use super::error::TlsphError;

/// The plate clamped to the cylinder (Turek & Hron 2006 geometry by default).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlateGeometry {
    /// Cylinder centre \[m\]. Turek–Hron: (0.2, 0.2).
    pub cylinder_centre: [f64; 2],
    /// Cylinder radius \[m\]. Turek–Hron: 0.05.
    pub cylinder_radius: f64,
    /// Free length on the centreline, from the cylinder surface to the tip \[m\]. Turek–Hron:
    /// 0.35.
    pub length: f64,
    /// Thickness \[m\]. Turek–Hron: 0.02.
    pub thickness: f64,
    /// Centreline y minus cylinder centre y \[m\]. Turek–Hron: 0.
    pub offset: f64,
}

impl PlateGeometry {
    /// Turek & Hron (2006): cylinder (0.2, 0.2), r = 0.05, plate 0.35 × 0.02, no offset.
    pub fn turek_hron() -> Self {
        Self {
            cylinder_centre: [0.2, 0.2],
            cylinder_radius: 0.05,
            length: 0.35,
            thickness: 0.02,
            offset: 0.0,
        }
    }

    /// Centreline `y_c = y_C + offset` \[m\].
    pub fn centreline_y(&self) -> f64 {
        self.cylinder_centre[1] + self.offset
    }

    /// Where the centreline leaves the cylinder, `x_C + √(r² − offset²)` \[m\].
    pub fn root_x(&self) -> f64 {
        self.cylinder_centre[0]
            + (self.cylinder_radius.powi(2) - self.offset.powi(2))
                .max(0.0)
                .sqrt()
    }

    /// Tip `x_root + length` \[m\].
    pub fn tip_x(&self) -> f64 {
        self.root_x() + self.length
    }

    /// Point A: the tip at mid-thickness \[m\] (Turek–Hron: (0.6, 0.2)).
    pub fn point_a(&self) -> [f64; 2] {
        [self.tip_x(), self.centreline_y()]
    }

    /// Whether the reference point `x` lies inside the (closed) cylinder, with a slack of
    /// `slack` \[m\] outwards.
    pub fn in_cylinder(&self, x: [f64; 2], slack: f64) -> bool {
        let dx = x[0] - self.cylinder_centre[0];
        let dy = x[1] - self.cylinder_centre[1];
        (dx * dx + dy * dy).sqrt() <= self.cylinder_radius + slack
    }
}

/// St.Venant–Kirchhoff material of the plate (plane strain) and its body force.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolidMaterial {
    /// Reference density ρ0 [kg/m³]. Turek–Hron: 1000 (FSI2: 10000).
    pub density: f64,
    /// Lamé λ = νE/((1+ν)(1−2ν)) \[Pa\]. Turek–Hron (μ = 0.5e6, ν = 0.4): 2e6.
    pub lambda: f64,
    /// Shear modulus μ \[Pa\]. Turek–Hron: 0.5e6 (FSI3, CSM2: 2e6).
    pub mu: f64,
    /// Body force per unit mass g [m/s²]. CSM1–3: (0, −2); FSI: 0.
    pub gravity: [f64; 2],
}

impl SolidMaterial {
    /// CSM1/CSM3: ρ = 1000, μ = 0.5e6, ν = 0.4, g = (0, −2).
    pub fn csm3() -> Self {
        Self::from_shear_modulus(1000.0, 0.5e6, 0.4, [0.0, -2.0])
    }

    /// From ρ, μ, ν and g: λ = 2μν/(1 − 2ν).
    pub fn from_shear_modulus(density: f64, mu: f64, nu: f64, gravity: [f64; 2]) -> Self {
        Self {
            density,
            lambda: 2.0 * mu * nu / (1.0 - 2.0 * nu),
            mu,
            gravity,
        }
    }

    /// Young's modulus E = μ(3λ + 2μ)/(λ + μ) \[Pa\].
    pub fn youngs_modulus(&self) -> f64 {
        self.mu * (3.0 * self.lambda + 2.0 * self.mu) / (self.lambda + self.mu)
    }

    /// Poisson ratio ν = λ / (2(λ + μ)).
    pub fn poisson_ratio(&self) -> f64 {
        self.lambda / (2.0 * (self.lambda + self.mu))
    }

    /// Plane-strain P-wave speed c_p = √((λ + 2μ)/ρ0) [m/s] (Turek–Hron CSM: 54.8).
    pub fn wave_speed(&self) -> f64 {
        ((self.lambda + 2.0 * self.mu) / self.density).sqrt()
    }
}

/// How the particle volumes `V0` (the quadrature weights of the discrete energy
/// `Π = Σ_a V_a Ψ(F_a)`, and `m_a = ρ0 V_a`) are set through the thickness. Along the plate
/// every rule uses `Δx`, the tip column `Δx/2`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SurfaceVolumes {
    /// Simpson's rule through the thickness (odd `particles_across` only): row weights
    /// `Δx/3 · [1, 4, 2, 4, …, 2, 4, 1]`. Exact mass, and exact for the quadratic energy
    /// density of bending (∫ y² dy), so with the quadratic gradient the bending stiffness of
    /// the lattice is exact (default).
    #[default]
    Simpson,
    /// Trapezoidal rule: surface rows `Δx/2`. Exact mass; over-estimates ∫ y² dy by
    /// `2/(n − 1)²` (12.5 % at 5 across).
    Trapezoidal,
    /// Every particle carries V0 = Δx² (TrixiParticles' `oscillating_beam_2d.jl`): the plate
    /// is effectively `n/(n−1)` times thicker and heavier.
    Full,
}

/// How the kernel gradient is corrected.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum GradientCorrection {
    /// Bonet & Lok (1999): exact for linear fields ([`super::kernel_correction`]).
    BonetLok,
    /// Weighted least squares on the second-order Taylor expansion (Liszka & Orkisz 1980):
    /// exact for quadratic fields, so also for bending near the surfaces
    /// ([`super::quadratic_gradient_correction`]) (default).
    #[default]
    QuadraticLeastSquares,
}

/// How the plate is held by the cylinder.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ClampModel {
    /// Lattice particles inside the closed disc are held, the lattice reaching `clamp_depth`
    /// supports behind the arc (SPHinXsys' `FixBodyPartConstraint`, TrixiParticles' clamp).
    /// The stencils of the free particles near the root then straddle the clamp, where the
    /// strain jumps; measured too soft (CSM1 at 5 across: u_y(A) 6.8 % above Featflow, against
    /// 0.6 % with [`ClampModel::Arc`]; `fluid-sph/docs/tlsph.md`).
    Disc,
    /// One held particle per row **on** the arc; free lattice points closer than Δx/2 to the
    /// arc are dropped and the volumes along each row follow the trapezoidal rule on the actual
    /// spacing, so the elastic domain ends at the arc as in the FEM plate and no stencil reaches
    /// into the rigid cylinder (default).
    #[default]
    Arc,
}

/// Particle lattice and kernel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Discretisation {
    /// Rows of particles through the thickness, the outer two **on** the surfaces, so the
    /// spacing is Δx = t/(n − 1); default 5, ≥ 3 (notes/sph.md §D: ≥ 5 for the bending
    /// stiffness).
    pub particles_across: usize,
    /// Smoothing length over spacing h/Δx of the Wendland C2 kernel (support 2h); default 1.3,
    /// in [1.0, 3.0].
    pub h_over_dx: f64,
    /// [`ClampModel::Disc`] only: depth of the clamped lattice behind the cylinder surface, in
    /// kernel supports 2h; default 2.0, ≥ 0: clamped particles within one support of a free
    /// one then have full neighbourhoods themselves; deeper ones would have F = I and carry no
    /// stress.
    pub clamp_depth: f64,
    /// Volume weights through the thickness; default [`SurfaceVolumes::Simpson`].
    pub surface_volumes: SurfaceVolumes,
    /// Kernel-gradient correction; default [`GradientCorrection::QuadraticLeastSquares`].
    pub gradient: GradientCorrection,
    /// Whether the clamped particles' strain energy counts in `Π` (their `ω_a = V_a`; else 0);
    /// default true.
    pub clamped_energy: bool,
    /// How the cylinder holds the plate; default [`ClampModel::Arc`].
    pub clamp: ClampModel,
}

impl Default for Discretisation {
    fn default() -> Self {
        Self {
            particles_across: 5,
            h_over_dx: 1.3,
            clamp_depth: 2.0,
            surface_volumes: SurfaceVolumes::Simpson,
            gradient: GradientCorrection::QuadraticLeastSquares,
            clamped_energy: true,
            clamp: ClampModel::Arc,
        }
    }
}

/// Zero-energy-mode (hourglass) control.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HourglassParams {
    /// Ganzenmüller (2015) penalty coefficient α (dimensionless, default 0.1 as DualSPHysics'
    /// `hgfactor`; TrixiParticles suggests 0.01–0.1; 0 switches it off), ≥ 0.
    pub alpha: f64,
}

impl Default for HourglassParams {
    fn default() -> Self {
        Self { alpha: 0.1 }
    }
}

/// Explicit time stepping.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeParams {
    /// Courant number of the acoustic limit Δt ≤ cfl · Δx / c_p (c_p the plane-strain P-wave
    /// speed, Δx the particle spacing); default 0.5, in (0, 1]. Measured stability limit of the
    /// default discretisation (h/Δx = 1.3, 5 across): between 0.75 (stable, CSM3 numbers
    /// unchanged) and 1.0 (blows up within 0.01 s) (`fluid-sph/docs/tlsph.md`).
    /// Sub-steps inside a window are equal and no longer than this.
    pub cfl: f64,
    /// Sampling step of a standalone dynamic run \[s\] (`solid.time_step`, default 0.005): point
    /// A is recorded, and the probe/VTK schedules checked, every `output_step`.
    pub output_step: f64,
}

impl Default for TimeParams {
    fn default() -> Self {
        Self {
            cfl: 0.5,
            output_step: 0.005,
        }
    }
}

/// Damped dynamics to a static equilibrium (Otter 1966; Underwood 1983), for static cases.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RelaxationParams {
    /// Mass-proportional damping c = 2 ζ ω₁ [1/s] as a fraction ζ of the critical damping of
    /// the first bending mode, ω₁ = 1.8751² √(E′I/(ρ t L⁴)) (Euler–Bernoulli cantilever,
    /// E′ = E/(1 − ν²)); default 1.0 (critical), > 0.
    pub damping_ratio: f64,
    /// Converged when the RMS residual acceleration of the free particles is below
    /// `tolerance` · |g| (or · the RMS external acceleration when g = 0); default 1e-7, > 0.
    pub tolerance: f64,
    /// Longest relaxation time \[s\]; default 30, > 0. Not converged by then is an error.
    pub max_time: f64,
}

impl Default for RelaxationParams {
    fn default() -> Self {
        Self {
            damping_ratio: 1.0,
            tolerance: 1e-7,
            max_time: 30.0,
        }
    }
}

/// Which velocity the plate reports at the interface points at the end of a coupling window.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum InterfaceVelocity {
    /// The window mean `v̄ = (u(t_n + Δt_c) − u(t_n))/Δt_c` (default): the velocity of the
    /// straight path on which the fluid moves its dummy particles from `u(t_n)` to
    /// `u(t_n + Δt_c)`, so the fluid's positions and velocities agree and the work of the fluid
    /// force over the window, `F·v̄ Δt_c = F·Δu`, is the work done on the plate.
    #[default]
    WindowMean,
    /// The particles' velocity after the window's last explicit sub-step. It carries the
    /// plate's high-frequency modes at an arbitrary phase (the through-thickness P-wave is
    /// about 2.7 kHz at FSI3's stiffness, shorter than two windows).
    EndOfWindow,
}

/// What the plate hands to the coupling.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct InterfaceParams {
    /// Reported velocity; default [`InterfaceVelocity::WindowMean`].
    pub velocity: InterfaceVelocity,
}

/// All parameters of the TLSPH plate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SphSolidParams {
    /// Plate and cylinder.
    pub geometry: PlateGeometry,
    /// Material and gravity.
    pub material: SolidMaterial,
    /// Lattice and kernel.
    pub discretisation: Discretisation,
    /// Hourglass control.
    pub hourglass: HourglassParams,
    /// Time stepping.
    pub time: TimeParams,
    /// Static solution by damped dynamics.
    pub relaxation: RelaxationParams,
    /// Interface kinematics handed to the coupling.
    pub interface: InterfaceParams,
}

impl SphSolidParams {
    /// Turek–Hron CSM3 (also CSM1's material) with the default discretisation.
    pub fn csm3() -> Self {
        Self {
            geometry: PlateGeometry::turek_hron(),
            material: SolidMaterial::csm3(),
            discretisation: Discretisation::default(),
            hourglass: HourglassParams::default(),
            time: TimeParams::default(),
            relaxation: RelaxationParams::default(),
            interface: InterfaceParams::default(),
        }
    }

    /// Particle spacing Δx = t/(n − 1) \[m\].
    pub fn spacing(&self) -> f64 {
        self.geometry.thickness / (self.discretisation.particles_across as f64 - 1.0)
    }

    /// Smoothing length h = h_over_dx · Δx \[m\].
    pub fn smoothing_length(&self) -> f64 {
        self.discretisation.h_over_dx * self.spacing()
    }

    /// Checks every field's range.
    pub fn validate(&self) -> Result<(), TlsphError> {
        fn check(
            name: &'static str,
            value: f64,
            ok: bool,
            reason: &'static str,
        ) -> Result<(), TlsphError> {
            if ok && value.is_finite() {
                Ok(())
            } else {
                Err(TlsphError::InvalidParameter {
                    name,
                    value,
                    reason,
                })
            }
        }
        let g = &self.geometry;
        check(
            "geometry.cylinder_radius",
            g.cylinder_radius,
            g.cylinder_radius > 0.0,
            "must be > 0",
        )?;
        check("geometry.length", g.length, g.length > 0.0, "must be > 0")?;
        check(
            "geometry.thickness",
            g.thickness,
            g.thickness > 0.0,
            "must be > 0",
        )?;
        check(
            "geometry.offset",
            g.offset,
            g.offset.abs() + 0.5 * g.thickness < g.cylinder_radius,
            "|offset| + thickness/2 must be < cylinder radius",
        )?;
        for c in g.cylinder_centre {
            check("geometry.cylinder_centre", c, true, "must be finite")?;
        }
        let m = &self.material;
        check(
            "material.density",
            m.density,
            m.density > 0.0,
            "must be > 0",
        )?;
        check("material.mu", m.mu, m.mu > 0.0, "must be > 0")?;
        check(
            "material.lambda",
            m.lambda,
            m.lambda > -m.mu,
            "must be > −μ (positive bulk modulus)",
        )?;
        for c in m.gravity {
            check("material.gravity", c, true, "must be finite")?;
        }
        let d = &self.discretisation;
        check(
            "discretisation.particles_across",
            d.particles_across as f64,
            d.particles_across >= 3,
            "must be ≥ 3",
        )?;
        check(
            "discretisation.particles_across",
            d.particles_across as f64,
            d.surface_volumes != SurfaceVolumes::Simpson || d.particles_across % 2 == 1,
            "must be odd for Simpson volumes",
        )?;
        check(
            "discretisation.h_over_dx",
            d.h_over_dx,
            (1.0..=3.0).contains(&d.h_over_dx),
            "must be in [1, 3]",
        )?;
        check(
            "discretisation.clamp_depth",
            d.clamp_depth,
            d.clamp_depth >= 0.0,
            "must be ≥ 0 (kernel supports)",
        )?;
        check(
            "hourglass.alpha",
            self.hourglass.alpha,
            self.hourglass.alpha >= 0.0,
            "must be ≥ 0",
        )?;
        let t = &self.time;
        check(
            "time.cfl",
            t.cfl,
            t.cfl > 0.0 && t.cfl <= 1.0,
            "must be in (0, 1]",
        )?;
        check(
            "time.output_step",
            t.output_step,
            t.output_step > 0.0,
            "must be > 0",
        )?;
        let r = &self.relaxation;
        check(
            "relaxation.damping_ratio",
            r.damping_ratio,
            r.damping_ratio > 0.0,
            "must be > 0",
        )?;
        check(
            "relaxation.tolerance",
            r.tolerance,
            r.tolerance > 0.0,
            "must be > 0",
        )?;
        check(
            "relaxation.max_time",
            r.max_time,
            r.max_time > 0.0,
            "must be > 0",
        )?;
        Ok(())
    }
}

/// Why a case cannot be run by the TLSPH plate.
#[derive(Debug, thiserror::Error)]
pub enum CaseConversionError {
    /// The case has no `[plate]`, `[cylinder]` or `[solid]` table.
    #[error("case {case}: the SPH plate needs a [{table}] table")]
    Missing {
        /// Case name.
        case: String,
        /// The missing table.
        table: &'static str,
    },
    /// The plate is rigid.
    #[error(
        "case {case}: plate.model is \"rigid\", so there is nothing for the SPH plate to solve"
    )]
    Rigid {
        /// Case name.
        case: String,
    },
    /// A converted parameter is out of range.
    #[error("case {case}: {source}")]
    Invalid {
        /// Case name.
        case: String,
        /// The parameter error.
        source: TlsphError,
    },
}

impl SphSolidParams {
    /// The TLSPH plate of a case (validated). `solid.model` is not checked, so that
    /// `--solid sph` can run a case written for the FEM plate; the caller decides which model
    /// runs.
    pub fn from_case(case: &Case) -> Result<Self, CaseConversionError> {
        let missing = |table| CaseConversionError::Missing {
            case: case.name.clone(),
            table,
        };
        let plate = case.plate.as_ref().ok_or_else(|| missing("plate"))?;
        let cylinder = case.cylinder.as_ref().ok_or_else(|| missing("cylinder"))?;
        let solid = case.solid.as_ref().ok_or_else(|| missing("solid"))?;
        if plate.model != CasePlateModel::Elastic {
            return Err(CaseConversionError::Rigid {
                case: case.name.clone(),
            });
        }
        // The FEM-only keys of [solid] (fem, rho_inf, load_steps) do not apply.
        let elastic = solid.elastic();
        let n = solid.sph.particles_across;
        if n < 3 || n % 2 == 0 {
            return Err(CaseConversionError::Invalid {
                case: case.name.clone(),
                source: TlsphError::InvalidParameter {
                    name: "solid.sph.particles_across",
                    value: n as f64,
                    reason: "must be odd and ≥ 3 (outer rows on the surfaces, Simpson volumes \
                             through the thickness)",
                },
            });
        }
        let params = Self {
            geometry: PlateGeometry {
                cylinder_centre: cylinder.centre,
                cylinder_radius: cylinder.radius,
                length: plate.length,
                thickness: plate.thickness,
                offset: plate.offset,
            },
            material: SolidMaterial {
                density: solid.density,
                lambda: elastic.lambda,
                mu: elastic.shear_modulus,
                gravity: solid.gravity,
            },
            discretisation: Discretisation {
                particles_across: solid.sph.particles_across,
                ..Discretisation::default()
            },
            hourglass: HourglassParams::default(),
            time: TimeParams {
                output_step: solid.time_step,
                ..TimeParams::default()
            },
            relaxation: RelaxationParams::default(),
            interface: InterfaceParams {
                velocity: match solid.sph.interface_velocity {
                    fsi_cases::InterfaceVelocity::WindowMean => InterfaceVelocity::WindowMean,
                    fsi_cases::InterfaceVelocity::EndOfWindow => InterfaceVelocity::EndOfWindow,
                },
            },
        };
        params
            .validate()
            .map_err(|source| CaseConversionError::Invalid {
                case: case.name.clone(),
                source,
            })?;
        Ok(params)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fsi_cases::bundled_case_path;

    fn load(stem: &str, overrides: &[&str]) -> Case {
        let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
        Case::load(&bundled_case_path(stem), &overrides).unwrap()
    }

    #[test]
    fn csm3_case_gives_the_benchmark_parameters() {
        let p = SphSolidParams::from_case(&load("csm3", &["solid.model=sph"])).unwrap();
        let e = SphSolidParams::csm3();
        assert_eq!(p.geometry, e.geometry);
        assert_eq!(p.material.density, 1000.0);
        assert!((p.material.mu - 0.5e6).abs() < 1e-6);
        assert!((p.material.lambda - 2.0e6).abs() < 1e-3);
        assert!((p.material.youngs_modulus() - 1.4e6).abs() < 1e-3);
        assert!((p.material.poisson_ratio() - 0.4).abs() < 1e-12);
        assert_eq!(p.material.gravity, [0.0, -2.0]);
        assert_eq!(p.discretisation.particles_across, 5);
        assert_eq!(p.time.output_step, 0.005);
        assert!((p.spacing() - 0.005).abs() < 1e-15);
        assert!((p.geometry.point_a()[0] - 0.6).abs() < 1e-15);
    }

    #[test]
    fn overrides_and_rejections() {
        let p =
            SphSolidParams::from_case(&load("fsi2", &["solid.sph.particles_across=9"])).unwrap();
        assert_eq!(p.discretisation.particles_across, 9);
        assert_eq!(p.material.density, 10_000.0);
        assert!(SphSolidParams::from_case(&load("cfd1", &[])).is_err());
        for bad in ["2", "4"] {
            let set = format!("solid.sph.particles_across={bad}");
            let err = SphSolidParams::from_case(&load("csm3", &[set.as_str()])).unwrap_err();
            let msg = err.to_string();
            assert!(
                msg.contains("csm3")
                    && msg.contains("solid.sph.particles_across")
                    && msg.contains("odd"),
                "{msg}"
            );
        }
    }
}

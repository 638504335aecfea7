//! Every numerical and physical knob of the FEM plate, one documented struct per concern.
//!
//! Units are SI throughout (m, kg, s, Pa, N). The problem is two-dimensional (plane strain), so
//! forces and masses are per metre of depth: point forces in N/m, densities in kg/m³ multiply
//! areas in m².
//!
//! Constructors named after the Turek–Hron benchmark (`csm1()`, `fsi3()`, …) give the values of
//! Turek & Hron, "Proposal for numerical benchmarking of fluid–structure interaction between an
//! elastic object and laminar incompressible flow", LNCSE 53 (2006) 371–385, Table 1 and the
//! Featflow CSM page.

use crate::error::FemError;
use crate::material::StVenantKirchhoff;

/// Geometry of the elastic plate clamped behind the rigid cylinder.
///
/// The plate occupies `y ∈ [yc − h/2, yc + h/2]` with the centreline `yc = cy + offset`, and
/// `x ∈ [x_left(y), x_tip]` with the clamped left edge on the cylinder arc,
/// `x_left(y) = cx + √(r² − (y − cy)²)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlateGeometry {
    /// Cylinder centre `(cx, cy)` \[m\] (default `(0.2, 0.2)`).
    pub cylinder_center: [f64; 2],
    /// Cylinder radius `r` \[m\] (default `0.05`).
    pub cylinder_radius: f64,
    /// Free length `l` on the centreline, from the cylinder surface to the tip \[m\]
    /// (default `0.35`); the tip lies at `x_tip = cx + √(r² − offset²) + l`.
    pub length: f64,
    /// Plate thickness `h` \[m\] (default `0.02`).
    pub thickness: f64,
    /// Centreline offset `yc − cy` \[m\] (default `0`).
    pub offset: f64,
}

impl PlateGeometry {
    /// The benchmark geometry: cylinder of radius 0.05 m at (0.2, 0.2), plate 0.35 m × 0.02 m.
    pub fn turek_hron() -> Self {
        Self {
            cylinder_center: [0.2, 0.2],
            cylinder_radius: 0.05,
            length: 0.35,
            thickness: 0.02,
            offset: 0.0,
        }
    }

    /// `x_tip = cx + √(r² − offset²) + l` \[m\].
    pub fn tip_x(&self) -> f64 {
        self.clamp_x(self.centre_y()) + self.length
    }

    /// Centreline `yc = cy + offset` \[m\].
    pub fn centre_y(&self) -> f64 {
        self.cylinder_center[1] + self.offset
    }

    /// Reference position of point A, the middle of the tip: `(x_tip, yc)` \[m\].
    pub fn point_a(&self) -> [f64; 2] {
        [self.tip_x(), self.centre_y()]
    }

    /// The clamped edge `x_left(y) = cx + √(r² − (y − cy)²)` \[m\].
    pub fn clamp_x(&self, y: f64) -> f64 {
        let dy = y - self.cylinder_center[1];
        self.cylinder_center[0] + (self.cylinder_radius * self.cylinder_radius - dy * dy).sqrt()
    }

    /// Exact plate area `∫ (x_tip − x_left(y)) dy` \[m²\]
    /// `= (x_tip − cx) h − [G(s)]_{offset − h/2}^{offset + h/2}` with
    /// `G(s) = ½ (s √(r² − s²) + r² asin(s / r))` (7.00671e-3 m² for the benchmark).
    pub fn exact_area(&self) -> f64 {
        let r = self.cylinder_radius;
        let g = |s: f64| 0.5 * (s * (r * r - s * s).sqrt() + r * r * (s / r).asin());
        let half = 0.5 * self.thickness;
        (self.tip_x() - self.cylinder_center[0]) * self.thickness
            - (g(self.offset + half) - g(self.offset - half))
    }

    pub(crate) fn validate(&self) -> Result<(), FemError> {
        positive("geometry.cylinder_radius", self.cylinder_radius)?;
        positive("geometry.length", self.length)?;
        positive("geometry.thickness", self.thickness)?;
        if self.cylinder_center.iter().any(|c| !c.is_finite()) {
            return Err(FemError::invalid(
                "geometry.cylinder_center",
                f64::NAN,
                "must be finite",
            ));
        }
        if self.offset.is_nan() || self.offset.abs() + 0.5 * self.thickness >= self.cylinder_radius
        {
            return Err(FemError::invalid(
                "geometry.offset",
                self.offset,
                "|offset| + thickness/2 must be below the cylinder radius (clamp on the arc)",
            ));
        }
        Ok(())
    }
}

impl Default for PlateGeometry {
    fn default() -> Self {
        Self::turek_hron()
    }
}

/// Resolution of the structured Q2 mesh.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MeshParams {
    /// Elements along the plate (default `60`; 40 is the coarsest that meets CSM1/2 to 0.5 %,
    /// see `docs/validation.md`).
    pub nx: usize,
    /// Elements across the thickness (default `2`; more changes CSM1 by < 0.05 %).
    pub ny: usize,
}

impl MeshParams {
    /// `nx × ny` Q2 elements.
    pub fn new(nx: usize, ny: usize) -> Self {
        Self { nx, ny }
    }

    pub(crate) fn validate(&self) -> Result<(), FemError> {
        if self.nx < 1 || self.ny < 1 {
            return Err(FemError::InvalidMesh {
                nx: self.nx,
                ny: self.ny,
            });
        }
        Ok(())
    }
}

impl Default for MeshParams {
    fn default() -> Self {
        Self { nx: 60, ny: 2 }
    }
}

/// Density, body force and constitutive law of the plate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolidParams {
    /// Reference density `ρ₀` \[kg/m³\] (default `1000`).
    pub density: f64,
    /// Body acceleration `g` \[m/s²\] (default `(0, −2)`, the CSM load).
    pub gravity: [f64; 2],
    /// St.Venant–Kirchhoff law (default: CSM1, `μ = 0.5 MPa`, `ν = 0.4`).
    pub material: StVenantKirchhoff,
}

impl SolidParams {
    /// CSM1 (static): ρ = 1000, μ = 0.5e6, ν = 0.4, g = 2 m/s² downwards.
    pub fn csm1() -> Self {
        Self {
            density: 1000.0,
            gravity: [0.0, -2.0],
            material: StVenantKirchhoff::from_shear_poisson(0.5e6, 0.4),
        }
    }

    /// CSM2 (static): as CSM1 with μ = 2.0e6.
    pub fn csm2() -> Self {
        Self {
            material: StVenantKirchhoff::from_shear_poisson(2.0e6, 0.4),
            ..Self::csm1()
        }
    }

    /// CSM3 (dynamic, from rest): the CSM1 material (μ = 0.5e6, E = 1.4e6), g = 2.
    pub fn csm3() -> Self {
        Self::csm1()
    }

    /// FSI1: ρ = 1000, μ = 0.5e6, ν = 0.4, no gravity.
    pub fn fsi1() -> Self {
        Self {
            gravity: [0.0, 0.0],
            ..Self::csm1()
        }
    }

    /// FSI2: ρ = 10 000, μ = 0.5e6, ν = 0.4, no gravity.
    pub fn fsi2() -> Self {
        Self {
            density: 10_000.0,
            ..Self::fsi1()
        }
    }

    /// FSI3: ρ = 1000, μ = 2.0e6, ν = 0.4, no gravity.
    pub fn fsi3() -> Self {
        Self {
            material: StVenantKirchhoff::from_shear_poisson(2.0e6, 0.4),
            ..Self::fsi1()
        }
    }

    pub(crate) fn validate(&self) -> Result<(), FemError> {
        positive("solid.density", self.density)?;
        if self.gravity.iter().any(|g| !g.is_finite()) {
            return Err(FemError::invalid(
                "solid.gravity",
                f64::NAN,
                "must be finite",
            ));
        }
        self.material.validate()
    }
}

impl Default for SolidParams {
    fn default() -> Self {
        Self::csm1()
    }
}

/// Newton iteration on the discrete balance, and what to do when it fails.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NewtonParams {
    /// Relative residual tolerance: converged when `‖R‖₂ ≤ rtol · max(‖f_ext‖₂, ‖f_int‖₂,
    /// ‖M a‖₂)` (default `1e-8`; the double-precision floor is ≈3e-10 on 1 000 dofs and grows
    /// with the mesh, so 1e-10 can stall).
    pub rtol: f64,
    /// Increment tolerance: converged when `‖Δu‖∞ ≤ du_rtol · max(‖u‖∞, h)` with `h` the plate
    /// thickness, so that it also works at `u = 0` (default `1e-10`).
    pub du_rtol: f64,
    /// Maximum Newton iterations (linear solves) per step (default `25`).
    pub max_iter: usize,
    /// How many times a failed step is retried with half the step (load increment or Δt)
    /// before giving up (default `4`).
    pub max_cutbacks: usize,
}

impl Default for NewtonParams {
    fn default() -> Self {
        Self {
            rtol: 1e-8,
            du_rtol: 1e-10,
            max_iter: 25,
            max_cutbacks: 4,
        }
    }
}

impl NewtonParams {
    pub(crate) fn validate(&self) -> Result<(), FemError> {
        positive("newton.rtol", self.rtol)?;
        positive("newton.du_rtol", self.du_rtol)?;
        if self.max_iter < 1 {
            return Err(FemError::invalid(
                "newton.max_iter",
                self.max_iter as f64,
                "must be at least 1",
            ));
        }
        Ok(())
    }
}

/// Static analysis: load stepping.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StaticParams {
    /// Number of equal load increments from zero to the full load (default `4`).
    pub load_steps: usize,
}

impl Default for StaticParams {
    fn default() -> Self {
        Self { load_steps: 4 }
    }
}

impl StaticParams {
    pub(crate) fn validate(&self) -> Result<(), FemError> {
        if self.load_steps < 1 {
            return Err(FemError::invalid(
                "static.load_steps",
                self.load_steps as f64,
                "must be at least 1",
            ));
        }
        Ok(())
    }
}

/// Dynamic analysis: generalized-α time stepping (see [`crate::generalized_alpha`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeParams {
    /// Time step Δt \[s\] (default `0.005`, Featflow's finest CSM3 step, ≈180 steps per period).
    /// A coupling window longer than Δt is split into equal sub-steps no longer than Δt.
    pub dt: f64,
    /// Spectral radius at infinite frequency ρ∞ ∈ [0, 1] (default `1`, Newmark average
    /// acceleration, no numerical damping; 0.8–0.9 damps only unresolved modes).
    pub rho_inf: f64,
}

impl Default for TimeParams {
    fn default() -> Self {
        Self {
            dt: 0.005,
            rho_inf: 1.0,
        }
    }
}

impl TimeParams {
    pub(crate) fn validate(&self) -> Result<(), FemError> {
        positive("time.dt", self.dt)?;
        if !(0.0..=1.0).contains(&self.rho_inf) {
            return Err(FemError::invalid(
                "time.rho_inf",
                self.rho_inf,
                "must lie in [0, 1]",
            ));
        }
        Ok(())
    }
}

/// Everything the FEM plate needs, bundled.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FemParams {
    /// Plate geometry.
    pub geometry: PlateGeometry,
    /// Mesh resolution.
    pub mesh: MeshParams,
    /// Density, gravity and material.
    pub solid: SolidParams,
    /// Newton tolerances and retries.
    pub newton: NewtonParams,
    /// Load stepping of the static analysis.
    pub statics: StaticParams,
    /// Time stepping of the dynamic analysis.
    pub time: TimeParams,
}

impl FemParams {
    /// Benchmark geometry, default mesh and numerics, the given solid.
    pub fn with_solid(solid: SolidParams) -> Self {
        Self {
            solid,
            ..Self::default()
        }
    }

    /// CSM1 (static, μ = 0.5 MPa, g = 2).
    pub fn csm1() -> Self {
        Self::with_solid(SolidParams::csm1())
    }

    /// CSM2 (static, μ = 2 MPa, g = 2).
    pub fn csm2() -> Self {
        Self::with_solid(SolidParams::csm2())
    }

    /// CSM3 (dynamic from rest, μ = 0.5 MPa, g = 2, Δt = 0.005, ρ∞ = 1).
    pub fn csm3() -> Self {
        Self::with_solid(SolidParams::csm3())
    }

    /// Same parameters on an `nx × ny` mesh.
    pub fn with_mesh(self, nx: usize, ny: usize) -> Self {
        Self {
            mesh: MeshParams::new(nx, ny),
            ..self
        }
    }

    /// Checks every field; the error names the offending parameter.
    pub fn validate(&self) -> Result<(), FemError> {
        self.geometry.validate()?;
        self.mesh.validate()?;
        self.solid.validate()?;
        self.newton.validate()?;
        self.statics.validate()?;
        self.time.validate()
    }
}

pub(crate) fn positive(name: &'static str, value: f64) -> Result<(), FemError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(FemError::invalid(
            name,
            value,
            "must be positive and finite",
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_area_matches_the_benchmark_value() {
        let area = PlateGeometry::turek_hron().exact_area();
        assert!((area - 7.00671e-3).abs() < 5e-9, "area {area}");
    }

    #[test]
    fn offset_plate_area_is_the_integral_of_its_width() {
        let g = PlateGeometry {
            offset: 0.02,
            ..PlateGeometry::turek_hron()
        };
        // Midpoint rule on 20 000 strips.
        let n = 20_000;
        let (y0, dy) = (g.centre_y() - 0.01, 0.02 / n as f64);
        let area: f64 = (0..n)
            .map(|i| (g.tip_x() - g.clamp_x(y0 + (i as f64 + 0.5) * dy)) * dy)
            .sum();
        assert!(
            (area - g.exact_area()).abs() < 1e-12,
            "{area} vs {}",
            g.exact_area()
        );
        assert!(
            (g.tip_x() - (0.2 + (0.05f64.powi(2) - 0.02f64.powi(2)).sqrt() + 0.35)).abs() < 1e-15
        );
    }

    #[test]
    fn zero_elements_are_rejected() {
        let err = FemParams::csm1().with_mesh(0, 2).validate().unwrap_err();
        assert!(matches!(err, FemError::InvalidMesh { nx: 0, ny: 2 }));
        let err = FemParams::csm1().with_mesh(4, 0).validate().unwrap_err();
        assert!(matches!(err, FemError::InvalidMesh { nx: 4, ny: 0 }));
    }

    #[test]
    fn bad_numbers_name_the_parameter() {
        let mut p = FemParams::csm3();
        p.time.rho_inf = 1.5;
        let msg = p.validate().unwrap_err().to_string();
        assert!(msg.contains("time.rho_inf"), "{msg}");
        let mut p = FemParams::csm3();
        p.solid.density = -1.0;
        assert!(
            p.validate()
                .unwrap_err()
                .to_string()
                .contains("solid.density")
        );
    }
}

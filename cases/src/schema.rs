//! The case schema: one struct per TOML table, every field documented with its unit and
//! default. Unknown keys are rejected everywhere (`deny_unknown_fields`).
//!
//! Parameters of the Turek–Hron benchmark: S. Turek, J. Hron, *Proposal for numerical
//! benchmarking of fluid–structure interaction between an elastic object and laminar
//! incompressible flow*, LNCSE 53, Springer 2006, pp. 371–385.

use serde::{Deserialize, Serialize};

/// A scene described as data: channel, bodies, materials, numerics, coupling and output.
///
/// Read it with [`Case::from_path`] or [`Case::from_toml_str`] (both validate), change it with
/// [`Case::apply_override`], write it back with [`Case::to_toml_string`].
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Case {
    /// `name`, required: short identifier of the case (letters, digits, `_`, `-`, `.`); used in
    /// run directory names and reports.
    pub name: String,
    /// `description`, default `""`: free text.
    #[serde(default)]
    pub description: String,
    /// `[channel]`, required: the rectangular channel `[0, length] × [0, height]`.
    pub channel: Channel,
    /// `[cylinder]`, optional: a rigid, fixed disc.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cylinder: Option<Cylinder>,
    /// `[plate]`, optional: a plate clamped to the cylinder (requires `[cylinder]`), lying along
    /// +x behind it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plate: Option<Plate>,
    /// `[fluid]`, optional: present when the scene has a fluid (CFD and FSI cases).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fluid: Option<Fluid>,
    /// `[solid]`, optional: material and discretisation of the elastic plate (CSM and FSI
    /// cases; ignored when the plate is rigid).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub solid: Option<Solid>,
    /// `[coupling]`, optional: the partitioned coupling of an FSI case (required there, ignored
    /// otherwise).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coupling: Option<Coupling>,
    /// `[run]`, required: end time and output.
    pub run: Run,
    /// Where the case was read from (file name, or the `origin` given to
    /// [`Case::from_toml_str`]); used in error messages. Not part of the TOML, not compared by
    /// `==`, not hashed.
    #[serde(skip)]
    pub origin: String,
}

/// `[channel]`: the fluid domain `[0, length] × [0, height]`; inflow at x = 0, outflow at
/// x = `length`, no-slip walls at y = 0 and y = `height`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Channel {
    /// `length`, required, m, > 0. Turek–Hron: 2.5.
    pub length: f64,
    /// `height`, required, m, > 0. Turek–Hron: 0.41.
    pub height: f64,
}

/// `[cylinder]`: a rigid disc, fixed in space.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Cylinder {
    /// `centre = [x, y]`, required, m. Turek–Hron: (0.2, 0.2).
    pub centre: [f64; 2],
    /// `radius`, required, m, > 0. Turek–Hron: 0.05.
    pub radius: f64,
}

/// `[plate]`: a rectangular plate clamped to the cylinder, its centreline along +x at
/// y = cylinder centre y + `offset`; its left end lies inside the disc.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Plate {
    /// `length`, required, m, > 0: free length on the centreline, from the cylinder surface to
    /// the tip. Turek–Hron: 0.35 (tip at x = 0.6).
    pub length: f64,
    /// `thickness`, required, m, > 0. Turek–Hron: 0.02.
    pub thickness: f64,
    /// `offset`, m, default 0: centreline y minus cylinder centre y; |offset| + thickness/2 must
    /// be < radius so that the plate is attached to the disc.
    #[serde(default)]
    pub offset: f64,
    /// `model`, default `"elastic"`: `"elastic"` (solved by the solid participant, needs
    /// `[solid]`) or `"rigid"` (a fixed wall, as in CFD1–3).
    #[serde(default)]
    pub model: PlateModel,
}

/// `plate.model`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PlateModel {
    /// Deformable; material in `[solid]`.
    #[default]
    Elastic,
    /// Fixed, like the cylinder.
    Rigid,
}

/// `[fluid]`: a weakly compressible Newtonian fluid, solved with δ+-SPH.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fluid {
    /// `density` ρ_f, required, kg/m³, > 0. Turek–Hron: 1000.
    pub density: f64,
    /// `viscosity` ν_f, required: **kinematic** viscosity, m²/s, > 0. Turek–Hron: 1e-3.
    pub viscosity: f64,
    /// `mean_inflow` Ū, required, m/s, ≥ 0: mean velocity of the parabolic inflow profile
    /// (peak 1.5 Ū); 0 means no inflow.
    pub mean_inflow: f64,
    /// `ramp_time`, s, default 2.0, ≥ 0: the inflow is multiplied by (1 − cos(π t / T))/2 for
    /// t < T (Turek & Hron 2006: T = 2 s).
    #[serde(default = "default_ramp_time")]
    pub ramp_time: f64,
    /// `dx`, required, m, > 0: initial particle spacing Δx. The plate thickness must hold at
    /// least 2 spacings.
    pub dx: f64,
    /// `h_over_dx`, default 1.3, in [1.0, 2.5]: smoothing length h = h_over_dx · Δx (Wendland C2
    /// support 2h).
    #[serde(default = "default_h_over_dx")]
    pub h_over_dx: f64,
    /// `sound_speed` c0, m/s, optional, > 0: artificial sound speed of the linear equation of
    /// state. Default: 10 × the peak inflow 1.5 Ū, at least [`crate::MIN_SOUND_SPEED`] (so
    /// that Ū = 0 cases get a usable value); see [`Fluid::resolved_sound_speed`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sound_speed: Option<f64>,
    /// `density_diffusion` δ, default 0.1, in [0, 1]: δ-SPH density diffusion coefficient.
    #[serde(default = "default_density_diffusion")]
    pub density_diffusion: f64,
    /// `cfl`, default 0.25, in (0, 1]: acoustic Courant number, Δt = cfl · h / c0.
    #[serde(default = "default_cfl")]
    pub cfl: f64,
    /// `shifting`, default true: δ+-SPH particle shifting.
    #[serde(default = "default_true")]
    pub shifting: bool,
    /// `shifting_at_walls`, default `"full"`: `"full"` shifts beside walls as everywhere else;
    /// `"tangential"` removes the wall-normal component of the shift within the support of a
    /// wall (fluid-sph `ShiftingParams::tangential_at_walls`; measured in
    /// fluid-sph/docs/validation.md, session 14). Left out of the written case when `"full"`,
    /// so the case hash of earlier runs stays.
    #[serde(default, skip_serializing_if = "ShiftingAtWalls::is_full")]
    pub shifting_at_walls: ShiftingAtWalls,
    /// `viscous_form`, default `"morris"`: the viscous pair force (fluid-sph `ViscousForm`,
    /// measured in fluid-sph/docs/validation.md, sessions 17–18). `"morris"`: Morris, Fox & Zhu
    /// (1997) for every pair; `"monaghan"`: Monaghan's (2005) central form for every pair;
    /// `"monaghan_wall_pairs"`: Morris' between fluid particles, Monaghan's for fluid–wall
    /// pairs. Left out of the written case when `"morris"`, so the case hash of earlier runs
    /// stays.
    #[serde(default, skip_serializing_if = "ViscousForm::is_morris")]
    pub viscous_form: ViscousForm,
    /// `background_pressure` p_b, Pa, default 0, in [0, ρ_f c0²]: added to the equation of
    /// state, p = c0² (ρ − ρ_f) + p_b (fluid-sph `FluidParams::background_pressure`). A
    /// p_b above the flow's pressure drops keeps every particle's pressure positive, so the
    /// tensile-instability control's switch for p < 0 never acts; it also shifts the gauge
    /// that the discrete wall force carries (measured in fluid-sph/docs/validation.md,
    /// sessions 15 and 23). Left out of the written case when 0, so the case hash of earlier
    /// runs stays.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub background_pressure: f64,
    /// `tensile_instability_control`, default `"everywhere"`: where the tensile-instability
    /// control of Sun et al. (2018) acts (fluid-sph `FluidParams::tensile_instability_control`
    /// and `tic_beside_walls`; measured in fluid-sph/docs/validation.md, sessions 23–24).
    /// `"everywhere"`: every fluid particle with p < 0; `"away_from_walls"`: only particles
    /// with no boundary particle within their support (those beside a wall keep the
    /// symmetric pressure form, so the momentum they exchange with a body is the reciprocal of
    /// its force; a diagnostic: it changes CFD2's drag at Δx 0.005 by −10 %); `"off"`:
    /// nowhere. Left out of the written case when `"everywhere"`, so the
    /// case hash of earlier runs stays.
    #[serde(
        default,
        skip_serializing_if = "TensileInstabilityControl::is_everywhere"
    )]
    pub tensile_instability_control: TensileInstabilityControl,
    /// `inflow`, default `"parabolic"`: inflow profile (the only one for now).
    #[serde(default)]
    pub inflow: Inflow,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

/// `fluid.viscous_form`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ViscousForm {
    /// Morris, Fox & Zhu (1997) for every pair.
    #[default]
    Morris,
    /// Monaghan (2005) for every pair.
    Monaghan,
    /// Morris between fluid particles, Monaghan for fluid–wall pairs.
    MonaghanWallPairs,
}

impl ViscousForm {
    /// The default (`"morris"`), which the written case leaves out.
    pub fn is_morris(&self) -> bool {
        *self == ViscousForm::Morris
    }
}

/// `fluid.tensile_instability_control`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TensileInstabilityControl {
    /// Every fluid particle with p < 0.
    #[default]
    Everywhere,
    /// Only fluid particles with no boundary particle within their support.
    AwayFromWalls,
    /// Nowhere.
    Off,
}

impl TensileInstabilityControl {
    /// The default (`"everywhere"`), which the written case leaves out.
    pub fn is_everywhere(&self) -> bool {
        *self == TensileInstabilityControl::Everywhere
    }
}

/// `fluid.shifting_at_walls`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ShiftingAtWalls {
    /// The same shift beside walls as in the bulk.
    #[default]
    Full,
    /// Beside walls, only the component of the shift along the wall.
    Tangential,
}

impl ShiftingAtWalls {
    /// The default (`"full"`), which the written case leaves out.
    pub fn is_full(&self) -> bool {
        *self == ShiftingAtWalls::Full
    }
}

/// `fluid.inflow`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Inflow {
    /// u(0, y) = 1.5 Ū · 4 y (H − y) / H² (Turek & Hron 2006).
    #[default]
    Parabolic,
}

/// `[solid]`: St.Venant–Kirchhoff material of the elastic plate and its discretisation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Solid {
    /// `density` ρ_s, required, kg/m³, > 0. Turek–Hron: 1000 (FSI2: 10000).
    pub density: f64,
    /// `youngs_modulus` E, Pa, > 0: give exactly one of `youngs_modulus`, `shear_modulus`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub youngs_modulus: Option<f64>,
    /// `shear_modulus` μ_s (Lamé's second parameter), Pa, > 0: give exactly one of
    /// `youngs_modulus`, `shear_modulus`. Turek–Hron give μ_s: 0.5e6 or 2e6.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shear_modulus: Option<f64>,
    /// `poisson_ratio` ν_s, required, in (−1, 0.5). Turek–Hron: 0.4.
    pub poisson_ratio: f64,
    /// `gravity = [gx, gy]`, m/s², default [0, 0]: body force per unit mass on the solid only.
    /// CSM1–3: [0, −2].
    #[serde(default)]
    pub gravity: [f64; 2],
    /// `model`, default `"fem"`: `"fem"` (Q2 St.Venant–Kirchhoff plate) or `"sph"`
    /// (total-Lagrangian SPH solid).
    #[serde(default)]
    pub model: SolidModel,
    /// `analysis`, default `"dynamic"`: `"static"` (load-stepped equilibrium, CSM1–2) or
    /// `"dynamic"`.
    #[serde(default)]
    pub analysis: Analysis,
    /// `time_step`, s, default 0.005, > 0: time step of a standalone dynamic solid run; in FSI
    /// the largest step of the FEM plate, which cuts each coupling window into
    /// ⌈window / time_step⌉ equal steps (one step per window for windows ≤ time_step).
    #[serde(default = "default_solid_time_step")]
    pub time_step: f64,
    /// `rho_inf`, default 1.0, in [0, 1]: spectral radius at infinity of the generalized-α
    /// integrator (Chung & Hulbert 1993); 1.0 is Newmark average acceleration.
    #[serde(default = "default_rho_inf")]
    pub rho_inf: f64,
    /// `load_steps`, default 4, ≥ 1: load increments of a static analysis.
    #[serde(default = "default_load_steps")]
    pub load_steps: usize,
    /// `[solid.fem]`: finite-element discretisation (used when `model = "fem"`).
    #[serde(default)]
    pub fem: Fem,
    /// `[solid.sph]`: SPH-solid discretisation (used when `model = "sph"`).
    #[serde(default)]
    pub sph: SolidSph,
}

/// `solid.model`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SolidModel {
    /// Q2 finite elements.
    #[default]
    Fem,
    /// Total-Lagrangian SPH.
    Sph,
}

/// `solid.analysis`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Analysis {
    /// Equilibrium under the loads, in `load_steps` increments.
    Static,
    /// Transient from rest.
    #[default]
    Dynamic,
}

/// `[solid.fem]`: structured Q2 mesh of the plate and the Newton solver.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fem {
    /// `nx`, default 60, ≥ 1: elements along the plate.
    #[serde(default = "default_fem_nx")]
    pub nx: usize,
    /// `ny`, default 2, ≥ 1: elements across the plate.
    #[serde(default = "default_fem_ny")]
    pub ny: usize,
    /// `newton_rtol`, default 1e-8, > 0: Newton stops when ‖R‖ ≤ newton_rtol ·
    /// max(‖f_ext‖, ‖f_int‖, ‖M a‖) — a force scale that is not zero at u = 0 — or when the
    /// update is at round-off (below 1e-10 · max(‖u‖∞, element size)).
    #[serde(default = "default_newton_rtol")]
    pub newton_rtol: f64,
    /// `newton_max_iter`, default 25, ≥ 1: Newton iteration cap per load or time step.
    #[serde(default = "default_newton_max_iter")]
    pub newton_max_iter: usize,
}

impl Default for Fem {
    fn default() -> Self {
        Self {
            nx: default_fem_nx(),
            ny: default_fem_ny(),
            newton_rtol: default_newton_rtol(),
            newton_max_iter: default_newton_max_iter(),
        }
    }
}

/// `[solid.sph]`: total-Lagrangian SPH solid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolidSph {
    /// `particles_across`, default 5, ≥ 2: particles through the plate thickness (spacing
    /// thickness / particles_across).
    #[serde(default = "default_particles_across")]
    pub particles_across: usize,
    /// `interface_velocity`, default `"window_mean"`: the velocity the plate reports at the
    /// interface at the end of a window, `"window_mean"` ((u(t + Δt_c) − u(t))/Δt_c) or
    /// `"end_of_window"` (after the last explicit sub-step).
    #[serde(default)]
    pub interface_velocity: InterfaceVelocity,
}

impl Default for SolidSph {
    fn default() -> Self {
        Self {
            particles_across: default_particles_across(),
            interface_velocity: InterfaceVelocity::default(),
        }
    }
}

/// `solid.sph.interface_velocity`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum InterfaceVelocity {
    /// The mean over the coupling window, (u(t + Δt_c) − u(t))/Δt_c.
    #[default]
    WindowMean,
    /// The velocity after the window's last explicit sub-step.
    EndOfWindow,
}

/// `[coupling]`: serial Dirichlet–Neumann coupling per window.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Coupling {
    /// `scheme`, default `"aitken"`: `"explicit"` (one pass per window), `"constant"`
    /// (implicit, constant relaxation `omega`), `"aitken"` (implicit, Aitken Δ² relaxation) or
    /// `"iqn-ils"` (implicit, interface quasi-Newton; `omega` relaxes its first iteration).
    #[serde(default)]
    pub scheme: Scheme,
    /// `window` Δt_c, required, s, > 0 and ≤ run.end_time: coupling window length.
    pub window: f64,
    /// `rel_tol`, default 1e-4, in (0, 1): converged when ‖r‖₂ ≤ rel_tol · ‖d̃‖₂.
    #[serde(default = "default_rel_tol")]
    pub rel_tol: f64,
    /// `abs_tol`, m, default 1e-9, ≥ 0: absolute floor, converged when ‖r‖₂ ≤ abs_tol (first
    /// windows, when the displacement is near zero).
    #[serde(default = "default_abs_tol")]
    pub abs_tol: f64,
    /// `max_iterations`, default 50, ≥ 1: sub-iteration cap per window.
    #[serde(default = "default_max_iterations")]
    pub max_iterations: usize,
    /// `strict`, default false: a window that hits the cap is an error (true) or is logged as
    /// unconverged and accepted (false).
    #[serde(default)]
    pub strict: bool,
    /// `omega`, default 0.5, in (0, 1]: the constant relaxation factor, or Aitken's initial one.
    #[serde(default = "default_omega")]
    pub omega: f64,
    /// `predictor`, default `"linear"`: first guess of a window's interface displacement,
    /// `"constant"` (last converged), `"linear"` (extrapolated from the last two) or
    /// `"quadratic"` (extrapolated from the last three).
    #[serde(default)]
    pub predictor: Predictor,
    /// `staggering_limit`, default 3e-2, ≥ 0 (0: off), explicit scheme only: the run stops
    /// with a diagnosis once the median of the staggering residual ‖x̃ − x‖₂/‖x̃‖₂ over 50
    /// windows exceeds this and has risen more than 10 × above its lowest median (the
    /// coupler's `acceleration::staggering`). Written to `case.toml` only when changed.
    #[serde(
        default = "default_staggering_limit",
        skip_serializing_if = "is_default_staggering_limit"
    )]
    pub staggering_limit: f64,
}

fn default_staggering_limit() -> f64 {
    3e-2
}

fn is_default_staggering_limit(x: &f64) -> bool {
    *x == default_staggering_limit()
}

/// `coupling.scheme`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Scheme {
    /// One fluid and one solid solve per window, no sub-iterations.
    Explicit,
    /// Sub-iterations with constant relaxation ω.
    Constant,
    /// Sub-iterations with Aitken Δ² dynamic relaxation (Küttler & Wall 2008).
    #[default]
    Aitken,
    /// Sub-iterations with the interface quasi-Newton least-squares method IQN-ILS
    /// (Degroote, Bathe & Vierendeels 2009): `omega` relaxes the very first iteration; the
    /// model keeps at most 100 columns from the last 10 windows with a QR2 filter of 1e-2
    /// (preCICE's defaults, the coupler's `AccelerationParams::iqn_ils_default`).
    #[serde(rename = "iqn-ils")]
    IqnIls,
}

/// `coupling.predictor`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Predictor {
    /// d₀ = last converged interface displacement.
    Constant,
    /// d₀ = 2 dⁿ − dⁿ⁻¹ (linear extrapolation).
    #[default]
    Linear,
    /// d₀ = 3 dⁿ − 3 dⁿ⁻¹ + dⁿ⁻² (quadratic extrapolation).
    Quadratic,
}

/// `[run]`: end time and output.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Run {
    /// `end_time`, required, s, > 0: simulated time (static analyses: pseudo-time, unused).
    pub end_time: f64,
    /// `output_interval`, required, s, > 0: interval of the VTK snapshots.
    pub output_interval: f64,
    /// `probe_interval`, s, default 1e-3, > 0: sampling interval of `probes.csv` (point A,
    /// forces, extra probes).
    #[serde(default = "default_probe_interval")]
    pub probe_interval: f64,
    /// `[[run.probes]]`, default none: extra fluid probes (pressure, velocity) at fixed points.
    #[serde(default)]
    pub probes: Vec<Probe>,
    /// `checkpoint_interval`, s of simulated time, default 1.0, >= 0 (0: no periodic
    /// checkpoints): a coupled run writes a restart checkpoint (`RUN/checkpoint/`) at the first
    /// window end at or after every multiple of it, a fluid-only `fsi run` at the first fluid
    /// step at or after it; `fsi run --resume RUN` continues from the last one. A run
    /// interrupted by SIGINT/SIGTERM writes one in any case.
    #[serde(default = "default_checkpoint_interval")]
    pub checkpoint_interval: f64,
    /// `[run.steady]`, default none: stop the run early once the monitored quantities have
    /// settled (steady cases).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub steady: Option<SteadyStop>,
}

/// A quantity of `probes.csv` that `[run.steady]` can monitor.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum SteadyQuantity {
    /// Drag on cylinder + plate [N/m] (`drag` column).
    #[serde(rename = "drag")]
    Drag,
    /// Lift on cylinder + plate [N/m] (`lift` column).
    #[serde(rename = "lift")]
    Lift,
    /// x displacement of point A \[m\] (`ux_A` column).
    #[serde(rename = "ux_A")]
    UxA,
    /// y displacement of point A \[m\] (`uy_A` column).
    #[serde(rename = "uy_A")]
    UyA,
}

impl SteadyQuantity {
    /// The column name in `probes.csv`.
    pub fn column(self) -> &'static str {
        match self {
            Self::Drag => "drag",
            Self::Lift => "lift",
            Self::UxA => "ux_A",
            Self::UyA => "uy_A",
        }
    }
}

/// `[run.steady]`: the steady-stop criterion. With m₁, m₂, m₃ the means of a quantity over the
/// three consecutive spans of length `span` ending at t, the run stops at the first probe time
/// t ≥ `after` + 3 `span` where max(m) − min(m) ≤ `rel_tol` · |m₃| holds for every monitored
/// quantity (fsi-reference's `steady` module). Comparing span means (not the range of the raw
/// signal) makes the test insensitive to the acoustic noise of the weakly compressible fluid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SteadyStop {
    /// `quantities`, required, non-empty, each one of "drag", "lift", "ux_A", "uy_A".
    pub quantities: Vec<SteadyQuantity>,
    /// `rel_tol`, required, in (0, 1): relative spread allowed among the three span means.
    pub rel_tol: f64,
    /// `span`, required, s, > 0: length of each averaging span.
    pub span: f64,
    /// `after`, s, default 0, >= 0: no test before t = after + 3 span (e.g. the inflow ramp).
    #[serde(default)]
    pub after: f64,
}

/// `[[run.probes]]`: a fixed sampling point in the channel.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Probe {
    /// `name`, required: unique identifier (letters, digits, `_`, `-`, `.`), used as a column
    /// prefix in `probes.csv`.
    pub name: String,
    /// `at = [x, y]`, required, m: inside the channel.
    pub at: [f64; 2],
}

fn default_checkpoint_interval() -> f64 {
    1.0
}
fn default_ramp_time() -> f64 {
    2.0
}
fn default_h_over_dx() -> f64 {
    1.3
}
fn default_density_diffusion() -> f64 {
    0.1
}
fn default_cfl() -> f64 {
    0.25
}
fn default_true() -> bool {
    true
}
fn default_solid_time_step() -> f64 {
    0.005
}
fn default_rho_inf() -> f64 {
    1.0
}
fn default_load_steps() -> usize {
    4
}
fn default_fem_nx() -> usize {
    60
}
fn default_fem_ny() -> usize {
    2
}
fn default_newton_rtol() -> f64 {
    1e-8
}
fn default_newton_max_iter() -> usize {
    25
}
fn default_particles_across() -> usize {
    5
}
fn default_rel_tol() -> f64 {
    1e-4
}
fn default_abs_tol() -> f64 {
    1e-9
}
fn default_max_iterations() -> usize {
    50
}
fn default_omega() -> f64 {
    0.5
}
fn default_probe_interval() -> f64 {
    1e-3
}

impl PartialEq for Case {
    /// Compares the scene, not where it was read from (`origin` is ignored).
    fn eq(&self, other: &Self) -> bool {
        // Destructure so that a new field cannot be forgotten here.
        let Case {
            name,
            description,
            channel,
            cylinder,
            plate,
            fluid,
            solid,
            coupling,
            run,
            origin: _,
        } = self;
        *name == other.name
            && *description == other.description
            && *channel == other.channel
            && *cylinder == other.cylinder
            && *plate == other.plate
            && *fluid == other.fluid
            && *solid == other.solid
            && *coupling == other.coupling
            && *run == other.run
    }
}

//! Every numerical knob of the fluid, with units and defaults.

use serde::{Deserialize, Serialize};

/// Density-diffusion term of δ-SPH in the continuity equation.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum DensityDiffusion {
    /// No diffusion (plain weakly compressible SPH; noisy pressure).
    None,
    /// Molteni & Colagrossi, CPC 180 (2009) 861: δ h c0 Σ_j 2(ρ_j − ρ_i) r_ji·∇_iW_ij/|r_ij|² V_j.
    MolteniColagrossi {
        /// δ [-], default 0.1.
        delta: f64,
    },
    /// Antuono et al., CPC 181 (2010) 532: the Molteni–Colagrossi term minus the renormalised
    /// density gradients (⟨∇ρ⟩_i^L + ⟨∇ρ⟩_j^L)·∇_iW_ij, consistent with hydrostatics. One extra pass.
    Antuono {
        /// δ [-], default 0.1.
        delta: f64,
    },
}

/// Particle shifting (δ+-SPH; Sun, Colagrossi, Marrone, Zhang, CMAME 315 (2017) 25).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShiftingParams {
    /// Anti-clumping weight R in [1 + R (W_ij/W(Δx))ⁿ] [-], default 0.2.
    pub r: f64,
    /// Exponent n, default 4.
    pub n: i32,
    /// Multiplier of Sun's prefactor CFL·Ma·(2h)², written as Δt U_ref (2h)²/(2Δx)
    /// (TrixiParticles' h/Δx-independent form) [-], default 0.5 (with the volume-consistent
    /// continuity term, 1.0 makes Poiseuille flow 4.6 % too fast at h = 1.3 Δx, 0.5 gives 1 %;
    /// see docs/validation.md).
    pub coefficient: f64,
    /// Largest shift per step, as a fraction of Δx [-], default 0.1 (a safeguard of this code).
    pub max_shift_over_dx: f64,
    /// Remove the wall-normal component of the shift beside walls; default false.
    pub tangential_at_walls: bool,
    /// Add the shift velocity δr/Δt (lagged one step) to the relative velocity of the
    /// continuity equation, so that the density follows the shifted particle spacing (the
    /// volume-consistency idea of Sun et al., CMAME 348 (2019) 912); default true (without it
    /// the shifting opens gaps beside the cylinder and plate and the channel loses 7 % of its
    /// particles through the outlet in 5 s of CFD2).
    pub volume_consistent: bool,
    /// Correct each shifted particle's velocity by the first-order Taylor expansion
    /// u_i ← u_i + (∇u)_i·δr_i, with (∇u)_i = b_i Σ_j V_j (u_j − u_i) ⊗ ∇_iW_ij over fluid and
    /// dummy neighbours (dummies: the no-slip velocity of the viscous term) and b_i the scalar
    /// first-moment normalisation (Xu, Stansby & Laurence, JCP 228 (2009) 6703; Lind, Xu,
    /// Stansby & Rogers, JCP 231 (2012) 1499). Without it a shift carries the particle's
    /// velocity to its new place unchanged, an error δr·∇u that is largest across boundary
    /// layers. Default false.
    #[serde(default)]
    pub velocity_correction: bool,
}

impl Default for ShiftingParams {
    fn default() -> Self {
        Self {
            r: 0.2,
            n: 4,
            coefficient: 0.5,
            max_shift_over_dx: 0.1,
            tangential_at_walls: false,
            volume_consistent: true,
            velocity_correction: false,
        }
    }
}

/// No-slip velocity of a dummy wall particle in the viscous term, formed per fluid–wall pair.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WallViscosity {
    /// Mirror the fluid particle's own velocity: v_w = 2 v_wall − v_i, i.e. a pair velocity jump of
    /// 2(v_i − v_wall) (as in SPHinXsys' viscous wall contact).
    Mirror,
    /// Free slip: walls exert no viscous force.
    FreeSlip,
}

/// The viscous pair force (measured in fluid-sph/docs/validation.md, sessions 17–18).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ViscousForm {
    /// Morris, Fox & Zhu (1997) for every pair: the pair force along the velocity difference,
    /// a discrete μ∇²u (`crate::morris_viscosity`). Its stress is not symmetric: through a
    /// wall it transmits the traction μ(n·∇)u, and the fluid's angular momentum is not kept.
    #[default]
    Morris,
    /// Monaghan (2005) and Cleary (1998) for every pair: the pair force along r_ij, a discrete
    /// μ[∇²u + 2∇(∇·u)] (`crate::monaghan_viscosity`); central, so angular momentum is kept.
    /// Its shear is transmitted 9–18 % low in the Couette cell.
    Monaghan,
    /// Morris' form between fluid particles, Monaghan's for the fluid–wall pairs. Measured
    /// (session 18): at D/20 CFD1, CFD2 and DFG 2D-1 within 1.3 % of their references (Morris:
    /// 3–7 % high), at D/10 CFD2 6.8 % low; the no-slip is weaker (the Couette fluid slips by
    /// 2.7 % of the wall speed at R1/Δx = 20, 1.4 % at 40).
    MonaghanWallPairs,
}

impl ViscousForm {
    /// Whether pairs of fluid particles take the central form.
    pub fn central_fluid_pairs(self) -> bool {
        self == ViscousForm::Monaghan
    }

    /// Whether fluid–wall pairs take the central form.
    pub fn central_wall_pairs(self) -> bool {
        matches!(self, ViscousForm::Monaghan | ViscousForm::MonaghanWallPairs)
    }
}

/// Where a dummy wall particle's pressure and no-slip velocity come from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WallExtrapolation {
    /// Per fluid–wall pair, from the fluid particle's own state (`crate::dummy_walls`):
    /// p_ik = p_i + ρ_i (g − a_k)·(r_k − r_i), ṽ_k = 2 v_k − v_i. The two sides of a thin plate
    /// never mix at any Δx.
    #[default]
    Pairwise,
    /// Adami, Hu & Adams (2012) as published: one state per dummy particle k, the Shepard
    /// average over the fluid particles f in its support,
    /// p_k = Σ_f [p_f + ρ_f (g − a_k)·(r_k − r_f)] W_kf / Σ_f W_kf and
    /// ṽ_k = 2 v_k − Σ_f v_f W_kf / Σ_f W_kf. A dummy particle of a thin plate sees the fluid on
    /// both sides when its distance from the farther face is under 2h, so `Scene::channel`
    /// refuses a plate whose innermost dummy row is closer than 2h − Δx/4 to the farther face:
    /// for rows symmetric about the mid-line, a plate thinner than 4h − 1.5 Δx (at h = 1.3 Δx,
    /// 3.7 Δx: FSI's 0.02-m plate passes from Δx = 0.005 on, not at 0.01).
    Shepard,
}

/// Numerical parameters of the δ+-SPH fluid. `Default` gives the documented defaults for a
/// Turek–Hron-like channel with Ū = 1 m/s; `sound_speed` and `u_ref` must be set per case.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FluidParams {
    /// Reference density ρ0 [kg/m³], default 1000.
    pub rho0: f64,
    /// Kinematic viscosity ν [m²/s], default 1e-3. Dynamic viscosity μ = ρ0 ν.
    pub nu: f64,
    /// Reference (peak) flow speed U_ref [m/s], used for c0 and the shifting magnitude; default 1.5.
    pub u_ref: f64,
    /// Artificial sound speed c0 [m/s] of the linear EOS p = c0² (ρ − ρ0); default 10 U_ref = 15.
    pub sound_speed: f64,
    /// Particle spacing Δx \[m\], default 0.01.
    pub dx: f64,
    /// Smoothing length over spacing h/Δx [-], default 1.3 (Wendland C2 support 2h).
    pub h_over_dx: f64,
    /// Body force per unit mass g [m/s²], default (0, 0).
    pub gravity: [f64; 2],
    /// Acoustic Courant number: Δt ≤ cfl_acoustic · h/(c0 + |v|max) [-], default 0.6
    /// (kick–drift–kick, as SPHinXsys' acoustic step).
    pub cfl_acoustic: f64,
    /// Viscous limit: Δt ≤ cfl_viscous · h²/ν [-], default 0.125 (Morris et al. 1997).
    pub cfl_viscous: f64,
    /// Force limit: Δt ≤ cfl_force · √(h/|a|max) [-], default 0.25 (Monaghan 1992).
    pub cfl_force: f64,
    /// Density diffusion, default Molteni–Colagrossi with δ = 0.1.
    pub density_diffusion: DensityDiffusion,
    /// Tensile-instability control (Sun et al., CPC 224 (2018) 63) for fluid particles with p < 0;
    /// default true.
    pub tensile_instability_control: bool,
    /// Apply the TIC difference form to the fluid–wall pairs too (as to the fluid–fluid
    /// pairs). With `false` a fluid–wall pair always uses the symmetric form p_i + p_k on the
    /// fluid side, the exact reciprocal of the force the wall receives, so that the momentum
    /// exchanged with a body is the same on both sides. Default true.
    #[serde(default = "default_true")]
    pub tic_at_walls: bool,
    /// Apply TIC to the fluid particles beside a wall too. With `false`, a fluid particle
    /// that has a boundary particle within its support uses the symmetric form p_i + p_j
    /// for all its pairs, fluid and wall alike, whatever its pressure: TIC acts only away
    /// from walls, as Sun et al. (2018) leave it out at the free surface. The momentum such
    /// a particle exchanges with a body is then the exact reciprocal of the body's force,
    /// and the particle's own pair sums stay of one form (unlike `tic_at_walls = false`,
    /// which mixes the two). A diagnostic (fluid-sph/docs/validation.md, session 24): it
    /// makes the oscillating cylinder's damping right, but at the edge of the wall layer a
    /// layer particle with p < 0 is pulled by TIC neighbours that do not pull back, which
    /// lowers CFD2's drag at Δx 0.005 by 10 % and stops an impulsive start. Default true
    /// (TIC everywhere).
    #[serde(default = "default_true")]
    pub tic_beside_walls: bool,
    /// Pressure below which TIC's difference form acts, p_s \[Pa\]: F_ij = p_j − p_i for
    /// p_i < p_s. Default 0 (Sun et al. 2018). A value above every pressure of the flow makes
    /// the pressure term the difference form for every particle TIC covers, so that a uniform
    /// pressure exerts no force on them (with `tic_beside_walls = false`: everywhere but
    /// beside walls). Compared with the absolute pressure, background pressure included.
    #[serde(default)]
    pub tic_switch_pressure: f64,
    /// Particle shifting; `None` switches it off. Default `Some(ShiftingParams::default())`.
    pub shifting: Option<ShiftingParams>,
    /// Wall no-slip treatment in the viscous term, default `Mirror`.
    pub wall_viscosity: WallViscosity,
    /// Dummy-particle state per pair or per particle, default `Pairwise`.
    #[serde(default)]
    pub wall_extrapolation: WallExtrapolation,
    /// Use the mirrored dummy velocity 2 v_wall − v_i in the wall term of continuity (as
    /// SPHinXsys does), which doubles the compression of a particle approaching a wall; default
    /// false (measured: it raises the CFD2 drag at Δx = 0.01 from 138.7 N to 157.1 N, +13 %).
    pub mirror_wall_continuity: bool,
    /// Outlet pressure from the outgoing characteristic of the bulk acoustic mode,
    /// p = ρ0 c0 (ū_out − Ū(t)), instead of p = 0 (which reflects the quarter-wave mode of the
    /// channel between the velocity inlet and the outlet); default true.
    pub non_reflecting_outlet: bool,
    /// Form of the viscous pair force, default Morris' (`crate::morris_viscosity`).
    #[serde(default)]
    pub viscous_form: ViscousForm,
    /// Morris' regularisation η in r²/(r² + η h²) [-], default 0.01.
    pub viscosity_eta: f64,
    /// Normalise the viscous term by the particle's second kernel moment (corrects the 3.7 %
    /// low lattice Laplacian of Wendland C2 at h = 1.3 Δx); default true.
    pub laplacian_normalisation: bool,
    /// Normalise the pressure term by the particle's first kernel moment (corrects the 2.6 %
    /// low lattice gradient, and so the 2.6 % low wall pressure force, at h = 1.3 Δx); default
    /// true.
    pub gradient_normalisation: bool,
    /// Layers of dummy particles behind walls; 0 = ⌈2h/Δx⌉ (3 at h = 1.3 Δx). Default 0.
    pub wall_layers: usize,
    /// Layers of the inflow and outflow buffers; 0 = ⌈2h/Δx⌉ + 2. Default 0.
    pub buffer_layers: usize,
    /// Blow-up check: largest admissible |ρ/ρ0 − 1| [-], default 0.2.
    pub max_density_deviation: f64,
    /// Blow-up check: largest admissible realised Courant number (c0 + |v|)Δt/h [-], default 1.0.
    pub max_courant: f64,
    /// Background pressure p_b added to the equation of state, p = c0²(ρ − ρ0) + p_b \[Pa\];
    /// default 0. It sets the gauge of the pressure field: the continuum forces do not depend
    /// on it, the discrete wall forces do (see docs/validation.md, "The pressure gauge").
    #[serde(default)]
    pub background_pressure: f64,
    /// Worker threads; 0 = all available cores. Default 0.
    pub threads: usize,
}

fn default_true() -> bool {
    true
}

impl Default for FluidParams {
    fn default() -> Self {
        Self {
            rho0: 1000.0,
            nu: 1e-3,
            u_ref: 1.5,
            sound_speed: 15.0,
            dx: 0.01,
            h_over_dx: 1.3,
            gravity: [0.0, 0.0],
            cfl_acoustic: 0.6,
            cfl_viscous: 0.125,
            cfl_force: 0.25,
            density_diffusion: DensityDiffusion::MolteniColagrossi { delta: 0.1 },
            tensile_instability_control: true,
            tic_at_walls: true,
            tic_beside_walls: true,
            tic_switch_pressure: 0.0,
            shifting: Some(ShiftingParams::default()),
            wall_viscosity: WallViscosity::Mirror,
            wall_extrapolation: WallExtrapolation::Pairwise,
            mirror_wall_continuity: false,
            non_reflecting_outlet: true,
            viscous_form: ViscousForm::Morris,
            viscosity_eta: 0.01,
            background_pressure: 0.0,
            laplacian_normalisation: true,
            gradient_normalisation: true,
            wall_layers: 0,
            buffer_layers: 0,
            max_density_deviation: 0.2,
            max_courant: 1.0,
            threads: 0,
        }
    }
}

impl FluidParams {
    /// Splits command-line assignments into case overrides `KEY=VALUE` (for
    /// `fsi_cases::Case::load`) and fluid-knob overrides `FIELD:=JSON` (for
    /// [`FluidParams::with_overrides`]), each in its given order: `(case_sets, field_sets)`.
    pub fn split_overrides(args: &[String]) -> (Vec<String>, Vec<String>) {
        let (field_sets, case_sets): (Vec<String>, Vec<String>) =
            args.iter().cloned().partition(|s| s.contains(":="));
        (case_sets, field_sets)
    }

    /// These parameters with `FIELD:=JSON` overrides applied in order, each setting one field
    /// by its serde name, with a dotted path into nested structs (`laplacian_normalisation:=false`,
    /// `shifting.coefficient:=0.25`, `wall_viscosity:="free_slip"`), then validated. For the
    /// studies that reach knobs the case schema does not expose.
    pub fn with_overrides<S: AsRef<str>>(&self, overrides: &[S]) -> Result<Self, crate::SphError> {
        let bad = crate::SphError::Setup;
        let mut value = serde_json::to_value(self).map_err(|e| bad(e.to_string()))?;
        for o in overrides {
            let o = o.as_ref();
            let (path, json) = o
                .split_once(":=")
                .ok_or_else(|| bad(format!("`{o}`: expected FIELD:=JSON")))?;
            let mut at = &mut value;
            for key in path.split('.') {
                at = at.get_mut(key).ok_or_else(|| {
                    bad(format!("FluidParams has no field `{path}` (at `{key}`)"))
                })?;
            }
            *at = serde_json::from_str(json).map_err(|e| bad(format!("`{o}`: {e}")))?;
        }
        let params: Self = serde_json::from_value(value).map_err(|e| bad(e.to_string()))?;
        params.validate()?;
        Ok(params)
    }

    /// Smoothing length h = (h/Δx) Δx \[m\].
    pub fn h(&self) -> f64 {
        self.h_over_dx * self.dx
    }
    /// Dynamic viscosity μ = ρ0 ν [Pa s].
    pub fn mu(&self) -> f64 {
        self.rho0 * self.nu
    }
    /// Dummy-wall layers actually used.
    pub fn wall_layers(&self) -> usize {
        if self.wall_layers > 0 {
            self.wall_layers
        } else {
            (2.0 * self.h_over_dx - 1e-9).ceil() as usize
        }
    }
    /// Buffer layers actually used.
    pub fn buffer_layers(&self) -> usize {
        if self.buffer_layers > 0 {
            self.buffer_layers
        } else {
            (2.0 * self.h_over_dx - 1e-9).ceil() as usize + 2
        }
    }
    /// Check ranges; returns a typed error naming the first bad knob.
    pub fn validate(&self) -> Result<(), crate::SphError> {
        let bad = |what: &str| Err(crate::SphError::Setup(what.to_string()));
        let pos = [
            ("rho0", self.rho0),
            ("sound_speed", self.sound_speed),
            ("dx", self.dx),
            ("h_over_dx", self.h_over_dx),
            ("cfl_acoustic", self.cfl_acoustic),
            ("cfl_viscous", self.cfl_viscous),
            ("cfl_force", self.cfl_force),
            ("max_density_deviation", self.max_density_deviation),
            ("max_courant", self.max_courant),
        ];
        for (name, v) in pos {
            if !(v.is_finite() && v > 0.0) {
                return bad(&format!("{name} must be positive and finite, got {v}"));
            }
        }
        if !(self.nu.is_finite() && self.nu >= 0.0) {
            return bad(&format!("nu must be ≥ 0, got {}", self.nu));
        }
        if !(self.u_ref.is_finite() && self.u_ref >= 0.0) {
            return bad(&format!("u_ref must be ≥ 0, got {}", self.u_ref));
        }
        if !(self.h_over_dx >= 1.0 && self.h_over_dx <= 2.5) {
            return bad(&format!(
                "h_over_dx must be in [1, 2.5], got {}",
                self.h_over_dx
            ));
        }
        match self.density_diffusion {
            DensityDiffusion::MolteniColagrossi { delta } | DensityDiffusion::Antuono { delta }
                if !(delta.is_finite() && delta >= 0.0) =>
            {
                return bad(&format!("density diffusion δ must be ≥ 0, got {delta}"));
            }
            _ => {}
        }
        if let Some(s) = self.shifting
            && !(s.r >= 0.0 && s.coefficient >= 0.0 && s.max_shift_over_dx > 0.0)
        {
            return bad("shifting parameters must be non-negative");
        }
        if self.gravity.iter().any(|g| !g.is_finite()) {
            return bad("gravity must be finite");
        }
        if !self.tic_switch_pressure.is_finite() {
            return bad(&format!(
                "tic_switch_pressure must be finite, got {}",
                self.tic_switch_pressure
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod override_tests {
    use super::FluidParams;

    #[test]
    fn overrides_set_nested_fields_and_name_a_missing_one() {
        let p = FluidParams::default()
            .with_overrides(&[
                "shifting.coefficient:=0.25",
                "laplacian_normalisation:=false",
            ])
            .unwrap();
        assert_eq!(p.shifting.map(|s| s.coefficient), Some(0.25));
        assert!(!p.laplacian_normalisation);
        let e = FluidParams::default()
            .with_overrides(&["shifting.nothing:=1"])
            .unwrap_err();
        assert!(
            e.to_string().contains("`shifting.nothing` (at `nothing`)"),
            "{e}"
        );
        assert!(FluidParams::default().with_overrides(&["dx=0.01"]).is_err());
    }

    #[test]
    fn split_overrides_keeps_each_kind_in_order() {
        let args: Vec<String> = [
            "fluid.dx=0.005",
            "shifting:=null",
            "run.end_time=2",
            "nu:=2e-3",
        ]
        .map(String::from)
        .into();
        let (case_sets, field_sets) = FluidParams::split_overrides(&args);
        assert_eq!(case_sets, ["fluid.dx=0.005", "run.end_time=2"]);
        assert_eq!(field_sets, ["shifting:=null", "nu:=2e-3"]);
    }
}

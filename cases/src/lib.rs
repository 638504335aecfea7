//! # fsi-cases: a scene as data
//!
//! A case file is a TOML document that describes a 2D channel scene (channel, a rigid
//! cylinder, a plate clamped to it), the materials, the numerics of each participant, the
//! coupling and the output. This crate reads it ([`Case::from_path`]), validates it with
//! messages that name the file, the key, the value and the allowed range
//! ([`Case::validate`]), applies command-line overrides ([`Case::apply_override`]), derives
//! the numbers that follow from it ([`Case::derived`]: Re, ρs/ρf, E, μ, λ, point A, particle
//! counts, time-step estimates), prints it resolved ([`Case::describe`], for `fsi check`) and
//! writes it back with every default filled in ([`Case::to_toml_string`], the run directory's
//! `case.toml`), with a hash for the coupler's handshake ([`Case::hash`]).
//!
//! The nine Turek–Hron cases (Turek & Hron, LNCSE 53 (2006) 371–385) ship next to this crate:
//! `cases/csm1.toml` … `csm3`, `cfd1` … `cfd3`, `fsi1` … `fsi3`; `cases/examples/` holds other
//! scenes (empty channel, cylinder only, a plate alone, a longer plate elsewhere).
//!
//! ## Schema, annotated (FSI3)
//!
//! Every key with a default may be left out; unknown keys are errors. Units are SI.
//!
//! ```toml
//! name = "fsi3"                      # required; letters, digits, _ - .
//! description = "Turek-Hron FSI3"    # default ""
//!
//! [channel]                          # required: the domain [0, length] x [0, height]
//! length = 2.5                       # m
//! height = 0.41                      # m
//!
//! [cylinder]                         # optional, always rigid
//! centre = [0.2, 0.2]                # m
//! radius = 0.05                      # m
//!
//! [plate]                            # optional; clamped to [cylinder], along +x behind it
//! length = 0.35                      # m, free length on the centreline (tip at x = 0.6)
//! thickness = 0.02                   # m
//! offset = 0.0                       # m, centreline y - cylinder y (default 0)
//! model = "elastic"                  # "elastic" (default, needs [solid]) | "rigid"
//!
//! [fluid]                            # optional: present for CFD and FSI
//! density = 1000.0                   # kg/m^3
//! viscosity = 1e-3                   # m^2/s, KINEMATIC
//! mean_inflow = 2.0                  # m/s, mean of the parabolic inflow (peak 1.5x); 0 = none
//! ramp_time = 2.0                    # s, (1 - cos(pi t/T))/2 start-up (default 2)
//! dx = 0.01                          # m, particle spacing (plate must hold >= 2)
//! h_over_dx = 1.3                    # h = 1.3 dx (default), in [1, 2.5]
//! # sound_speed = 30.0               # m/s (default 10 x 1.5 mean_inflow, at least 1)
//! density_diffusion = 0.1            # delta (default 0.1)
//! cfl = 0.25                         # dt = cfl h / c0 (default 0.25)
//! shifting = true                    # particle shifting (default true)
//! shifting_at_walls = "full"         # "full" (default) | "tangential": normal shift removed beside walls
//! viscous_form = "morris"            # "morris" (default) | "monaghan" | "monaghan_wall_pairs"
//! background_pressure = 0.0          # Pa, added to the equation of state (default 0)
//! tensile_instability_control = "everywhere"  # "everywhere" (default) | "away_from_walls" | "off"
//! inflow = "parabolic"               # the only profile (default)
//!
//! [solid]                            # material of an elastic plate
//! density = 1000.0                   # kg/m^3
//! shear_modulus = 2.0e6              # Pa; or youngs_modulus, exactly one of the two
//! poisson_ratio = 0.4                # in (-1, 0.5)
//! gravity = [0.0, 0.0]               # m/s^2 on the solid (default [0, 0])
//! model = "fem"                      # "fem" (default) | "sph"
//! analysis = "dynamic"               # "dynamic" (default) | "static"
//! time_step = 0.005                  # s, standalone step; in FSI the largest step per window (default 0.005)
//! rho_inf = 1.0                      # generalized-alpha, 1 = Newmark average acceleration
//! load_steps = 4                     # static load increments (default 4)
//!
//! [solid.fem]                        # Q2 mesh and Newton (all defaulted)
//! nx = 60                            # elements along the plate
//! ny = 2                             # elements across
//! newton_rtol = 1e-8
//! newton_max_iter = 25
//!
//! [solid.sph]                        # total-Lagrangian SPH solid (defaulted)
//! particles_across = 5
//! interface_velocity = "window_mean"  # or "end_of_window"
//!
//! [coupling]                         # required for FSI (fluid + elastic plate)
//! scheme = "aitken"                  # "explicit" | "constant" | "aitken" (default) | "iqn-ils"
//! window = 5e-4                      # s, coupling window
//! rel_tol = 1e-4                     # ||r|| <= rel_tol ||d~|| (default 1e-4)
//! abs_tol = 1e-9                     # m, absolute floor (default 1e-9)
//! max_iterations = 50                # per window (default 50)
//! strict = false                     # cap reached: error (true) or logged (false, default)
//! omega = 0.5                        # constant / initial relaxation, in (0, 1]
//! predictor = "linear"               # "constant" | "linear" (default) | "quadratic"
//! staggering_limit = 3e-2            # explicit: stop once the staggering residual rises past this (0: off)
//!
//! [run]                              # required
//! end_time = 10.0                    # s
//! output_interval = 0.1              # s, VTK snapshots
//! probe_interval = 5e-4              # s, probes.csv (default 1e-3)
//! checkpoint_interval = 1.0          # s, restart checkpoints of coupled and fluid-only runs (default 1; 0: none)
//!
//! [run.steady]                       # optional: stop once settled
//! quantities = ["drag", "lift"]      # of "drag", "lift", "ux_A", "uy_A"
//! rel_tol = 1e-3                     # spread of the means of the last 3 spans <= rel_tol |mean|
//! span = 1.0                         # s
//! after = 2.0                        # s, no test before after + 3 span (default 0)
//!
//! [[run.probes]]                     # optional extra probes
//! name = "wake"
//! at = [1.0, 0.2]                    # m
//! ```
//!
//! ```
//! let text = r#"
//! name = "poiseuille"
//! [channel]
//! length = 1.0
//! height = 0.41
//! [fluid]
//! density = 1000.0
//! viscosity = 1e-3
//! mean_inflow = 0.2
//! dx = 0.01
//! [run]
//! end_time = 5.0
//! output_interval = 0.5
//! "#;
//! let mut case = fsi_cases::Case::from_toml_str(text, "poiseuille.toml").unwrap();
//! assert_eq!(case.kind(), fsi_cases::CaseKind::FluidOnly);
//! case.apply_override("fluid.dx=0.005").unwrap();
//! assert!(case.apply_override("fluid.viscosity=-1").unwrap_err().to_string()
//!     .contains("fluid.viscosity = -1 is out of range: must be > 0"));
//! ```
//!
//! ## Scenes
//!
//! What runs follows from the tables ([`Case::scene`], [`Case::kind`]): a fluid if `[fluid]`
//! is present, a solid if the plate is elastic (which requires `[solid]`); both make an FSI
//! case, which also requires `[coupling]`. A rigid plate is a fixed wall; `[solid]` and
//! `[coupling]` are then ignored (so `--set plate.model=rigid` turns FSI3 into a CFD run).

#![warn(missing_docs)]

pub mod changes;
mod derived;
mod describe;
mod error;
mod format;
mod overrides;
mod schema;
mod validate;

use std::path::{Path, PathBuf};

pub use derived::{
    CaseKind, Derived, Elastic, MIN_SOUND_SPEED, PlateGeometry, SOUND_SPEED_FACTOR, Scene,
    plate_geometry,
};
pub use error::CaseError;
pub use format::{fmt_num, fmt_si};
pub use schema::{
    Analysis, Case, Channel, Coupling, Cylinder, Fem, Fluid, Inflow, InterfaceVelocity, Plate,
    PlateModel, Predictor, Probe, Run, Scheme, ShiftingAtWalls, Solid, SolidModel, SolidSph,
    SteadyQuantity, SteadyStop, TensileInstabilityControl, ViscousForm,
};
pub use validate::{
    H_OVER_DX_RANGE, MIN_CHANNEL_SPACINGS, MIN_PLATE_SPACINGS, WALL_CLEARANCE_SPACINGS,
};

/// The nine Turek–Hron cases, by file stem, in the order of the benchmark.
pub const TUREK_HRON_CASES: [&str; 9] = [
    "csm1", "csm2", "csm3", "cfd1", "cfd2", "cfd3", "fsi1", "fsi2", "fsi3",
];

/// The directory of the case files in the source tree this crate was built from
/// (`<workspace>/cases`). For tests and tools that run from the source tree; an installed
/// binary should take case paths from its user.
pub fn bundled_cases_dir() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// `bundled_cases_dir()/<stem>.toml`, e.g. `bundled_case_path("fsi2")`.
pub fn bundled_case_path(stem: &str) -> PathBuf {
    bundled_cases_dir().join(format!("{stem}.toml"))
}

/// 64-bit FNV-1a of `bytes` (Fowler, Noll, Vo): h = (h ⊕ byte) · 0x100000001b3 from
/// 0xcbf29ce484222325.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    const OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
    const PRIME: u64 = 0x0000_0100_0000_01b3;
    bytes
        .iter()
        .fold(OFFSET, |h, &b| (h ^ u64::from(b)).wrapping_mul(PRIME))
}

impl Case {
    /// Reads, parses and validates a case file; messages start with `path`.
    pub fn from_path(path: &Path) -> Result<Case, CaseError> {
        let text = std::fs::read_to_string(path).map_err(|error| CaseError::Io {
            path: path.to_path_buf(),
            error,
        })?;
        Case::from_toml_str(&text, &path.display().to_string())
    }

    /// Parses and validates case text; `origin` (a file name) starts every message and is kept
    /// in [`Case::origin`].
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Case, CaseError> {
        let mut case: Case = toml::from_str(text).map_err(|e| CaseError::Parse {
            origin: origin.to_string(),
            message: e.to_string().trim_end().to_string(),
        })?;
        case.origin = origin.to_string();
        case.validate()?;
        Ok(case)
    }

    /// [`Case::from_path`], then each `KEY=VALUE` of `overrides` in order
    /// ([`Case::apply_override`]).
    pub fn load(path: &Path, overrides: &[String]) -> Result<Case, CaseError> {
        let mut case = Case::from_path(path)?;
        for assignment in overrides {
            case.apply_override(assignment)?;
        }
        Ok(case)
    }

    /// The case as TOML with every default filled in (the optional `fluid.sound_speed` is
    /// written only when given, since its default follows `mean_inflow`). Reading it back
    /// gives an equal case.
    pub fn to_toml_string(&self) -> String {
        // Every field is a string, number, bool, array or table: TOML can represent it.
        toml::to_string(self).expect("a Case always serializes to TOML")
    }

    /// FNV-1a 64 of [`Case::to_toml_string`]: equal for equal cases, whatever file and
    /// formatting they came from. The coupler compares it with its participants' at `Setup`.
    pub fn hash(&self) -> u64 {
        fnv1a64(self.to_toml_string().as_bytes())
    }
}

#[cfg(test)]
mod tests {
    /// The annotated schema in the crate docs is a valid case (so the docs cannot drift).
    #[test]
    fn documented_schema_example_is_a_valid_case() {
        let source = include_str!("lib.rs");
        let mut inside = false;
        let mut text = String::new();
        for line in source.lines() {
            let Some(doc) = line.strip_prefix("//!") else {
                continue;
            };
            let doc = doc.strip_prefix(' ').unwrap_or(doc);
            if doc.starts_with("```toml") {
                inside = true;
            } else if inside && doc.starts_with("```") {
                break;
            } else if inside {
                text.push_str(doc);
                text.push('\n');
            }
        }
        assert!(text.contains("[coupling]"), "schema block not found");
        let case = crate::Case::from_toml_str(&text, "lib.rs docs").unwrap();
        assert_eq!(case.kind(), crate::CaseKind::Fsi);
        assert_eq!(case.run.probes.len(), 1);
        let fsi3 = crate::Case::from_path(&crate::bundled_case_path("fsi3")).unwrap();
        assert_eq!(case.derived().reynolds, fsi3.derived().reynolds);
    }
}

//! `fsi run --fork-from RUN_DIR`: a new run directory that starts from another run's last
//! checkpoint with changed coupling or output settings.
//!
//! The accuracy of a coupling setting is measured on a developed periodic state; reaching one
//! from rest costs the whole transient (FSI2: ~15 s simulated, ~20 min to ~1.5 h). A fork
//! takes the parent's fluid and solid states as they are and continues them under the new
//! settings, so each point of a study (`fsi sweep --from`) only pays for the seconds it
//! measures.
//!
//! Only settings that do not change what the saved state *means* may differ from the parent's
//! case.toml: `coupling.*` (scheme, window, tolerances, ω, predictor, cap), the solid's
//! generalized-α spectral radius `solid.rho_inf` and its largest step `solid.time_step` (the
//! saved state u, v, a is the same for any ρ∞ and Δt; only how the next steps damp high
//! frequencies, and into how many steps a window is cut, change), the fluid's method knobs
//! (`fluid.sound_speed`, `fluid.viscous_form`, `fluid.density_diffusion`, `fluid.shifting`,
//! `fluid.shifting_at_walls`, `fluid.tensile_instability_control`, `fluid.cfl`: the saved particles mean the same flow under each;
//! for another sound speed the density field is
//! rescaled so that the pressure field is kept, see
//! [`fluid_sph::coupling::FluidCheckpoint::rescale_sound_speed`]) and the run's end time and
//! output intervals ([`FORKABLE`]). A different Δx, material, geometry or solid model
//! would need a different state; such a difference is an error naming the key. What the
//! coupler's own state keeps and resets is described at [`crate::fsi_run::fork_checkpoint`].

use std::path::{Path, PathBuf};

use fsi_cases::Case;
use fsi_reference::RunDir;

use crate::fsi_run::{ForkStart, FsiRunError, fork_checkpoint};

/// Keys (or key prefixes ending in `.`) that a fork may change.
pub const FORKABLE: &[&str] = &[
    "coupling.",
    "solid.rho_inf",
    "solid.time_step",
    "fluid.sound_speed",
    "fluid.viscous_form",
    "fluid.density_diffusion",
    "fluid.shifting",
    "fluid.shifting_at_walls",
    "fluid.tensile_instability_control",
    "fluid.cfl",
    "run.end_time",
    "run.output_interval",
    "run.probe_interval",
    "run.checkpoint_interval",
    "description",
];

/// The file a fork writes into its run directory: where it came from and what it reset.
pub const FORK_FILE: &str = "fork.json";

/// Errors of preparing a fork.
#[derive(Debug, thiserror::Error)]
pub enum ForkError {
    /// The parent is not a usable run directory.
    #[error("--fork-from {path}: {why}")]
    Parent {
        /// The parent run directory.
        path: PathBuf,
        /// What is wrong.
        why: String,
    },
    /// A setting other than [`FORKABLE`] differs from the parent's.
    #[error(
        "--fork-from {parent}: `{key}` is {old} in the parent's case.toml but {new} here; a fork \
         may only change {allowed} (the saved state depends on everything else); start a new \
         run for another {key}",
        allowed = forkable_keys()
    )]
    NotForkable {
        /// The parent run directory.
        parent: PathBuf,
        /// The dotted key.
        key: String,
        /// The parent's value.
        old: String,
        /// The fork's value.
        new: String,
    },
    /// Creating the run directory or carrying the state over failed.
    #[error(transparent)]
    Run(#[from] FsiRunError),
    /// The run directory could not be created or written.
    #[error(transparent)]
    RunDir(#[from] fsi_reference::RunDirError),
}

pub use fsi_cases::changes::{Change, case_changes};

/// Whether a fork may change `key` ([`FORKABLE`]).
pub fn forkable(key: &str) -> bool {
    FORKABLE.iter().any(|k| {
        if k.ends_with('.') {
            key.starts_with(k)
        } else {
            key == *k
        }
    })
}

/// [`FORKABLE`] as an error message lists it: `coupling.*, solid.rho_inf, …, description`.
fn forkable_keys() -> String {
    let keys: Vec<String> = FORKABLE
        .iter()
        .map(|k| match k.strip_suffix('.') {
            Some(prefix) => format!("{prefix}.*"),
            None => (*k).to_owned(),
        })
        .collect();
    keys.join(", ")
}

/// The parent's case (its case.toml) and the changes of `case` against it; an error names the
/// first key that a fork may not change.
pub fn check(parent: &Path, case: &Case) -> Result<(Case, Vec<Change>), ForkError> {
    let file = parent.join("case.toml");
    let parent_case = Case::load(&file, &[]).map_err(|e| ForkError::Parent {
        path: parent.to_path_buf(),
        why: e.to_string(),
    })?;
    let changes = case_changes(&parent_case, case);
    if let Some(c) = changes.iter().find(|c| !forkable(&c.key)) {
        return Err(ForkError::NotForkable {
            parent: parent.to_path_buf(),
            key: c.key.clone(),
            old: c.from.clone(),
            new: c.to.clone(),
        });
    }
    let ckpt = crate::checkpoint::dir(parent).join(crate::checkpoint::COUPLER_FILE);
    if !ckpt.is_file() {
        return Err(ForkError::Parent {
            path: parent.to_path_buf(),
            why: format!(
                "no checkpoint {} (a coupled run with run.checkpoint_interval > 0 writes one)",
                ckpt.display()
            ),
        });
    }
    Ok((parent_case, changes))
}

/// What [`prepare`] made.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Fork {
    /// The parent run directory.
    pub parent: PathBuf,
    /// The settings that differ from the parent's.
    pub changes: Vec<Change>,
    /// What was carried over and reset.
    pub start: ForkStart,
}

/// Creates the run directory `out` for `case`, forked from `parent`'s last checkpoint, and
/// writes `out/fork.json`; run it afterwards as a resumed run.
pub fn prepare(parent: &Path, case: &Case, out: &Path) -> Result<(RunDir, Fork), ForkError> {
    let (parent_case, changes) = check(parent, case)?;
    let run_dir = RunDir::create(out)?;
    run_dir.write_case(&case.to_toml_string())?;
    let start = fork_checkpoint(parent, &parent_case, case, &run_dir)?;
    let fork = Fork {
        parent: parent.to_path_buf(),
        changes,
        start,
    };
    let text = serde_json::to_string_pretty(&fork).unwrap_or_default();
    let path = run_dir.file(FORK_FILE);
    std::fs::write(&path, text + "\n").map_err(|source| {
        ForkError::RunDir(fsi_reference::RunDirError::Io {
            action: "writing",
            path: path.clone(),
            source,
        })
    })?;
    Ok((run_dir, fork))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fsi2(set: &[&str]) -> Case {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../cases/fsi2.toml");
        let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
        Case::load(&path, &set).unwrap()
    }

    #[test]
    fn changes_name_every_differing_leaf() {
        let a = fsi2(&[]);
        let b = fsi2(&["coupling.window=0.002", "fluid.dx=0.005"]);
        let keys: Vec<String> = case_changes(&a, &b).into_iter().map(|c| c.key).collect();
        assert_eq!(keys, ["coupling.window", "fluid.dx"]);
        assert!(case_changes(&a, &a).is_empty());
    }

    #[test]
    fn the_refusal_lists_every_forkable_key() {
        let e = ForkError::NotForkable {
            parent: PathBuf::from("runs/p"),
            key: "fluid.dx".into(),
            old: "0.01".into(),
            new: "0.005".into(),
        }
        .to_string();
        assert!(
            e.contains("may only change coupling.*, solid.rho_inf, "),
            "{e}"
        );
        for k in FORKABLE.iter().filter(|k| !k.ends_with('.')) {
            assert!(
                e.contains(&format!(" {k},")) || e.contains(&format!(" {k} (")),
                "{k}: {e}"
            );
        }
        assert!(e.ends_with("start a new run for another fluid.dx"), "{e}");
    }

    #[test]
    fn only_coupling_integrator_fluid_method_and_output_keys_are_forkable() {
        for k in [
            "coupling.window",
            "coupling.scheme",
            "solid.rho_inf",
            "solid.time_step",
            "fluid.sound_speed",
            "fluid.shifting_at_walls",
            "fluid.tensile_instability_control",
            "run.end_time",
            "run.probe_interval",
        ] {
            assert!(forkable(k), "{k}");
        }
        for k in [
            "fluid.dx",
            "fluid.h_over_dx",
            "fluid.density",
            "fluid.viscosity",
            "solid.model",
            "solid.density",
            "solid.shear_modulus",
            "solid.fem.nx",
            "run.probes",
            "name",
            "couplingx",
        ] {
            assert!(!forkable(k), "{k}");
        }
    }
}

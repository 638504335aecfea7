//! `fsi run --resume RUN_DIR --set run.end_time=T`: a stopped or finished run continued past
//! the end time it was started with, in place.
//!
//! A steady case whose answer is a long mean (FSI1's wandering tip) or a periodic case that
//! needs more cycles is only known to need more simulated time once it has run. Resuming it
//! with a later `run.end_time` continues the same run directory from its last checkpoint, so
//! `probes.csv` and `fsi report --steady-from` cover the whole run, where a fork
//! (`fsi run --fork-from`) would start a second directory.
//!
//! Every restart file carries the case hash, and the end time is part of the case. Extending
//! therefore re-stamps the files of the checkpoint generation with the extended case's hash
//! (payloads unchanged, each file replaced atomically, a file already re-stamped left alone)
//! and then replaces `case.toml`. A stop at any point of that is repaired by running the same
//! command again. Only [`EXTENDABLE`] keys may differ: anything else would change what the
//! saved state means (a fork may change more, into a new directory). A fluid-only run's single
//! restart file is the fluid crate's: [`fluid_sph::standalone::extend`] re-stamps it, the same
//! function `fluid-sph run --resume RUN --set run.end_time=T` uses.

use std::path::{Path, PathBuf};

use fsi_cases::Case;
use fsi_reference::RunDir;

use crate::checkpoint::{self, CheckpointError};
use crate::fork::{Change, case_changes};
use crate::launch::Participant;
use crate::participants::FLUID;

/// The keys a resumed run may change.
pub const EXTENDABLE: &[&str] = &["run.end_time"];

/// Errors of extending a run.
#[derive(Debug, thiserror::Error)]
pub enum ExtendError {
    /// A key other than [`EXTENDABLE`] differs from the run's case.toml.
    #[error(
        "--resume {run_dir}: `{key}` is {old} in the run's case.toml but {new} here; a resumed \
         run may only change run.end_time (to continue past it); to change {key}, start a new \
         run, or fork this one (`fsi run --fork-from`) if the key is forkable"
    )]
    NotExtendable {
        /// The run directory.
        run_dir: PathBuf,
        /// The dotted key.
        key: String,
        /// The run's value.
        old: String,
        /// The requested value.
        new: String,
    },
    /// The new end time is not after the checkpoint.
    #[error(
        "--resume {run_dir} --set run.end_time={end_time}: the run's last checkpoint is at \
         t = {t} s ({path}); the new end time must be later than that"
    )]
    EndNotAfterCheckpoint {
        /// The run directory.
        run_dir: PathBuf,
        /// The requested end time \[s\].
        end_time: f64,
        /// The checkpoint's time \[s\].
        t: f64,
        /// The checkpoint file read.
        path: PathBuf,
    },
    /// The run has no checkpoint to continue from.
    #[error("--resume {run_dir}: no checkpoint {path} to continue from ({why})")]
    NoCheckpoint {
        /// The run directory.
        run_dir: PathBuf,
        /// The file looked for.
        path: PathBuf,
        /// Which runs write one.
        why: &'static str,
    },
    /// A restart file could not be read or re-stamped.
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
    /// case.toml could not be written.
    #[error(transparent)]
    RunDir(#[from] fsi_reference::RunDirError),
    /// Extending a fluid-only run failed (`fluid_sph::standalone::extend`).
    #[error(transparent)]
    FluidOnly(#[from] fluid_sph::standalone::ExtendError),
}

/// Whether a resumed run may change `key` ([`EXTENDABLE`]).
pub fn extendable(key: &str) -> bool {
    EXTENDABLE.contains(&key)
}

/// Continues the run in `run_dir` (its case `old`, as in its case.toml) under `new`, which may
/// differ from it only in [`EXTENDABLE`] keys, with an end time after the last checkpoint:
/// re-stamps the checkpoint generation with `new`'s hash and writes `new` as case.toml.
/// Returns the changes (none: nothing was touched). Resume the run afterwards as usual.
pub fn extend(run_dir: &RunDir, old: &Case, new: &Case) -> Result<Vec<Change>, ExtendError> {
    let dir = run_dir.path();
    let changes = case_changes(old, new);
    if let Some(c) = changes.iter().find(|c| !extendable(&c.key)) {
        return Err(ExtendError::NotExtendable {
            run_dir: dir.to_path_buf(),
            key: c.key.clone(),
            old: c.from.clone(),
            new: c.to.clone(),
        });
    }
    if changes.is_empty() {
        return Ok(changes);
    }
    let scene = old.derived().scene;
    if scene.fluid && !scene.solid {
        fluid_sph::standalone::extend(run_dir, old, new)?;
        return Ok(changes);
    }
    let (from, to) = (old.hash(), new.hash());
    let (files, t) = generation(dir, old)?;
    let end_time = new.run.end_time;
    if end_time <= t {
        return Err(ExtendError::EndNotAfterCheckpoint {
            run_dir: dir.to_path_buf(),
            end_time,
            t,
            path: files[0].0.clone(),
        });
    }
    // The participants' files first and the one naming the generation last, then case.toml:
    // until case.toml is replaced the old case still describes the run, and every step can
    // be repeated.
    for (path, writer) in files.iter().rev() {
        checkpoint::restamp(path, writer, from, to)?;
    }
    run_dir.write_case(&new.to_toml_string())?;
    Ok(changes)
}

/// The restart files of a coupled run's last checkpoint in `dir` with their writers, and the
/// checkpoint's time \[s\]; the first file, `coupler.bin`, names the generation.
fn generation(dir: &Path, case: &Case) -> Result<(Vec<(PathBuf, String)>, f64), ExtendError> {
    let scene = case.derived().scene;
    let missing = |path: PathBuf, why| ExtendError::NoCheckpoint {
        run_dir: dir.to_path_buf(),
        path,
        why,
    };
    if !(scene.fluid && scene.solid) {
        return Err(missing(
            checkpoint::dir(dir),
            "solid-only runs write no restart checkpoints",
        ));
    }
    let coupler = checkpoint::dir(dir).join(checkpoint::COUPLER_FILE);
    if !coupler.is_file() {
        return Err(missing(
            coupler,
            "a coupled run writes one every run.checkpoint_interval and when interrupted",
        ));
    }
    // The coupler's file names the generation.
    let header = checkpoint::read_header(&coupler)?;
    let solid = Participant::solid_of(case).name();
    let mut files = vec![(coupler, crate::fsi_run::COUPLER.to_owned())];
    for name in [FLUID, solid] {
        files.push((
            checkpoint::participant_file(dir, name, header.window),
            name.to_owned(),
        ));
    }
    Ok((files, header.t))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_the_end_time_is_extendable() {
        assert!(extendable("run.end_time"));
        for k in [
            "run.output_interval",
            "coupling.window",
            "fluid.dx",
            "solid.rho_inf",
        ] {
            assert!(!extendable(k), "{k}");
        }
    }
}

//! Restart checkpoints of a coupled run: the generations in the run directory's `checkpoint/`.
//!
//! A coupled run writes, every `run.checkpoint_interval` of simulated time and when it is
//! interrupted, one *generation* of restart files for the state at the start of window n:
//!
//! ```text
//! RUN/checkpoint/fluid-sph-00000120.bin   the fluid participant's state (Command::Save)
//! RUN/checkpoint/solid-fem-00000120.bin   the solid participant's state
//! RUN/checkpoint/coupler.bin              the coupler's state; names the generation
//! ```
//!
//! Order of writing (a crash at any point loses nothing): the participants write their files
//! of generation n, the coupler then replaces `coupler.bin` atomically (temporary file, fsync,
//! rename, fsync of the directory) — that rename is the commit — and only then deletes the
//! files of the previous generation. `coupler.bin` therefore always names a complete
//! generation.
//!
//! Every file is in the container of [`fsi_reference::restart`] (magic, version, writer, case
//! hash, window, time, CRC-32), re-exported here.

pub use fsi_reference::restart::{
    CHECKPOINT_DIR, CheckpointError, FORMAT_VERSION, FileHeader, copy_with_header, decode, dir,
    encode, read_file, read_header, restamp, write_atomic, write_file,
};
use serde::de::DeserializeOwned;
use std::path::{Path, PathBuf};

/// The coupler's file (the commit point of a generation).
pub const COUPLER_FILE: &str = "coupler.bin";

/// The restart file of participant `name` for the state at the start of window `window`.
pub fn participant_file(run_dir: &Path, name: &str, window: u64) -> PathBuf {
    dir(run_dir).join(format!("{name}-{window:08}.bin"))
}

/// Reads participant `name`'s restart file of window `window` (time `t`) in `run_dir`.
pub fn read_participant<T: DeserializeOwned>(
    run_dir: &Path,
    name: &str,
    case_hash: u64,
    window: u64,
    t: f64,
) -> Result<T, CheckpointError> {
    let path = participant_file(run_dir, name, window);
    let (header, state) = read_file(&path, name, case_hash)?;
    if header.window != window || header.t.to_bits() != t.to_bits() {
        return Err(CheckpointError::Mismatch {
            path,
            what: format!(
                "state of window {} (t = {} s), the coupler resumes window {window} (t = {t} s)",
                header.window, header.t
            ),
        });
    }
    Ok(state)
}

/// Deletes the restart files in `run_dir/checkpoint/` of every generation other than `keep`
/// (the one `coupler.bin` names); leftovers of interrupted writes (`*.tmp`) too.
pub fn remove_other_generations(run_dir: &Path, keep: u64) {
    let Ok(entries) = std::fs::read_dir(dir(run_dir)) else {
        return;
    };
    let suffix = format!("-{keep:08}.bin");
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let stale = name.ends_with(".tmp")
            || (name.ends_with(".bin") && name != COUPLER_FILE && !name.ends_with(&suffix));
        if stale {
            let _ = std::fs::remove_file(e.path());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmp(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("fsi-ckpt-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn only_the_committed_generation_is_kept() {
        let d = tmp("gen");
        for w in [3u64, 5] {
            for who in ["fluid-sph", "solid-fem"] {
                write_atomic(&participant_file(&d, who, w), b"x").unwrap();
            }
        }
        write_atomic(&dir(&d).join(COUPLER_FILE), b"c").unwrap();
        std::fs::write(dir(&d).join("solid-fem-00000007.bin.tmp"), b"half").unwrap();
        remove_other_generations(&d, 5);
        let mut left: Vec<String> = std::fs::read_dir(dir(&d))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        left.sort();
        assert_eq!(
            left,
            [
                "coupler.bin",
                "fluid-sph-00000005.bin",
                "solid-fem-00000005.bin"
            ]
        );
        std::fs::remove_dir_all(&d).unwrap();
    }
}

//! Launching participants as separate processes.
//!
//! The `fsi` binary carries every participant's entry point as a hidden subcommand
//! (`fsi participant solid-fem …`, `fsi participant solid-sph …`, `fsi participant fluid-sph …`), and the launcher starts them
//! by re-executing its own executable. That guarantees that the participant binaries always
//! exist and match the coupler's protocol version, whatever `cargo run` built. The standalone
//! binaries `solid-fem` and `fluid-sph` call the same library entry points.
//!
//! A participant command can be overridden for tests (a missing or failing binary) with the
//! environment variable [`PARTICIPANT_EXE_ENV`].

use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

/// Environment variable that replaces the executable used to start participants
/// (default: the running `fsi` executable itself).
pub const PARTICIPANT_EXE_ENV: &str = "FSI_PARTICIPANT_EXE";

/// The participant processes a scene can need.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Participant {
    /// The St.Venant–Kirchhoff FEM plate (`solid-fem`).
    SolidFem,
    /// The δ+-SPH fluid (`fluid-sph`).
    FluidSph,
    /// The total-Lagrangian SPH plate (`solid-sph`).
    SolidSph,
}

impl Participant {
    /// The participant's name, as used on the command line and in messages.
    pub fn name(self) -> &'static str {
        match self {
            Participant::SolidFem => "solid-fem",
            Participant::FluidSph => "fluid-sph",
            Participant::SolidSph => "solid-sph",
        }
    }

    /// The solid of `case`: [`Participant::SolidSph`] for `solid.model = "sph"`, else the FEM
    /// plate.
    pub fn solid_of(case: &fsi_cases::Case) -> Self {
        match case.solid.as_ref().map(|s| s.model) {
            Some(fsi_cases::SolidModel::Sph) => Participant::SolidSph,
            _ => Participant::SolidFem,
        }
    }

    /// The `summary.json` `solid` entry for the size a solid reports at `Setup`/`Finish`
    /// (dofs for the FEM plate, particles for the SPH plate).
    pub fn solid_summary(self, size: u64) -> fsi_reference::summary::SolidSummary {
        let sph = self == Participant::SolidSph;
        fsi_reference::summary::SolidSummary {
            dofs: (!sph).then_some(size),
            particles: sph.then_some(size),
        }
    }
}

/// Errors of starting or supervising a participant process.
#[derive(Debug, thiserror::Error)]
pub enum LaunchError {
    /// The executable could not be started.
    #[error("cannot start participant {participant} ({exe}): {source}")]
    Spawn {
        /// Participant name.
        participant: &'static str,
        /// The executable that was tried.
        exe: PathBuf,
        /// The operating-system error.
        source: std::io::Error,
    },
    /// The executable that runs participants could not be located.
    #[error("cannot locate the executable for participants: {0}")]
    NoExecutable(std::io::Error),
    /// Waiting for the process failed.
    #[error("waiting for participant {participant} failed: {source}")]
    Wait {
        /// Participant name.
        participant: &'static str,
        /// The operating-system error.
        source: std::io::Error,
    },
}

/// The executable that participants are started from.
pub fn participant_exe() -> Result<PathBuf, LaunchError> {
    match std::env::var_os(PARTICIPANT_EXE_ENV) {
        Some(exe) => Ok(PathBuf::from(exe)),
        None => std::env::current_exe().map_err(LaunchError::NoExecutable),
    }
}

/// A running participant process.
#[derive(Debug)]
pub struct ParticipantProcess {
    /// Which participant it is.
    pub participant: Participant,
    child: Child,
}

impl ParticipantProcess {
    /// Starts `exe participant <name> <args…>` with the extra environment `envs` and
    /// stdout/stderr inherited, so that progress and log lines reach the user.
    pub fn spawn(
        participant: Participant,
        args: &[String],
        envs: &[(&str, String)],
        threads: Option<usize>,
    ) -> Result<Self, LaunchError> {
        let exe = participant_exe()?;
        let mut cmd = Command::new(&exe);
        cmd.arg("participant").arg(participant.name()).args(args);
        for (k, v) in envs {
            cmd.env(k, v);
        }
        if let Some(n) = threads {
            cmd.env("RAYON_NUM_THREADS", n.to_string());
        }
        cmd.stdin(Stdio::null());
        // A process group of its own: the terminal's SIGINT (Ctrl-C) goes to the foreground
        // group, i.e. to `fsi` only, which then stops the participants in order (checkpoint,
        // Finish) instead of having them die mid-window before it can.
        std::os::unix::process::CommandExt::process_group(&mut cmd, 0);
        let child = cmd.spawn().map_err(|source| LaunchError::Spawn {
            participant: participant.name(),
            exe: exe.clone(),
            source,
        })?;
        Ok(Self { participant, child })
    }

    /// The process id.
    pub fn id(&self) -> u32 {
        self.child.id()
    }

    /// Non-blocking check whether the process has exited.
    pub fn try_exit_status(&mut self) -> Result<Option<ExitStatus>, LaunchError> {
        self.child.try_wait().map_err(|source| LaunchError::Wait {
            participant: self.participant.name(),
            source,
        })
    }

    /// Waits for the process to exit.
    pub fn wait(&mut self) -> Result<ExitStatus, LaunchError> {
        self.child.wait().map_err(|source| LaunchError::Wait {
            participant: self.participant.name(),
            source,
        })
    }

    /// Asks the process to stop (SIGTERM through `kill`), waits up to `grace`, then kills it.
    pub fn terminate(&mut self, grace: Duration) {
        if let Ok(Some(_)) = self.child.try_wait() {
            return;
        }
        // SIGTERM first so that the participant can flush its outputs.
        let _ = Command::new("kill")
            .arg("-TERM")
            .arg(self.child.id().to_string())
            .status();
        let start = Instant::now();
        while start.elapsed() < grace {
            if let Ok(Some(_)) = self.child.try_wait() {
                return;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

impl Drop for ParticipantProcess {
    fn drop(&mut self) {
        // Never leave an orphan behind.
        if let Ok(None) = self.child.try_wait() {
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
    }
}

/// A default run directory name: `runs/<case>-<UTC yyyymmdd-hhmmss>`.
pub fn default_run_dir(case_name: &str) -> PathBuf {
    Path::new("runs").join(format!("{case_name}-{}", utc_timestamp()))
}

/// The current UTC time as `yyyymmdd-hhmmss`.
pub fn utc_timestamp() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0);
    let (days, rem) = (secs / 86_400, secs % 86_400);
    let (y, m, d) = civil_from_days(days as i64);
    format!(
        "{y:04}{m:02}{d:02}-{:02}{:02}{:02}",
        rem / 3600,
        (rem % 3600) / 60,
        rem % 60
    )
}

/// Gregorian date from days since 1970-01-01 (H. Hinnant's `civil_from_days` algorithm).
fn civil_from_days(z: i64) -> (i64, u32, u32) {
    let z = z + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let y = yoe + era * 400;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    (if m <= 2 { y + 1 } else { y }, m, d)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn civil_dates() {
        assert_eq!(civil_from_days(0), (1970, 1, 1));
        assert_eq!(civil_from_days(11_016), (2000, 2, 29));
        assert_eq!(civil_from_days(20_799), (2026, 12, 12));
    }
}

//! SIGINT, SIGTERM and SIGHUP for every binary that runs a simulation (`fsi`, `fluid-sph`,
//! `solid-fem`, and the participants `fsi` starts): the first one sets a stop flag; a second one
//! has the signal's default action (terminate at once), so that a run that does not react can
//! still be killed with a second Ctrl-C.
//!
//! On the flag a coupled run finishes its current window, writes a checkpoint, lets the
//! participants finish and exits with a message saying how to resume; a standalone run
//! (`fluid_sph::standalone`, `solid_fem::standalone`, the SPH plate's) ends after its current
//! step and writes its outputs and an `interrupted` summary with what it measured so far.
//!
//! The handler is installed whatever the inherited disposition of SIGINT and SIGTERM: a job
//! started in the background by a non-interactive shell inherits SIGINT as ignored, and would
//! otherwise be stoppable only by SIGKILL, losing its summary.
//!
//! SIGHUP (the terminal closed) is handled the same way, unless it was ignored when `fsi`
//! started (`nohup fsi run …`): then it stays ignored, as nohup intends.
//!
//! The participants run in process groups of their own (`fsi_coupler::launch`), so the
//! terminal's Ctrl-C reaches only `fsi`, which then stops them in order.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};

/// Exit status of a run stopped by a signal (128 + SIGINT, the shell convention).
pub const INTERRUPTED_EXIT: u8 = 130;

/// Installs the handlers and returns the stop flag.
pub fn stop_flag() -> std::io::Result<Arc<AtomicBool>> {
    let flag = Arc::new(AtomicBool::new(false));
    let mut signals = vec![SIGINT, SIGTERM];
    if !is_ignored(SIGHUP) {
        signals.push(SIGHUP);
    }
    for sig in signals {
        // Registered first, so it sees the flag before this signal sets it: the default
        // action only from the second signal on.
        signal_hook::flag::register_conditional_default(sig, Arc::clone(&flag))?;
        signal_hook::flag::register(sig, Arc::clone(&flag))?;
    }
    Ok(flag)
}

/// Whether the optional stop flag has been raised.
pub fn is_raised(flag: Option<&Arc<AtomicBool>>) -> bool {
    flag.is_some_and(|f| f.load(Ordering::SeqCst))
}

/// The `error` text of a standalone run that stopped on the flag at `t` \[s\]: the time, the
/// end time, and `restart` (what became of a restart checkpoint).
pub fn interrupted_message(t: f64, end_time: f64, restart: &str) -> String {
    format!(
        "interrupted by a signal at t = {t} s of run.end_time = {end_time} s; {restart}; the \
         values are those of the probes up to then"
    )
}

/// Whether the disposition of `sig` is "ignore" (set by `nohup` for SIGHUP, inherited across
/// exec).
fn is_ignored(sig: i32) -> bool {
    // SAFETY: sigaction with a null new action only reads the current disposition into `old`,
    // a zero-initialised plain C struct.
    unsafe {
        let mut old: libc::sigaction = std::mem::zeroed();
        libc::sigaction(sig, std::ptr::null(), &mut old) == 0 && old.sa_sigaction == libc::SIG_IGN
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_ignored_signal_is_seen_as_ignored() {
        // SIGUSR2 is not used by the test harness; set it to "ignore", then restore.
        unsafe {
            let previous = libc::signal(libc::SIGUSR2, libc::SIG_IGN);
            assert!(is_ignored(libc::SIGUSR2));
            libc::signal(libc::SIGUSR2, libc::SIG_DFL);
            assert!(!is_ignored(libc::SIGUSR2));
            libc::signal(libc::SIGUSR2, previous);
        }
    }
}

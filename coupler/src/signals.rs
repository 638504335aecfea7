//! SIGINT and SIGTERM for `fsi run`: the first one sets a stop flag, on which a coupled run
//! finishes its current window, writes a checkpoint, lets the participants finish and exits
//! with a message saying how to resume (a single-participant run stops its participant); a
//! second one has the signal's default action (terminate at once), so that a run that does
//! not react can still be killed with a second Ctrl-C.
//!
//! The participants run in process groups of their own ([`crate::launch`]), so the
//! terminal's Ctrl-C reaches only `fsi`, which then stops them in order.

use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use signal_hook::consts::{SIGINT, SIGTERM};

/// Exit status of a run stopped by a signal (128 + SIGINT, the shell convention).
pub const INTERRUPTED_EXIT: u8 = 130;

/// Installs the handlers and returns the stop flag.
pub fn stop_flag() -> std::io::Result<Arc<AtomicBool>> {
    let flag = Arc::new(AtomicBool::new(false));
    for sig in [SIGINT, SIGTERM] {
        // Registered first, so it sees the flag before this signal sets it: the default
        // action only from the second signal on.
        signal_hook::flag::register_conditional_default(sig, Arc::clone(&flag))?;
        signal_hook::flag::register(sig, Arc::clone(&flag))?;
    }
    Ok(flag)
}

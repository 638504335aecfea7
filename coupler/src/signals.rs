//! The stop flag of `fsi` and its exit status: [`fsi_reference::signals`], shared with the
//! standalone binaries.

pub use fsi_reference::signals::{INTERRUPTED_EXIT, stop_flag};

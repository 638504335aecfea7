//! The partitioned FSI coupler and the `fsi` command.
//!
//! * [`launch`]: participant processes (spawn, supervise, terminate).
pub mod launch;

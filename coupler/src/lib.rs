//! The partitioned FSI coupler and the `fsi` command.
//!
//! * [`launch`]: participant processes (spawn, supervise, terminate).
pub mod acceleration;
pub mod launch;
pub mod protocol;
pub mod transport;

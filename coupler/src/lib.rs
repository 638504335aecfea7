//! The partitioned FSI coupler and the `fsi` command.
//!
//! * [`launch`]: participant processes (spawn, supervise, terminate).
//! * [`protocol`], [`transport`]: the coupling messages and their transport (iceoryx2 between
//!   processes, channels in-process for tests).
//! * [`acceleration`]: coupling schemes (explicit, constant relaxation, Aitken, IQN-ILS) and the
//!   window loop.
//! * [`participants`]: the FEM plate and the SPH fluid as protocol servers.
//! * [`fsi_run`]: the coupler's driver of a coupled run.
//! * [`checkpoint`]: restart files (container, atomic writes, generations).
//! * [`extend`]: a run continued in place past its end time (`fsi run --resume … --set
//!   run.end_time=T`).
//! * [`fork`]: a new run from another run's checkpoint with changed coupling settings.
//! * [`sweep`]: `fsi sweep`, a grid of settings run point by point, table and Pareto plot.
//! * [`signals`]: SIGINT/SIGTERM → stop after the current window with a checkpoint.

#![warn(missing_docs)]

pub mod acceleration;
pub mod checkpoint;
pub mod extend;
pub mod fork;
pub mod fsi_run;
pub mod launch;
pub mod participants;
pub mod protocol;
pub mod signals;
pub mod sweep;
pub mod transport;

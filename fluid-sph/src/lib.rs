//! Weakly compressible δ+-SPH fluid for the Turek–Hron benchmark.
//!
//! * [`wendland_c2`] kernel behind the [`kernel::Kernel`] trait;
//! * [`cell_list`]: dense cell list of cell size 2h, counting sort, particles sorted by cell;
//! * [`delta_plus_sph`]: the pair sums (momentum, continuity) in gather form with rayon, built
//!   from [`tensile_instability_control`], [`morris_viscosity`], [`density_diffusion`],
//!   [`particle_shifting`] and [`dummy_walls`];
//! * [`solver::FluidSolver`]: kick–drift–kick integration, open-boundary buffers, body forces,
//!   blow-up checks; [`coupling`]: driven bodies, window forces, checkpoint/restore;
//! * [`scene`]: initial particles for channels, cylinder and plate; [`geometry`]: shapes and
//!   the parabolic inflow;
//! * [`oscillating_cylinder`]: a driven cylinder in an annulus, the fluid's added mass and
//!   damping against the exact linear solution (a validation harness).
//!
//! Every numerical knob is in [`params::FluidParams`].

#![warn(missing_docs)]

pub mod awake_workers;
pub mod bench;
pub mod cell_list;
pub mod checkpoint_io;
pub mod coupling;
pub mod delta_plus_sph;
pub mod density_diffusion;
pub mod dummy_walls;
mod error;
pub mod from_case;
pub mod geometry;
pub mod kernel;
pub mod monaghan_viscosity;
pub mod morris_viscosity;
pub mod oscillating_cylinder;
pub mod params;
pub mod particle_shifting;
pub mod scene;
pub mod solver;
pub mod standalone;
pub mod tensile_instability_control;
pub mod time_step;
pub mod total_lagrangian;
pub mod vtk;
pub mod wendland_c2;

pub use error::SphError;
pub use geometry::{BodyMotion, ChannelEnds, ChannelGeometry, Cylinder, ParabolicInflow, Plate};
pub use kernel::Kernel;
pub use params::FluidParams;
pub use scene::Scene;
pub use solver::{EvaluatedForces, FluidSolver};
pub use wendland_c2::WendlandC2;

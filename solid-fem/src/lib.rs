//! Total-Lagrangian St.Venant–Kirchhoff plate of the Turek–Hron benchmark: 9-node Q2
//! quadrilaterals with 3×3 Gauss quadrature in plane strain, a structured mesh clamped along
//! the cylinder arc, consistent mass, gravity; static load stepping and generalized-α dynamics
//! with full Newton on a consistent tangent; faer sparse Cholesky with the symbolic
//! factorisation done once and a pivoted-LU fallback.
//!
//! Layers, bottom to top:
//!
//! * kernels — [`q2`] (shape functions, Gauss rule), [`material`] (the
//!   [`material::HyperelasticMaterial`] trait, [`material::StVenantKirchhoff`]),
//!   [`assembly`] (element force/tangent, global scatter on a fixed pattern);
//! * discretisation — [`mesh`], [`model::PlateModel`];
//! * solvers — [`linear_solver`], [`newton`], [`static_solve`], [`generalized_alpha`];
//! * coupling — [`interface`] (`H`, `Hᵀ`), [`coupling`] (the
//!   [`coupling::SolidParticipant`] trait and [`coupling::FemSolid`]);
//! * output and drivers — [`vtk`], [`standalone`] (and [`from_case`], the conversion of an
//!   `fsi-cases` case).
//!
//! Every knob is in [`params`]; errors are in [`error`].

// Index loops mirror the index notation of the formulas (K_(ai)(bk), Σ_a N_a u_a).
#![warn(missing_docs)]
#![allow(clippy::needless_range_loop)]

pub mod assembly;
pub mod coupling;
pub mod error;
pub mod from_case;
pub mod generalized_alpha;
pub mod interface;
pub mod linear_solver;
pub mod material;
pub mod mesh;
pub mod model;
pub mod newton;
pub mod params;
pub mod q2;
pub mod standalone;
pub mod static_solve;
pub mod vtk;

pub use coupling::{FemSolid, InterfaceKinematics, SolidParticipant};
pub use error::FemError;
pub use generalized_alpha::{DynamicState, GeneralizedAlpha};
pub use material::{HyperelasticMaterial, StVenantKirchhoff};
pub use model::PlateModel;
pub use params::{
    FemParams, MeshParams, NewtonParams, PlateGeometry, SolidParams, StaticParams, TimeParams,
};
pub use static_solve::{solve_static, static_workspace};

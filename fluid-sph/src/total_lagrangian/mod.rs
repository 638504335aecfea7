//! Total-Lagrangian SPH (TLSPH) St.Venant–Kirchhoff plate: the SPH solid of the cross-method
//! check (DESIGN §8, notes/sph.md §D), a drop-in replacement for the FEM plate behind the same
//! [`solid_fem::coupling::SolidParticipant`] contract ([`TlsphSolid`]).
//!
//! Method (Vignjevic, Reveles & Campbell, CMES 14 (2006) 181; Bonet & Lok 1999; Ganzenmüller
//! 2015; O'Connor & Rogers 2021): particles on a lattice in the reference configuration `X`,
//! neighbourhoods and gradient weights fixed once there, so there is no tensile instability and
//! no neighbour search during the run.
//!
//! ```text
//! F_a = I + Σ_b (u_b − u_a) ⊗ g_ab                 (corrected gradient, exact for affine u)
//! E = ½(FᵀF − I),  S = λ tr(E) I + 2μ E,  P = F S  (plane strain)
//! Π = Σ_a ω_a Ψ(F_a)                               (particle quadrature of the energy)
//! m_a dv_a/dt = −∂Π/∂x_a + f_a^HG + m_a g + (Hᵀ f)_a
//! ```
//!
//! The internal force is the exact gradient of the discrete energy, so it is antisymmetric per
//! pair (momentum) and conservative (energy). Three choices make 5 particles across accurate
//! (each measured in `fluid-sph/docs/tlsph.md`): the **quadratic** gradient correction (the
//! Bonet–Lok one under-estimates the surface strain of bending by 30 %), **Simpson** volumes
//! through the thickness (exact bending energy of the lattice) and the clamp **on the arc**
//! (particles straddling the clamp inside the disc make CSM1's u_y(A) 6 % too large).
//!
//! * [`params`]: every knob ([`SphSolidParams`], `from_case`);
//! * [`kernel_correction`]: the fixed reference neighbourhoods, Bonet–Lok corrected gradients
//!   and the deformation gradient;
//! * [`quadratic_gradient_correction`]: the second-order (quadratic least-squares) corrected
//!   gradient, the default;
//! * [`st_venant_kirchhoff`]: the material behind the small [`st_venant_kirchhoff::Material`]
//!   trait;
//! * [`hourglass_control`]: Ganzenmüller's zero-energy-mode penalty;
//! * [`tlsph_plate`]: the plate model (lattice, clamp, volumes, forces, time-step limit);
//! * [`velocity_verlet`]: kick–drift–kick sub-stepping inside a window;
//! * [`dynamic_relaxation`]: damped dynamics to a static equilibrium (CSM1/CSM2);
//! * [`mls_interface`]: the interpolation operator `H` (linear moving least squares) for the
//!   interface points; kinematics `H u`, forces `Hᵀ f`;
//! * [`coupling`]: [`TlsphSolid`], the coupling participant;
//! * [`vtk_output`]: ParaView `.vtp` particles with a `.pvd` collection;
//! * [`standalone`]: CSM runs into a run directory (probes, summary, log, VTK);
//! * [`tensor2`]: the 2 × 2 tensor helpers.

pub mod coupling;
pub mod dynamic_relaxation;
mod error;
pub mod hourglass_control;
pub mod kernel_correction;
pub mod mls_interface;
pub mod params;
pub mod quadratic_gradient_correction;
pub mod st_venant_kirchhoff;
pub mod standalone;
pub mod tensor2;
pub mod tlsph_plate;
pub mod velocity_verlet;
pub mod vtk_output;

pub use coupling::TlsphSolid;
pub use error::TlsphError;
pub use params::{CaseConversionError, SphSolidParams};
pub use tlsph_plate::TlsphPlate;

//! The participant side of a coupled run: the FEM plate (or the SPH plate) and the SPH fluid as
//! servers of the coupling protocol, each in its own process
//! (`fsi participant solid-fem|solid-sph|fluid-sph --serve`).
//!
//! Payload conventions of the FSI protocol (all flat `f64` slices, n interface points):
//!
//! | command | to the fluid: input → reply | to the solid: input → reply |
//! |---|---|---|
//! | `Setup` | – → points `[X₀, Y₀, X₁, Y₁, …]` (2n, material coordinates) | points (2n) → `[dofs]` |
//! | `Advance` | interface data `[u (2n), v (2n)]` at the window end → window-averaged point forces (2n) | point forces (2n) → `[u (2n), v (2n)]` |
//! | `Restore` | – → – | – → – |
//! | `Accept` | – → `[drag, lift, fluid steps]` | – → `[u_x(A), u_y(A), Newton iterations]` |
//! | `Write` | – → – (a `.vtp` snapshot) | – → – (a `.vtu` snapshot) |
//! | `Finish` | – → `[fluid particles, fluid steps]` | – → `[dofs]` |
//!
//! Both keep the state at the start of the window (taken at its first `Advance`) so that
//! `Restore` makes the next `Advance` start from the same state, bit for bit.
//!
//! The SPH plate (`solid-sph`, [`solid_sph`]) answers with the same payloads
//! ([`solid_server`]): its particle count where the FEM plate gives `[dofs]`, its explicit
//! sub-steps of the window where the FEM plate gives Newton iterations, a `.vtp` snapshot.

pub mod fluid;
pub mod solid;
pub mod solid_server;
pub mod solid_sph;

use crate::transport::HandlerError;

/// The participant names used on the transport.
pub const FLUID: &str = "fluid-sph";
/// See [`FLUID`].
pub const SOLID: &str = "solid-fem";
/// The total-Lagrangian SPH plate, in place of [`SOLID`] (`--solid sph`, `solid.model = "sph"`).
pub const SOLID_SPH: &str = "solid-sph";

/// Values per interface point in the interface vector (u_x, u_y, v_x, v_y).
pub const INTERFACE_VALUES_PER_POINT: usize = 4;

/// Pairs `[a, b, c, d, …]` → `[[a, b], [c, d], …]`.
pub(crate) fn to_pairs(flat: &[f64]) -> Result<Vec<[f64; 2]>, HandlerError> {
    if !flat.len().is_multiple_of(2) {
        return Err(HandlerError::solver(format!(
            "payload of {} values is not a list of 2D vectors",
            flat.len()
        )));
    }
    Ok(flat.chunks_exact(2).map(|c| [c[0], c[1]]).collect())
}

/// `[[a, b], …]` appended to `out` as `[a, b, …]`.
pub(crate) fn push_pairs(pairs: &[[f64; 2]], out: &mut Vec<f64>) {
    out.reserve(2 * pairs.len());
    for p in pairs {
        out.extend_from_slice(p);
    }
}

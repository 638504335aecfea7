//! Restart files of the fluid: a [`FluidCheckpoint`] is `serde`-serializable (the encoding and
//! the file container with version, case hash and checksum are the caller's, e.g. the
//! coupler's `checkpoint` module); this module checks, before a checkpoint read from disk
//! replaces the solver's state, that it belongs to a scene of the same shape (same particle
//! counts per set, same cell grids, same bodies), so that a file of another case or a damaged
//! one is refused with a message instead of corrupting the run.
//!
//! Restoring a checkpoint continues the run bit for bit: the state holds every array the next
//! step reads (positions, velocities, densities, the last continuity rates, the sorted order
//! and cell lists, the driven bodies' kinematics windows, counters); what the solver keeps
//! besides it is scratch rebuilt every step or fixed by the case.

use crate::SphError;
use crate::coupling::FluidCheckpoint;
use crate::kernel::Kernel;
use crate::solver::FluidSolver;

impl FluidCheckpoint {
    /// Simulated time of the checkpoint \[s\].
    pub fn time(&self) -> f64 {
        self.state.t
    }

    /// Steps taken up to the checkpoint.
    pub fn steps(&self) -> u64 {
        self.state.step
    }
}

impl<K: Kernel> FluidSolver<K> {
    /// Replaces the state by `cp` (read from a restart file) after checking that it fits this
    /// solver's scene; on error the state is unchanged.
    pub fn restore_checked(&mut self, cp: &FluidCheckpoint) -> Result<(), SphError> {
        let bad = |what: String| Err(SphError::Interface(format!("restart file: {what}")));
        let (s, own) = (&cp.state, &self.state);
        let n = s.pos.len();
        let moving = [
            ("vel", s.vel.len()),
            ("rho", s.rho.len()),
            ("drho", s.drho.len()),
            ("kind", s.kind.len()),
            ("visc_norm", s.visc_norm.len()),
            ("grad_norm", s.grad_norm.len()),
            ("shift_vel", s.shift_vel.len()),
            ("cell_of", s.cell_of.len()),
        ];
        if let Some((name, len)) = moving.iter().find(|(_, len)| *len != n) {
            return bad(format!("{name} has {len} entries, the moving set {n}"));
        }
        let nw = own.wall_pos.len();
        let walls = [
            ("wall_pos", s.wall_pos.len()),
            ("wall_vel", s.wall_vel.len()),
            ("wall_acc", s.wall_acc.len()),
            ("wall_vol", s.wall_vol.len()),
            ("wall_body", s.wall_body.len()),
            ("wall_original", s.wall_original.len()),
            ("wall_force", s.wall_force.len()),
        ];
        if let Some((name, len)) = walls.iter().find(|(_, len)| *len != nw) {
            return bad(format!(
                "{name} has {len} entries, this scene has {nw} boundary particles"
            ));
        }
        if s.cells.grid != own.cells.grid || s.wall_cells.grid != own.wall_cells.grid {
            return bad("the cell grid differs from this scene's (another case?)".into());
        }
        for (name, list) in [("cells", &s.cells), ("wall_cells", &s.wall_cells)] {
            if list.cell_start.len() != list.grid.cells() + 1 {
                return bad(format!("{name} has a cell list of the wrong size"));
            }
        }
        if s.body_force.len() != self.bodies.len() || cp.driven.n_bodies() != self.bodies.len() {
            return bad(format!(
                "{} bodies in the file, {} in this scene",
                cp.driven.n_bodies(),
                self.bodies.len()
            ));
        }
        if s.wall_original.iter().any(|&o| o as usize >= nw)
            || s.wall_body.iter().any(|&b| b as usize >= self.bodies.len())
        {
            return bad("boundary particle indices out of range".into());
        }
        if !s.t.is_finite() || s.pos.iter().flatten().any(|v| !v.is_finite()) {
            return bad("non-finite time or positions".into());
        }
        self.restore(cp);
        Ok(())
    }
}

//! The δ+-SPH pair sums (Sun, Colagrossi, Marrone, Zhang, CMAME 315 (2017) 25; Antuono et al.,
//! CPC 181 (2010) 532), in gather form: every pass loops over the particles it updates, in
//! parallel, and each particle sums over its own neighbours, so no two threads write the same
//! memory and the result does not depend on the thread count. Each particle's neighbours are
//! the candidates of its 3 × 3 cells that [`crate::cell_list::Ranges::for_each_in_support`]
//! keeps (the support test without a branch per candidate).
//!
//! Notation: r_ij = r_i − r_j, g_ij = W'(r_ij)/r_ij (so ∇_iW_ij = g_ij r_ij), V_j = m/ρ_j,
//! p = c0²(ρ − ρ0).
//!
//! * Momentum (pass A): du_i/dt = (1/ρ_i) Σ_j V_j g_ij [ −F_ij r_ij + κ_ij u_ij ] + g,
//!   F_ij from [`crate::tensile_instability_control`], κ_ij from [`crate::morris_viscosity`];
//!   wall pairs from [`crate::dummy_walls`].
//! * Continuity (pass B): dρ_i/dt = Σ_j V_j g_ij [ ρ_i u_ij·r_ij ] + D_i with D_i from
//!   [`crate::density_diffusion`] (fluid–fluid pairs only), and the shifting sum of
//!   [`crate::particle_shifting`] in the same loop.

use crate::cell_list::CellList;
use crate::density_diffusion as dd;
use crate::dummy_walls;
use crate::kernel::Kernel;
use crate::monaghan_viscosity;
use crate::morris_viscosity;
use crate::particle_shifting::{self, AntiClumpingPower};
use crate::scene::ParticleKind;
use crate::tensile_instability_control::{difference_form, pressure_pair};
use rayon::prelude::*;

/// Per-run constants of the pair sums.
#[derive(Clone, Copy, Debug)]
pub struct Coefficients {
    /// Particle mass m = ρ0 Δx² [kg/m].
    pub mass: f64,
    /// 2μ [Pa s].
    pub two_mu: f64,
    /// η h² \[m²\].
    pub eta_h2: f64,
    /// Body force [m/s²].
    pub gravity: [f64; 2],
    /// TIC on.
    pub tic: bool,
    /// TIC on the fluid side of the fluid–wall pairs too (`FluidParams::tic_at_walls`).
    pub tic_at_walls: bool,
    /// TIC for the fluid particles with a boundary particle in their support too
    /// (`FluidParams::tic_beside_walls`).
    pub tic_beside_walls: bool,
    /// Switch pressure of TIC p_s \[Pa\] (`FluidParams::tic_switch_pressure`).
    pub tic_switch_pressure: f64,
    /// δ h c0 [m²/s] (0 without diffusion).
    pub delta_h_c0: f64,
    /// Antuono correction on.
    pub antuono: bool,
    /// Shifting: (R, n, 1/W(Δx)).
    pub shifting: Option<(f64, i32, f64)>,
    /// Mirror no-slip walls (false: free slip).
    pub no_slip: bool,
    /// 1/c0² [s²/m²].
    pub inv_c0sq: f64,
    /// Factor of the wall term of continuity: 2 with the mirrored dummy velocity, 1 with the
    /// wall velocity.
    pub wall_continuity_factor: f64,
    /// Normalise the viscous term by the kernel's second moment (see [`View::continuity`]).
    pub laplacian_normalisation: bool,
    /// Normalise the pressure term by the kernel's first moment (see [`View::continuity`]).
    pub gradient_normalisation: bool,
    /// Dummy particles carry their own Shepard-averaged pressure and no-slip velocity
    /// ([`View::wall_shepard`]) instead of the pairwise state of [`crate::dummy_walls`].
    pub shepard_walls: bool,
    /// Monaghan's central viscous pair force instead of Morris' between fluid particles
    /// ([`crate::params::ViscousForm`]).
    pub central_viscosity: bool,
    /// Monaghan's central viscous pair force instead of Morris' for fluid–wall pairs.
    pub central_wall_viscosity: bool,
}

/// Read-only view of the particle state for one pass.
pub struct View<'a, K: Kernel> {
    /// Kernel.
    pub kernel: K,
    /// Constants.
    pub c: Coefficients,
    /// Cell list of the moving particles.
    pub cells: &'a CellList,
    /// Cell of each moving particle.
    pub cell_of: &'a [u32],
    /// Moving particles.
    pub pos: &'a [[f64; 2]],
    /// Velocities.
    pub vel: &'a [[f64; 2]],
    /// Densities.
    pub rho: &'a [f64],
    /// Pressures.
    pub p: &'a [f64],
    /// Volumes m/ρ.
    pub vol: &'a [f64],
    /// Kinds.
    pub kind: &'a [ParticleKind],
    /// Laplacian normalisation factors c_i (1 without normalisation).
    pub visc_norm: &'a [f64],
    /// Gradient normalisation factors b_i (1 without normalisation).
    pub grad_norm: &'a [f64],
    /// Shift velocities δr/Δt of the previous step, when the shift enters continuity (else 0).
    pub shift_vel: &'a [[f64; 2]],
    /// Cell list of the boundary particles.
    pub wall_cells: &'a CellList,
    /// Boundary positions.
    pub wall_pos: &'a [[f64; 2]],
    /// Boundary velocities.
    pub wall_vel: &'a [[f64; 2]],
    /// Boundary accelerations.
    pub wall_acc: &'a [[f64; 2]],
    /// Boundary volumes.
    pub wall_vol: &'a [f64],
    /// Shepard-averaged dummy pressures (empty unless `c.shepard_walls`).
    pub wall_p: &'a [f64],
    /// Shepard-extrapolated no-slip dummy velocities 2 v_k − v̄_k (empty unless
    /// `c.shepard_walls`).
    pub wall_v_no_slip: &'a [[f64; 2]],
    /// Whether a boundary particle lies within each moving particle's support (empty unless
    /// TIC is on and `c.tic_beside_walls` is off; see [`View::beside_walls`]).
    pub beside_wall: &'a [bool],
}

/// Particles per rayon task in the pair passes: from `MIN_LEN` to `MAX_LEN`, 15–60 µs of work
/// at one thread. Rayon splits a range further only when a part of it is stolen, so without the
/// upper bound a worker could be left in the last quarter of the range while the other one
/// idles (at 10k particles about 4 × 2 500 particles, a few hundred µs); with it, the two
/// finish within one task of each other.
const MIN_LEN: usize = 64;
const MAX_LEN: usize = 256;

/// One neighbour's terms of the renormalised density gradient, with d = r_ij and
/// w = V_j g_ij: M −= d ⊗ d w (r_ji ⊗ ∇W V = −d ⊗ (g d) V) and b += (ρ_j − ρ_i) w d.
#[inline(always)]
fn add_gradient_moments(m: &mut [[f64; 2]; 2], b: &mut [f64; 2], d: [f64; 2], w: f64, drho: f64) {
    for p in 0..2 {
        for q in 0..2 {
            m[p][q] -= d[p] * d[q] * w;
        }
    }
    b[0] += drho * w * d[0];
    b[1] += drho * w * d[1];
}

/// The per-particle outputs of pass B ([`View::continuity`]), one slice each over the moving
/// particles.
pub struct ContinuityOutputs<'a> {
    /// dρ/dt [kg/m³/s].
    pub drho: &'a mut [f64],
    /// Shifting sums S_i [1/m].
    pub shift_sum: &'a mut [[f64; 2]],
    /// Normalisation factors [b_i, c_i].
    pub norms: &'a mut [[f64; 2]],
    /// Wall-normal sums n_i = −Σ_k V_k ∇_iW_ik.
    pub wall_normal: &'a mut [[f64; 2]],
}

/// The normalisation factor 2/(−m) of a kernel moment m = Σ_j V_j g_ij r_ij² (or Morris'
/// weighted form), clamped to [0.5, 2]; `None` for a particle without neighbours (m ≥ 0).
#[inline(always)]
fn moment_factor(m: f64) -> Option<f64> {
    (m < 0.0).then(|| (-2.0 / m).clamp(0.5, 2.0))
}

/// One neighbour's term of the velocity gradient: G_pq += du_p d_q w with du = u_j − u_i,
/// d = r_ij and w = V_j g_ij (so that w d = V_j ∇_iW_ij).
#[inline(always)]
fn add_outer(g: &mut [f64; 4], du: [f64; 2], d: [f64; 2], w: f64) {
    g[0] += du[0] * d[0] * w;
    g[1] += du[0] * d[1] * w;
    g[2] += du[1] * d[0] * w;
    g[3] += du[1] * d[1] * w;
}

impl<K: Kernel> View<'_, K> {
    #[inline(always)]
    fn cell_xy(&self, i: usize) -> (usize, usize) {
        let c = self.cell_of[i] as usize;
        (c % self.cells.grid.nx, c / self.cells.grid.nx)
    }

    /// Pass A: accelerations of the fluid particles (zero for buffer particles).
    pub fn momentum(&self, acc: &mut [[f64; 2]]) {
        let support2 = self.kernel.support_radius().powi(2);
        let c = self.c;
        acc.par_iter_mut()
            .with_min_len(MIN_LEN)
            .with_max_len(MAX_LEN)
            .enumerate()
            .for_each(|(i, a)| {
                if self.kind[i] != ParticleKind::Fluid {
                    *a = [0.0; 2];
                    return;
                }
                let xi = self.pos[i];
                let vi = self.vel[i];
                let pi = self.p[i];
                let rhoi = self.rho[i];
                let ci = self.visc_norm[i];
                let bi = self.grad_norm[i];
                let (ix, iy) = self.cell_xy(i);
                // TIC for this particle: everywhere, or (`tic_beside_walls = false`) only
                // where no boundary particle is within the support (see `beside_walls`).
                let tic_i = c.tic && (c.tic_beside_walls || !self.beside_wall[i]);
                let diff_i = difference_form(pi, tic_i, c.tic_switch_pressure);
                let mut sx = 0.0;
                let mut sy = 0.0;
                let (pos, vel, pj, vol) = (self.pos, self.vel, self.p, self.vol);
                let (cj, bj) = (self.visc_norm, self.grad_norm);
                self.cells.ranges(ix, iy).for_each_in_support(
                    pos,
                    xi,
                    support2,
                    |j, dx, dy, r2| {
                        let g = self.kernel.grad_factor(r2.sqrt());
                        let f = 0.5 * (bi + bj[j]) * pressure_pair(pi, pj[j], diff_i);
                        let kappa = 0.5
                            * (ci + cj[j])
                            * morris_viscosity::pair_factor(c.two_mu, r2, c.eta_h2);
                        let w = vol[j] * g;
                        let mut du = [vi[0] - vel[j][0], vi[1] - vel[j][1]];
                        if c.central_viscosity {
                            du = monaghan_viscosity::central_jump(du, [dx, dy], r2);
                        }
                        sx += w * (-f * dx + kappa * du[0]);
                        sy += w * (-f * dy + kappa * du[1]);
                    },
                );
                let mut a_i = [sx / rhoi, sy / rhoi];
                // walls: f_ik / m
                let v_i = c.mass / rhoi;
                let inv_m = 1.0 / c.mass;
                self.wall_cells.ranges(ix, iy).for_each_in_support(
                    self.wall_pos,
                    xi,
                    support2,
                    |k, dx, dy, r2| {
                        let f = self.wall_pair(i, k, [dx, dy], r2, v_i, diff_i && c.tic_at_walls);
                        a_i[0] += f[0] * inv_m;
                        a_i[1] += f[1] * inv_m;
                    },
                );
                a_i[0] += c.gravity[0];
                a_i[1] += c.gravity[1];
                *a = a_i;
            });
    }

    /// Pre-pass of TIC away from walls (`FluidParams::tic_beside_walls = false`): whether a
    /// boundary particle lies within the support of each moving particle. Such a particle
    /// takes the symmetric form p_i + p_j for all its pairs; every other particle keeps TIC
    /// for all of its own. The decision is per particle, so that each particle's pair sum is
    /// of one form: a sum that mixes the forms carries 2 p_i Σ_j V_j ∇_iW_ij over part of the
    /// support only, a force towards the mixed-in neighbours. Deciding per pair instead (the
    /// symmetric form on both sides of a pair that touches the wall layer, which conserves
    /// momentum there) did that to the particles next to the layer: on the oscillating
    /// cylinder it gave k_a 1.10 and k_d 0.34 against 1.90 and 0.83 (fluid-sph/docs/
    /// validation.md, session 24).
    pub fn beside_walls(&self, out: &mut [bool]) {
        let support2 = self.kernel.support_radius().powi(2);
        out.par_iter_mut()
            .with_min_len(MIN_LEN)
            .with_max_len(MAX_LEN)
            .enumerate()
            .for_each(|(i, b)| {
                let mut found = false;
                let (ix, iy) = self.cell_xy(i);
                self.wall_cells.ranges(ix, iy).for_each_in_support(
                    self.wall_pos,
                    self.pos[i],
                    support2,
                    |_, _, _, _| found = true,
                );
                *b = found;
            });
    }

    /// Force on fluid particle i from boundary particle k (pressure + viscous), with TIC's
    /// difference form for the pressure if `difference`.
    #[inline(always)]
    fn wall_pair(
        &self,
        i: usize,
        k: usize,
        rik: [f64; 2],
        r2: f64,
        v_i: f64,
        difference: bool,
    ) -> [f64; 2] {
        let c = self.c;
        let pi = self.p[i];
        let rhoi = self.rho[i];
        let g = self.kernel.grad_factor(r2.sqrt());
        let pk = if c.shepard_walls {
            self.wall_p[k]
        } else {
            dummy_walls::wall_pressure(pi, rhoi, c.gravity, self.wall_acc[k], rik)
        };
        let f = self.grad_norm[i] * pressure_pair(pi, pk, difference);
        let (kappa, dv) = if c.no_slip {
            (
                self.visc_norm[i] * morris_viscosity::pair_factor(c.two_mu, r2, c.eta_h2),
                self.viscous_wall_jump(i, k, rik, r2),
            )
        } else {
            (0.0, [0.0; 2])
        };
        dummy_walls::pair_force(v_i * self.wall_vol[k], g, f, rik, kappa, dv)
    }

    /// Viscous part of [`Self::wall_pair`] (the no-slip term alone; zero with free slip).
    #[inline(always)]
    fn wall_pair_viscous(&self, i: usize, k: usize, rik: [f64; 2], r2: f64, v_i: f64) -> [f64; 2] {
        let c = self.c;
        if !c.no_slip {
            return [0.0; 2];
        }
        let g = self.kernel.grad_factor(r2.sqrt());
        let kappa = self.visc_norm[i] * morris_viscosity::pair_factor(c.two_mu, r2, c.eta_h2);
        let dv = self.viscous_wall_jump(i, k, rik, r2);
        dummy_walls::pair_force(v_i * self.wall_vol[k], g, 0.0, rik, kappa, dv)
    }

    /// Velocity jump v_i − ṽ_k of a fluid–wall pair in the viscous term: 2(v_i − v_k) with the
    /// pairwise mirror, v_i − (2 v_k − v̄_k) with Shepard walls.
    #[inline(always)]
    fn no_slip_jump(&self, i: usize, k: usize) -> [f64; 2] {
        let vi = self.vel[i];
        if self.c.shepard_walls {
            let vk = self.wall_v_no_slip[k];
            [vi[0] - vk[0], vi[1] - vk[1]]
        } else {
            let vk = self.wall_vel[k];
            [2.0 * (vi[0] - vk[0]), 2.0 * (vi[1] - vk[1])]
        }
    }

    /// The jump of [`Self::no_slip_jump`] as the viscous pair force uses it: unchanged for
    /// Morris' form, [`monaghan_viscosity::central_jump`] for the central one.
    #[inline(always)]
    fn viscous_wall_jump(&self, i: usize, k: usize, rik: [f64; 2], r2: f64) -> [f64; 2] {
        let dv = self.no_slip_jump(i, k);
        if self.c.central_wall_viscosity {
            monaghan_viscosity::central_jump(dv, rik, r2)
        } else {
            dv
        }
    }

    /// Shepard-averaged state of every dummy particle k (Adami, Hu & Adams 2012, eqs. 27–28 and
    /// 22): with w_kf = W(|r_k − r_f|) over the moving particles f in its support,
    /// p_k = Σ_f [p_f + ρ_f (g − a_k)·(r_k − r_f)] w_kf / Σ_f w_kf and
    /// ṽ_k = 2 v_k − Σ_f v_f w_kf / Σ_f w_kf. A dummy particle with no fluid in its support
    /// gets p_k = 0 and ṽ_k = v_k (no pair uses it).
    pub fn wall_shepard(&self, p_out: &mut [f64], v_out: &mut [[f64; 2]]) {
        let support2 = self.kernel.support_radius().powi(2);
        let g = self.c.gravity;
        p_out
            .par_iter_mut()
            .zip(v_out.par_iter_mut())
            .with_min_len(64)
            .with_max_len(256)
            .enumerate()
            .for_each(|(k, (pk, vk))| {
                let xk = self.wall_pos[k];
                let ak = self.wall_acc[k];
                let ga = [g[0] - ak[0], g[1] - ak[1]];
                let (mut sw, mut sp) = (0.0, 0.0);
                let mut sv = [0.0; 2];
                for r in self.cells.ranges_at(xk).as_slice() {
                    for f in r.start as usize..r.end as usize {
                        // r_kf = x_k − x_f, with the periodic shift as the pair passes form it
                        let rkf = [(xk[0] - r.shift_x) - self.pos[f][0], xk[1] - self.pos[f][1]];
                        let r2 = rkf[0] * rkf[0] + rkf[1] * rkf[1];
                        if r2 < support2 {
                            let w = self.kernel.w(r2.sqrt());
                            sw += w;
                            sp += w * (self.p[f] + self.rho[f] * (ga[0] * rkf[0] + ga[1] * rkf[1]));
                            sv[0] += w * self.vel[f][0];
                            sv[1] += w * self.vel[f][1];
                        }
                    }
                }
                let v_wall = self.wall_vel[k];
                if sw > 0.0 {
                    *pk = sp / sw;
                    *vk = [2.0 * v_wall[0] - sv[0] / sw, 2.0 * v_wall[1] - sv[1] / sw];
                } else {
                    *pk = 0.0;
                    *vk = v_wall;
                }
            });
    }

    /// Body pass: force on each boundary particle k with `tracked[k]`, F_k = −Σ_i f_ik over the
    /// fluid particles i, with the conservative (symmetric) pressure pair, into `out`, and its
    /// viscous part alone into `viscous` (the pressure part is the difference). Untracked: zero.
    pub fn wall_forces(&self, tracked: &[bool], out: &mut [[f64; 2]], viscous: &mut [[f64; 2]]) {
        let support2 = self.kernel.support_radius().powi(2);
        out.par_iter_mut()
            .zip(viscous.par_iter_mut())
            .with_min_len(16)
            .with_max_len(64)
            .enumerate()
            .for_each(|(k, (o, ov))| {
                *o = [0.0; 2];
                *ov = [0.0; 2];
                if !tracked[k] {
                    return;
                }
                self.for_each_fluid_neighbour_of_wall(k, support2, |i, rik, r2| {
                    let v_i = self.c.mass / self.rho[i];
                    let f = self.wall_pair(i, k, rik, r2, v_i, false);
                    o[0] -= f[0];
                    o[1] -= f[1];
                    let fv = self.wall_pair_viscous(i, k, rik, r2, v_i);
                    ov[0] -= fv[0];
                    ov[1] -= fv[1];
                });
            });
    }

    /// Calls `f(i, r_ik, r²)` for every fluid particle i within the support of boundary
    /// particle k, with r_ik = x_i − x_k formed exactly as the fluid side forms it (periodic
    /// shift included), so that a body pass is the reciprocal of the fluid's pair sums.
    #[inline(always)]
    fn for_each_fluid_neighbour_of_wall(
        &self,
        k: usize,
        support2: f64,
        mut f: impl FnMut(usize, [f64; 2], f64),
    ) {
        let xk = self.wall_pos[k];
        for r in self.cells.ranges_at(xk).as_slice() {
            for i in r.start as usize..r.end as usize {
                if self.kind[i] != ParticleKind::Fluid {
                    continue;
                }
                let rik = [self.pos[i][0] - (xk[0] - r.shift_x), self.pos[i][1] - xk[1]];
                let r2 = rik[0] * rik[0] + rik[1] * rik[1];
                if r2 < support2 && r2 > 0.0 {
                    f(i, rik, r2);
                }
            }
        }
    }

    /// Gauge weight of each boundary particle k with `tracked[k]`: the force a uniform unit
    /// pressure added to every fluid particle (and so to every dummy pressure) would add to
    /// [`Self::wall_forces`], q_k = −Σ_i V_i V_k g_ik 2 b_i (−r_ik) [m per unit depth]; the
    /// discrete counterpart of ∮ n dS, which vanishes for a closed body in the continuum.
    /// Untracked: zero. A diagnostic, not evaluated in the step.
    pub fn wall_gauge_weights(&self, tracked: &[bool], out: &mut [[f64; 2]]) {
        let support2 = self.kernel.support_radius().powi(2);
        out.par_iter_mut()
            .with_min_len(16)
            .with_max_len(64)
            .enumerate()
            .for_each(|(k, o)| {
                *o = [0.0; 2];
                if !tracked[k] {
                    return;
                }
                self.for_each_fluid_neighbour_of_wall(k, support2, |i, rik, r2| {
                    let v_i = self.c.mass / self.rho[i];
                    let g = self.kernel.grad_factor(r2.sqrt());
                    let f = dummy_walls::pair_force(
                        v_i * self.wall_vol[k],
                        g,
                        2.0 * self.grad_norm[i],
                        rik,
                        0.0,
                        [0.0; 2],
                    );
                    o[0] -= f[0];
                    o[1] -= f[1];
                });
            });
    }

    /// Renormalised density gradients ⟨∇ρ⟩^L (Antuono correction), for all moving particles.
    pub fn density_gradient(&self, out: &mut [[f64; 2]]) {
        let support2 = self.kernel.support_radius().powi(2);
        let c = self.c;
        out.par_iter_mut()
            .with_min_len(MIN_LEN)
            .with_max_len(MAX_LEN)
            .enumerate()
            .for_each(|(i, o)| {
                let xi = self.pos[i];
                let rhoi = self.rho[i];
                let (ix, iy) = self.cell_xy(i);
                let mut m = [[0.0; 2]; 2];
                let mut b = [0.0; 2];
                self.cells.ranges(ix, iy).for_each_in_support(
                    self.pos,
                    xi,
                    support2,
                    |j, dx, dy, r2| {
                        let w = self.vol[j] * self.kernel.grad_factor(r2.sqrt());
                        add_gradient_moments(&mut m, &mut b, [dx, dy], w, self.rho[j] - rhoi);
                    },
                );
                let p_i = self.p[i];
                self.wall_cells.ranges(ix, iy).for_each_in_support(
                    self.wall_pos,
                    xi,
                    support2,
                    |k, dx, dy, r2| {
                        let d = [dx, dy];
                        let w = self.wall_vol[k] * self.kernel.grad_factor(r2.sqrt());
                        let pk =
                            dummy_walls::wall_pressure(p_i, rhoi, c.gravity, self.wall_acc[k], d);
                        add_gradient_moments(&mut m, &mut b, d, w, (pk - p_i) * c.inv_c0sq);
                    },
                );
                *o = dd::renormalised_gradient(m, b);
            });
    }

    /// Velocity gradients of the fluid particles for the shift's Taylor correction
    /// (`ShiftingParams::velocity_correction`; a pass of its own, run only with it):
    /// (∇u)_i = b_i Σ_j V_j (u_j − u_i) ⊗ ∇_iW_ij, stored as [∂u/∂x, ∂u/∂y, ∂v/∂x, ∂v/∂y],
    /// where a dummy neighbour k carries the no-slip velocity of the viscous term
    /// (u_k − u_i = −(the no-slip jump of the dummy particles); nothing with free slip) and
    /// b_i = 2/(−Σ_j V_j g_ij r_ij²) over fluid and dummy neighbours is the first-moment
    /// normalisation (always applied here, so that a linear field is differentiated exactly on
    /// the lattice). Zero for buffer particles.
    pub fn velocity_gradient(&self, out: &mut [[f64; 4]]) {
        let support2 = self.kernel.support_radius().powi(2);
        let c = self.c;
        out.par_iter_mut()
            .with_min_len(MIN_LEN)
            .with_max_len(MAX_LEN)
            .enumerate()
            .for_each(|(i, o)| {
                *o = [0.0; 4];
                if self.kind[i] != ParticleKind::Fluid {
                    return;
                }
                let xi = self.pos[i];
                let u_i = self.vel[i];
                let (ix, iy) = self.cell_xy(i);
                let mut m1 = 0.0;
                let mut g = [0.0; 4];
                let (vel, vol) = (self.vel, self.vol);
                self.cells.ranges(ix, iy).for_each_in_support(
                    self.pos,
                    xi,
                    support2,
                    |j, dx, dy, r2| {
                        let w = vol[j] * self.kernel.grad_factor(r2.sqrt());
                        m1 += w * r2;
                        add_outer(
                            &mut g,
                            [vel[j][0] - u_i[0], vel[j][1] - u_i[1]],
                            [dx, dy],
                            w,
                        );
                    },
                );
                self.wall_cells.ranges(ix, iy).for_each_in_support(
                    self.wall_pos,
                    xi,
                    support2,
                    |k, dx, dy, r2| {
                        let w = self.wall_vol[k] * self.kernel.grad_factor(r2.sqrt());
                        m1 += w * r2;
                        if c.no_slip {
                            let jump = self.no_slip_jump(i, k);
                            add_outer(&mut g, [-jump[0], -jump[1]], [dx, dy], w);
                        }
                    },
                );
                if let Some(b) = moment_factor(m1) {
                    *o = [b * g[0], b * g[1], b * g[2], b * g[3]];
                }
            });
    }

    /// Pass B: dρ/dt of the fluid particles (the relative velocity includes the shift
    /// velocities of the previous step, zero unless `ShiftingParams::volume_consistent`), the
    /// wall-normal sums n_i = −Σ_k V_k ∇_iW_ik (zero
    /// away from walls; used to keep the shift tangential to walls), their shifting sums S_i (zero for buffers) and the
    /// kernel-moment normalisations over fluid and wall neighbours, a scalar form of the kernel
    /// renormalisation of Randles & Libersky, CMAME 139 (1996) 375:
    ///
    /// * gradient: b_i = 2 / (−Σ_j V_j g_ij r_ij²), the inverse of tr(Σ_j V_j r_ji ⊗ ∇_iW_ij)/2,
    ///   which is 0.974 instead of 1 on a square lattice at h = 1.3 Δx (so both the pressure
    ///   gradient and the pressure force on a wall would be 2.6 % low);
    /// * Laplacian: c_i = 2 / (−Σ_j V_j g_ij r_ij⁴/(r_ij² + η h²)), the same moment with Morris'
    ///   weight (0.963 on the lattice).
    ///
    /// Pairs use ½(b_i + b_j) and ½(c_i + c_j) (wall pairs b_i, c_i), so momentum conservation
    /// and the reciprocity of wall forces are kept. Factors are 1 when switched off.
    pub fn continuity(&self, grad_rho: Option<&[[f64; 2]]>, out: ContinuityOutputs<'_>) {
        match self.c.shifting {
            Some((_, 4, _)) => self.continuity_with(particle_shifting::Fourth, grad_rho, out),
            s => self.continuity_with(
                particle_shifting::IntegerPower(s.map_or(0, |s| s.1)),
                grad_rho,
                out,
            ),
        }
    }

    /// [`Self::continuity`] with the anti-clumping power fixed by type.
    fn continuity_with<P: AntiClumpingPower>(
        &self,
        power: P,
        grad_rho: Option<&[[f64; 2]]>,
        out: ContinuityOutputs<'_>,
    ) {
        let ContinuityOutputs {
            drho,
            shift_sum,
            norms,
            wall_normal,
        } = out;
        let support2 = self.kernel.support_radius().powi(2);
        let c = self.c;
        drho.par_iter_mut()
            .zip(shift_sum.par_iter_mut())
            .zip(norms.par_iter_mut())
            .zip(wall_normal.par_iter_mut())
            .with_min_len(MIN_LEN)
            .with_max_len(MAX_LEN)
            .enumerate()
            .for_each(|(i, (((d_out, s_out), n_out), wn_out))| {
                *wn_out = [0.0; 2];
                if self.kind[i] != ParticleKind::Fluid {
                    *d_out = 0.0;
                    *s_out = [0.0; 2];
                    *n_out = [1.0; 2];
                    return;
                }
                let mut wn = [0.0; 2];
                let mut m1 = 0.0;
                let mut m2 = 0.0;
                let xi = self.pos[i];
                let vi = {
                    let (v, u) = (self.vel[i], self.shift_vel[i]);
                    [v[0] + u[0], v[1] + u[1]]
                };
                let rhoi = self.rho[i];
                let gi = grad_rho.map(|g| g[i]);
                let (ix, iy) = self.cell_xy(i);
                let mut d = 0.0;
                let mut sh = [0.0; 2];
                let (vel, rho, vol, sv) = (self.vel, self.rho, self.vol, self.shift_vel);
                self.cells.ranges(ix, iy).for_each_in_support(
                    self.pos,
                    xi,
                    support2,
                    |j, dx, dy, r2| {
                        let rr = r2.sqrt();
                        let (wk, g) = self.kernel.w_and_grad_factor(rr);
                        let w = vol[j] * g;
                        m1 += w * r2;
                        m2 += w * r2 * r2 / (r2 + c.eta_h2);
                        let vj = [vel[j][0] + sv[j][0], vel[j][1] + sv[j][1]];
                        let uij_r = (vi[0] - vj[0]) * dx + (vi[1] - vj[1]) * dy;
                        let mut t = rhoi * uij_r * w;
                        if c.delta_h_c0 > 0.0 {
                            t += vol[j] * dd::molteni_colagrossi(c.delta_h_c0, g, rhoi, rho[j]);
                            if let (Some(gi), Some(gr)) = (gi, grad_rho) {
                                let gj = gr[j];
                                t += vol[j]
                                    * dd::antuono_correction(
                                        c.delta_h_c0,
                                        g,
                                        [gi[0] + gj[0], gi[1] + gj[1]],
                                        [dx, dy],
                                    );
                            }
                        }
                        d += t;
                        if let Some((rr_w, _, inv_wdx)) = c.shifting {
                            let ww = particle_shifting::weight_with(power, wk, inv_wdx, rr_w) * w;
                            sh[0] += ww * dx;
                            sh[1] += ww * dy;
                        }
                    },
                );
                self.wall_cells.ranges(ix, iy).for_each_in_support(
                    self.wall_pos,
                    xi,
                    support2,
                    |k, dx, dy, r2| {
                        let rr = r2.sqrt();
                        let (wk, g) = self.kernel.w_and_grad_factor(rr);
                        let w = self.wall_vol[k] * g;
                        let vk = self.wall_vel[k];
                        m1 += w * r2;
                        m2 += w * r2 * r2 / (r2 + c.eta_h2);
                        wn[0] -= w * dx;
                        wn[1] -= w * dy;
                        // mirrored dummy velocity 2 v_k − v_i (SPHinXsys' wall continuity)
                        d += c.wall_continuity_factor
                            * rhoi
                            * ((vi[0] - vk[0]) * dx + (vi[1] - vk[1]) * dy)
                            * w;
                        if let Some((rr_w, _, inv_wdx)) = c.shifting {
                            let ww = particle_shifting::weight_with(power, wk, inv_wdx, rr_w) * w;
                            sh[0] += ww * dx;
                            sh[1] += ww * dy;
                        }
                    },
                );
                *d_out = d;
                *s_out = sh;
                *wn_out = wn;
                let norm = |on: bool, m: f64| {
                    if on {
                        moment_factor(m).unwrap_or(1.0)
                    } else {
                        1.0
                    }
                };
                *n_out = [
                    norm(c.gradient_normalisation, m1),
                    norm(c.laplacian_normalisation, m2),
                ];
            });
    }
}

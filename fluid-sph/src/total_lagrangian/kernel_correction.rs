//! Kernel-gradient correction (Bonet & Lok 1999) on fixed reference neighbourhoods, and the
//! deformation gradient it makes exact for affine motions.
//!
//! J. Bonet, T.-S. L. Lok, *Variational and momentum preservation aspects of Smooth Particle
//! Hydrodynamic formulations*, CMAME 180 (1999) 97–115: the corrected gradient
//! `∇̃_a W_ab = L_a ∇_a W_ab` with
//!
//! ```text
//! M_a = −Σ_b V_b X_ab ⊗ ∇_a W_ab,   L_a = M_a⁻¹,   X_ab = X_a − X_b,
//! ∇_a W_ab = W′(|X_ab|) X_ab / |X_ab|
//! ```
//!
//! so that `Σ_b V_b (φ_b − φ_a) ∇̃_a W_ab = ∇φ` exactly for every linear φ, at every particle
//! with a spanning neighbourhood, surfaces and corners included. M_a is symmetric, so the
//! L vs Lᵀ conventions of SPHinXsys, DualSPHysics and TrixiParticles coincide (notes/sph.md §D).
//! The deformation gradient (Vignjevic, Reveles & Campbell, CMES 14 (2006) 181):
//!
//! ```text
//! F_a = Σ_b V_b (x_b − x_a) ⊗ L_a ∇_a W_ab
//! ```
//!
//! Everything that depends only on the reference configuration (neighbours, W_ab, the corrected
//! gradients of both ends of a pair) is computed once here.

use std::ops::Range;

use super::error::TlsphError;
use super::params::GradientCorrection;
use super::quadratic_gradient_correction;
use super::tensor2::{self, Mat2};
use crate::kernel::Kernel;

/// Smallest accepted det M_a (M_a ≈ I on a full neighbourhood, ≈ ½ diag on a surface).
const MIN_DET: f64 = 1e-6;

/// Reference neighbourhoods (compressed rows) with W, X_ab and both corrected gradients per
/// pair.
#[derive(Debug, Clone)]
pub struct CorrectedNeighbourhoods {
    offsets: Vec<usize>,
    neighbour: Vec<u32>,
    /// `X_ab = X_a − X_b` [m].
    x0_ab: Vec<[f64; 2]>,
    /// `W_ab` [1/m²].
    w: Vec<f64>,
    /// `g_ab = V_b G_ab` [1/m] (Bonet–Lok: `V_b L_a ∇_a W_ab`): the weight of `x_b − x_a` in
    /// `F_a`.
    grad_ab: Vec<[f64; 2]>,
    /// `g_ba = V_a G_ba` [1/m]: the weight of `x_a − x_b` in `F_b` (the pair seen from `b`).
    grad_ba: Vec<[f64; 2]>,
    /// `Σ_b g_ab` [1/m] (zero in the interior of a uniform lattice).
    grad_sum: Vec<[f64; 2]>,
}

impl CorrectedNeighbourhoods {
    /// Finds all pairs with `|X_a − X_b| < support` (a sweep over the particles sorted by x)
    /// and computes the corrected gradients of `correction`. Fails on a particle whose
    /// neighbourhood does not span the plane (or, for the quadratic correction, does not
    /// determine a quadratic).
    pub fn new<K: Kernel>(
        kernel: &K,
        x0: &[[f64; 2]],
        volume: &[f64],
        correction: GradientCorrection,
    ) -> Result<Self, TlsphError> {
        let n = x0.len();
        let support = kernel.support_radius();
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&i, &j| x0[i][0].total_cmp(&x0[j][0]));
        let mut rank = vec![0usize; n];
        for (r, &i) in order.iter().enumerate() {
            rank[i] = r;
        }
        let mut offsets = Vec::with_capacity(n + 1);
        offsets.push(0);
        let (mut neighbour, mut x0_ab, mut w) = (Vec::new(), Vec::new(), Vec::new());
        let mut found: Vec<u32> = Vec::new();
        for a in 0..n {
            found.clear();
            let xa = x0[a];
            let mut visit = |b: usize| {
                let d = [xa[0] - x0[b][0], xa[1] - x0[b][1]];
                if b != a && d[0] * d[0] + d[1] * d[1] < support * support {
                    found.push(b as u32);
                }
            };
            for &b in order[rank[a] + 1..]
                .iter()
                .take_while(|&&b| x0[b][0] - xa[0] < support)
            {
                visit(b);
            }
            for &b in order[..rank[a]]
                .iter()
                .rev()
                .take_while(|&&b| xa[0] - x0[b][0] < support)
            {
                visit(b);
            }
            found.sort_unstable();
            for &b in &found {
                let d = [xa[0] - x0[b as usize][0], xa[1] - x0[b as usize][1]];
                neighbour.push(b);
                x0_ab.push(d);
                w.push(kernel.w((d[0] * d[0] + d[1] * d[1]).sqrt()));
            }
            offsets.push(neighbour.len());
        }
        let mut grad_ab = vec![[0.0; 2]; neighbour.len()];
        match correction {
            GradientCorrection::BonetLok => bonet_lok_weights(
                kernel,
                x0,
                volume,
                &offsets,
                &neighbour,
                &x0_ab,
                &mut grad_ab,
            )?,
            GradientCorrection::QuadraticLeastSquares => {
                let h = kernel.smoothing_length();
                for a in 0..n {
                    let r = offsets[a]..offsets[a + 1];
                    let wv: Vec<f64> = r
                        .clone()
                        .map(|k| volume[neighbour[k] as usize] * w[k])
                        .collect();
                    quadratic_gradient_correction::gradient_weights(
                        a,
                        x0,
                        &neighbour[r.clone()],
                        &wv,
                        h,
                        &mut grad_ab[r],
                    )?;
                }
            }
        }
        // grad_ba[k] = V_a G_ba, the entry for a in b's row.
        let mut grad_ba = vec![[0.0; 2]; neighbour.len()];
        let mut grad_sum = vec![[0.0; 2]; n];
        for a in 0..n {
            for k in offsets[a]..offsets[a + 1] {
                let b = neighbour[k] as usize;
                let row = &neighbour[offsets[b]..offsets[b + 1]];
                let slot = offsets[b]
                    + row
                        .binary_search(&(a as u32))
                        .expect("reference neighbourhoods are symmetric");
                grad_ba[k] = grad_ab[slot];
                grad_sum[a][0] += grad_ab[k][0];
                grad_sum[a][1] += grad_ab[k][1];
            }
        }
        Ok(Self {
            offsets,
            neighbour,
            x0_ab,
            w,
            grad_ab,
            grad_ba,
            grad_sum,
        })
    }

    /// Number of particles.
    pub fn n_particles(&self) -> usize {
        self.offsets.len() - 1
    }

    /// Number of ordered pairs (each unordered pair counted twice).
    pub fn n_pairs(&self) -> usize {
        self.neighbour.len()
    }

    /// Pair slots of particle `a`.
    #[inline(always)]
    pub fn pairs(&self, a: usize) -> Range<usize> {
        self.offsets[a]..self.offsets[a + 1]
    }

    /// Neighbour `b` of pair slot `k`.
    #[inline(always)]
    pub fn neighbour(&self, k: usize) -> usize {
        self.neighbour[k] as usize
    }

    /// `X_ab` of pair slot `k` \[m\].
    #[inline(always)]
    pub fn x0_ab(&self, k: usize) -> [f64; 2] {
        self.x0_ab[k]
    }

    /// `W_ab` of pair slot `k` [1/m²].
    #[inline(always)]
    pub fn w(&self, k: usize) -> f64 {
        self.w[k]
    }

    /// `g_ab = V_b G_ab` of pair slot `k` [1/m]: the weight of `x_b − x_a` in `F_a`.
    #[inline(always)]
    pub fn grad_ab(&self, k: usize) -> [f64; 2] {
        self.grad_ab[k]
    }

    /// `g_ba = V_a G_ba` of pair slot `k` [1/m]: the weight of `x_a − x_b` in `F_b`.
    #[inline(always)]
    pub fn grad_ba(&self, k: usize) -> [f64; 2] {
        self.grad_ba[k]
    }

    /// `Σ_b g_ab` of particle `a` [1/m].
    #[inline(always)]
    pub fn grad_sum(&self, a: usize) -> [f64; 2] {
        self.grad_sum[a]
    }

    /// `F_a = Σ_b V_b (x_b − x_a) ⊗ G_ab = I + Σ_b V_b (u_b − u_a) ⊗ G_ab` for the
    /// displacements `u` (the second form, exact because `Σ_b V_b (X_b − X_a) ⊗ G_ab = I`,
    /// keeps the differences free of the round-off of absolute positions).
    #[inline]
    pub fn deformation_gradient(&self, a: usize, u: &[[f64; 2]]) -> Mat2 {
        let ua = u[a];
        let mut f = [[1.0, 0.0], [0.0, 1.0]];
        for k in self.pairs(a) {
            let ub = u[self.neighbour[k] as usize];
            let d = [ub[0] - ua[0], ub[1] - ua[1]];
            let g = self.grad_ab[k];
            f[0][0] += d[0] * g[0];
            f[0][1] += d[0] * g[1];
            f[1][0] += d[1] * g[0];
            f[1][1] += d[1] * g[1];
        }
        f
    }

    /// The corrected gradient `Σ_b V_b (φ_b − φ_a) L_a ∇_a W_ab` of a scalar field.
    pub fn scalar_gradient(&self, a: usize, phi: &[f64]) -> [f64; 2] {
        let mut g = [0.0; 2];
        for k in self.pairs(a) {
            let d = phi[self.neighbour[k] as usize] - phi[a];
            g[0] += d * self.grad_ab[k][0];
            g[1] += d * self.grad_ab[k][1];
        }
        g
    }
}

/// Bonet–Lok weights `V_b L_a ∇_a W_ab` with `L_a = (−Σ_b V_b X_ab ⊗ ∇_a W_ab)⁻¹`.
fn bonet_lok_weights<K: Kernel>(
    kernel: &K,
    x0: &[[f64; 2]],
    volume: &[f64],
    offsets: &[usize],
    neighbour: &[u32],
    x0_ab: &[[f64; 2]],
    out: &mut [[f64; 2]],
) -> Result<(), TlsphError> {
    for a in 0..offsets.len() - 1 {
        let r = offsets[a]..offsets[a + 1];
        // ∇_a W_ab = (W′/r) X_ab
        let raw: Vec<[f64; 2]> = x0_ab[r.clone()]
            .iter()
            .map(|d| {
                let g = kernel.grad_factor((d[0] * d[0] + d[1] * d[1]).sqrt());
                [g * d[0], g * d[1]]
            })
            .collect();
        let mut m = [[0.0; 2]; 2];
        for (k, g) in r.clone().zip(&raw) {
            let vb = volume[neighbour[k] as usize];
            for i in 0..2 {
                for j in 0..2 {
                    m[i][j] -= vb * x0_ab[k][i] * g[j];
                }
            }
        }
        let l = tensor2::inverse(&m, MIN_DET).ok_or(TlsphError::DegenerateNeighbourhood {
            index: a,
            x: x0[a][0],
            y: x0[a][1],
            det: tensor2::det(&m),
        })?;
        for (k, g) in r.zip(&raw) {
            let vb = volume[neighbour[k] as usize];
            let c = tensor2::mul_vec(&l, *g);
            out[k] = [vb * c[0], vb * c[1]];
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wendland_c2::WendlandC2;

    /// A 7 × 4 patch with irregular volumes: corrected gradients reproduce linear fields and
    /// the neighbour sweep equals brute force.
    #[test]
    fn linear_fields_exact_and_pairs_complete() {
        let dx = 0.01;
        let mut x0 = Vec::new();
        let mut vol = Vec::new();
        for i in 0..7 {
            for j in 0..4 {
                x0.push([i as f64 * dx, j as f64 * dx]);
                vol.push(dx * dx * (1.0 + 0.1 * ((i * 3 + j) % 4) as f64));
            }
        }
        let k = WendlandC2::new(1.5 * dx);
        let nb = CorrectedNeighbourhoods::new(&k, &x0, &vol, GradientCorrection::BonetLok).unwrap();
        let brute: usize = (0..x0.len())
            .map(|a| {
                (0..x0.len())
                    .filter(|&b| {
                        b != a
                            && (x0[a][0] - x0[b][0]).hypot(x0[a][1] - x0[b][1]) < k.support_radius()
                    })
                    .count()
            })
            .sum();
        assert_eq!(nb.n_pairs(), brute);
        let phi: Vec<f64> = x0.iter().map(|p| 3.0 - 2.0 * p[0] + 5.0 * p[1]).collect();
        for a in 0..x0.len() {
            let g = nb.scalar_gradient(a, &phi);
            assert!(
                (g[0] + 2.0).abs() < 1e-11 && (g[1] - 5.0).abs() < 1e-11,
                "{a}: {g:?}"
            );
        }
    }

    #[test]
    fn collinear_particles_are_rejected() {
        let x0: Vec<[f64; 2]> = (0..5).map(|i| [i as f64 * 0.01, 0.0]).collect();
        let vol = vec![1e-4; 5];
        let err = CorrectedNeighbourhoods::new(
            &WendlandC2::new(0.015),
            &x0,
            &vol,
            GradientCorrection::BonetLok,
        )
        .unwrap_err();
        assert!(
            matches!(err, TlsphError::DegenerateNeighbourhood { .. }),
            "{err}"
        );
    }
}

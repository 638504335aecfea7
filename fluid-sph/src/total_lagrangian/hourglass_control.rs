//! Zero-energy-mode (hourglass) control by Ganzenmüller's penalty force.
//!
//! G. C. Ganzenmüller, *An hourglass control algorithm for Lagrangian Smooth Particle
//! Hydrodynamics*, CMAME 286 (2015) 87–106; as used by DualSPHysics
//! FlexStruc (O'Connor & Rogers, JFS 104 (2021) 103312, `hgfactor`) and TrixiParticles
//! (`PenaltyForceGanzenmueller`). The corrected deformation gradient is blind to particle
//! motions that leave every `F_a` unchanged (zero-energy modes); the penalty measures, per
//! pair, how far the actual separation departs from the one each end's `F` predicts:
//!
//! ```text
//! ε_ab^a = F_a X_ab − x_ab,   δ_ab^a = ε_ab^a · e_ab,   e_ab = x_ab/|x_ab|,
//! δ_ab^a + δ_ba^b = ((F_a + F_b) X_ab − 2 x_ab) · e_ab
//! f_a^HG = ½ α E Σ_b (V_a V_b W_ab / |X_ab|²) (δ_ab^a + δ_ba^b) e_ab
//! ```
//!
//! (`X_ab = X_a − X_b`, `x_ab = x_a − x_b`; a pair closer than predicted, δ > 0, is pushed
//! apart.) The pair force is antisymmetric (momentum is conserved) and vanishes whenever
//! `x_ab = ½(F_a + F_b) X_ab`, which holds exactly for every **quadratic** displacement field
//! when `F` is exact for it. With the default quadratic gradient correction
//! ([`super::quadratic_gradient_correction`]) the penalty therefore leaves rigid motions,
//! uniform strain and pure bending untouched (tested in `tests/tlsph_patch.rs`) and acts only
//! on the part of the motion that is not locally quadratic, the particle-scale zigzag; with
//! the Bonet–Lok correction it also acts (weakly) on bending. Its effect on the CSM numbers is
//! measured in `fluid-sph/docs/tlsph.md`.

use super::kernel_correction::CorrectedNeighbourhoods;
use super::tensor2::Mat2;

/// The penalty with its per-pair coefficients `½ α E V_a V_b W_ab / |X_ab|²` precomputed.
#[derive(Debug, Clone)]
pub struct GanzenmuellerHourglass {
    coefficient: Vec<f64>,
}

impl GanzenmuellerHourglass {
    /// Coefficients for penalty `alpha` and Young's modulus `youngs_modulus` \[Pa\].
    pub fn new(
        neighbourhoods: &CorrectedNeighbourhoods,
        volume: &[f64],
        alpha: f64,
        youngs_modulus: f64,
    ) -> Self {
        let mut coefficient = Vec::with_capacity(neighbourhoods.n_pairs());
        for a in 0..neighbourhoods.n_particles() {
            for k in neighbourhoods.pairs(a) {
                let b = neighbourhoods.neighbour(k);
                let d = neighbourhoods.x0_ab(k);
                let r2 = d[0] * d[0] + d[1] * d[1];
                coefficient.push(
                    0.5 * alpha * youngs_modulus * volume[a] * volume[b] * neighbourhoods.w(k) / r2,
                );
            }
        }
        Self { coefficient }
    }

    /// Whether the penalty is switched off (α = 0).
    pub fn is_off(&self) -> bool {
        self.coefficient.iter().all(|&c| c == 0.0)
    }

    /// The penalty force on `a` from pair slot `k` [N/m], from both ends' deformation
    /// gradients, the reference separation `X_ab` and `u_ab = u_a − u_b`
    /// (`x_ab = X_ab + u_ab`).
    #[inline(always)]
    pub fn pair_force(
        &self,
        k: usize,
        fa: &Mat2,
        fb: &Mat2,
        x0_ab: [f64; 2],
        u_ab: [f64; 2],
    ) -> [f64; 2] {
        let xab = [x0_ab[0] + u_ab[0], x0_ab[1] + u_ab[1]];
        let r2 = xab[0] * xab[0] + xab[1] * xab[1];
        if r2 == 0.0 {
            return [0.0; 2];
        }
        // (F_a + F_b) X_ab − 2 x_ab
        let d = x0_ab;
        let pred = [
            (fa[0][0] + fb[0][0]) * d[0] + (fa[0][1] + fb[0][1]) * d[1] - 2.0 * xab[0],
            (fa[1][0] + fb[1][0]) * d[0] + (fa[1][1] + fb[1][1]) * d[1] - 2.0 * xab[1],
        ];
        // c (pred · e) e with e = x_ab/|x_ab|: c (pred · x_ab) x_ab / |x_ab|²
        let s = self.coefficient[k] * (pred[0] * xab[0] + pred[1] * xab[1]) / r2;
        [s * xab[0], s * xab[1]]
    }
}

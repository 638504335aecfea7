//! St.Venant–Kirchhoff material in plane strain, behind the small [`Material`] trait.
//!
//! ```text
//! E = ½(FᵀF − I),  S = λ tr(E) I + 2μ E,  P = F S,  Ψ = ½λ (tr E)² + μ E:E
//! plane strain (F_zz = 1, E_zz = 0):  S_zz = λ tr E,  σ = J⁻¹ P Fᵀ,  σ_zz = J⁻¹ S_zz
//! ```
//!
//! (e.g. Holzapfel, *Nonlinear Solid Mechanics*, Wiley 2000, §6.5; Turek & Hron 2006 use the
//! same law.)

use super::tensor2::{self, Mat2};

/// A hyperelastic law in plane strain.
pub trait Material: Copy + Send + Sync {
    /// First Piola–Kirchhoff stress `P(F)` \[Pa\].
    fn pk1(&self, f: &Mat2) -> Mat2;
    /// Strain-energy density `Ψ(F)` per reference volume [J/m³].
    fn energy_density(&self, f: &Mat2) -> f64;
    /// Cauchy stress `(σ_xx, σ_yy, σ_xy, σ_zz)` \[Pa\].
    fn cauchy(&self, f: &Mat2) -> [f64; 4];
}

/// St.Venant–Kirchhoff with Lamé constants λ, μ \[Pa\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StVenantKirchhoff {
    /// Lamé λ \[Pa\].
    pub lambda: f64,
    /// Shear modulus μ \[Pa\].
    pub mu: f64,
}

impl StVenantKirchhoff {
    /// Green–Lagrange strain `E = ½(FᵀF − I)`.
    #[inline(always)]
    pub fn green_lagrange(f: &Mat2) -> Mat2 {
        let c = tensor2::tmul(f, f);
        [
            [0.5 * (c[0][0] - 1.0), 0.5 * c[0][1]],
            [0.5 * c[1][0], 0.5 * (c[1][1] - 1.0)],
        ]
    }

    /// Second Piola–Kirchhoff stress `S = λ tr(E) I + 2μ E` (in-plane part) and `S_zz`.
    #[inline(always)]
    pub fn pk2(&self, e: &Mat2) -> (Mat2, f64) {
        let tr = e[0][0] + e[1][1];
        let l = self.lambda * tr;
        let m2 = 2.0 * self.mu;
        (
            [
                [l + m2 * e[0][0], m2 * e[0][1]],
                [m2 * e[1][0], l + m2 * e[1][1]],
            ],
            l,
        )
    }
}

impl Material for StVenantKirchhoff {
    #[inline(always)]
    fn pk1(&self, f: &Mat2) -> Mat2 {
        let (s, _) = self.pk2(&Self::green_lagrange(f));
        tensor2::mul(f, &s)
    }

    fn energy_density(&self, f: &Mat2) -> f64 {
        let e = Self::green_lagrange(f);
        let tr = e[0][0] + e[1][1];
        let ee = e[0][0] * e[0][0] + e[0][1] * e[0][1] + e[1][0] * e[1][0] + e[1][1] * e[1][1];
        0.5 * self.lambda * tr * tr + self.mu * ee
    }

    fn cauchy(&self, f: &Mat2) -> [f64; 4] {
        let (s, szz) = self.pk2(&Self::green_lagrange(f));
        let j = tensor2::det(f);
        let fs = tensor2::mul(f, &s);
        // σ = J⁻¹ F S Fᵀ
        let sxx = (fs[0][0] * f[0][0] + fs[0][1] * f[0][1]) / j;
        let syy = (fs[1][0] * f[1][0] + fs[1][1] * f[1][1]) / j;
        let sxy = (fs[0][0] * f[1][0] + fs[0][1] * f[1][1]) / j;
        [sxx, syy, sxy, szz / j]
    }
}

/// von Mises stress of `(σ_xx, σ_yy, σ_xy, σ_zz)` \[Pa\]:
/// `√(½[(σxx−σyy)² + (σyy−σzz)² + (σzz−σxx)²] + 3σxy²)`.
pub fn von_mises(s: [f64; 4]) -> f64 {
    let [xx, yy, xy, zz] = s;
    (0.5 * ((xx - yy).powi(2) + (yy - zz).powi(2) + (zz - xx).powi(2)) + 3.0 * xy * xy).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    const SVK: StVenantKirchhoff = StVenantKirchhoff {
        lambda: 2.0e6,
        mu: 0.5e6,
    };

    /// P = ∂Ψ/∂F by central differences.
    #[test]
    fn pk1_is_the_derivative_of_the_energy() {
        let f = [[1.1, 0.2], [-0.15, 0.93]];
        let p = SVK.pk1(&f);
        let h = 1e-6;
        for i in 0..2 {
            for j in 0..2 {
                let (mut fp, mut fm) = (f, f);
                fp[i][j] += h;
                fm[i][j] -= h;
                let fd = (SVK.energy_density(&fp) - SVK.energy_density(&fm)) / (2.0 * h);
                assert!(
                    (fd - p[i][j]).abs() < 1e-6 * p[i][j].abs().max(1e5),
                    "{i}{j}"
                );
            }
        }
    }

    /// A rigid rotation carries no stress; uniaxial plane-strain stretch gives the Lamé values.
    #[test]
    fn rotation_is_stress_free_and_small_strain_is_linear_elastic() {
        let th: f64 = 0.7;
        let r = [[th.cos(), -th.sin()], [th.sin(), th.cos()]];
        assert!(tensor2::norm(&SVK.pk1(&r)) < 1e-9);
        assert!(von_mises(SVK.cauchy(&r)) < 1e-9);
        let eps = 1e-7;
        let s = SVK.cauchy(&[[1.0 + eps, 0.0], [0.0, 1.0]]);
        assert!((s[0] / eps - (SVK.lambda + 2.0 * SVK.mu)).abs() < 1.0);
        assert!((s[1] / eps - SVK.lambda).abs() < 1.0);
        assert!((s[3] / eps - SVK.lambda).abs() < 1.0);
    }
}

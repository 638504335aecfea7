//! Hyperelastic constitutive laws in the total-Lagrangian form, plane strain.
//!
//! A law provides the stored energy `ψ(F)`, the first Piola–Kirchhoff stress `P = ∂ψ/∂F` and
//! the *stress contraction* `𝒞_P(F, a, b)_{ik} = Σ_{JL} a_J (∂P_{iJ}/∂F_{kL}) b_L`, which is
//! exactly the 2×2 tangent block between two nodes with reference gradients `a = ∇_X N_a` and
//! `b = ∇_X N_b` (Bonet & Wood, *Nonlinear Continuum Mechanics for Finite Element Analysis*,
//! 2nd ed., §9.4; the same contraction is used by fenris, Longva et al.).

use nalgebra::{Matrix2, Vector2};

use crate::error::FemError;

/// Values of a law at one deformation gradient, computed once per quadrature point and reused
/// for the force and all 45 node-pair tangent blocks.
pub trait HyperelasticMaterial: Send + Sync {
    /// Per-point cache (typically `F`, `S`, `P`, `F Fᵀ`).
    type PointState: Copy;

    /// Evaluates the law at the in-plane deformation gradient `F` (`F₃₃ = 1`).
    #[allow(non_snake_case)]
    fn point_state(&self, F: &Matrix2<f64>) -> Self::PointState;

    /// Stored energy per reference volume `ψ` \[J/m³\].
    fn strain_energy_density(&self, state: &Self::PointState) -> f64;

    /// First Piola–Kirchhoff stress `P` (in-plane 2×2 block) \[Pa\].
    fn first_piola_kirchhoff(&self, state: &Self::PointState) -> Matrix2<f64>;

    /// Stress contraction `𝒞_P(F, a, b)` (see the module docs) \[Pa · (1/m)²\].
    fn stress_contraction(
        &self,
        state: &Self::PointState,
        a: &Vector2<f64>,
        b: &Vector2<f64>,
    ) -> Matrix2<f64>;

    /// Out-of-plane second Piola–Kirchhoff stress `S₃₃` for post-processing \[Pa\].
    fn out_of_plane_second_piola(&self, state: &Self::PointState) -> f64;

    /// Adds `dv · 𝒞_P(F, G_a, G_b)` for all node pairs `b ≥ a` to the upper blocks of the
    /// row-major `2N × 2N` matrix `k`; the lower blocks of `b > a` are left for the caller to
    /// mirror. Laws override this when they can share work between pairs.
    ///
    /// # Panics
    /// If `k.len() != 4 N²`.
    fn add_tangent_blocks<const N: usize>(
        &self,
        state: &Self::PointState,
        grads: &[Vector2<f64>; N],
        dv: f64,
        k: &mut [f64],
    ) {
        assert_eq!(k.len(), 4 * N * N);
        let n = 2 * N;
        for (a, ga) in grads.iter().enumerate() {
            for (b, gb) in grads.iter().enumerate().skip(a) {
                let kab = self.stress_contraction(state, ga, gb) * dv;
                for i in 0..2 {
                    for c in 0..2 {
                        k[(2 * a + i) * n + 2 * b + c] += kab[(i, c)];
                    }
                }
            }
        }
    }
}

/// St.Venant–Kirchhoff: `ψ = μ E:E + ½ λ (tr E)²`, `S = λ tr(E) I + 2μ E`, `P = F S`, with the
/// Green–Lagrange strain `E = ½ (FᵀF − I)`. In plane strain `E₃₃ = 0`, so the 2×2 formulas are
/// complete and `S₃₃ = λ tr E`.
///
/// λ is the three-dimensional Lamé constant `λ = 2μν / (1 − 2ν)` (plane strain, not the
/// plane-stress λ*).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StVenantKirchhoff {
    /// First Lamé parameter λ \[Pa\].
    pub lambda: f64,
    /// Shear modulus μ \[Pa\].
    pub mu: f64,
}

impl StVenantKirchhoff {
    /// From the shear modulus μ \[Pa\] and Poisson's ratio ν: `λ = 2μν / (1 − 2ν)`.
    pub fn from_shear_poisson(mu: f64, nu: f64) -> Self {
        Self {
            lambda: 2.0 * mu * nu / (1.0 - 2.0 * nu),
            mu,
        }
    }

    /// From Young's modulus E \[Pa\] and Poisson's ratio ν: `μ = E / (2 (1 + ν))`.
    pub fn from_young_poisson(youngs_modulus: f64, nu: f64) -> Self {
        Self::from_shear_poisson(youngs_modulus / (2.0 * (1.0 + nu)), nu)
    }

    /// Young's modulus `E = μ (3λ + 2μ) / (λ + μ)` \[Pa\].
    pub fn youngs_modulus(&self) -> f64 {
        self.mu * (3.0 * self.lambda + 2.0 * self.mu) / (self.lambda + self.mu)
    }

    /// Poisson's ratio `ν = λ / (2 (λ + μ))`.
    pub fn poisson_ratio(&self) -> f64 {
        self.lambda / (2.0 * (self.lambda + self.mu))
    }

    pub(crate) fn validate(&self) -> Result<(), FemError> {
        crate::params::positive("material.mu", self.mu)?;
        if !self.lambda.is_finite() || self.lambda < 0.0 {
            return Err(FemError::invalid(
                "material.lambda",
                self.lambda,
                "must be finite and non-negative (Poisson's ratio in [0, 0.5))",
            ));
        }
        Ok(())
    }
}

/// Cached St.Venant–Kirchhoff values at one point.
#[allow(non_snake_case)]
#[derive(Debug, Clone, Copy)]
pub struct SvkPointState {
    /// Deformation gradient `F`.
    pub F: Matrix2<f64>,
    /// Green–Lagrange strain `E`.
    pub E: Matrix2<f64>,
    /// Second Piola–Kirchhoff stress `S`.
    pub S: Matrix2<f64>,
    /// `F Fᵀ` (left Cauchy–Green tensor).
    pub FFt: Matrix2<f64>,
}

impl HyperelasticMaterial for StVenantKirchhoff {
    type PointState = SvkPointState;

    #[allow(non_snake_case)]
    fn point_state(&self, F: &Matrix2<f64>) -> SvkPointState {
        let E = 0.5 * (F.transpose() * F - Matrix2::identity());
        let S = Matrix2::identity() * (self.lambda * E.trace()) + E * (2.0 * self.mu);
        SvkPointState {
            F: *F,
            E,
            S,
            FFt: F * F.transpose(),
        }
    }

    fn strain_energy_density(&self, s: &SvkPointState) -> f64 {
        let tr = s.E.trace();
        self.mu * s.E.component_mul(&s.E).sum() + 0.5 * self.lambda * tr * tr
    }

    fn first_piola_kirchhoff(&self, s: &SvkPointState) -> Matrix2<f64> {
        s.F * s.S
    }

    /// `𝒞_P(F, a, b) = (a · S b) I + λ (F a)(F b)ᵀ + μ (F b)(F a)ᵀ + μ (a · b) F Fᵀ`.
    /// The first term is the geometric (initial-stress) stiffness.
    fn stress_contraction(
        &self,
        s: &SvkPointState,
        a: &Vector2<f64>,
        b: &Vector2<f64>,
    ) -> Matrix2<f64> {
        let fa = s.F * a;
        let fb = s.F * b;
        Matrix2::identity() * a.dot(&(s.S * b))
            + fa * fb.transpose() * self.lambda
            + fb * fa.transpose() * self.mu
            + s.FFt * (self.mu * a.dot(b))
    }

    fn out_of_plane_second_piola(&self, s: &SvkPointState) -> f64 {
        self.lambda * s.E.trace()
    }

    /// The contraction with `F G_a`, `S G_a` precomputed once per node instead of per pair.
    fn add_tangent_blocks<const N: usize>(
        &self,
        s: &SvkPointState,
        grads: &[Vector2<f64>; N],
        dv: f64,
        k: &mut [f64],
    ) {
        assert_eq!(k.len(), 4 * N * N);
        let n = 2 * N;
        let (lambda, mu) = (self.lambda * dv, self.mu * dv);
        let ffw = s.FFt * mu;
        let fg: [Vector2<f64>; N] = std::array::from_fn(|a| s.F * grads[a]);
        for (a, ga) in grads.iter().enumerate() {
            let fa = fg[a];
            let sa = s.S * ga * dv;
            let (la, ma) = (fa * lambda, fa * mu);
            for (b, gb) in grads.iter().enumerate().skip(a) {
                let fb = fg[b];
                let geometric = sa.dot(gb);
                let ab = ga.dot(gb);
                let row0 = (2 * a) * n + 2 * b;
                let row1 = row0 + n;
                k[row0] += geometric + la[0] * fb[0] + fb[0] * ma[0] + ab * ffw[(0, 0)];
                k[row0 + 1] += la[0] * fb[1] + fb[0] * ma[1] + ab * ffw[(0, 1)];
                k[row1] += la[1] * fb[0] + fb[1] * ma[0] + ab * ffw[(1, 0)];
                k[row1 + 1] += geometric + la[1] * fb[1] + fb[1] * ma[1] + ab * ffw[(1, 1)];
            }
        }
    }
}

/// Cauchy stress of the plane-strain state: in-plane `σ = J⁻¹ P Fᵀ` and `σ₃₃ = J⁻¹ S₃₃`
/// (because `F₃₃ = 1`). Returns `(σ, σ₃₃)` \[Pa\].
#[allow(non_snake_case)]
pub fn cauchy_stress<M: HyperelasticMaterial>(
    material: &M,
    F: &Matrix2<f64>,
) -> (Matrix2<f64>, f64) {
    let state = material.point_state(F);
    let J = F.determinant();
    let P = material.first_piola_kirchhoff(&state);
    (
        P * F.transpose() / J,
        material.out_of_plane_second_piola(&state) / J,
    )
}

/// Von Mises equivalent stress of a plane-strain Cauchy state
/// `√(½[(σ₁₁−σ₂₂)² + (σ₂₂−σ₃₃)² + (σ₃₃−σ₁₁)²] + 3σ₁₂²)` \[Pa\].
pub fn von_mises(sigma: &Matrix2<f64>, sigma33: f64) -> f64 {
    let (s11, s22, s12) = (sigma[(0, 0)], sigma[(1, 1)], sigma[(0, 1)]);
    (0.5 * ((s11 - s22).powi(2) + (s22 - sigma33).powi(2) + (sigma33 - s11).powi(2))
        + 3.0 * s12 * s12)
        .sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[allow(non_snake_case)]
    fn sample_F() -> Matrix2<f64> {
        Matrix2::new(1.07, -0.21, 0.13, 0.94)
    }

    #[test]
    fn lame_conversions_round_trip() {
        let m = StVenantKirchhoff::from_young_poisson(1.4e6, 0.4);
        assert!((m.mu - 0.5e6).abs() < 1e-6);
        assert!((m.lambda - 2.0e6).abs() < 1e-6);
        assert!((m.youngs_modulus() - 1.4e6).abs() < 1e-6);
        assert!((m.poisson_ratio() - 0.4).abs() < 1e-14);
    }

    /// `P = ∂ψ/∂F` by central differences of ψ.
    #[test]
    #[allow(non_snake_case)]
    fn stress_is_the_energy_derivative() {
        let m = StVenantKirchhoff::from_shear_poisson(0.5e6, 0.4);
        let F = sample_F();
        let P = m.first_piola_kirchhoff(&m.point_state(&F));
        let h = 1e-6;
        for i in 0..2 {
            for j in 0..2 {
                let mut Fp = F;
                let mut Fm = F;
                Fp[(i, j)] += h;
                Fm[(i, j)] -= h;
                let dpsi = (m.strain_energy_density(&m.point_state(&Fp))
                    - m.strain_energy_density(&m.point_state(&Fm)))
                    / (2.0 * h);
                assert!(
                    (dpsi - P[(i, j)]).abs() <= 1e-7 * P.norm(),
                    "P[{i}{j}] = {} vs FD {dpsi}",
                    P[(i, j)]
                );
            }
        }
    }

    /// `𝒞_P(F, a, b)_{ik} = d/dε [P(F + ε e_k ⊗ b) a]_i` by central differences.
    #[test]
    #[allow(non_snake_case)]
    fn contraction_is_the_stress_derivative() {
        let m = StVenantKirchhoff::from_shear_poisson(0.5e6, 0.4);
        let F = sample_F();
        let a = Vector2::new(0.3, -1.2);
        let b = Vector2::new(-0.7, 0.4);
        let C = m.stress_contraction(&m.point_state(&F), &a, &b);
        let h = 1e-6;
        for k in 0..2 {
            let mut dF = Matrix2::zeros();
            dF.set_row(k, &b.transpose());
            let Pp = m.first_piola_kirchhoff(&m.point_state(&(F + dF * h)));
            let Pm = m.first_piola_kirchhoff(&m.point_state(&(F - dF * h)));
            let fd = (Pp - Pm) * a / (2.0 * h);
            for i in 0..2 {
                assert!(
                    (fd[i] - C[(i, k)]).abs() <= 1e-7 * C.norm(),
                    "C[{i}{k}] = {} vs FD {}",
                    C[(i, k)],
                    fd[i]
                );
            }
        }
        // The batched SVK path equals the generic per-pair contraction.
        let grads = [a, b, Vector2::new(2.0, 0.5)];
        let state = m.point_state(&F);
        let (mut fast, mut slow) = (vec![0.0; 36], vec![0.0; 36]);
        m.add_tangent_blocks(&state, &grads, 0.7, &mut fast);
        for (i, ga) in grads.iter().enumerate() {
            for (j, gb) in grads.iter().enumerate().skip(i) {
                let c = m.stress_contraction(&state, ga, gb) * 0.7;
                for r in 0..2 {
                    for q in 0..2 {
                        slow[(2 * i + r) * 6 + 2 * j + q] += c[(r, q)];
                    }
                }
            }
        }
        for (x, y) in fast.iter().zip(&slow) {
            assert!((x - y).abs() <= 1e-12 * C.norm());
        }
        // Major symmetry: 𝒞_P(F, a, b) = 𝒞_P(F, b, a)ᵀ.
        let Cba = m.stress_contraction(&m.point_state(&F), &b, &a);
        assert!((C - Cba.transpose()).norm() <= 1e-12 * C.norm());
    }

    #[test]
    fn cauchy_stress_is_symmetric_and_vanishes_for_rotations() {
        let m = StVenantKirchhoff::from_shear_poisson(0.5e6, 0.4);
        let (sigma, _) = cauchy_stress(&m, &sample_F());
        assert!((sigma[(0, 1)] - sigma[(1, 0)]).abs() <= 1e-10 * sigma.norm());
        let (c, s) = (0.3f64.cos(), 0.3f64.sin());
        let rotation = Matrix2::new(c, -s, s, c);
        let (sigma, s33) = cauchy_stress(&m, &rotation);
        assert!(sigma.norm() < 1e-9 && s33.abs() < 1e-9);
        assert!(von_mises(&sigma, s33) < 1e-9);
    }

    #[test]
    fn von_mises_of_uniaxial_stress_is_its_magnitude() {
        let sigma = Matrix2::new(-3.0, 0.0, 0.0, 0.0);
        assert!((von_mises(&sigma, 0.0) - 3.0).abs() < 1e-14);
        let shear = Matrix2::new(0.0, 2.0, 2.0, 0.0);
        assert!((von_mises(&shear, 0.0) - 2.0 * 3f64.sqrt()).abs() < 1e-14);
    }
}

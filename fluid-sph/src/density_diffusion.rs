//! Density diffusion of δ-SPH.
//!
//! Molteni & Colagrossi, CPC 180 (2009) 861:
//!   D_i = δ h c0 Σ_j ψ_ji·∇_iW_ij V_j,  ψ_ji = 2(ρ_j − ρ_i) r_ji/|r_ji|².
//! With ∇_iW_ij = g r_ij this is D_i = −2 δ h c0 Σ_j g (ρ_j − ρ_i) V_j.
//!
//! Antuono, Colagrossi, Marrone, Molteni, CPC 181 (2010) 532 (δ-SPH) subtract the renormalised
//! gradients: ψ_ji = 2(ρ_j − ρ_i) r_ji/|r_ji|² − (⟨∇ρ⟩_i^L + ⟨∇ρ⟩_j^L), where
//! ⟨∇ρ⟩_i^L = L_i Σ_j (ρ_j − ρ_i) ∇_iW_ij V_j and L_i = [Σ_j r_ji ⊗ ∇_iW_ij V_j]^{-1}; the extra
//! pair term is −g (⟨∇ρ⟩_i^L + ⟨∇ρ⟩_j^L)·r_ij.

/// Molteni–Colagrossi pair term without V_j: −2 δhc0 g (ρ_j − ρ_i).
#[inline(always)]
pub fn molteni_colagrossi(delta_h_c0: f64, g: f64, rho_i: f64, rho_j: f64) -> f64 {
    -2.0 * delta_h_c0 * g * (rho_j - rho_i)
}

/// Antuono correction pair term without V_j: −δhc0 g (∇ρ_i + ∇ρ_j)·r_ij.
#[inline(always)]
pub fn antuono_correction(delta_h_c0: f64, g: f64, grad_sum: [f64; 2], r_ij: [f64; 2]) -> f64 {
    -delta_h_c0 * g * (grad_sum[0] * r_ij[0] + grad_sum[1] * r_ij[1])
}

/// Solve the 2 × 2 renormalisation L ∇ρ = b, with L given as the moment matrix M = Σ r_ji ⊗ ∇W V
/// (so ∇ρ = M^{-1} b). Falls back to b itself (M ≈ I) when M is near singular.
#[inline]
pub fn renormalised_gradient(m: [[f64; 2]; 2], b: [f64; 2]) -> [f64; 2] {
    let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    if det.abs() < 1e-3 {
        return b;
    }
    [
        (m[1][1] * b[0] - m[0][1] * b[1]) / det,
        (-m[1][0] * b[0] + m[0][0] * b[1]) / det,
    ]
}

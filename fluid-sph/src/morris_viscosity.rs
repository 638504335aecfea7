//! Laminar viscosity of Morris, Fox & Zhu, "Modeling low Reynolds number incompressible flows
//! using SPH", JCP 136 (1997) 214, with constant μ = ρ0 ν:
//!
//! (du_i/dt)_visc = Σ_j V_j/ρ_i · 2μ (r_ij·∇_iW_ij)/(r_ij² + η h²) · (u_i − u_j).
//!
//! With ∇_iW_ij = g(r) r_ij (g = W'/r) the pair weight is g(r) · 2μ r²/(r² + η h²) =: g(r) · κ_ij.

/// κ_ij = 2μ r²/(r² + η h²) [Pa s]; multiply by g(r)(u_i − u_j) V_j/ρ_i.
#[inline(always)]
pub fn pair_factor(two_mu: f64, r2: f64, eta_h2: f64) -> f64 {
    two_mu * r2 / (r2 + eta_h2)
}

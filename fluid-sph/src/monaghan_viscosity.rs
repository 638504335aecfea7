//! Laminar viscosity in the central form of Monaghan, "Smoothed particle hydrodynamics",
//! Rep. Prog. Phys. 68 (2005) 1703, §7, and Cleary, "Modelling confined multi-material heat and
//! mass flows using SPH", Appl. Math. Model. 22 (1998) 981, with constant μ = ρ0 ν, in d = 2:
//!
//! (du_i/dt)_visc = Σ_j V_j/ρ_i · 2(d + 2) μ (u_ij·r_ij)/(r_ij² + η h²) · ∇_iW_ij,
//!
//! whose continuum limit is μ[∇²u + 2∇(∇·u)]/ρ (μ∇²u/ρ for a solenoidal field). The pair force
//! lies along r_ij, so the fluid's angular momentum is conserved and the stress it stands for is
//! symmetric. With ∇_iW_ij = g r_ij and Morris' pair weight κ_ij = 2μ r²/(r² + η h²)
//! ([`crate::morris_viscosity::pair_factor`]) it is the Morris term with the velocity jump
//! u_ij replaced by (d + 2)(u_ij·r̂_ij) r̂_ij ([`central_jump`]).

/// (d + 2)(Δu·r̂) r̂ with d = 2: the velocity jump that turns Morris' pair term κ g Δu into the
/// central form.
#[inline(always)]
pub fn central_jump(du: [f64; 2], r: [f64; 2], r2: f64) -> [f64; 2] {
    let s = 4.0 * (du[0] * r[0] + du[1] * r[1]) / r2;
    [s * r[0], s * r[1]]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The jump is along r and its projection on r is (d + 2) times the original one.
    #[test]
    fn central_jump_is_along_r_with_four_times_the_projection() {
        let (du, r) = ([0.3, -1.1], [0.002, 0.005]);
        let r2 = r[0] * r[0] + r[1] * r[1];
        let j = central_jump(du, r, r2);
        assert!((j[0] * r[1] - j[1] * r[0]).abs() < 1e-15);
        let proj = |v: [f64; 2]| v[0] * r[0] + v[1] * r[1];
        assert!((proj(j) - 4.0 * proj(du)).abs() < 1e-15);
    }
}

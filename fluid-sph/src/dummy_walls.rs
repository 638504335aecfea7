//! Dummy-particle walls with the wall state formed *per fluid–wall pair* from the fluid
//! particle's own state: the pairwise form of Adami, Hu & Adams, "A generalized wall boundary
//! condition for SPH", JCP 231 (2012) 7057, as SPHinXsys applies it (Zhang, Rezavand & Hu,
//! JCP 404 (2020) 109135).
//!
//! Wall pressure seen by fluid particle i at dummy particle k:
//!   p_ik = p_i + ρ_i (g − a_k)·(r_k − r_i)
//! (Adami's extrapolation with a single fluid particle), wall density from the inverse EOS.
//! No-slip in the viscous term: the dummy velocity mirrors the fluid particle's own velocity,
//! ṽ_k = 2 v_k − v_i (pair jump 2(v_i − v_k)).
//! Because nothing is averaged over all fluid neighbours of a dummy particle, the two sides of a
//! thin plate never mix.
//!
//! The pair force on fluid i from dummy k (pressure + viscous),
//!   f_ik = V_i V_k g(r) [ −F_ik r_ik + κ_ik Δv_ik ],
//! is evaluated by the same function on the fluid side and on the body side, so the body force
//! −Σ f_ik is the exact reciprocal.

/// p_ik = p_i − ρ_i (g − a_k)·r_ik with r_ik = r_i − r_k.
#[inline(always)]
pub fn wall_pressure(p_i: f64, rho_i: f64, g: [f64; 2], a_k: [f64; 2], r_ik: [f64; 2]) -> f64 {
    p_i - rho_i * ((g[0] - a_k[0]) * r_ik[0] + (g[1] - a_k[1]) * r_ik[1])
}

/// f_ik = vv g [ −F r_ik + κ Δv ] with vv = V_i V_k.
#[inline(always)]
pub fn pair_force(vv: f64, g: f64, f: f64, r_ik: [f64; 2], kappa: f64, dv: [f64; 2]) -> [f64; 2] {
    let s = vv * g;
    [
        s * (-f * r_ik[0] + kappa * dv[0]),
        s * (-f * r_ik[1] + kappa * dv[1]),
    ]
}

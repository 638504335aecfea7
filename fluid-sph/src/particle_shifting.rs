//! Particle shifting technique of δ+-SPH: Sun, Colagrossi, Marrone, Zhang, "The δplus-SPH model:
//! simple procedures for a further improvement of the SPH scheme", CMAME 315 (2017) 25.
//!
//! δr_i = −C Σ_j [1 + R (W_ij/W(Δx))ⁿ] ∇_iW_ij V_j,  C = CFL·Ma·(2h)²,
//! written here as C = coefficient · Δt U_ref (2h)²/(2Δx), the form TrixiParticles found to
//! scale correctly for any h/Δx (it equals Sun's CFL·Ma·(2h)² at h = 2Δx). The shift is clipped
//! to `max_shift_over_dx` Δx. It is applied after each step to fluid particles more than 2h
//! downstream of the inlet and up to the outlet interface; buffer particles are never shifted.
//!
//! Optionally (`tangential_at_walls`) the shift is made tangential beside walls: its component along the wall normal
//! n_i = −Σ_k V_k ∇_iW_ik (sum over dummy particles) is removed, as Sun et al. do at a free
//! surface. With continuity-evolved density a shift changes the particle spacing but not the
//! density, so a normal shift away from a wall opens a gap that no pressure closes (observed
//! here at the cylinder and plate as a steady loss of particles through the outlet).

/// Anti-clumping weight 1 + R (W/W(Δx))ⁿ.
#[inline(always)]
pub fn weight(w: f64, inv_w_dx: f64, r: f64, n: i32) -> f64 {
    let x = w * inv_w_dx;
    let p = if n == 4 {
        let x2 = x * x;
        x2 * x2
    } else {
        x.powi(n)
    };
    1.0 + r * p
}

/// Shift from the sum S_i = Σ_j [..] ∇_iW_ij V_j: δr = −C S, clipped to `max_shift`.
#[inline(always)]
pub fn shift(sum: [f64; 2], c: f64, max_shift: f64) -> [f64; 2] {
    let d = [-c * sum[0], -c * sum[1]];
    let n = (d[0] * d[0] + d[1] * d[1]).sqrt();
    if n > max_shift {
        let f = max_shift / n;
        [d[0] * f, d[1] * f]
    } else {
        d
    }
}

/// Remove the component of `d` along the wall normal `n` (no-op for n = 0).
#[inline(always)]
pub fn tangential(d: [f64; 2], n: [f64; 2]) -> [f64; 2] {
    let nn = n[0] * n[0] + n[1] * n[1];
    if nn <= 0.0 {
        return d;
    }
    let s = (d[0] * n[0] + d[1] * n[1]) / nn;
    [d[0] - s * n[0], d[1] - s * n[1]]
}

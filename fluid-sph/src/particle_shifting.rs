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

/// The power xⁿ of the anti-clumping weight, fixed for a whole pass. The default n = 4 has its
/// own type, so that the pair loop multiplies twice: with a run-time exponent the compiler
/// folded the n = 4 branch into a call of `__powidf2` per pair (3–4 % of the step), and the
/// call spilled every pair sum of the loop around it.
pub trait AntiClumpingPower: Copy + Send + Sync {
    /// xⁿ.
    fn pow(self, x: f64) -> f64;
}

/// n = 4: x⁴ = (x²)², the same value `powi(4)` gives.
#[derive(Clone, Copy, Debug, Default)]
pub struct Fourth;

impl AntiClumpingPower for Fourth {
    #[inline(always)]
    fn pow(self, x: f64) -> f64 {
        let x2 = x * x;
        x2 * x2
    }
}

/// Any integer n.
#[derive(Clone, Copy, Debug)]
pub struct IntegerPower(pub i32);

impl AntiClumpingPower for IntegerPower {
    #[inline(always)]
    fn pow(self, x: f64) -> f64 {
        x.powi(self.0)
    }
}

/// Anti-clumping weight 1 + R (W/W(Δx))ⁿ with the power chosen by type.
#[inline(always)]
pub fn weight_with<P: AntiClumpingPower>(power: P, w: f64, inv_w_dx: f64, r: f64) -> f64 {
    1.0 + r * power.pow(w * inv_w_dx)
}

/// Anti-clumping weight 1 + R (W/W(Δx))ⁿ.
#[inline(always)]
pub fn weight(w: f64, inv_w_dx: f64, r: f64, n: i32) -> f64 {
    if n == 4 {
        weight_with(Fourth, w, inv_w_dx, r)
    } else {
        weight_with(IntegerPower(n), w, inv_w_dx, r)
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The n = 4 form is bit-identical to `powi` with a run-time exponent (what the pair loop
    /// evaluated before, `__powidf2`: (x²)²) and to the general path. (With a constant
    /// exponent the compiler may expand `powi(4)` as ((x·x)·x)·x, which differs in the last bit.)
    #[test]
    fn fourth_power_matches_powi() {
        let four = std::hint::black_box(4);
        for k in 1..1000 {
            let w = k as f64 * 0.7391e-3;
            let x = w * 1.37;
            assert_eq!(Fourth.pow(x).to_bits(), x.powi(four).to_bits());
            assert_eq!(
                weight(w, 1.37, 0.2, 4).to_bits(),
                weight_with(IntegerPower(four), w, 1.37, 0.2).to_bits()
            );
        }
        assert_eq!(weight(2.0, 0.5, 0.2, 3), 1.2);
    }
}

//! Tensile-instability control (TIC) of Sun, Colagrossi, Marrone, Antuono, Zhang,
//! "Multi-resolution Delta-plus-SPH with tensile instability control", CPC 224 (2018) 63.
//!
//! The pressure term of the momentum equation, −(1/ρ_i) Σ_j F_ij ∇_iW_ij V_j, uses
//! F_ij = p_i + p_j when p_i ≥ 0 and F_ij = p_j − p_i when p_i < 0 (no free surface here).
//! The difference form is zero for a uniform negative pressure, so particles in the suction
//! region of a wake are not pulled together.
//!
//! In this code the TIC form acts on the fluid side only: the force transmitted to a wall
//! (drag and lift) is always the reciprocal of the conservative symmetric pair force
//! −V_i V_k (p_i + p_k) ∇_iW_ik. TIC therefore is the symmetric pair force plus a per-particle
//! correction 2 p_i Σ_j V_j ∇_iW_ij/ρ_i that vanishes for a complete, regular support.

/// Whether particle i takes the difference form: TIC on and p_i < p_s, the switch pressure
/// (0 in Sun et al. 2018; `FluidParams::tic_switch_pressure`).
#[inline(always)]
pub fn difference_form(p_i: f64, tic: bool, p_switch: f64) -> bool {
    tic && p_i < p_switch
}

/// F_ij: p_j − p_i with the difference form, p_i + p_j without.
#[inline(always)]
pub fn pressure_pair(p_i: f64, p_j: f64, difference: bool) -> f64 {
    if difference { p_j - p_i } else { p_i + p_j }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn forms() {
        let f =
            |p_i: f64, p_j: f64, tic: bool| pressure_pair(p_i, p_j, difference_form(p_i, tic, 0.0));
        assert_eq!(f(2.0, 3.0, true), 5.0);
        assert_eq!(f(-2.0, 3.0, true), 5.0);
        assert_eq!(f(-2.0, -2.0, true), 0.0);
        assert_eq!(f(-2.0, -2.0, false), -4.0);
        // a switch pressure above p_i: the difference form for a positive pressure too
        assert!(difference_form(2.0, true, 5.0));
        assert!(!difference_form(2.0, false, 5.0));
        assert_eq!(
            pressure_pair(2.0, 2.0, difference_form(2.0, true, 5.0)),
            0.0
        );
    }
}

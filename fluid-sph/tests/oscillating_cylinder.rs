//! Added mass and damping of a cylinder oscillating in an annulus of fluid at rest, against the
//! exact linear (unsteady Stokes) solution: a = 0.05 m, b = 0.15 m, ν = 1e-3 m²/s, f = 2 Hz give
//! k_a = 1.8956 and k_d = 0.8254 (`python3 docs/scripts/oscillating_cylinder.py 0.05 0.15 1e-3 2`).
//! At Δx = 0.005 (a/Δx = 10) and X0 = 0.01 m (KC = 0.63), fitted over periods 2–7.
//!
//! The runs keep the pressure-sign switch of the tensile-instability control away from the
//! walls: one without TIC, one with a background pressure that keeps every particle's
//! pressure positive, one with TIC only where no boundary particle is within a particle's
//! support (`tic_beside_walls = false`). With TIC everywhere and p_b = 0 (the channel default)
//! the pressure crosses zero beside the cylinder and the damping comes out at a twentieth of
//! the exact value (fluid-sph/docs/validation.md, "An oscillating cylinder").

use fluid_sph::oscillating_cylinder::OscillatingCylinder;
use fluid_sph::params::FluidParams;

const K_A: f64 = 1.8956;
const K_D: f64 = 0.8254;

fn coefficients(overrides: &[&str]) -> (f64, f64) {
    let case = OscillatingCylinder {
        amplitude: 0.01,
        ..OscillatingCylinder::default()
    };
    let params = FluidParams {
        dx: 0.005,
        nu: 1e-3,
        u_ref: 1.5,
        sound_speed: 15.0,
        threads: 1,
        ..FluidParams::default()
    }
    .with_overrides(overrides)
    .unwrap();
    let records = case.run(&params, 8, |_, _| {}).unwrap();
    let per_period = case.windows_per_period().unwrap();
    let fit = case.fit(&records[2 * per_period..], params.rho0);
    assert!(
        records
            .iter()
            .all(|r| r.force[0].is_finite() && r.force[1].is_finite())
    );
    (fit.total.added_mass, fit.total.damping)
}

fn assert_near_exact(k_a: f64, k_d: f64) {
    let (e_a, e_d) = (k_a / K_A - 1.0, k_d / K_D - 1.0);
    // measured: +0.8 % / +9.0 % without TIC, −2.7 % / +1.4 % with p_b = 5000 Pa,
    // −0.2 % / +12.9 % with TIC away from walls
    assert!(
        e_a.abs() < 0.04,
        "added mass k_a = {k_a:.4}, {:+.1} %",
        100.0 * e_a
    );
    assert!(
        e_d.abs() < 0.15,
        "damping k_d = {k_d:.4}, {:+.1} %",
        100.0 * e_d
    );
}

#[test]
fn without_tic_the_added_mass_and_damping_are_the_exact_ones() {
    let (k_a, k_d) = coefficients(&["tensile_instability_control:=false"]);
    assert_near_exact(k_a, k_d);
}

#[test]
fn with_a_positive_pressure_everywhere_the_added_mass_and_damping_are_the_exact_ones() {
    let (k_a, k_d) = coefficients(&["background_pressure:=5000"]);
    assert_near_exact(k_a, k_d);
}

#[test]
fn with_tic_away_from_walls_the_added_mass_and_damping_are_the_exact_ones() {
    let (k_a, k_d) = coefficients(&["tic_beside_walls:=false"]);
    assert_near_exact(k_a, k_d);
}

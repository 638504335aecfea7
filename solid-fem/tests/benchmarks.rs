//! Turek–Hron CSM1–3 against the Featflow reference (Turek & Hron 2006; values as in
//! `docs/validation.md`), on the default 60 × 2 mesh.

mod common;

use fsi_reference::{PeriodOptions, TimeSeries, last_full_period};
use solid_fem::{FemParams, PlateModel, solve_static, static_workspace};

fn rel(got: f64, reference: f64) -> f64 {
    (got - reference) / reference
}

fn static_point_a(params: &FemParams) -> [f64; 2] {
    let model = PlateModel::new(params).unwrap();
    let mut ws = static_workspace(&model).unwrap();
    let sol = solve_static(&model, None, &params.statics, &params.newton, &mut ws).unwrap();
    model.point_a(&sol.u)
}

#[test]
fn csm1_tip_displacement_within_half_a_percent() {
    let a = static_point_a(&FemParams::csm1());
    let (ex, ey) = (rel(a[0], -7.187e-3), rel(a[1], -66.10e-3));
    println!(
        "CSM1 u_A = {a:?}, errors {:.3} % {:.3} %",
        100.0 * ex,
        100.0 * ey
    );
    assert!(ex.abs() < 5e-3 && ey.abs() < 5e-3);
}

#[test]
fn csm2_tip_displacement_within_half_a_percent() {
    let a = static_point_a(&FemParams::csm2());
    let (ex, ey) = (rel(a[0], -0.469e-3), rel(a[1], -16.97e-3));
    println!(
        "CSM2 u_A = {a:?}, errors {:.3} % {:.3} %",
        100.0 * ex,
        100.0 * ey
    );
    assert!(ex.abs() < 5e-3 && ey.abs() < 5e-3);
}

/// CSM3, 10 s from rest, Δt = 0.005, Newmark average acceleration (ρ∞ = 1). Reference
/// u_x = −14.305 ± 14.305, u_y = −63.607 ± 65.160 [×1e-3 m], 1.0995 Hz, evaluated over the last
/// full period by fsi-reference's `last_full_period` (between the last two upward crossings of
/// the mid-level, each quantity with its own crossings, as `fsi report` does). Tolerances: 1 % on u_y and frequency, 2 % on
/// u_x (the single-period values wander by ±1–2 % from period to period because of beating
/// with unresolved higher modes; Featflow's own Δt = 0.01 and 0.005 runs differ by 2.4 % in
/// u_x).
#[test]
fn csm3_last_period_matches_the_reference() {
    let params = FemParams::csm3();
    let h = common::run_dynamic(&params, 10.0);
    let period = |y: &[f64]| {
        let ts = TimeSeries::new(h.t.clone(), y.to_vec()).unwrap();
        last_full_period(&ts, &PeriodOptions::default()).unwrap()
    };
    let (x, y) = (period(&h.ux), period(&h.uy));
    let errors = [
        rel(x.mean, -14.305e-3),
        rel(x.amplitude, 14.305e-3),
        rel(y.mean, -63.607e-3),
        rel(y.amplitude, 65.160e-3),
        rel(y.frequency_hz, 1.0995),
    ];
    println!(
        "u_x window [{:.3}, {:.3}] s, u_y window [{:.3}, {:.3}] s",
        x.t_start, x.t_end, y.t_start, y.t_end
    );
    println!(
        "CSM3: u_x {:.4} ± {:.4}, u_y {:.4} ± {:.4} [mm], f {:.4} Hz; errors {:?} %; Newton/step {:.2}",
        x.mean * 1e3,
        x.amplitude * 1e3,
        y.mean * 1e3,
        y.amplitude * 1e3,
        y.frequency_hz,
        errors.map(|e| (1e4 * e).round() / 1e2),
        h.newton_iterations as f64 / (h.t.len() - 1) as f64
    );
    assert!(errors[0].abs() < 0.02 && errors[1].abs() < 0.02, "u_x");
    assert!(errors[2].abs() < 0.01 && errors[3].abs() < 0.01, "u_y");
    assert!(errors[4].abs() < 0.01, "frequency");
}

//! Stability at the extremes (issue 7), the cheap cases: each run either completes or stops
//! with a diagnosis that names the quantity, the place and the time, and never leaves NaN or
//! inf in its outputs (summary.json, the CSV logs, the VTK files), checked with
//! [`fsi_tests::finite::scan_run_dir`]. The full suite (1 s runs over density ratio,
//! stiffness, Re, window, Mach and Δx) is `tests/examples/stability_suite.rs`, its results are
//! in docs/stability.md.

use std::path::Path;
use std::time::{Duration, Instant};

use fsi_tests::finite::scan_run_dir;
use fsi_tests::{read_summary, run_fsi, scratch_dir, text};

const LIMIT: Duration = Duration::from_secs(300);

/// `fsi run CASE --out DIR --threads 1 --set …`.
fn run_case(case: &str, out: &Path, sets: &[&str]) -> std::process::Output {
    let mut args = vec![
        "run",
        case,
        "--out",
        out.to_str().unwrap(),
        "--threads",
        "1",
    ];
    for s in sets {
        args.push("--set");
        args.push(s);
    }
    run_fsi(&args, LIMIT)
}

/// Every output of the run is finite, and there are outputs to check.
fn assert_outputs_finite(dir: &Path) {
    let r = scan_run_dir(dir).unwrap_or_else(|e| panic!("scanning {}: {e}", dir.display()));
    assert!(
        r.files >= 4 && r.values > 0,
        "too little to scan in {}: {}",
        dir.display(),
        r.describe(0)
    );
    assert!(r.is_clean(), "{}", r.describe(10));
}

/// A run that must have failed with a diagnosis: non-zero exit, no panic, `summary.json`
/// status `failed`. Returns the summary and its `error`.
fn failed_with_diagnosis(o: &std::process::Output, out: &Path) -> (serde_json::Value, String) {
    let s = text(o);
    assert!(!o.status.success(), "the run survived:\n{s}");
    assert!(!s.contains("panicked"), "{s}");
    let summary = read_summary(out);
    assert_eq!(summary["status"], "failed", "{summary}");
    let error = summary["error"].as_str().unwrap_or_default().to_owned();
    (summary, error)
}

/// The number after `needle` in `s` (e.g. the time in "t = 0.012 s").
fn number_after(s: &str, needle: &str) -> Option<f64> {
    let rest = &s[s.find(needle)? + needle.len()..];
    let end = rest
        .find(|c: char| !(c.is_ascii_digit() || matches!(c, '.' | 'e' | 'E' | '-' | '+')))
        .unwrap_or(rest.len());
    rest[..end].parse().ok()
}

#[test]
fn coarse_dx_is_rejected_naming_file_key_and_range() {
    // 0.01 m is the coarsest spacing the 0.02 m plate allows (2 spacings across it).
    let out = scratch_dir("stab-dx").join("run");
    let started = Instant::now();
    let o = run_case("cases/fsi2.toml", &out, &["fluid.dx=0.02"]);
    let s = text(&o);
    assert!(!o.status.success(), "Δx = 0.02 was accepted:\n{s}");
    for needle in [
        "cases/fsi2.toml",
        "fluid.dx = 0.02",
        "out of range",
        "<= plate.thickness / 2 = 0.01 m",
    ] {
        assert!(s.contains(needle), "`{needle}` missing in:\n{s}");
    }
    assert!(!s.contains("panicked"), "{s}");
    assert!(
        started.elapsed() < Duration::from_secs(10),
        "the rejection took {:?}",
        started.elapsed()
    );
    // Rejected before anything ran: no run directory, so no output with NaN either.
    assert!(!out.join("summary.json").exists());
    // The coarsest allowed spacing passes the same check.
    let ok = run_fsi(
        &["check", "cases/fsi2.toml", "--set", "fluid.dx=0.01"],
        LIMIT,
    );
    assert!(ok.status.success(), "{}", text(&ok));
}

/// FSI3 with a light plate, ρs/ρf = 0.1, and 2 ms windows: the added mass dominates.
const LIGHT_PLATE: [&str; 3] = [
    "run.end_time=0.024",
    "solid.density=100",
    "coupling.window=0.002",
];

#[test]
fn explicit_light_plate_stops_naming_quantity_place_and_time_with_finite_outputs() {
    let out = scratch_dir("stab-explicit").join("run");
    let mut sets = LIGHT_PLATE.to_vec();
    sets.push("coupling.scheme=explicit");
    let o = run_case("cases/fsi3.toml", &out, &sets);
    let (summary, error) = failed_with_diagnosis(&o, &out);
    // When: the window and the fluid's time, inside the run.
    let t_window = number_after(&error, "(t = ").unwrap_or(f64::NAN);
    let t_reached = summary["sim_time_s"].as_f64().unwrap();
    assert!(
        t_window > 0.0 && t_window <= 0.024 && (t_window - t_reached).abs() < 0.0021,
        "window time {t_window} (reached {t_reached}) in: {error}"
    );
    assert!(error.contains("fluid blow-up at t = "), "{error}");
    // What: the quantity, its value and the bound it broke.
    assert!(
        error.contains("density ρ = ") && error.contains("|ρ/ρ0 − 1| = "),
        "no quantity in: {error}"
    );
    // Where: the particle's position, inside the channel.
    let x = number_after(&error, "at particle (").unwrap_or(f64::NAN);
    assert!((0.0..=2.5).contains(&x), "no position in: {error}");
    // The windows before the failure are in coupling.csv and all outputs are finite.
    let windows = summary["coupling"]["windows"].as_u64().unwrap();
    assert!((1..12).contains(&windows), "{summary}");
    assert_outputs_finite(&out);
}

/// Runs the light-plate case for 9 windows, to t = 0.018 s (past the explicit run's blow-up,
/// window 8, fluid time 0.0179 s), with `scheme`: every window converges, the outputs stay
/// finite. Returns the mean sub-iterations per window.
fn light_plate_converges(scheme: &str) -> f64 {
    let out = scratch_dir(&format!("stab-{scheme}")).join("run");
    let mut sets = LIGHT_PLATE.to_vec();
    sets[0] = "run.end_time=0.018";
    let scheme_set = format!("coupling.scheme={scheme}");
    sets.push(&scheme_set);
    let o = run_case("cases/fsi3.toml", &out, &sets);
    assert!(o.status.success(), "{}", text(&o));
    let s = read_summary(&out);
    assert_eq!(s["status"], "ok", "{s}");
    assert_eq!(s["coupling"]["scheme"], scheme, "{s}");
    assert_eq!(s["coupling"]["windows"], 9, "{s}");
    assert_eq!(s["coupling"]["unconverged_windows"], 0, "{s}");
    assert_outputs_finite(&out);
    let mean = s["coupling"]["iterations_mean"].as_f64().unwrap();
    eprintln!("{scheme} at rho_s/rho_f = 0.1, 2 ms windows: {mean} iterations per window");
    mean
}

#[test]
fn aitken_light_plate_runs_its_windows_with_finite_outputs() {
    // 12 windows would cost ~40 % more (≈ 25 iterations each).
    let mean = light_plate_converges("aitken");
    // The added mass shows in the iteration count (FSI3 at ρs/ρf = 1 needs ~2–3).
    assert!(mean > 5.0, "only {mean} iterations per window");
}

#[test]
fn iqn_ils_light_plate_runs_its_windows_with_finite_outputs() {
    // `coupling.scheme = "iqn-ils"`, selectable from the case since session 3.
    light_plate_converges("iqn-ils");
}

#[test]
fn mach_0_2_runs_a_few_windows_with_finite_outputs() {
    // c0 = 7.5 m/s = 5 × the 1.5 m/s peak inflow of FSI2 (default 15 m/s, Mach 0.1): the
    // acoustic step doubles, the density fluctuations grow four-fold.
    let out = scratch_dir("stab-mach").join("run");
    let o = run_case(
        "cases/fsi2.toml",
        &out,
        &[
            "run.end_time=0.02",
            "fluid.ramp_time=0.01",
            "fluid.sound_speed=7.5",
            "run.output_interval=0.01",
        ],
    );
    assert!(o.status.success(), "{}", text(&o));
    let s = read_summary(&out);
    assert_eq!(s["status"], "ok", "{s}");
    assert_eq!(s["coupling"]["windows"], 20, "{s}");
    assert_outputs_finite(&out);
}

#[test]
fn explicit_one_step_windows_stop_when_the_staggering_residual_rises() {
    // FSI2 (ρs/ρf = 10) at 0.4 ms windows, one fluid step each: the explicit staggering is
    // unstable. Without the watch it runs to its end with the lift oscillating at ±9 kN
    // (docs/sweep.md, "Windows down to one fluid step"); with it, the run stops once the
    // 50-window median of ‖x̃ − x‖₂/‖x̃‖₂ has risen ten-fold past its lowest and above 3e-2,
    // measured at t = 0.1088 s (window 272), before any participant fails.
    let one_step_explicit = |out: &Path, end: &str, extra: &[&str]| {
        let mut sets = vec![
            end,
            "run.output_interval=0.05",
            "coupling.scheme=explicit",
            "coupling.window=0.0004",
        ];
        sets.extend_from_slice(extra);
        run_case("cases/fsi2.toml", out, &sets)
    };
    let out = scratch_dir("stab-staggering").join("run");
    let o = one_step_explicit(&out, "run.end_time=0.2", &[]);
    let (summary, error) = failed_with_diagnosis(&o, &out);
    assert!(
        error.contains("explicit coupling is unstable")
            && error.contains("over the last 50 windows")
            && error.contains("coupling.staggering_limit = 3e-2"),
        "{error}"
    );
    // When: the window's time, and the windows done before it in the summary.
    let t_window = number_after(&error, "(t = ").unwrap_or(f64::NAN);
    assert!((0.05..0.2).contains(&t_window), "{error}");
    let windows = summary["coupling"]["windows"].as_u64().unwrap();
    assert!(
        (windows as f64 * 4e-4 - t_window).abs() < 1e-9,
        "{windows} windows, stopped at {t_window}: {summary}"
    );
    // The median it stopped on is in the summary, above the limit.
    let median = summary["coupling"]["staggering_residual"].as_f64().unwrap();
    assert!(median > 3e-2, "{summary}");
    assert_outputs_finite(&out);

    // The same run with the watch off passes that time (it is the watch that stopped it).
    let off = scratch_dir("stab-staggering-off").join("run");
    let end = format!("run.end_time={:.4}", t_window + 0.004);
    let o = one_step_explicit(&off, &end, &["coupling.staggering_limit=0"]);
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(read_summary(&off)["status"], "ok");
}

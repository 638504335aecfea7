//! The `fsi` command end to end: check, run dispatch, report, bad input.

use std::time::Duration;

use fsi_tests::{case_path, run_fsi, scratch_dir, text};

const LIMIT: Duration = Duration::from_secs(120);

#[test]
fn check_fsi3_prints_the_derived_numbers() {
    let out = run_fsi(&["check", "cases/fsi3.toml"], LIMIT);
    let s = text(&out);
    assert!(out.status.success(), "{s}");
    for needle in [
        "Re = 200",
        "rho_s/rho_f = 1",
        "E = 5.6 MPa",
        "lambda = 8 MPa",
    ] {
        assert!(s.contains(needle), "missing `{needle}` in:\n{s}");
    }
}

#[test]
fn check_applies_and_validates_overrides() {
    let ok = run_fsi(
        &["check", "cases/fsi2.toml", "--set", "fluid.dx=0.005"],
        LIMIT,
    );
    assert!(ok.status.success(), "{}", text(&ok));
    assert!(text(&ok).contains("0.005"), "{}", text(&ok));

    let bad = run_fsi(
        &["check", "cases/fsi2.toml", "--set", "coupling.window=-1"],
        LIMIT,
    );
    let s = text(&bad);
    assert!(
        !bad.status.success(),
        "a negative window was accepted:\n{s}"
    );
    assert!(
        s.contains("coupling.window"),
        "message does not name the key:\n{s}"
    );
    assert!(
        s.contains("> 0"),
        "message does not give the allowed range:\n{s}"
    );
}

#[test]
fn bad_case_file_names_file_key_and_range() {
    let dir = scratch_dir("badcase");
    let text_in = std::fs::read_to_string(case_path("fsi2.toml")).unwrap();
    let broken = text_in.replacen("poisson_ratio = 0.4", "poisson_ratio = 0.7", 1);
    assert_ne!(
        broken, text_in,
        "fsi2.toml has no `poisson_ratio = 0.4` line"
    );
    let file = dir.join("broken.toml");
    std::fs::write(&file, broken).unwrap();
    let out = run_fsi(&["check", file.to_str().unwrap()], LIMIT);
    let s = text(&out);
    assert!(!out.status.success(), "{s}");
    assert!(s.contains("broken.toml"), "no file name in:\n{s}");
    assert!(s.contains("solid.poisson_ratio"), "no key in:\n{s}");
    assert!(s.contains("0.5"), "no range in:\n{s}");
}

#[test]
fn run_refuses_to_overwrite_an_existing_run_directory() {
    let dir = scratch_dir("existing");
    let keep = dir.join("keep.txt");
    std::fs::write(&keep, "precious").unwrap();
    let out = run_fsi(
        &["run", "cases/csm1.toml", "--out", dir.to_str().unwrap()],
        LIMIT,
    );
    assert!(!out.status.success(), "{}", text(&out));
    assert_eq!(std::fs::read_to_string(&keep).unwrap(), "precious");
}

#[test]
fn missing_case_file_is_a_clear_error() {
    let out = run_fsi(&["run", "cases/no-such-case.toml"], LIMIT);
    let s = text(&out);
    assert!(!out.status.success());
    assert!(s.contains("no-such-case.toml"), "{s}");
}

#[test]
fn csm1_runs_the_solid_alone_and_meets_the_reference() {
    let dir = scratch_dir("csm1");
    let out_dir = dir.join("run");
    let out = run_fsi(
        &["run", "cases/csm1.toml", "--out", out_dir.to_str().unwrap()],
        LIMIT,
    );
    let s = text(&out);
    assert!(out.status.success(), "{s}");
    assert!(s.contains("running csm1 (solid-fem)"), "{s}");
    assert!(
        !s.contains("fluid-sph"),
        "a fluid was started for a solid-only case:\n{s}"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["status"], "ok");
    let uy = summary["point_a"]["uy"]
        .as_f64()
        .expect("steady u_y is a number");
    assert!((uy / -66.10e-3 - 1.0).abs() < 5e-3, "u_y(A) = {uy}");
    for f in ["case.toml", "probes.csv", "report.md", "log.txt"] {
        assert!(out_dir.join(f).is_file(), "{f} missing");
    }
}

//! The `solid-fem` binary end to end.

use std::path::PathBuf;
use std::process::Command;

fn exe() -> Command {
    Command::new(env!("CARGO_BIN_EXE_solid-fem"))
}

fn temp(tag: &str) -> PathBuf {
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_nanos())
        .unwrap_or(0);
    std::env::temp_dir().join(format!(
        "solid-fem-cli-{tag}-{}-{nanos}",
        std::process::id()
    ))
}

#[test]
fn run_writes_the_run_directory_and_the_report() {
    let out = temp("csm2");
    let case = fsi_cases::bundled_case_path("csm2");
    let output = exe()
        .args([
            "run",
            case.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .args(["--set", "solid.fem.nx=10", "--quiet"])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        output.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&output.stderr)
    );
    assert!(stdout.contains("u_y(A)"), "{stdout}");
    for file in [
        "case.toml",
        "summary.json",
        "probes.csv",
        "report.md",
        "log.txt",
        "vtk/plate.pvd",
    ] {
        assert!(out.join(file).exists(), "{file}");
    }
    let case_toml = std::fs::read_to_string(out.join("case.toml")).unwrap();
    assert!(case_toml.contains("nx = 10"), "{case_toml}");
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn bad_input_gives_a_clear_message_and_a_failure_status() {
    let out = temp("bad");
    let output = exe()
        .args(["run", "no/such/case.toml", "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(!output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("cannot load case no/such/case.toml"),
        "{stderr}"
    );

    let case = fsi_cases::bundled_case_path("csm1");
    let output = exe()
        .args([
            "run",
            case.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .args(["--set", "solid.fem.nx=0"])
        .output()
        .unwrap();
    assert!(!output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("nx"), "{stderr}");
    let _ = std::fs::remove_dir_all(&out);
}

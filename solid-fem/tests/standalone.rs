//! The standalone run: run directory contents, summary keys, ParaView files, failures.

use std::path::PathBuf;

use fsi_cases::{Case, bundled_case_path};
use fsi_reference::{Measured, RunDir, RunStatus, Summary};
use solid_fem::standalone::{self, StandaloneOptions};

struct TempDir(PathBuf);

impl TempDir {
    fn new(tag: &str) -> Self {
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.as_nanos())
            .unwrap_or(0);
        Self(std::env::temp_dir().join(format!("solid-fem-{tag}-{}-{nanos}", std::process::id())))
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn case(stem: &str, overrides: &[&str]) -> Case {
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    Case::load(&bundled_case_path(stem), &overrides).unwrap()
}

const QUIET: StandaloneOptions = StandaloneOptions {
    vtk: true,
    progress: false,
    stop: None,
};

fn summary_json(dir: &RunDir) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.file("summary.json")).unwrap()).unwrap()
}

#[test]
fn static_run_writes_numbers_probes_and_paraview_files() {
    let tmp = TempDir::new("csm1");
    let dir = RunDir::create(&tmp.0).unwrap();
    let c = case("csm1", &["solid.fem.nx=20"]);
    let outcome = standalone::run(&c, &dir, &QUIET).unwrap();
    let json = summary_json(&dir);
    assert_eq!(json["status"], "ok");
    assert_eq!(json["case"], "csm1");
    let ux = json["point_a"]["ux"].as_f64().unwrap();
    let uy = json["point_a"]["uy"].as_f64().unwrap();
    assert_eq!([ux, uy], outcome.final_point_a);
    assert!((uy / -66.10e-3 - 1.0).abs() < 0.01, "u_y = {uy}");
    assert_eq!(json["solid"]["dofs"].as_u64(), Some(2 * 40 * 5));
    assert!(json["reference"]["point_a"]["uy"]["rel_error"].is_number());
    let probes = std::fs::read_to_string(dir.file("probes.csv")).unwrap();
    let lines: Vec<&str> = probes.lines().collect();
    assert_eq!(lines[0], "t,ux_A,uy_A,drag,lift");
    assert_eq!(lines.len(), 2);
    assert!(lines[1].starts_with("1.0,") && lines[1].ends_with(",,"));
    let pvd = std::fs::read_to_string(dir.vtk_dir().join("plate.pvd")).unwrap();
    assert_eq!(pvd.matches("<DataSet").count(), 2);
    let vtu = std::fs::read_to_string(dir.vtk_dir().join("plate_000001.vtu")).unwrap();
    assert!(vtu.contains(r#"NumberOfPoints="205" NumberOfCells="40""#));
    for name in ["displacement", "sigma_xx", "von_mises"] {
        assert!(vtu.contains(&format!(r#"Name="{name}""#)), "{name}");
    }
    let types = vtu
        .split(r#"Name="types" format="ascii">"#)
        .nth(1)
        .and_then(|rest| rest.split("</DataArray>").next())
        .unwrap();
    let types: Vec<&str> = types.split_whitespace().collect();
    assert_eq!(types.len(), 40);
    assert!(types.iter().all(|t| *t == "28"), "VTK_BIQUADRATIC_QUAD");
    // The summary parses with fsi-reference's own type.
    let s =
        Summary::from_json(&std::fs::read_to_string(dir.file("summary.json")).unwrap()).unwrap();
    assert!(matches!(
        s.measured(fsi_reference::Quantity::UyA),
        Some(Measured::Steady(_))
    ));
}

#[test]
fn dynamic_run_reports_mean_amplitude_frequency() {
    let tmp = TempDir::new("csm3");
    let dir = RunDir::create(&tmp.0).unwrap();
    let c = case(
        "csm3",
        &[
            "solid.fem.nx=10",
            "solid.fem.ny=1",
            "run.end_time=3.0",
            "run.output_interval=1.0",
            "run.probe_interval=0.01",
        ],
    );
    let outcome = standalone::run(&c, &dir, &QUIET).unwrap();
    assert_eq!(outcome.steps, 600);
    let json = summary_json(&dir);
    let uy = &json["point_a"]["uy"];
    let f = uy["frequency_hz"].as_f64().unwrap();
    assert!((f - 1.1).abs() < 0.05, "frequency {f}");
    assert!(uy["mean"].as_f64().unwrap() < 0.0 && uy["amplitude"].as_f64().unwrap() > 0.0);
    assert!(json["point_a"]["ux"]["mean"].is_number());
    assert_eq!(json["sim_time_s"].as_f64(), Some(3.0));
    let probes = std::fs::read_to_string(dir.file("probes.csv")).unwrap();
    assert_eq!(probes.lines().count(), 1 + 301);
    let pvd = std::fs::read_to_string(dir.vtk_dir().join("plate.pvd")).unwrap();
    assert_eq!(pvd.matches("<DataSet").count(), 4);
    for k in 0..4 {
        assert!(dir.vtk_dir().join(format!("plate_{k:06}.vtu")).exists());
    }
}

#[test]
fn failed_run_writes_a_failed_summary_with_the_message() {
    let tmp = TempDir::new("fail");
    let dir = RunDir::create(&tmp.0).unwrap();
    let c = case("csm1", &["solid.fem.nx=10", "solid.fem.newton_max_iter=1"]);
    let err = standalone::run(&c, &dir, &QUIET).unwrap_err();
    let json = summary_json(&dir);
    assert_eq!(json["status"], "failed");
    let message = json["error"].as_str().unwrap();
    assert_eq!(message, err.to_string());
    assert!(message.contains("residual history"), "{message}");
    let log = std::fs::read_to_string(dir.file("log.txt")).unwrap();
    assert!(log.contains("error: load step"), "{log}");
    let s =
        Summary::from_json(&std::fs::read_to_string(dir.file("summary.json")).unwrap()).unwrap();
    assert_eq!(s.status, RunStatus::Failed);
}

#[test]
fn a_case_without_an_fem_plate_is_refused() {
    let tmp = TempDir::new("cfd");
    let dir = RunDir::create(&tmp.0).unwrap();
    let err = standalone::run(&case("cfd1", &[]), &dir, &QUIET).unwrap_err();
    assert!(err.to_string().contains("cfd1"), "{err}");
}

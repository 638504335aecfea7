//! TLSPH plate against the Turek–Hron CSM benchmarks (Featflow, reference/data), through the
//! standalone run: CSM1 (static, dynamic relaxation) and CSM3 (dynamic), default
//! discretisation (5 particles across). Numbers and the resolution study: docs/tlsph.md.

use fluid_sph::total_lagrangian::standalone::{StandaloneOptions, run};
use fsi_cases::{Case, bundled_case_path};
use fsi_reference::{
    Measured, PeriodOptions, Probes, RunDir, RunStatus, TimeSeries, last_full_period,
};

fn temp_dir(tag: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("fluid_sph_tlsph_{tag}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn case(stem: &str, overrides: &[&str]) -> Case {
    let mut all = vec!["solid.model=sph".to_owned()];
    all.extend(overrides.iter().map(|s| s.to_string()));
    Case::load(&bundled_case_path(stem), &all).unwrap()
}

fn quiet() -> StandaloneOptions {
    StandaloneOptions {
        vtk: false,
        progress: false,
        params: None,
        stop: None,
    }
}

/// CSM1: u_y(A) within 3 % of Featflow's −66.10e-3 m (measured −66.52e-3, +0.6 %), and u_x(A)
/// within 3 % of −7.187e-3 m (measured −7.266e-3, +1.1 %).
#[test]
fn csm1_static_tip_displacement() {
    let dir = temp_dir("csm1");
    let run_dir = RunDir::create(&dir).unwrap();
    let out = run(&case("csm1", &[]), &run_dir, &quiet()).unwrap();
    let [ux, uy] = out.final_point_a;
    assert!((uy / -66.10e-3 - 1.0).abs() < 0.03, "u_y(A) = {uy}");
    assert!((ux / -7.187e-3 - 1.0).abs() < 0.03, "u_x(A) = {ux}");
    let s = &out.summary;
    assert_eq!(s.status, RunStatus::Ok);
    assert_eq!(s.point_a.unwrap().uy, Some(Measured::Steady(uy)));
    let reference = s.reference.as_ref().unwrap().point_a.as_ref().unwrap();
    assert!(reference.uy.is_some() && reference.ux.is_some());
    let _ = std::fs::remove_dir_all(&dir);
}

/// CSM3 over the last full period, measured with fsi-reference's `last_full_period`:
/// amplitude of u_y(A) within 3 % of 65.160e-3 m and frequency within 2 % of 1.0995 Hz.
fn check_csm3(end_time: f64, tag: &str) {
    let dir = temp_dir(tag);
    let run_dir = RunDir::create(&dir).unwrap();
    let end = format!("run.end_time={end_time}");
    let out = run(&case("csm3", &[&end]), &run_dir, &quiet()).unwrap();
    let (t, _, uy) = &out.series;
    let ts = TimeSeries::new(t.clone(), uy.clone()).unwrap();
    let p = last_full_period(&ts, &PeriodOptions::default()).unwrap();
    assert!(
        (p.amplitude / 65.160e-3 - 1.0).abs() < 0.03,
        "amplitude {} m",
        p.amplitude
    );
    assert!(
        (p.frequency_hz / 1.0995 - 1.0).abs() < 0.02,
        "frequency {} Hz",
        p.frequency_hz
    );
    // The probes on disk carry the same signal.
    let probes = Probes::parse(&std::fs::read_to_string(dir.join("probes.csv")).unwrap()).unwrap();
    let from_disk = probes.series("uy_A").unwrap();
    assert_eq!(from_disk.len(), t.len());
    let _ = std::fs::remove_dir_all(&dir);
}

/// Two periods (2.5 s): the last full period lies in [~1.4, 2.3] s. Measured: 65.23e-3 m at
/// 1.0907 Hz (+0.1 %, −0.8 %).
#[test]
fn csm3_amplitude_and_frequency_short() {
    check_csm3(2.5, "csm3_short");
}

/// The benchmark's 10 s (the Featflow values are taken near t = 10 s). Measured: 65.45e-3 m at
/// 1.0906 Hz (+0.4 %, −0.8 %); 220 000 steps, 125 s wall in release at load average 14
/// (docs/tlsph.md).
#[test]
#[ignore = "10 s of CSM3 (~220 k steps): run with --ignored; the 2.5 s test checks the same property"]
fn csm3_amplitude_and_frequency_full() {
    check_csm3(10.0, "csm3_full");
}

/// A short dynamic run writes the whole run directory: probes.csv, summary.json with
/// `solid.particles`, log.txt and the ParaView series.
#[test]
fn standalone_writes_the_run_directory() {
    let dir = temp_dir("rundir");
    let run_dir = RunDir::create(&dir).unwrap();
    let c = case(
        "csm3",
        &[
            "run.end_time=0.03",
            "run.output_interval=0.01",
            "run.probe_interval=0.01",
        ],
    );
    run_dir.write_case(&c.to_toml_string()).unwrap();
    let opts = StandaloneOptions {
        vtk: true,
        ..quiet()
    };
    let out = run(&c, &run_dir, &opts).unwrap();
    let json = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["status"], "ok");
    assert_eq!(v["solid"]["particles"], 355);
    assert_eq!(v["tlsph"]["lattice"]["particles_across"], 5);
    assert!((v["sim_time_s"].as_f64().unwrap() - 0.03).abs() < 1e-12);
    let probes = std::fs::read_to_string(dir.join("probes.csv")).unwrap();
    assert!(probes.starts_with("t,ux_A,uy_A,drag,lift"));
    assert_eq!(probes.lines().count(), 1 + 4, "{probes}");
    let log = std::fs::read_to_string(dir.join("log.txt")).unwrap();
    assert!(log.contains("TLSPH plate") && log.contains("done"), "{log}");
    let pvd = std::fs::read_to_string(dir.join("vtk/plate.pvd")).unwrap();
    assert_eq!(pvd.matches("<DataSet").count(), 4, "{pvd}");
    let vtp = std::fs::read(dir.join("vtk/plate_000003.vtp")).unwrap();
    let head = String::from_utf8_lossy(&vtp[..vtp.len().min(2000)]).into_owned();
    for name in ["displacement", "von_mises", "velocity", "clamped"] {
        assert!(head.contains(&format!("Name=\"{name}\"")), "{name}");
    }
    // Under gravity alone the tip starts to fall.
    assert!(out.final_point_a[1] < 0.0);
    let _ = std::fs::remove_dir_all(&dir);
}

/// A case without an elastic plate fails with a message, recorded in summary.json and log.txt.
#[test]
fn rigid_plate_case_fails_cleanly() {
    let dir = temp_dir("rigid");
    let run_dir = RunDir::create(&dir).unwrap();
    let c = Case::load(&bundled_case_path("cfd2"), &[]).unwrap();
    let err = run(&c, &run_dir, &quiet()).unwrap_err();
    let msg = err.to_string();
    assert!(msg.contains("cfd2"), "{msg}");
    let summary = run_dir.read_summary().unwrap().unwrap();
    assert_eq!(summary.status, RunStatus::Failed);
    assert_eq!(summary.error.as_deref(), Some(msg.as_str()));
    assert!(
        std::fs::read_to_string(dir.join("log.txt"))
            .unwrap()
            .contains("error")
    );
    let _ = std::fs::remove_dir_all(&dir);
}

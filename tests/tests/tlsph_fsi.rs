//! The total-Lagrangian SPH plate behind the `fsi` command: a solid-only case starts only the
//! SPH solid (`--solid sph` or `solid.model = "sph"`), and a coupled run of three real
//! processes (coupler, fluid, SPH solid) completes a few windows with the same run directory
//! and summary as with the FEM plate.

use std::path::Path;
use std::time::{Duration, Instant};

use fsi_tests::{processes_mentioning, read_csv, read_summary, run_fsi, scratch_dir, text};

const LIMIT: Duration = Duration::from_secs(300);

fn run(case: &str, out: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "run",
        case,
        "--out",
        out.to_str().unwrap(),
        "--threads",
        "1",
    ];
    args.extend_from_slice(extra);
    run_fsi(&args, LIMIT)
}

fn assert_no_process_left(run_dir: &Path) {
    let needle = run_dir.to_str().unwrap().to_owned();
    let deadline = Instant::now() + Duration::from_secs(10);
    loop {
        let left = processes_mentioning(&needle);
        if left.is_empty() {
            return;
        }
        assert!(Instant::now() < deadline, "processes left behind: {left:?}");
        std::thread::sleep(Duration::from_millis(100));
    }
}

/// CSM3 for 0.1 s with `--solid sph`, and again selected in the case (`solid.model=sph`):
/// only the SPH solid runs (log.txt names no other participant), the run directory has the
/// probes, the particle snapshots and summary.json with `solid.particles` (5 across: 355) and
/// no `solid.dofs`.
#[test]
fn csm3_runs_the_sph_solid_alone() {
    let dir = scratch_dir("tlsph-csm3");
    for (tag, extra) in [
        (
            "flag",
            ["--solid", "sph", "--set", "run.end_time=0.1"].as_slice(),
        ),
        (
            "case",
            ["--set", "solid.model=sph", "--set", "run.end_time=0.1"].as_slice(),
        ),
    ] {
        let out = dir.join(tag);
        let o = run("cases/csm3.toml", &out, extra);
        let t = text(&o);
        assert!(o.status.success(), "{t}");
        assert!(t.contains("running csm3 (solid-sph)"), "{t}");
        let log = std::fs::read_to_string(out.join("log.txt")).unwrap();
        assert!(
            log.contains("[solid-sph]") && log.contains("TLSPH plate"),
            "{log}"
        );
        for other in ["solid-fem", "fluid-sph", "[fsi]"] {
            assert!(!log.contains(other), "{other} in log.txt:\n{log}");
        }
        let s = read_summary(&out);
        assert_eq!(s["status"], "ok", "{s}");
        assert_eq!(s["solid"]["particles"], 355, "{s}");
        assert!(s["solid"].get("dofs").is_none(), "{s}");
        assert!((s["sim_time_s"].as_f64().unwrap() - 0.1).abs() < 1e-12);
        assert_eq!(s["tlsph"]["lattice"]["particles_across"], 5);
        // One probe row every 5 ms from t = 0; the tip falls.
        let (header, rows) = read_csv(&out.join("probes.csv"));
        assert_eq!(header[..3], ["t", "ux_A", "uy_A"]);
        assert_eq!(rows.len(), 21);
        assert!(rows[20][2] < -5e-3, "u_y(A)(0.1 s) = {}", rows[20][2]);
        let pvd = std::fs::read_to_string(out.join("vtk/plate.pvd")).unwrap();
        assert!(pvd.contains("plate_000000.vtp"), "{pvd}");
        assert!(!out.join("vtk/fluid.pvd").exists());
        assert!(out.join("case.toml").is_file() && out.join("report.md").is_file());
        let case = std::fs::read_to_string(out.join("case.toml")).unwrap();
        assert!(case.contains("model = \"sph\""), "{case}");
    }
}

/// FSI2 for five 1 ms windows (the SPH plate takes 7 sub-steps in each) with gravity on the
/// plate so that it moves from the first window, once with `--solid sph` and once with the FEM
/// plate: both complete with converged windows, the SPH run reports `solid.particles` instead
/// of `solid.dofs`, writes the plate as `.vtp` snapshots, leaves no process behind, and its
/// u_y(A) follows the FEM plate's within 5 % from the third window on. (Measured at 5 ms with
/// the window-mean interface velocity: SPH 0.43 % below FEM at 1 ms windows, 0.62 % at
/// 0.25 ms; with the end-of-window velocity it was 3.8 % and 1.6 % below;
/// `fluid-sph/docs/tlsph.md` §6.)
#[test]
fn fsi2_three_processes_with_the_sph_solid() {
    let dir = scratch_dir("tlsph-fsi2");
    let sets = [
        "--set",
        "run.end_time=0.005",
        "--set",
        "solid.gravity=[0.0, -2.0]",
        "--set",
        "run.output_interval=0.003",
    ];
    let sph = dir.join("sph");
    let mut args = vec!["--solid", "sph"];
    args.extend_from_slice(&sets);
    let o = run("cases/fsi2.toml", &sph, &args);
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(t.contains("fluid-sph + solid-sph + coupler"), "{t}");
    let s = read_summary(&sph);
    assert_eq!(s["status"], "ok", "{s}");
    assert_eq!(s["coupling"]["windows"], 5, "{s}");
    assert_eq!(s["coupling"]["unconverged_windows"], 0, "{s}");
    assert!(s["coupling"]["iterations_mean"].as_f64().unwrap() > 1.0);
    assert_eq!(s["solid"]["particles"], 355, "{s}");
    assert!(s["solid"].get("dofs").is_none(), "{s}");
    assert!(s["fluid"]["particles"].as_u64().unwrap() > 5000);
    let log = std::fs::read_to_string(sph.join("log.txt")).unwrap();
    assert!(
        log.contains("started solid-sph") && !log.contains("solid-fem"),
        "{log}"
    );
    let pvd = std::fs::read_to_string(sph.join("vtk/plate.pvd")).unwrap();
    assert_eq!(pvd.matches(".vtp").count(), 2, "{pvd}");
    assert_no_process_left(&sph);

    let fem = dir.join("fem");
    let o = run("cases/fsi2.toml", &fem, &sets);
    assert!(o.status.success(), "{}", text(&o));
    assert!(read_summary(&fem)["solid"]["dofs"].as_u64().unwrap() > 0);
    let (_, ps) = read_csv(&sph.join("probes.csv"));
    let (_, pf) = read_csv(&fem.join("probes.csv"));
    assert_eq!(ps.len(), pf.len());
    assert!(pf.last().unwrap()[2] < -1e-5, "the plate did not move");
    for (rs, rf) in ps.iter().zip(&pf).skip(2) {
        assert!(
            (rs[2] / rf[2] - 1.0).abs() < 0.05,
            "t = {}: u_y(A) SPH {} FEM {}",
            rs[0],
            rs[2],
            rf[2]
        );
    }
}

/// FSI3 (ρs/ρf = 1) with the SPH plate past t = 0.0575 s, where it used to blow up: with the
/// window-mean interface velocity (the default) the forces stay at the FEM plate's level,
/// max |drag| 90 N and |lift| 32 N over 0.03–0.07 s (FEM plate: 93 N and 31 N). With the
/// end-of-window velocity (`solid.sph.interface_velocity = "end_of_window"`) they reached
/// 2 841 N and 258 N there, and a fluid particle beside the plate was compressed by 20 % at
/// t = 0.0575 s (`fluid-sph/docs/tlsph.md` §6).
#[test]
fn fsi3_with_the_sph_plate_stays_bounded_past_the_old_blow_up() {
    let dir = scratch_dir("tlsph-fsi3");
    let out = dir.join("run");
    let o = run(
        "cases/fsi3.toml",
        &out,
        &[
            "--solid",
            "sph",
            "--set",
            "run.end_time=0.07",
            "--set",
            "run.output_interval=1",
        ],
    );
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    let s = read_summary(&out);
    assert_eq!(s["status"], "ok", "{s}");
    assert_eq!(s["coupling"]["unconverged_windows"], 0, "{s}");
    let (header, rows) = read_csv(&out.join("probes.csv"));
    assert_eq!(header, ["t", "ux_A", "uy_A", "drag", "lift"]);
    let late: Vec<&Vec<f64>> = rows.iter().filter(|r| r[0] >= 0.03).collect();
    assert!(late.len() >= 70, "{} probe rows after 0.03 s", late.len());
    let max_abs = |k: usize| late.iter().map(|r| r[k].abs()).fold(0.0, f64::max);
    let (drag, lift) = (max_abs(3), max_abs(4));
    assert!(
        drag < 150.0 && lift < 150.0,
        "max |drag| {drag} N, max |lift| {lift} N over 0.03-0.07 s"
    );
    assert_no_process_left(&out);
}

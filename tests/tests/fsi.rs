//! Coupled runs of three real processes (coupler, fluid, solid) over iceoryx2: completion,
//! convergence of the sub-iterations, faults (killed participants, missing or failing
//! binaries, mismatched cases, non-convergence) and isolation of concurrent runs.
//!
//! All runs are short (a few coupling windows at the coarsest resolution) and use one thread
//! per participant so that concurrently running tests do not oversubscribe the cores.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use fsi_tests::{
    fsi_exe, line_with, processes_mentioning, read_csv, read_summary, repo_root, run_fsi_env,
    scratch_dir, text, window_named,
};

const LIMIT: Duration = Duration::from_secs(300);

/// `fsi run CASE --out DIR --threads 1 --set …`.
fn run_case(case: &str, out: &Path, sets: &[&str]) -> std::process::Output {
    run_case_env(case, out, sets, &[])
}

fn run_case_env(
    case: &str,
    out: &Path,
    sets: &[&str],
    env: &[(&str, &str)],
) -> std::process::Output {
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
    run_fsi_env(&args, env, LIMIT)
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

#[test]
fn fsi3_three_processes_complete_with_falling_residuals() {
    let out = scratch_dir("fsi3-aitken").join("run");
    let o = run_case("cases/fsi3.toml", &out, &["run.end_time=0.01"]);
    assert!(o.status.success(), "{}", text(&o));
    let s = read_summary(&out);
    assert_eq!(s["status"], "ok", "{s}");
    assert_eq!(s["coupling"]["windows"], 20);
    assert_eq!(s["coupling"]["unconverged_windows"], 0);
    assert!(s["fluid"]["particles"].as_u64().unwrap() > 5000);
    assert!(s["solid"]["dofs"].as_u64().unwrap() > 0);
    for f in [
        "probes.csv",
        "coupling.csv",
        "report.md",
        "log.txt",
        "vtk/fluid.pvd",
        "vtk/plate.pvd",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    // Inside every window the displacement residual falls from one sub-iteration to the next.
    let (_, rows) = read_csv(&out.join("coupling_iterations.csv"));
    let mut windows_with_iterations = 0;
    for pair in rows.windows(2) {
        let (a, b) = (&pair[0], &pair[1]);
        if a[0] == b[0] {
            windows_with_iterations += 1;
            assert!(
                b[3] < a[3],
                "window {}: residual rose from {:e} (iteration {}) to {:e}",
                a[0],
                a[3],
                a[2],
                b[3]
            );
        }
    }
    assert!(
        windows_with_iterations > 0,
        "no window needed a second iteration"
    );
    assert_no_process_left(&out);
}

#[test]
fn constant_relaxation_and_aitken_reach_the_same_interface_state() {
    let dir = scratch_dir("const-vs-aitken");
    // Gravity on the plate makes it move from the first window on (the inflow ramp alone
    // gives forces near round-off in the first milliseconds).
    let sets = |scheme: &'static str| {
        [
            "run.end_time=0.01",
            scheme,
            "coupling.rel_tol=1e-6",
            "solid.gravity=[0.0, -2.0]",
        ]
    };
    let a = dir.join("aitken");
    let c = dir.join("constant");
    let oa = run_case("cases/fsi3.toml", &a, &sets("coupling.scheme=aitken"));
    assert!(oa.status.success(), "{}", text(&oa));
    let oc = run_case("cases/fsi3.toml", &c, &sets("coupling.scheme=constant"));
    assert!(oc.status.success(), "{}", text(&oc));
    let (_, pa) = read_csv(&a.join("probes.csv"));
    let (_, pc) = read_csv(&c.join("probes.csv"));
    assert_eq!(pa.len(), pc.len());
    // The tip displacement (u_x, u_y)(A), columns 1 and 2, compared as a vector.
    let scale = pa.iter().map(|r| r[1].hypot(r[2])).fold(0.0, f64::max);
    assert!(scale > 0.0, "the plate did not move");
    for (ra, rc) in pa.iter().zip(&pc) {
        let d = (ra[1] - rc[1]).hypot(ra[2] - rc[2]);
        // Both converged to 1e-6 relative per window; allow the accumulation over 20 windows.
        assert!(
            d <= 1e-4 * scale,
            "t = {}: (u_x, u_y)(A) ({}, {}) vs ({}, {}) (scale {scale:e})",
            ra[0],
            ra[1],
            ra[2],
            rc[1],
            rc[2]
        );
    }
    let ia = read_summary(&a)["coupling"]["iterations_mean"]
        .as_f64()
        .unwrap();
    let ic = read_summary(&c)["coupling"]["iterations_mean"]
        .as_f64()
        .unwrap();
    eprintln!("mean iterations per window: aitken {ia}, constant {ic}");
}

/// Starts a coupled FSI2 run in the background and kills `victim` with SIGKILL once the run
/// has written a few probe rows; `fsi` must exit non-zero within 10 s naming the victim and
/// the window, and leave no process behind.
fn kill_participant_mid_run(victim: &str) {
    let out = scratch_dir(&format!("kill-{victim}")).join("run");
    let mut child = Command::new(fsi_exe())
        .args([
            "run",
            "cases/fsi2.toml",
            "--threads",
            "1",
            "--set",
            "run.end_time=5",
            "--out",
        ])
        .arg(&out)
        .current_dir(repo_root())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    let probes = out.join("probes.csv");
    loop {
        let rows = std::fs::read_to_string(&probes)
            .map(|t| t.lines().count())
            .unwrap_or(0);
        if rows > 5 {
            break;
        }
        assert!(start.elapsed() < LIMIT, "the run did not start");
        assert!(child.try_wait().unwrap().is_none(), "the run ended early");
        std::thread::sleep(Duration::from_millis(50));
    }
    let needle = format!("participant {victim}");
    let procs = processes_mentioning(out.to_str().unwrap());
    let (pid, _) = procs
        .iter()
        .find(|(_, cmd)| cmd.contains(&needle))
        .unwrap_or_else(|| panic!("no {victim} process in {procs:?}"));
    let killed = Instant::now();
    assert!(
        Command::new("kill")
            .args(["-9", &pid.to_string()])
            .status()
            .unwrap()
            .success()
    );
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        assert!(
            killed.elapsed() < Duration::from_secs(10),
            "fsi did not notice within 10 s"
        );
        std::thread::sleep(Duration::from_millis(20));
    };
    let o = child.wait_with_output().unwrap();
    let s = text(&o);
    assert!(!status.success(), "{s}");
    // The error itself (one line) names the dead participant and the window it died in; the
    // start and progress lines name both too, so the check is on that line alone.
    let named = format!("participant `{victim}`");
    let line = line_with(&s, &[&named, " (t = "])
        .unwrap_or_else(|| panic!("no error line names {named} and a window:\n{s}"));
    assert!(
        line.contains("has exited") || line.contains("is dead"),
        "the error does not say that {victim} died: {line}"
    );
    assert!(
        window_named(line).is_some_and(|w| w > 0),
        "the error does not name the window: {line}"
    );
    assert_no_process_left(&out);
    // What was written stays readable.
    let (_, rows) = read_csv(&probes);
    assert!(rows.len() > 4);
    assert_eq!(read_summary(&out)["status"], "failed");
    // The next run on the machine is not disturbed by what the killed one left behind.
    let next = scratch_dir(&format!("after-kill-{victim}")).join("run");
    let o = run_case("cases/fsi2.toml", &next, &["run.end_time=0.003"]);
    assert!(o.status.success(), "{}", text(&o));
}

#[test]
fn killing_the_fluid_ends_the_run_with_a_diagnosis() {
    kill_participant_mid_run("fluid-sph");
}

#[test]
fn killing_the_solid_ends_the_run_with_a_diagnosis() {
    kill_participant_mid_run("solid-fem");
}

#[test]
fn two_runs_at_once_do_not_interfere() {
    let dir = scratch_dir("concurrent");
    let sets = ["run.end_time=0.004"];
    let alone = dir.join("alone");
    let o = run_case("cases/fsi2.toml", &alone, &sets);
    assert!(o.status.success(), "{}", text(&o));
    let (a, b) = (dir.join("a"), dir.join("b"));
    let ta = {
        let a = a.clone();
        std::thread::spawn(move || run_case("cases/fsi2.toml", &a, &sets))
    };
    let tb = {
        let b = b.clone();
        std::thread::spawn(move || run_case("cases/fsi3.toml", &b, &["run.end_time=0.002"]))
    };
    let (oa, ob) = (ta.join().unwrap(), tb.join().unwrap());
    assert!(oa.status.success(), "{}", text(&oa));
    assert!(ob.status.success(), "{}", text(&ob));
    // Same case, same thread count: the probes of each are bit-identical to a run made alone.
    let alone3 = dir.join("alone-fsi3");
    let o = run_case("cases/fsi3.toml", &alone3, &["run.end_time=0.002"]);
    assert!(o.status.success(), "{}", text(&o));
    let probes = |d: &Path| std::fs::read_to_string(d.join("probes.csv")).unwrap();
    assert_eq!(
        probes(&alone),
        probes(&a),
        "FSI2 beside FSI3 differs from FSI2 alone"
    );
    assert_eq!(
        probes(&alone3),
        probes(&b),
        "FSI3 beside FSI2 differs from FSI3 alone"
    );
}

#[test]
fn a_missing_participant_binary_is_a_clear_error() {
    let out = scratch_dir("missing-bin").join("run");
    let o = run_case_env(
        "cases/fsi2.toml",
        &out,
        &["run.end_time=0.002"],
        &[("FSI_PARTICIPANT_EXE", "/nonexistent/fsi-participant")],
    );
    let s = text(&o);
    assert!(!o.status.success(), "{s}");
    assert!(s.contains("cannot start participant"), "{s}");
    assert!(s.contains("/nonexistent/fsi-participant"), "{s}");
    assert!(out.join("case.toml").is_file());
}

#[test]
fn a_participant_failing_at_start_up_is_a_clear_error() {
    let out = scratch_dir("failing-bin").join("run");
    let o = run_case_env(
        "cases/fsi2.toml",
        &out,
        &["run.end_time=0.002"],
        &[("FSI_PARTICIPANT_EXE", "false")],
    );
    let s = text(&o);
    assert!(!o.status.success(), "{s}");
    assert!(
        line_with(&s, &["participant `fluid-sph` has exited"]).is_some()
            || line_with(&s, &["participant `solid-fem` has exited"]).is_some(),
        "no error line names the participant that exited:\n{s}"
    );
    assert_eq!(read_summary(&out)["status"], "failed");
}

#[test]
fn participants_that_disagree_on_the_case_are_refused() {
    let dir = scratch_dir("hash");
    // A wrapper that gives the solid a different case than the coupler's.
    let wrapper = dir.join("wrapper.sh");
    std::fs::write(
        &wrapper,
        format!(
            "#!/bin/bash\nif [ \"$2\" = solid-fem ]; then\n  sed 's/^end_time = .*/end_time = 0.5/' \"$4\" > \"$4.other\"\n  set -- \"$1\" \"$2\" \"$3\" \"$4.other\" \"${{@:5}}\"\nfi\nexec {} \"$@\"\n",
            fsi_exe().display()
        ),
    )
    .unwrap();
    assert!(
        Command::new("chmod")
            .arg("+x")
            .arg(&wrapper)
            .status()
            .unwrap()
            .success()
    );
    let out = dir.join("run");
    let o = run_case_env(
        "cases/fsi2.toml",
        &out,
        &["run.end_time=0.002"],
        &[("FSI_PARTICIPANT_EXE", wrapper.to_str().unwrap())],
    );
    let s = text(&o);
    assert!(!o.status.success(), "{s}");
    assert!(
        line_with(&s, &["solid-fem", "case hash"]).is_some(),
        "no error line names the solid and the case hash:\n{s}"
    );
    assert_no_process_left(&out);
}

#[test]
fn strict_coupling_that_does_not_converge_within_the_cap_stops() {
    let out = scratch_dir("strict").join("run");
    let o = run_case(
        "cases/fsi3.toml",
        &out,
        &[
            "run.end_time=0.01",
            "coupling.max_iterations=2",
            "coupling.strict=true",
            "coupling.rel_tol=1e-8",
        ],
    );
    let s = text(&o);
    assert!(!o.status.success(), "{s}");
    let line = line_with(
        &s,
        &["did not converge in 2 iterations", "(strict iteration cap)"],
    )
    .unwrap_or_else(|| panic!("no strict-cap error line:\n{s}"));
    assert!(window_named(line).is_some(), "{line}");
    let summary = read_summary(&out);
    assert_eq!(summary["status"], "failed");
    // coupling.csv stays readable up to the failing window.
    let (header, _) = read_csv(&out.join("coupling.csv"));
    assert_eq!(header[0], "window");
}

#[test]
fn explicit_coupling_is_unstable_where_aitken_converges() {
    // A light plate (rho_s/rho_f = 0.1) with 2 ms windows: the added mass dominates.
    let dir = scratch_dir("explicit");
    let sets = |scheme: &'static str| {
        [
            "run.end_time=0.024",
            "solid.density=100",
            "coupling.window=0.002",
            scheme,
        ]
    };
    let e = dir.join("explicit");
    let o = run_case("cases/fsi3.toml", &e, &sets("coupling.scheme=explicit"));
    let s = text(&o);
    assert!(!o.status.success(), "the explicit run survived:\n{s}");
    let diagnosis = ["blow-up", "diverged", "not finite", "unstable"];
    let line = s
        .lines()
        .find(|l| window_named(l).is_some() && diagnosis.iter().any(|d| l.contains(d)))
        .unwrap_or_else(|| panic!("no error line with a window and a diagnosis in:\n{s}"));
    eprintln!("explicit: {line}");
    assert_eq!(read_summary(&e)["status"], "failed");
    let a = dir.join("aitken");
    let o = run_case("cases/fsi3.toml", &a, &sets("coupling.scheme=aitken"));
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(read_summary(&a)["status"], "ok");
}

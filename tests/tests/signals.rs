//! SIGINT/SIGTERM/SIGHUP: `fsi run` stops all processes cleanly. A coupled run finishes its current
//! window, writes a checkpoint, lets both participants finish, writes `summary.json` with
//! status "interrupted" and exits with 130 and the command that resumes it; nothing is left
//! behind (processes, shared memory). The terminal's Ctrl-C reaches the whole foreground
//! process group, so the tests send SIGINT to the group, as a terminal does: the participants
//! run in groups of their own and must not die first.

use std::os::unix::process::CommandExt;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use fsi_tests::{
    fsi_exe, processes_mentioning, read_summary, repo_root, run_fsi, scratch_dir, text,
};

const LIMIT: Duration = Duration::from_secs(300);

/// Starts `fsi ARGS` as the leader of a new process group (like a shell job).
fn start(args: &[&str]) -> Child {
    command(args).spawn().unwrap()
}

fn command(args: &[&str]) -> Command {
    let mut c = Command::new(fsi_exe());
    c.args(args)
        .current_dir(repo_root())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .process_group(0);
    c
}

/// As [`start`], with SIGHUP at its default disposition in the child: a test harness started
/// under `nohup` would otherwise pass on "ignore", which `fsi` keeps on purpose.
fn start_with_default_sighup(args: &[&str]) -> Child {
    use std::os::unix::process::CommandExt;
    let mut c = command(args);
    // SAFETY: signal() is async-signal-safe, as pre_exec requires.
    unsafe {
        c.pre_exec(|| {
            libc::signal(libc::SIGHUP, libc::SIG_DFL);
            Ok(())
        });
    }
    c.spawn().unwrap()
}

fn rows(p: &Path) -> usize {
    std::fs::read_to_string(p)
        .map(|t| t.lines().count().saturating_sub(1))
        .unwrap_or(0)
}

fn wait_for_rows(child: &mut Child, probes: &Path, n: usize) {
    let start = Instant::now();
    while rows(probes) < n {
        assert!(child.try_wait().unwrap().is_none(), "the run ended early");
        assert!(start.elapsed() < LIMIT, "the run did not start");
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn signal(target: &str, sig: &str) {
    let ok = Command::new("kill")
        .args([sig, "--", target])
        .status()
        .unwrap()
        .success();
    assert!(ok, "kill {sig} {target} failed");
}

/// Waits (at most `limit`) for the child and returns (exit code, stdout + stderr).
fn wait_exit(child: Child, limit: Duration) -> (Option<i32>, String) {
    let start = Instant::now();
    let mut child = child;
    loop {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        assert!(
            start.elapsed() < limit,
            "fsi did not stop within {limit:?} of the signal"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let o = child.wait_with_output().unwrap();
    (o.status.code(), text(&o))
}

fn assert_nothing_left(run_dir: &Path) {
    let needle = run_dir.to_str().unwrap().to_owned();
    let deadline = Instant::now() + Duration::from_secs(10);
    loop {
        let left = processes_mentioning(&needle);
        if left.is_empty() {
            break;
        }
        assert!(Instant::now() < deadline, "processes left behind: {left:?}");
        std::thread::sleep(Duration::from_millis(100));
    }
    let stale = shared_memory_of(run_dir);
    assert!(
        stale.is_empty(),
        "stale shared memory of the run: {stale:?}"
    );
}

/// The run's iceoryx2 files (ports, services, nodes, data segments) in /dev/shm and
/// /tmp/iceoryx2, by the run id that log.txt names; iceoryx2's global management segment,
/// which stays after a clean end too, is not counted.
fn shared_memory_of(run_dir: &Path) -> Vec<String> {
    let log = std::fs::read_to_string(run_dir.join("log.txt")).unwrap();
    let run_id = log
        .split(", run ")
        .nth(1)
        .and_then(|s| s.split_whitespace().next())
        .expect("log.txt names the run id")
        .to_owned();
    let mut found = Vec::new();
    let mut visit = vec![
        std::path::PathBuf::from("/dev/shm"),
        std::path::PathBuf::from("/tmp/iceoryx2"),
    ];
    while let Some(dir) = visit.pop() {
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if e.file_type().is_ok_and(|t| t.is_dir()) {
                visit.push(e.path());
            } else if name.contains(&run_id) && !name.ends_with(".global_mgmt") {
                found.push(e.path().display().to_string());
            }
        }
    }
    found
}

fn coupled_args(out: &Path) -> Vec<String> {
    [
        "run",
        "cases/fsi3.toml",
        "--threads",
        "1",
        "--set",
        "run.end_time=0.012",
        "--out",
        out.to_str().unwrap(),
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}

#[test]
fn ctrl_c_stops_a_coupled_run_with_a_checkpoint_and_the_resumed_run_matches() {
    let dir = scratch_dir("sigint");
    let reference = dir.join("reference");
    let args = coupled_args(&reference);
    let o = run_fsi(&args.iter().map(String::as_str).collect::<Vec<_>>(), LIMIT);
    assert!(o.status.success(), "{}", text(&o));

    let out = dir.join("run");
    let args = coupled_args(&out);
    let mut child = start(&args.iter().map(String::as_str).collect::<Vec<_>>());
    wait_for_rows(&mut child, &out.join("probes.csv"), 4);
    assert!(
        !shared_memory_of(&out).is_empty(),
        "the shared-memory check does not see the running run"
    );
    // Ctrl-C in a terminal: SIGINT to the whole foreground process group.
    signal(&format!("-{}", child.id()), "-INT");
    let (code, said) = wait_exit(child, Duration::from_secs(30));
    assert_eq!(code, Some(130), "{said}");
    assert!(said.contains("fsi run --resume"), "{said}");
    let s = read_summary(&out);
    assert_eq!(s["status"], "interrupted", "{s}");
    assert!(s["error"].as_str().unwrap().contains("--resume"), "{s}");
    let windows = s["coupling"]["windows"].as_u64().unwrap();
    assert!((1..24).contains(&windows), "{s}");
    assert_eq!(
        rows(&out.join("probes.csv")) as u64,
        windows,
        "probes flushed"
    );
    assert!(out.join("checkpoint/coupler.bin").is_file());
    let log = std::fs::read_to_string(out.join("log.txt")).unwrap();
    assert!(
        !log.lines().any(|l| l.contains("] error:")),
        "a process failed:\n{log}"
    );
    assert_nothing_left(&out);

    let o = run_fsi(
        &["run", "--resume", out.to_str().unwrap(), "--threads", "1"],
        LIMIT,
    );
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(read_summary(&out)["status"], "ok");
    for f in ["probes.csv", "coupling.csv"] {
        assert!(
            std::fs::read(out.join(f)).unwrap() == std::fs::read(reference.join(f)).unwrap(),
            "{f}: interrupted + resumed differs from the uninterrupted run"
        );
    }
    assert_nothing_left(&out);
}

#[test]
fn sigterm_to_fsi_alone_stops_the_coupled_run_cleanly() {
    signal_to_fsi_alone_stops_the_coupled_run_cleanly("-TERM", "sigterm");
}

/// SIGHUP (the terminal closed) is handled like SIGTERM when it is not ignored (the child
/// starts with the default disposition; under `nohup` it stays ignored, see
/// coupler/src/signals.rs).
#[test]
fn sighup_to_fsi_alone_stops_the_coupled_run_cleanly() {
    signal_to_fsi_alone_stops_the_coupled_run_cleanly("-HUP", "sighup");
}

fn signal_to_fsi_alone_stops_the_coupled_run_cleanly(sig: &str, name: &str) {
    let out = scratch_dir(name).join("run");
    let args = coupled_args(&out);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let mut child = start_with_default_sighup(&args);
    wait_for_rows(&mut child, &out.join("probes.csv"), 3);
    signal(&child.id().to_string(), sig);
    let (code, said) = wait_exit(child, Duration::from_secs(30));
    assert_eq!(code, Some(130), "{said}");
    assert_eq!(read_summary(&out)["status"], "interrupted");
    assert!(out.join("checkpoint/coupler.bin").is_file());
    assert_nothing_left(&out);
}

#[test]
fn ctrl_c_stops_a_single_participant_run() {
    // CSM3 (solid only) for 10 s of simulated time: long enough to be interrupted.
    let out = scratch_dir("sigint-solid").join("run");
    let mut child = start(&[
        "run",
        "cases/csm3.toml",
        "--threads",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    wait_for_rows(&mut child, &out.join("probes.csv"), 3);
    signal(&format!("-{}", child.id()), "-INT");
    let (code, said) = wait_exit(child, Duration::from_secs(30));
    assert_eq!(code, Some(130), "{said}");
    assert!(said.contains("interrupted"), "{said}");
    let s = read_summary(&out);
    assert_eq!(s["status"], "interrupted", "{s}");
    assert!(s["sim_time_s"].as_f64().unwrap() > 0.0, "{s}");
    // the participant itself wrote it, on fsi's SIGTERM, with its solver details
    assert!(s["solid_fem"]["newton_iterations"].is_number(), "{s}");
    assert!(
        s["error"]
            .as_str()
            .unwrap()
            .contains("interrupted by a signal"),
        "{s}"
    );
    let needle = out.to_str().unwrap().to_owned();
    let deadline = Instant::now() + Duration::from_secs(10);
    while !processes_mentioning(&needle).is_empty() {
        assert!(Instant::now() < deadline, "processes left behind");
        std::thread::sleep(Duration::from_millis(100));
    }
}

/// `fsi run` of CFD2 to 0.2 s at one thread into `out`, checkpoints every 0.05 s, started as
/// [`start`] does.
fn start_fluid(out: &Path) -> Child {
    let out = out.to_str().unwrap();
    start(&[
        "run",
        "cases/cfd2.toml",
        "--threads",
        "1",
        "--set",
        "run.end_time=0.2",
        "--set",
        "run.probe_interval=0.002",
        "--set",
        "run.checkpoint_interval=0.05",
        "--set",
        "run.output_interval=0.1",
        "--out",
        out,
    ])
}

/// `fsi run --resume out` completes, and the run directory then holds what the uninterrupted
/// run `reference` wrote, byte for byte.
fn resume_matches(reference: &Path, out: &Path, how: &str) {
    let o = run_fsi(
        &["run", "--resume", out.to_str().unwrap(), "--threads", "1"],
        LIMIT,
    );
    assert!(o.status.success(), "{how}: {}", text(&o));
    assert!(text(&o).contains("resuming"), "{how}: {}", text(&o));
    let s = read_summary(out);
    assert_eq!(s["status"], "ok", "{how}: {s}");
    assert_eq!(
        s["fluid"]["steps"],
        read_summary(reference)["fluid"]["steps"],
        "{how}: {s}"
    );
    for f in [
        "probes.csv",
        "vtk/fluid.pvd",
        "vtk/walls.pvd",
        "vtk/fluid_000001.vtp",
    ] {
        let a = std::fs::read(reference.join(f)).unwrap();
        let b = std::fs::read(out.join(f)).unwrap();
        assert!(
            a == b,
            "{f}: {how} + resumed differs from the uninterrupted run"
        );
    }
}

#[test]
fn a_fluid_only_run_stopped_by_ctrl_c_or_killed_resumes_to_the_uninterrupted_result() {
    let dir = scratch_dir("resume-fluid");
    let reference = dir.join("reference");
    let (code, said) = wait_exit(start_fluid(&reference), LIMIT);
    assert_eq!(code, Some(0), "{said}");

    // Ctrl-C: the fluid writes a checkpoint where it stops, and an interrupted summary
    let out = dir.join("interrupted");
    let mut child = start_fluid(&out);
    wait_for_rows(&mut child, &out.join("probes.csv"), 12);
    signal(&format!("-{}", child.id()), "-INT");
    let (code, said) = wait_exit(child, Duration::from_secs(30));
    assert_eq!(code, Some(130), "{said}");
    assert!(said.contains("fsi run --resume"), "{said}");
    let s = read_summary(&out);
    assert_eq!(s["status"], "interrupted", "{s}");
    assert!(
        s["error"].as_str().unwrap().contains("fsi run --resume"),
        "{s}"
    );
    assert!(
        s["fluid_sph"]["params"].is_object(),
        "the participant's summary: {s}"
    );
    let t_stop = s["sim_time_s"].as_f64().unwrap();
    assert!(t_stop > 0.0 && t_stop < 0.2, "{s}");
    assert!(out.join("checkpoint/fluid-sph.bin").exists());
    resume_matches(&reference, &out, "interrupted");

    // kill -9 after the first periodic checkpoint (t = 0.05 s), with rows after it
    let out = dir.join("killed");
    let mut child = start_fluid(&out);
    wait_for_rows(&mut child, &out.join("probes.csv"), 35);
    assert!(out.join("checkpoint/fluid-sph.bin").exists());
    for (pid, _) in processes_mentioning(out.to_str().unwrap()) {
        let _ = Command::new("kill").args(["-9", &pid.to_string()]).status();
    }
    let _ = child.wait();
    assert!(
        !out.join("summary.json").exists(),
        "a killed run writes no summary"
    );
    resume_matches(&reference, &out, "killed");
    let log = std::fs::read_to_string(out.join("log.txt")).unwrap();
    assert!(log.contains("resume cfd2 at t = 0.05"), "{log}");
}

#[test]
fn resuming_a_run_without_a_checkpoint_is_refused_with_the_file_named() {
    let out = scratch_dir("resume-none").join("run");
    // checkpoints off: the run ends without one
    let o = run_fsi(
        &[
            "run",
            "cases/cfd2.toml",
            "--threads",
            "1",
            "--set",
            "run.end_time=0.004",
            "--set",
            "run.checkpoint_interval=0",
            "--out",
            out.to_str().unwrap(),
        ],
        LIMIT,
    );
    assert!(o.status.success(), "{}", text(&o));
    let o = run_fsi(&["run", "--resume", out.to_str().unwrap()], LIMIT);
    assert!(!o.status.success());
    let said = text(&o);
    assert!(said.contains("checkpoint/fluid-sph.bin"), "{said}");
}

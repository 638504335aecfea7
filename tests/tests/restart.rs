//! Restart of coupled runs: a run killed with `kill -9` after a checkpoint and resumed with
//! `fsi run --resume` ends with the same probes, coupling log and snapshots as an
//! uninterrupted run, bit for bit (same thread count: the fluid is deterministic for a given
//! number of threads); a changed case or a damaged checkpoint is refused with a message that
//! names the file; a finished run resumed with a later `run.end_time` ends as a run made to
//! that time from the start.
//!
//! Coarse FSI3 (Δx = 0.01, window 5e-4 s), 24 windows, one thread per participant.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use fsi_tests::{
    fsi_exe, processes_mentioning, read_csv, read_summary, repo_root, run_fsi, scratch_dir, text,
};

const LIMIT: Duration = Duration::from_secs(300);

/// 24 windows, checkpoints every 6, snapshots every 4.
const SETS: [&str; 3] = [
    "run.end_time=0.012",
    "run.checkpoint_interval=0.003",
    "run.output_interval=0.002",
];

fn run_args(out: &Path) -> Vec<String> {
    let mut args: Vec<String> = ["run", "cases/fsi3.toml", "--threads", "1", "--out"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    args.push(out.display().to_string());
    for s in SETS {
        args.push("--set".into());
        args.push(s.into());
    }
    args
}

/// [`run_args`] with another end time (the last `--set` of a key wins).
fn run_args_to(out: &Path, end_time: &str) -> Vec<String> {
    let mut args = run_args(out);
    args.push("--set".into());
    args.push(format!("run.end_time={end_time}"));
    args
}

fn run_full(out: &Path) {
    let args = run_args(out);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let o = run_fsi(&args, LIMIT);
    assert!(o.status.success(), "{}", text(&o));
}

fn resume(dir: &Path) -> std::process::Output {
    run_fsi(
        &["run", "--resume", dir.to_str().unwrap(), "--threads", "1"],
        LIMIT,
    )
}

fn wait_no_process_left(needle: &Path) {
    let needle = needle.to_str().unwrap().to_owned();
    let deadline = Instant::now() + Duration::from_secs(15);
    loop {
        let left = processes_mentioning(&needle);
        if left.is_empty() {
            return;
        }
        assert!(Instant::now() < deadline, "processes left behind: {left:?}");
        std::thread::sleep(Duration::from_millis(100));
    }
}

fn bytes(p: PathBuf) -> Vec<u8> {
    std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn rows(p: &Path) -> usize {
    std::fs::read_to_string(p)
        .map(|t| t.lines().count().saturating_sub(1))
        .unwrap_or(0)
}

#[test]
fn a_run_killed_after_a_checkpoint_resumes_to_the_same_results_bit_for_bit() {
    let dir = scratch_dir("restart-kill");
    let reference = dir.join("reference");
    run_full(&reference);

    // The same run, killed with SIGKILL once a checkpoint exists and a few windows more have
    // been written after it (those must be cut off again on resume).
    let victim = dir.join("victim");
    let mut child = Command::new(fsi_exe())
        .args(run_args(&victim))
        .current_dir(repo_root())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let committed = victim.join("checkpoint/coupler.bin");
    let start = Instant::now();
    loop {
        if committed.is_file() && rows(&victim.join("probes.csv")) >= 9 {
            break;
        }
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended before it could be killed"
        );
        assert!(start.elapsed() < LIMIT, "no checkpoint written");
        std::thread::sleep(Duration::from_millis(10));
    }
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    let written = rows(&victim.join("probes.csv"));
    assert!(written < 24, "killed too late: {written} windows were done");
    // The participants notice that their coupler is gone and exit on their own.
    wait_no_process_left(&victim);

    let o = resume(&victim);
    assert!(o.status.success(), "{}", text(&o));
    let s = read_summary(&victim);
    assert_eq!(s["status"], "ok", "{s}");
    assert_eq!(s["restart"]["resumed"], 1, "{s}");
    assert_eq!(s["coupling"]["windows"], 24, "{s}");
    let r = read_summary(&reference);
    assert_eq!(s["fluid"]["steps"], r["fluid"]["steps"]);
    assert_eq!(
        s["coupling"]["iterations_mean"],
        r["coupling"]["iterations_mean"]
    );
    // The timing split covers both segments: the requests up to the checkpoint (saved in it)
    // plus those after the resume are the uninterrupted run's, and the wall time is the sum.
    assert_eq!(s["timing"]["calls"], r["timing"]["calls"], "{s}");
    let before = s["restart"]["wall_time_before_s"].as_f64().unwrap();
    let wall = s["timing"]["wall_s"].as_f64().unwrap();
    assert!(before > 0.0 && wall > before, "{s}");
    assert_eq!(s["wall_time_s"], s["timing"]["wall_s"], "{s}");
    // The coupler's own split (send, wait, work) covers the last segment only: all of the
    // uninterrupted run's loop, part of the resumed one's.
    let segment = |s: &serde_json::Value, key: &str| s["timing"]["segment"][key].as_f64().unwrap();
    let loop_s = |s: &serde_json::Value| s["timing"]["loop_s"].as_f64().unwrap();
    for run in [&s, &r] {
        let (send, wait) = (segment(run, "send_s"), segment(run, "reply_wait_s"));
        assert!(send > 0.0 && wait > 0.0, "{run}");
        assert!(send + wait <= segment(run, "loop_s"), "{run}");
    }
    assert!((segment(&r, "loop_s") - loop_s(&r)).abs() < 0.05, "{r}");
    assert!(segment(&s, "loop_s") < loop_s(&s), "{s}");
    for f in [
        "probes.csv",
        "coupling.csv",
        "coupling_iterations.csv",
        "vtk/fluid.pvd",
        "vtk/plate.pvd",
        // The last snapshot (t = 0.010 s) was written after the resume.
        "vtk/plate_000005.vtu",
        "vtk/fluid_000005.vtp",
    ] {
        assert!(
            bytes(victim.join(f)) == bytes(reference.join(f)),
            "{f} differs from the uninterrupted run"
        );
    }
    let (_, p) = read_csv(&victim.join("probes.csv"));
    assert_eq!(p.len(), 24);
    // One generation is kept.
    let files: Vec<String> = std::fs::read_dir(victim.join("checkpoint"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(files.len(), 3, "{files:?}");
    wait_no_process_left(&victim);
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let target = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &target);
        } else {
            std::fs::copy(e.path(), target).unwrap();
        }
    }
}

fn flip_a_byte(p: &Path) {
    let mut b = std::fs::read(p).unwrap();
    let at = b.len() - 10;
    b[at] ^= 0x40;
    std::fs::write(p, b).unwrap();
}

#[test]
fn a_changed_case_or_a_damaged_checkpoint_is_refused_naming_the_file() {
    let dir = scratch_dir("restart-bad");
    let base = dir.join("base");
    // 8 windows, one checkpoint at window 4.
    let o = run_fsi(
        &[
            "run",
            "cases/fsi3.toml",
            "--threads",
            "1",
            "--out",
            base.to_str().unwrap(),
            "--set",
            "run.end_time=0.004",
            "--set",
            "run.checkpoint_interval=0.002",
        ],
        LIMIT,
    );
    assert!(o.status.success(), "{}", text(&o));
    assert!(base.join("checkpoint/fluid-sph-00000004.bin").is_file());

    let refused = |tag: &str, damage: &dyn Fn(&Path), fragments: &[&str]| {
        let d = dir.join(tag);
        copy_dir(&base, &d);
        damage(&d);
        let o = resume(&d);
        let t = text(&o);
        assert!(!o.status.success(), "{tag}: resumed anyway:\n{t}");
        for f in fragments {
            assert!(t.contains(f), "{tag}: {f:?} not in:\n{t}");
        }
        wait_no_process_left(&d);
    };
    refused(
        "changed-case",
        &|d| {
            let p = d.join("case.toml");
            let c = std::fs::read_to_string(&p).unwrap();
            let changed = c.replacen("rel_tol = 0.0001", "rel_tol = 0.001", 1);
            assert_ne!(c, changed, "case.toml has no rel_tol = 0.0001");
            std::fs::write(p, changed).unwrap();
        },
        &["checkpoint/coupler.bin", "the case was changed"],
    );
    refused(
        "damaged-coupler",
        &|d| flip_a_byte(&d.join("checkpoint/coupler.bin")),
        &["checkpoint/coupler.bin", "damaged"],
    );
    refused(
        "damaged-fluid",
        &|d| flip_a_byte(&d.join("checkpoint/fluid-sph-00000004.bin")),
        &["fluid-sph-00000004.bin", "damaged"],
    );
    refused(
        "missing-solid",
        &|d| std::fs::remove_file(d.join("checkpoint/solid-fem-00000004.bin")).unwrap(),
        &["solid-fem-00000004.bin"],
    );
    refused(
        "no-checkpoint",
        &|d| std::fs::remove_dir_all(d.join("checkpoint")).unwrap(),
        &["coupler.bin"],
    );
}

#[test]
fn a_finished_run_resumed_with_a_later_end_time_ends_as_a_run_made_to_that_time() {
    let dir = scratch_dir("restart-extend");
    let reference = dir.join("reference");
    run_full(&reference);

    // 15 windows: the last checkpoint is at window 12 (t = 0.006 s), so the resume also cuts
    // off the three windows logged after it.
    let short = dir.join("short");
    let args = run_args_to(&short, "0.0075");
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let o = run_fsi(&args, LIMIT);
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(read_summary(&short)["coupling"]["windows"], 15);
    assert_eq!(rows(&short.join("probes.csv")), 15);

    // Refused, and nothing touched: another key, an end time before the checkpoint.
    let case_before = bytes(short.join("case.toml"));
    let checkpoint_before = bytes(short.join("checkpoint/coupler.bin"));
    let short_s = short.to_str().unwrap();
    for (set, fragments) in [
        (
            "coupling.rel_tol=0.001",
            &["`coupling.rel_tol`", "only change run.end_time"][..],
        ),
        (
            "run.end_time=0.005",
            &["t = 0.006 s", "checkpoint/coupler.bin", "must be later"][..],
        ),
    ] {
        let o = run_fsi(&["run", "--resume", short_s, "--set", set], LIMIT);
        let t = text(&o);
        assert!(!o.status.success(), "{set}: resumed anyway:\n{t}");
        for f in fragments {
            assert!(t.contains(f), "{set}: {f:?} not in:\n{t}");
        }
        assert!(bytes(short.join("case.toml")) == case_before, "{set}");
        assert!(
            bytes(short.join("checkpoint/coupler.bin")) == checkpoint_before,
            "{set}"
        );
    }

    let o = run_fsi(
        &[
            "run",
            "--resume",
            short_s,
            "--threads",
            "1",
            "--set",
            "run.end_time=0.012",
        ],
        LIMIT,
    );
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        text(&o).contains("run.end_time 0.0075 -> 0.012"),
        "{}",
        text(&o)
    );
    let s = read_summary(&short);
    assert_eq!(s["status"], "ok", "{s}");
    assert_eq!(s["restart"]["resumed"], 1, "{s}");
    assert_eq!(s["coupling"]["windows"], 24, "{s}");
    // The case as run is now the reference's, and so is everything the run wrote.
    for f in [
        "case.toml",
        "probes.csv",
        "coupling.csv",
        "coupling_iterations.csv",
        "vtk/fluid.pvd",
        "vtk/plate.pvd",
        "vtk/fluid_000005.vtp",
        "vtk/plate_000005.vtu",
    ] {
        assert!(
            bytes(short.join(f)) == bytes(reference.join(f)),
            "{f} differs from the run made to 0.012 s"
        );
    }
    let log = String::from_utf8_lossy(&bytes(short.join("log.txt"))).into_owned();
    assert!(log.contains("[fsi] extended from its last checkpoint: run.end_time 0.0075 -> 0.012"));
    wait_no_process_left(&short);
}

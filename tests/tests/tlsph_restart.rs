//! Restart with the SPH plate: a coupled run with `--solid sph` killed with `kill -9` after a
//! checkpoint and resumed with `fsi run --resume` ends with the same probes, coupling log and
//! plate snapshots as an uninterrupted run, bit for bit (one thread per participant).
//!
//! Coarse FSI3 (Δx = 0.01, window 5e-4 s), 24 windows, the TLSPH plate at 5 particles across.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use fsi_tests::{
    fsi_exe, processes_mentioning, read_summary, repo_root, run_fsi, scratch_dir, text,
};

const LIMIT: Duration = Duration::from_secs(300);

fn run_args(out: &Path) -> Vec<String> {
    let mut args: Vec<String> = [
        "run",
        "cases/fsi3.toml",
        "--solid",
        "sph",
        "--threads",
        "1",
        "--set",
        "run.end_time=0.012",
        "--set",
        "run.checkpoint_interval=0.003",
        "--set",
        "run.output_interval=0.002",
        "--out",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    args.push(out.display().to_string());
    args
}

fn rows(p: &Path) -> usize {
    std::fs::read_to_string(p)
        .map(|t| t.lines().count().saturating_sub(1))
        .unwrap_or(0)
}

fn bytes(p: PathBuf) -> Vec<u8> {
    std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn an_sph_plate_run_killed_after_a_checkpoint_resumes_bit_for_bit() {
    let dir = scratch_dir("tlsph-restart");
    let reference = dir.join("reference");
    let args = run_args(&reference);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let o = run_fsi(&args, LIMIT);
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(read_summary(&reference)["solid"]["particles"], 355);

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
    while !(committed.is_file() && rows(&victim.join("probes.csv")) >= 9) {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended before it could be killed"
        );
        assert!(start.elapsed() < LIMIT, "no checkpoint written");
        std::thread::sleep(Duration::from_millis(10));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(rows(&victim.join("probes.csv")) < 24, "killed too late");
    assert!(
        victim.join("checkpoint").read_dir().unwrap().any(|e| e
            .unwrap()
            .file_name()
            .to_string_lossy()
            .starts_with("solid-sph-")),
        "no SPH-plate restart file"
    );
    let deadline = Instant::now() + Duration::from_secs(15);
    while !processes_mentioning(victim.to_str().unwrap()).is_empty() {
        assert!(Instant::now() < deadline, "processes left behind");
        std::thread::sleep(Duration::from_millis(100));
    }

    let o = run_fsi(
        &[
            "run",
            "--resume",
            victim.to_str().unwrap(),
            "--threads",
            "1",
        ],
        LIMIT,
    );
    assert!(o.status.success(), "{}", text(&o));
    let s = read_summary(&victim);
    assert_eq!(s["status"], "ok", "{s}");
    assert_eq!(s["restart"]["resumed"], 1, "{s}");
    for f in [
        "probes.csv",
        "coupling.csv",
        "coupling_iterations.csv",
        "vtk/plate.pvd",
        "vtk/plate_000005.vtp",
    ] {
        assert!(
            bytes(victim.join(f)) == bytes(reference.join(f)),
            "{f} differs from the uninterrupted run"
        );
    }
}

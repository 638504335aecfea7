//! SIGINT/SIGTERM end a standalone fluid run after its current step with the outputs flushed and
//! an `interrupted` summary, also when the run was started in the background by a
//! non-interactive shell (which starts it with SIGINT ignored).

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn scratch(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("fluid_sph_sig_{tag}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d.join("run")
}

fn probe_rows(p: &Path) -> usize {
    std::fs::read_to_string(p)
        .map(|t| t.lines().count().saturating_sub(1))
        .unwrap_or(0)
}

/// Starts `fluid-sph run` on CFD2 through `sh` with SIGINT set to "ignore" (as `cmd &` in a
/// script does), waits for ten probe rows, sends `sig` and returns (exit code, stderr).
fn interrupt(out: &Path, sig: &str) -> (Option<i32>, String) {
    let exe = env!("CARGO_BIN_EXE_fluid-sph");
    let case = fsi_cases::bundled_case_path("cfd2");
    let script = format!(
        "trap '' INT; exec '{exe}' run '{}' --out '{}' --threads 1 --no-vtk --quiet \
         --set run.end_time=5 --set run.probe_interval=0.002",
        case.display(),
        out.display()
    );
    let mut child = Command::new("sh")
        .args(["-c", &script])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while probe_rows(&out.join("probes.csv")) < 10 {
        assert!(child.try_wait().unwrap().is_none(), "the run ended early");
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "the run did not start"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let ok = Command::new("kill")
        .args([sig, &child.id().to_string()])
        .status()
        .unwrap()
        .success();
    assert!(ok, "kill {sig} failed");
    let sent = Instant::now();
    while child.try_wait().unwrap().is_none() {
        assert!(
            sent.elapsed() < Duration::from_secs(30),
            "fluid-sph did not stop within 30 s of {sig}"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let o = child.wait_with_output().unwrap();
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

fn check_interrupted(out: &Path, code: Option<i32>, said: &str) {
    assert_eq!(code, Some(130), "{said}");
    assert!(said.contains("interrupted by a signal"), "{said}");
    let text = std::fs::read_to_string(out.join("summary.json")).unwrap();
    let s: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(s["status"], "interrupted", "{s}");
    let t = s["sim_time_s"].as_f64().unwrap();
    assert!(t > 0.0 && t < 5.0, "{s}");
    assert!(s["fluid"]["steps"].as_u64().unwrap() > 0, "{s}");
    assert!(s["drag"].is_number() || s["drag"].is_object(), "{s}");
    assert!(!text.contains("NaN"));
    // the probes end at the time the summary gives (nothing written after the stop)
    let probes = std::fs::read_to_string(out.join("probes.csv")).unwrap();
    let last_t: f64 = probes
        .lines()
        .last()
        .and_then(|l| l.split(',').next())
        .and_then(|v| v.parse().ok())
        .unwrap();
    assert!(
        last_t <= t + 1e-12,
        "probes at {last_t} s after the stop at {t} s"
    );
    let log = std::fs::read_to_string(out.join("log.txt")).unwrap();
    assert!(log.contains("interrupted by a signal"), "{log}");
}

#[test]
fn sigint_stops_a_background_run_with_an_interrupted_summary() {
    let out = scratch("int");
    let (code, said) = interrupt(&out, "-INT");
    check_interrupted(&out, code, &said);
}

#[test]
fn sigterm_stops_a_run_with_an_interrupted_summary() {
    let out = scratch("term");
    let (code, said) = interrupt(&out, "-TERM");
    check_interrupted(&out, code, &said);
}

/// `fluid-sph run` on CFD2 to 0.2 s (one thread, a probe row every 2 ms, a checkpoint every
/// 0.05 s) into `out`, through `sh` with SIGINT ignored as a script's `cmd &` has it.
fn start_short_cfd2(out: &Path) -> std::process::Child {
    let exe = env!("CARGO_BIN_EXE_fluid-sph");
    let case = fsi_cases::bundled_case_path("cfd2");
    let script = format!(
        "trap '' INT; exec '{exe}' run '{}' --out '{}' --threads 1 --no-vtk --quiet \
         --set run.end_time=0.2 --set run.probe_interval=0.002 \
         --set run.checkpoint_interval=0.05",
        case.display(),
        out.display()
    );
    Command::new("sh")
        .args(["-c", &script])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

fn finish(child: std::process::Child) -> (Option<i32>, String) {
    let o = child.wait_with_output().unwrap();
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

fn summary(out: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap()
}

/// The continued run `out` ends `ok` with the drag and the step count of `reference`, the
/// same run made in one go.
fn assert_summary_as_the_reference(out: &Path, reference: &Path) {
    let (a, b) = (summary(out), summary(reference));
    assert_eq!(a["status"], "ok", "{a}");
    assert_eq!(a["drag"], b["drag"]);
    assert_eq!(a["fluid"]["steps"], b["fluid"]["steps"]);
}

#[test]
fn a_run_stopped_by_ctrl_c_continues_with_resume_to_the_uninterrupted_result() {
    let dir = scratch("resume");
    let reference = dir.with_file_name("reference");
    let (code, said) = finish(start_short_cfd2(&reference));
    assert_eq!(code, Some(0), "{said}");

    let out = dir.with_file_name("interrupted");
    let mut child = start_short_cfd2(&out);
    let start = Instant::now();
    while probe_rows(&out.join("probes.csv")) < 12 {
        assert!(child.try_wait().unwrap().is_none(), "the run ended early");
        assert!(start.elapsed() < Duration::from_secs(120), "no progress");
        std::thread::sleep(Duration::from_millis(10));
    }
    let ok = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap()
        .success();
    assert!(ok);
    let (code, said) = finish(child);
    assert_eq!(code, Some(130), "{said}");
    let command = format!("fluid-sph run --resume {}", out.display());
    assert!(said.contains(&command), "{said}");
    let s = summary(&out);
    assert_eq!(s["status"], "interrupted", "{s}");
    assert!(s["error"].as_str().unwrap().contains(&command), "{s}");
    let t_stop = s["sim_time_s"].as_f64().unwrap();
    assert!(t_stop > 0.0 && t_stop < 0.2, "{s}");
    assert!(out.join("checkpoint/fluid-sph.bin").exists());

    let o = Command::new(env!("CARGO_BIN_EXE_fluid-sph"))
        .args(["run", "--resume", out.to_str().unwrap(), "--threads", "1"])
        .args(["--no-vtk", "--quiet"])
        .output()
        .unwrap();
    let said = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{said}");
    let probes = |d: &Path| std::fs::read(d.join("probes.csv")).unwrap();
    assert!(
        probes(&out) == probes(&reference),
        "the resumed probes.csv differs from the uninterrupted run's"
    );
    assert_summary_as_the_reference(&out, &reference);
    let log = std::fs::read_to_string(out.join("log.txt")).unwrap();
    assert!(
        log.contains(&format!("resume cfd2 at t = {t_stop}")),
        "{log}"
    );
}

/// `fluid-sph run` on CFD2 as [`start_short_cfd2`], to `end_time`, waited for.
fn short_cfd2_to(out: &Path, end_time: &str) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_fluid-sph"))
        .arg("run")
        .arg(fsi_cases::bundled_case_path("cfd2"))
        .arg("--out")
        .arg(out)
        .args(["--threads", "1", "--no-vtk", "--quiet"])
        .args(["--set", &format!("run.end_time={end_time}")])
        .args(["--set", "run.probe_interval=0.002"])
        .args(["--set", "run.checkpoint_interval=0.05"])
        .output()
        .unwrap()
}

#[test]
fn a_finished_run_resumed_with_a_later_end_time_ends_as_a_run_made_to_that_time() {
    let dir = scratch("extend");
    let reference = dir.with_file_name("reference");
    let o = short_cfd2_to(&reference, "0.2");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // To 0.13 s: its last checkpoint is at 0.1 s, so the resume also cuts off about 15 probe rows.
    let out = dir.with_file_name("short");
    let o = short_cfd2_to(&out, "0.13");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let read = |p: PathBuf| std::fs::read(p).unwrap();
    let resume = |set: &str| {
        Command::new(env!("CARGO_BIN_EXE_fluid-sph"))
            .args(["run", "--resume", out.to_str().unwrap(), "--set", set])
            .args(["--threads", "1", "--no-vtk", "--quiet"])
            .output()
            .unwrap()
    };

    // Refusals touch nothing.
    let (case, restart) = (
        read(out.join("case.toml")),
        read(out.join("checkpoint/fluid-sph.bin")),
    );
    for (set, says) in [
        ("fluid.dx=0.005", "may only change run.end_time"),
        (
            "run.end_time=0.05",
            "the run's last checkpoint is at t = 0.1",
        ),
    ] {
        let o = resume(set);
        let said = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "--set {set} was accepted: {said}");
        assert!(said.contains(says), "--set {set}: {said}");
        assert!(
            read(out.join("case.toml")) == case,
            "--set {set} changed case.toml"
        );
        assert!(
            read(out.join("checkpoint/fluid-sph.bin")) == restart,
            "--set {set} changed the restart file"
        );
    }

    let o = resume("run.end_time=0.2");
    let said = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{said}");
    for f in ["case.toml", "probes.csv"] {
        assert!(
            read(out.join(f)) == read(reference.join(f)),
            "{f} of the extended run differs from the run made to 0.2 s"
        );
    }
    assert_summary_as_the_reference(&out, &reference);
    let log = std::fs::read_to_string(out.join("log.txt")).unwrap();
    // (the checkpoint is at the first step that reaches 0.1 s)
    assert!(
        log.lines()
            .any(|l| l.contains("extended from its checkpoint at t = 0.100")
                && l.ends_with("s: run.end_time 0.13 -> 0.2")),
        "{log}"
    );
}

#[test]
fn resume_without_a_checkpoint_is_refused_naming_the_file() {
    let out = scratch("resume-none");
    let exe = env!("CARGO_BIN_EXE_fluid-sph");
    let case = fsi_cases::bundled_case_path("cfd2");
    let o = Command::new(exe)
        .args([
            "run",
            case.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .args(["--threads", "1", "--no-vtk", "--quiet"])
        .args([
            "--set",
            "run.end_time=0.004",
            "--set",
            "run.checkpoint_interval=0",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = Command::new(exe)
        .args(["run", "--resume", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(!o.status.success());
    let said = String::from_utf8_lossy(&o.stderr);
    assert!(said.contains("checkpoint/fluid-sph.bin"), "{said}");
    // a case and --resume together are refused by the argument parser
    let o = Command::new(exe)
        .args([
            "run",
            case.to_str().unwrap(),
            "--resume",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(!o.status.success());
}

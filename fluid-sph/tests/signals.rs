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

//! Helpers for the integration tests in `tests/tests/`: locate (and build, once) the `fsi`
//! binary, make scratch directories, run commands with a time limit.
//!
//! The tests drive the real `fsi` executable as a user would. Cargo only provides
//! `CARGO_BIN_EXE_*` for binaries of the same package, so [`fsi_exe`] builds the coupler's binary
//! with the same cargo and profile as the test run (a no-op when it is up to date).

#![warn(missing_docs)]

pub mod finite;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

/// The repository root (the workspace directory).
pub fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("tests/ lies inside the workspace")
        .to_path_buf()
}

/// The path of a case file in `cases/`.
pub fn case_path(name: &str) -> PathBuf {
    repo_root().join("cases").join(name)
}

/// The `fsi` executable, built on first use with this test run's profile.
///
/// The profile is read off the test binary's own path, `TARGET/<profile dir>/deps/<test>`
/// (`debug` is the dev profile, any other directory the profile of its name, such as `release`
/// or `ci`, see the workspace's Cargo.toml), so `cargo test --profile ci` tests an `fsi` built
/// with the same profile and in the same target directory.
pub fn fsi_exe() -> PathBuf {
    static EXE: OnceLock<PathBuf> = OnceLock::new();
    EXE.get_or_init(|| {
        let test_exe = std::env::current_exe().expect("the test binary knows its own path");
        let profile_dir = test_exe
            .parent()
            .and_then(Path::parent)
            .expect("test binaries lie in TARGET/<profile>/deps/")
            .to_path_buf();
        let profile = profile_dir
            .file_name()
            .and_then(|n| n.to_str())
            .expect("the profile directory has a UTF-8 name")
            .to_string();
        let target = profile_dir
            .parent()
            .expect("the profile directory lies in the target directory");
        // Every profile builds into the directory of its name, except the dev profile (`debug`).
        let profile = if profile == "debug" { "dev" } else { &profile };
        let mut cmd = Command::new(env!("CARGO"));
        cmd.args(["build", "--quiet", "-p", "fsi-coupler", "--bin", "fsi"]);
        cmd.args(["--profile", profile])
            .arg("--target-dir")
            .arg(target);
        cmd.current_dir(repo_root());
        let out = cmd.output().expect("cargo can be started");
        assert!(
            out.status.success(),
            "building fsi failed:\n{}",
            String::from_utf8_lossy(&out.stderr)
        );
        profile_dir.join("fsi")
    })
    .clone()
}

/// A fresh, empty scratch directory under the target directory, unique per call.
pub fn scratch_dir(tag: &str) -> PathBuf {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static COUNTER: AtomicUsize = AtomicUsize::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let dir = repo_root()
        .join("target")
        .join("test-scratch")
        .join(format!("{tag}-{}-{n}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch directory can be created");
    dir
}

/// Runs `fsi ARGS…` in the repository root and returns its output; panics if it runs longer
/// than `limit` (then it is killed).
pub fn run_fsi(args: &[&str], limit: Duration) -> Output {
    run_fsi_env(args, &[], limit)
}

/// Like [`run_fsi`], with extra environment variables.
pub fn run_fsi_env(args: &[&str], env: &[(&str, &str)], limit: Duration) -> Output {
    let mut cmd = Command::new(fsi_exe());
    cmd.args(args).current_dir(repo_root());
    for (k, v) in env {
        cmd.env(k, v);
    }
    cmd.stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped());
    let mut child = cmd.spawn().expect("fsi can be started");
    // Drain both pipes on their own threads so that a chatty child never blocks on a full pipe.
    let mut stdout = child.stdout.take().expect("piped stdout");
    let mut stderr = child.stderr.take().expect("piped stderr");
    let out_reader = std::thread::spawn(move || {
        let mut buf = Vec::new();
        let _ = std::io::Read::read_to_end(&mut stdout, &mut buf);
        buf
    });
    let err_reader = std::thread::spawn(move || {
        let mut buf = Vec::new();
        let _ = std::io::Read::read_to_end(&mut stderr, &mut buf);
        buf
    });
    let start = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().expect("fsi can be waited for") {
            break status;
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            panic!("fsi {args:?} ran longer than {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    Output {
        status,
        stdout: out_reader.join().unwrap_or_default(),
        stderr: err_reader.join().unwrap_or_default(),
    }
}

/// The first line of `text` that contains every one of `needles`. Checks on a message use it
/// rather than `text.contains`: a run's start and progress lines name the participants and the
/// windows too, so a check on the whole output could not fail.
pub fn line_with<'a>(text: &'a str, needles: &[&str]) -> Option<&'a str> {
    text.lines().find(|l| needles.iter().all(|n| l.contains(n)))
}

/// The window a coupling error names: N in its "window N (t = " (the coupler's
/// `CouplingError` messages), or `None` if the line names none.
pub fn window_named(line: &str) -> Option<u64> {
    line.match_indices("window ").find_map(|(i, m)| {
        let rest = &line[i + m.len()..];
        let digits = rest.len() - rest.trim_start_matches(|c: char| c.is_ascii_digit()).len();
        if digits > 0 && rest[digits..].starts_with(" (t = ") {
            rest[..digits].parse().ok()
        } else {
            None
        }
    })
}

/// Standard output and error of a command, joined, for messages and `contains` checks.
pub fn text(out: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
}

/// Reads a CSV file with a header line into (header, rows of numbers); empty cells are NaN.
pub fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap_or_default()
        .split(',')
        .map(str::to_owned)
        .collect();
    let rows = lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            l.split(',')
                .map(|c| c.trim().parse::<f64>().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    (header, rows)
}

/// Reads `summary.json` of a run directory.
pub fn read_summary(run_dir: &Path) -> serde_json::Value {
    let path = run_dir.join("summary.json");
    let text = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Process ids of the processes whose command line mentions `needle` (e.g. a run directory).
pub fn processes_mentioning(needle: &str) -> Vec<(u32, String)> {
    let mut found = Vec::new();
    let Ok(entries) = std::fs::read_dir("/proc") else {
        return found;
    };
    for e in entries.flatten() {
        let Some(pid) = e.file_name().to_str().and_then(|s| s.parse::<u32>().ok()) else {
            continue;
        };
        if pid == std::process::id() {
            continue;
        }
        let Ok(raw) = std::fs::read(e.path().join("cmdline")) else {
            continue;
        };
        let cmd = String::from_utf8_lossy(&raw).replace('\0', " ");
        if cmd.contains(needle) {
            found.push((pid, cmd));
        }
    }
    found
}

#[cfg(test)]
mod tests {
    use super::{line_with, window_named};

    #[test]
    fn the_window_is_read_from_a_coupling_error_and_not_from_a_progress_line() {
        let error = "Error: window 317 (t = 0.316000 s), iteration 1: participant `fluid-sph` \
                     has exited: signal: 9 (SIGKILL)";
        let progress =
            "fsi: t = 0.9020 s / 15 s, window 902 (2 it, res 1.2e-6), mean 2.13 it/window";
        assert_eq!(window_named(error), Some(317));
        assert_eq!(window_named(progress), None);
        assert_eq!(window_named("window (t = 1 s)"), None);
        let out =
            format!("fsi: running fsi2 (fluid-sph + solid-fem + coupler)\n{progress}\n{error}\n");
        assert_eq!(
            line_with(&out, &["participant `fluid-sph`", "has exited"]),
            Some(error)
        );
        assert_eq!(line_with(&out, &["fluid-sph", "window 9"]), None);
    }
}

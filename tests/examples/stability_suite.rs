//! Stability at the extremes (issue 7): runs FSI2 variants one after the other, each into its
//! own directory, and records for each whether it completed, stopped with a diagnosis, or
//! ended otherwise, plus the simulated time reached, the sub-iterations per window and a scan
//! of every output file for NaN/inf ([`fsi_tests::finite::scan_run_dir`]).
//!
//! ```sh
//! cargo run --release -p fsi-tests --example stability_suite -- --out /work/val/report/stability
//! cargo run --release -p fsi-tests --example stability_suite -- --out DIR --table   # markdown
//! ```
//!
//! Options: `--only a,b` runs only the named variants, `--wall-limit S` (default 420) stops a
//! variant with SIGINT after S wall seconds (it then writes its summary as `interrupted`),
//! `--end-time T` (default 1.0 s) the simulated time of each run, `--list` prints the variants,
//! `--scan RUN_DIR` only scans one run directory for NaN/inf (exit status 1 if it finds any).
//! Each finished variant appends one JSON line to `DIR/results.jsonl`; a variant already there
//! is skipped, so the suite can be stopped and started again. Every run is
//! `nice -n 10 fsi run CASE --threads 1 --set …` (the machine is shared).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use fsi_tests::finite::scan_run_dir;
use fsi_tests::fsi_exe;
use serde_json::{Value, json};

/// One variant: a name, the case file and the `--set` overrides on top of the common ones.
struct Variant {
    name: &'static str,
    case: &'static str,
    /// What is varied, for the table (ρs/ρf, E, Re, window, Mach, Δx).
    what: &'static str,
    sets: Vec<&'static str>,
}

/// Overrides every variant gets: a short inflow ramp so that the flow develops within ~1 s,
/// and VTK snapshots every 0.1 s (they are scanned for NaN too).
const COMMON: &[&str] = &["fluid.ramp_time=0.2", "run.output_interval=0.1"];

fn variants() -> Vec<Variant> {
    let v = |name, what, sets: &[&'static str]| Variant {
        name,
        case: "cases/fsi2.toml",
        what,
        sets: sets.to_vec(),
    };
    let explicit = "coupling.scheme=\"explicit\"";
    let aitken = "coupling.scheme=\"aitken\"";
    vec![
        // Δx: 0.01 m is the coarsest the 0.02 m plate allows; 0.02 m must be rejected.
        v(
            "dx0.02-rejected",
            "Δx = 0.02 m (too coarse)",
            &["fluid.dx=0.02"],
        ),
        // Density ratio ρs/ρf (ρf = 1000 kg/m³), explicit first (cheap when it fails).
        v(
            "rho100-explicit",
            "ρs/ρf = 100, explicit",
            &["solid.density=100000", explicit],
        ),
        v(
            "rho10-explicit",
            "ρs/ρf = 10, explicit",
            &["solid.density=10000", explicit],
        ),
        v(
            "rho1-explicit",
            "ρs/ρf = 1, explicit",
            &["solid.density=1000", explicit],
        ),
        v(
            "rho0.5-explicit",
            "ρs/ρf = 0.5, explicit",
            &["solid.density=500", explicit],
        ),
        v(
            "rho0.1-explicit",
            "ρs/ρf = 0.1, explicit",
            &["solid.density=100", explicit],
        ),
        // Windows with explicit coupling (1 ms is rho10-explicit).
        v(
            "win0.25ms-explicit",
            "window 0.25 ms, explicit",
            &["coupling.window=2.5e-4", explicit],
        ),
        v(
            "win2ms-explicit",
            "window 2 ms, explicit",
            &["coupling.window=2e-3", explicit],
        ),
        v(
            "win5ms-explicit",
            "window 5 ms, explicit",
            &["coupling.window=5e-3", explicit],
        ),
        // The reference: FSI2 with Aitken at 1 ms (ρs/ρf = 10).
        v("rho10-aitken", "ρs/ρf = 10, Aitken (FSI2)", &[aitken]),
        v(
            "rho100-aitken",
            "ρs/ρf = 100, Aitken",
            &["solid.density=100000", aitken],
        ),
        v(
            "rho1-aitken",
            "ρs/ρf = 1, Aitken",
            &["solid.density=1000", aitken],
        ),
        v(
            "rho0.5-aitken",
            "ρs/ρf = 0.5, Aitken",
            &["solid.density=500", aitken],
        ),
        v(
            "rho0.1-aitken",
            "ρs/ρf = 0.1, Aitken",
            &["solid.density=100", aitken],
        ),
        // Stiffness: μs (and with it E at fixed νs) × 0.1 and × 10.
        v(
            "E0.1-aitken",
            "E × 0.1 (0.14 MPa), Aitken",
            &["solid.shear_modulus=0.5e5", aitken],
        ),
        v(
            "E10-aitken",
            "E × 10 (14 MPa), Aitken",
            &["solid.shear_modulus=0.5e7", aitken],
        ),
        // Reynolds number through ν (mean_inflow would also change c0 and the step).
        v(
            "Re200-aitken",
            "Re = 200 (ν = 5e-4), Aitken",
            &["fluid.viscosity=5e-4", aitken],
        ),
        v(
            "Re400-aitken",
            "Re = 400 (ν = 2.5e-4), Aitken",
            &["fluid.viscosity=2.5e-4", aitken],
        ),
        // Windows with Aitken (1 ms is rho10-aitken).
        v(
            "win0.25ms-aitken",
            "window 0.25 ms, Aitken",
            &["coupling.window=2.5e-4", aitken],
        ),
        v(
            "win2ms-aitken",
            "window 2 ms, Aitken",
            &["coupling.window=2e-3", aitken],
        ),
        v(
            "win5ms-aitken",
            "window 5 ms, Aitken",
            &["coupling.window=5e-3", aitken],
        ),
        // Sound speed: Mach = 1.5 Ū / c0 (peak inflow over c0; default 0.1 with c0 = 15 m/s).
        v(
            "Mach0.2-aitken",
            "Mach 0.2 (c0 = 7.5 m/s), Aitken",
            &["fluid.sound_speed=7.5", aitken],
        ),
        v(
            "Mach0.05-aitken",
            "Mach 0.05 (c0 = 30 m/s), Aitken",
            &["fluid.sound_speed=30", aitken],
        ),
    ]
}

struct Options {
    out: PathBuf,
    only: Option<Vec<String>>,
    wall_limit: Duration,
    end_time: f64,
    table: bool,
    list: bool,
    fsi: Option<PathBuf>,
    scan: Option<PathBuf>,
}

fn parse_args() -> Result<Options, String> {
    let mut o = Options {
        out: PathBuf::from("stability"),
        only: None,
        wall_limit: Duration::from_secs(420),
        end_time: 1.0,
        table: false,
        list: false,
        fsi: None,
        scan: None,
    };
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = |flag: &str| args.next().ok_or(format!("{flag} needs a value"));
        match a.as_str() {
            "--out" => o.out = PathBuf::from(value("--out")?),
            "--only" => {
                o.only = Some(
                    value("--only")?
                        .split(',')
                        .map(str::to_owned)
                        .collect::<Vec<_>>(),
                )
            }
            "--wall-limit" => {
                let s: f64 = value("--wall-limit")?
                    .parse()
                    .map_err(|e| format!("--wall-limit: {e} (seconds > 0)"))?;
                if s.is_nan() || s <= 0.0 {
                    return Err("--wall-limit must be > 0 seconds".into());
                }
                o.wall_limit = Duration::from_secs_f64(s);
            }
            "--end-time" => {
                o.end_time = value("--end-time")?
                    .parse()
                    .map_err(|e| format!("--end-time: {e} (seconds > 0)"))?;
                if o.end_time.is_nan() || o.end_time <= 0.0 {
                    return Err("--end-time must be > 0 s".into());
                }
            }
            "--fsi" => o.fsi = Some(PathBuf::from(value("--fsi")?)),
            "--scan" => o.scan = Some(PathBuf::from(value("--scan")?)),
            "--table" => o.table = true,
            "--list" => o.list = true,
            other => return Err(format!("unknown argument `{other}`")),
        }
    }
    Ok(o)
}

fn main() {
    if let Err(e) = run() {
        eprintln!("stability_suite: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), String> {
    let o = parse_args()?;
    if let Some(dir) = &o.scan {
        let r = scan_run_dir(dir).map_err(|e| e.to_string())?;
        println!("{}: {}", dir.display(), r.describe(10));
        return if r.is_clean() {
            Ok(())
        } else {
            Err("non-finite values found".into())
        };
    }
    let all = variants();
    if o.list {
        for v in &all {
            println!("{:<20} {:<34} {}", v.name, v.what, v.sets.join(" "));
        }
        return Ok(());
    }
    let results = o.out.join("results.jsonl");
    if o.table {
        print!("{}", table(&results, &all)?);
        return Ok(());
    }
    std::fs::create_dir_all(&o.out).map_err(|e| format!("creating {}: {e}", o.out.display()))?;
    let done = done_names(&results)?;
    let exe = o.fsi.clone().unwrap_or_else(fsi_exe);
    for v in &all {
        if let Some(only) = &o.only
            && !only.iter().any(|n| n == v.name)
        {
            continue;
        }
        if done.iter().any(|n| n == v.name) {
            eprintln!("{}: already in {}, skipped", v.name, results.display());
            continue;
        }
        let started = Instant::now();
        eprintln!("{}: running ({})", v.name, v.sets.join(" "));
        let record = run_variant(&exe, v, &o)?;
        eprintln!(
            "{}: {} after {:.0} s wall",
            v.name,
            record["outcome"],
            started.elapsed().as_secs_f64()
        );
        let mut f = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&results)
            .map_err(|e| format!("opening {}: {e}", results.display()))?;
        writeln!(f, "{record}").map_err(|e| format!("writing {}: {e}", results.display()))?;
    }
    Ok(())
}

fn done_names(results: &Path) -> Result<Vec<String>, String> {
    let text = match std::fs::read_to_string(results) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(format!("reading {}: {e}", results.display())),
    };
    text.lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let v: Value =
                serde_json::from_str(l).map_err(|e| format!("{}: {e}", results.display()))?;
            Ok(v["name"].as_str().unwrap_or_default().to_owned())
        })
        .collect()
}

/// Runs one variant and returns its JSON record.
fn run_variant(exe: &Path, v: &Variant, o: &Options) -> Result<Value, String> {
    let dir = o.out.join(v.name);
    if dir.exists() {
        // A run that was cut off before its record was written: start it again.
        std::fs::remove_dir_all(&dir).map_err(|e| format!("removing {}: {e}", dir.display()))?;
    }
    let log_path = o.out.join(format!("{}.log", v.name));
    let log = std::fs::File::create(&log_path)
        .map_err(|e| format!("creating {}: {e}", log_path.display()))?;
    let log_err = log
        .try_clone()
        .map_err(|e| format!("{}: {e}", log_path.display()))?;
    let end_time = format!("run.end_time={}", o.end_time);
    let mut sets: Vec<String> = COMMON.iter().map(|s| s.to_string()).collect();
    sets.push(end_time);
    sets.extend(v.sets.iter().map(|s| s.to_string()));
    let mut cmd = Command::new("nice");
    cmd.arg("-n").arg("10").arg(exe);
    cmd.args(["run", v.case, "--threads", "1", "--out"])
        .arg(&dir);
    for s in &sets {
        cmd.arg("--set").arg(s);
    }
    cmd.current_dir(fsi_tests::repo_root())
        .stdin(Stdio::null())
        .stdout(log)
        .stderr(log_err);
    let command_line = format!(
        "fsi run {} --threads 1 --out {} {}",
        v.case,
        dir.display(),
        sets.iter()
            .map(|s| format!("--set '{s}'"))
            .collect::<Vec<_>>()
            .join(" ")
    );
    let start = Instant::now();
    let mut child = cmd
        .spawn()
        .map_err(|e| format!("starting {}: {e}", exe.display()))?;
    let mut signalled = None;
    let status = loop {
        if let Some(s) = child.try_wait().map_err(|e| format!("waiting: {e}"))? {
            break s;
        }
        let elapsed = start.elapsed();
        match signalled {
            None if elapsed > o.wall_limit => {
                // SIGINT: the coupler finishes the window, writes a checkpoint and the summary.
                let _ = Command::new("kill")
                    .args(["-INT", &child.id().to_string()])
                    .status();
                signalled = Some("SIGINT");
            }
            Some("SIGINT") if elapsed > o.wall_limit + Duration::from_secs(120) => {
                let _ = child.kill();
                signalled = Some("SIGKILL");
            }
            _ => {}
        }
        std::thread::sleep(Duration::from_millis(200));
    };
    let wall_s = start.elapsed().as_secs_f64();
    let output = std::fs::read_to_string(&log_path).unwrap_or_default();
    let summary: Option<Value> = std::fs::read_to_string(dir.join("summary.json"))
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok());
    let scan = if dir.is_dir() {
        match scan_run_dir(&dir) {
            Ok(r) => json!({
                "files": r.files,
                "values": r.values,
                "non_finite": r.non_finite.len(),
                "first": r.non_finite.iter().take(5).map(|n| n.to_string()).collect::<Vec<_>>(),
            }),
            Err(e) => json!({"error": e.to_string()}),
        }
    } else {
        json!(null)
    };
    let status_text = summary
        .as_ref()
        .and_then(|s| s["status"].as_str())
        .unwrap_or("");
    let panicked = output.contains("panicked");
    let outcome = match (status.success(), status_text, signalled) {
        _ if panicked => "other: panic",
        (_, _, Some("SIGKILL")) => "other: hang (killed after SIGINT)",
        (true, "ok", None) => "completed",
        (_, "interrupted", Some(_)) => "interrupted at the wall limit",
        (false, "failed", None) => "stopped with diagnosis",
        (false, "", None) if !output.trim().is_empty() => "rejected with diagnosis",
        _ => "other",
    };
    let diagnosis = summary
        .as_ref()
        .and_then(|s| s["error"].as_str().map(str::to_owned))
        .or_else(|| {
            (!status.success()).then(|| {
                output
                    .lines()
                    .rfind(|l| !l.trim().is_empty())
                    .unwrap_or("")
                    .to_owned()
            })
        });
    let coupling = summary.as_ref().map(|s| s["coupling"].clone());
    Ok(json!({
        "name": v.name,
        "what": v.what,
        "case": v.case,
        "sets": sets,
        "command": command_line,
        "outcome": outcome,
        "exit": status.code(),
        "diagnosis": diagnosis,
        "sim_time_s": summary.as_ref().map(|s| s["sim_time_s"].clone()),
        "end_time_s": o.end_time,
        "coupling": coupling,
        "fluid_steps": summary.as_ref().map(|s| s["fluid"]["steps"].clone()),
        "wall_s": wall_s,
        "wall_limit_s": o.wall_limit.as_secs_f64(),
        "scan": scan,
    }))
}

/// The markdown table of the recorded variants, in suite order.
fn table(results: &Path, all: &[Variant]) -> Result<String, String> {
    let text = std::fs::read_to_string(results)
        .map_err(|e| format!("reading {}: {e}", results.display()))?;
    let records: Vec<Value> = text
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| serde_json::from_str(l).map_err(|e| format!("{}: {e}", results.display())))
        .collect::<Result<_, _>>()?;
    let dir = results.parent().unwrap_or(Path::new("."));
    let mut s = String::from(
        "| variant | settings | outcome | t reached [s] | windows | iterations mean / max | unconverged | max \\|u_y(A)\\| [mm] | NaN/inf in outputs | wall [s] | diagnosis |\n|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for v in all {
        let Some(r) = records.iter().rev().find(|r| r["name"] == v.name) else {
            continue;
        };
        let c = &r["coupling"];
        let num = |x: &Value, digits: usize| {
            x.as_f64()
                .map_or("–".to_owned(), |f| format!("{f:.digits$}"))
        };
        let int = |x: &Value| x.as_u64().map_or("–".to_owned(), |n| n.to_string());
        let scan = &r["scan"];
        let nan = if scan.is_null() {
            "no outputs".to_owned()
        } else if let Some(e) = scan["error"].as_str() {
            format!("scan failed: {e}")
        } else {
            format!(
                "{} of {} values ({} files)",
                scan["non_finite"], scan["values"], scan["files"]
            )
        };
        // Shortened for the table (the full text is in results.jsonl and summary.json).
        let full = r["diagnosis"].as_str().unwrap_or("");
        let diagnosis = if full.starts_with("interrupted by a signal") {
            "SIGINT at the wall limit, checkpoint written".to_owned()
        } else {
            full.replace(
                "participant `fluid-sph` failed `advance`: solver failure – ",
                "",
            )
        };
        let diagnosis = diagnosis.replace('|', "\\|").replace('\n', " ");
        let uy = max_abs_column(&dir.join(v.name).join("probes.csv"), "uy_A")
            .map_or("–".to_owned(), |m| format!("{:.3}", 1e3 * m));
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} / {} | {} | {} | {} | {:.0} | {} |\n",
            v.name,
            v.what,
            r["outcome"].as_str().unwrap_or(""),
            num(&r["sim_time_s"], 3),
            int(&c["windows"]),
            num(&c["iterations_mean"], 2),
            int(&c["iterations_max"]),
            int(&c["unconverged_windows"]),
            uy,
            nan,
            r["wall_s"].as_f64().unwrap_or(f64::NAN),
            diagnosis
        ));
    }
    Ok(s)
}

/// max |column| over the rows of a CSV file (`None` if the file or column is missing).
fn max_abs_column(path: &Path, column: &str) -> Option<f64> {
    let text = std::fs::read_to_string(path).ok()?;
    let mut lines = text.lines();
    let j = lines.next()?.split(',').position(|h| h == column)?;
    lines
        .filter_map(|l| l.split(',').nth(j)?.trim().parse::<f64>().ok())
        .map(f64::abs)
        .reduce(f64::max)
}

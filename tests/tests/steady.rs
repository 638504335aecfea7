//! Steady stop (`[run.steady]`): a run stops at the first probe time where the monitored
//! quantities' means over the last two spans agree within the tolerance, records it in
//! `summary.json` (`stopped_early`), and what it wrote is exactly the start of the run that
//! does not stop. The criterion is recomputed here from `probes.csv`, independently of the
//! monitor in fsi-reference. Short, loose criteria on the first fraction of a second keep the
//! runs cheap; the criterion itself is unit-tested on synthetic series in fsi-reference.

use std::path::Path;
use std::time::Duration;

use fsi_tests::{read_csv, read_summary, run_fsi, scratch_dir, text};

const LIMIT: Duration = Duration::from_secs(300);

/// Index of the first probe row where the criterion holds for column `col` (means over the
/// three spans (t − 3S, t − 2S], (t − 2S, t − S], (t − S, t] of the rows with t > 0, all within
/// `rel` of the last; no test before after + 3S).
fn first_settled(rows: &[Vec<f64>], col: usize, span: f64, after: f64, rel: f64) -> Option<usize> {
    for (i, row) in rows.iter().enumerate() {
        let t = row[0];
        if t <= 0.0 || t < after + 3.0 * span {
            continue;
        }
        let (mut sum, mut n) = ([0.0; 3], [0; 3]);
        for r in rows[..=i]
            .iter()
            .filter(|r| r[0] > 0.0 && r[0] > t - 3.0 * span)
        {
            let k = if r[0] > t - span {
                2
            } else if r[0] > t - 2.0 * span {
                1
            } else {
                0
            };
            sum[k] += r[col];
            n[k] += 1;
        }
        if n.iter().any(|&c| c < 2) {
            continue;
        }
        let m: Vec<f64> = (0..3).map(|k| sum[k] / n[k] as f64).collect();
        let hi = m.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let lo = m.iter().copied().fold(f64::INFINITY, f64::min);
        if (hi - lo) / m[2].abs() <= rel {
            return Some(i);
        }
    }
    None
}

fn run(case: &str, out: &Path, sets: &[&str]) {
    let mut args = vec![
        "run",
        case,
        "--threads",
        "1",
        "--out",
        out.to_str().unwrap(),
    ];
    for s in sets {
        args.push("--set");
        args.push(s);
    }
    let o = run_fsi(&args, LIMIT);
    assert!(o.status.success(), "{}", text(&o));
}

#[test]
fn a_fluid_run_stops_where_the_drag_has_settled_and_matches_the_full_run_up_to_there() {
    let dir = scratch_dir("steady-cfd1");
    let common = [
        "run.end_time=0.3",
        "run.probe_interval=0.005",
        "run.steady.span=0.02",
        "run.steady.rel_tol=0.05",
    ];
    let stopped = dir.join("stopped");
    run(
        "cases/cfd1.toml",
        &stopped,
        &[&common[..], &["run.steady.after=0.05"]].concat(),
    );
    // The same run with the test pushed beyond the end: it never stops.
    let full = dir.join("full");
    run(
        "cases/cfd1.toml",
        &full,
        &[&common[..], &["run.steady.after=1"]].concat(),
    );

    let s = read_summary(&stopped);
    assert_eq!(s["status"], "ok", "{s}");
    let t_stop = s["stopped_early"]["t"].as_f64().expect("stopped_early.t");
    assert!(t_stop < 0.3, "{s}");
    assert_eq!(s["sim_time_s"].as_f64().unwrap(), t_stop);
    assert_eq!(s["stopped_early"]["reason"], "steady");
    assert!(
        s["stopped_early"]["quantities"]["drag"]["rel_change"]
            .as_f64()
            .unwrap()
            <= 0.05
    );
    let f = read_summary(&full);
    assert!(f.get("stopped_early").is_none(), "{f}");
    assert!(f["sim_time_s"].as_f64().unwrap() >= 0.3 - 1e-9);

    let (header, rows) = read_csv(&stopped.join("probes.csv"));
    let drag = header.iter().position(|h| h == "drag").unwrap();
    let last = rows.len() - 1;
    assert_eq!(rows[last][0], t_stop);
    assert_eq!(first_settled(&rows, drag, 0.02, 0.05, 0.05), Some(last));
    // Stopping changes nothing before the stop.
    let a = std::fs::read_to_string(stopped.join("probes.csv")).unwrap();
    let b = std::fs::read_to_string(full.join("probes.csv")).unwrap();
    assert!(
        b.starts_with(&a),
        "the stopped run's probes are not a prefix of the full run's"
    );
    assert!(b.len() > a.len());
}

#[test]
fn a_coupled_run_stops_where_the_monitored_quantity_has_settled() {
    let out = scratch_dir("steady-fsi3").join("run");
    run(
        "cases/fsi3.toml",
        &out,
        &[
            "run.end_time=0.012",
            "run.steady={quantities = [\"ux_A\"], rel_tol = 0.9, span = 0.001, after = 0.002}",
        ],
    );
    let s = read_summary(&out);
    assert_eq!(s["status"], "ok", "{s}");
    let t_stop = s["stopped_early"]["t"].as_f64().expect("stopped early");
    assert!(t_stop < 0.012 - 1e-9, "{s}");
    let windows = s["coupling"]["windows"].as_u64().unwrap();
    assert!(windows < 24, "{s}");
    let (header, rows) = read_csv(&out.join("probes.csv"));
    let ux = header.iter().position(|h| h == "ux_A").unwrap();
    assert_eq!(rows.len() as u64, windows);
    assert_eq!(
        first_settled(&rows, ux, 0.001, 0.002, 0.9),
        Some(rows.len() - 1)
    );
}

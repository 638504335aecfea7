//! `fsi run --fork-from` and `fsi sweep` on a coarse FSI3 run (Δx = 0.01, window 5e-4 s, one
//! thread per participant): a parent of 16 windows with a checkpoint at t = 0.004 s; forks of
//! a few windows from it.
//!
//! - a fork with the parent's settings continues the parent's trajectory (to round-off), its
//!   probes start after the checkpoint time, its ParaView series list only its own snapshots
//!   (the parent's earlier ones stay in the parent's directory), and a changed window resets
//!   the predictor;
//! - a fork that changes a state-defining key (fluid.dx) or a window that does not divide the
//!   checkpoint time is refused naming the key;
//! - a 2-point sweep writes sweep.csv/md/svg/png with one row per point, is not rerun when
//!   called again, and a bad grid names the key and the allowed values.

use std::path::Path;
use std::sync::OnceLock;
use std::time::Duration;

use fsi_tests::{read_csv, read_summary, run_fsi, scratch_dir, text};

const LIMIT: Duration = Duration::from_secs(300);

/// The parent run (made once per test binary).
fn parent() -> &'static Path {
    static DIR: OnceLock<std::path::PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = scratch_dir("sweep-parent").join("parent");
        let o = run_fsi(
            &[
                "run",
                "cases/fsi3.toml",
                "--threads",
                "1",
                "--out",
                dir.to_str().unwrap(),
                "--set",
                "run.end_time=0.008",
                "--set",
                "run.checkpoint_interval=0.004",
                "--set",
                "run.output_interval=0.002",
            ],
            LIMIT,
        );
        assert!(o.status.success(), "{}", text(&o));
        dir
    })
}

/// The `(timestep, file)` entries of a `.pvd` collection (files resolved against its folder).
fn pvd_entries(path: &Path) -> Vec<(f64, std::path::PathBuf)> {
    fsi_reference::vtk_read::read_pvd(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn fork(out: &Path, sets: &[&str]) -> std::process::Output {
    let mut args = vec![
        "run",
        "--fork-from",
        parent().to_str().unwrap(),
        "--threads",
        "1",
        "--out",
        out.to_str().unwrap(),
    ];
    for s in sets {
        args.extend(["--set", s]);
    }
    run_fsi(&args, LIMIT)
}

#[test]
fn a_fork_continues_the_parent_and_a_changed_window_resets_the_predictor() {
    let dir = scratch_dir("sweep-fork");
    let same = dir.join("same");
    let o = fork(&same, &[]);
    assert!(o.status.success(), "{}", text(&o));
    let (_, p) = read_csv(&parent().join("probes.csv"));
    let (_, f) = read_csv(&same.join("probes.csv"));
    // The fork's probes start one window after the checkpoint at t = 0.004 s and end with
    // the parent's.
    assert!(
        (f[0][0] - 0.0045).abs() < 1e-9,
        "first fork probe at {}",
        f[0][0]
    );
    assert!((f.last().unwrap()[0] - 0.008).abs() < 1e-9);
    for row in &f {
        let q = p
            .iter()
            .find(|r| (r[0] - row[0]).abs() < 1e-9)
            .expect("parent probe at the same time");
        for c in 1..row.len() {
            let scale = q[c].abs().max(1e-12);
            assert!(
                (row[c] - q[c]).abs() <= 1e-6 * scale + 1e-12,
                "t = {}: column {c}: fork {} vs parent {}",
                row[0],
                row[c],
                q[c]
            );
        }
    }
    // Snapshots every 2 ms: the parent's series holds t = 0, 2, 4, 6 ms; the fork's only
    // its own, from the checkpoint at 4 ms on, each file present in the fork's directory.
    for series in ["fluid.pvd", "plate.pvd"] {
        let parent_times: Vec<f64> = pvd_entries(&parent().join("vtk").join(series))
            .iter()
            .map(|e| e.0)
            .collect();
        assert_eq!(parent_times.len(), 4, "{series}: {parent_times:?}");
        let entries = pvd_entries(&same.join("vtk").join(series));
        let times: Vec<f64> = entries.iter().map(|e| e.0).collect();
        assert_eq!(times.len(), 2, "{series}: {entries:?}");
        assert!((times[0] - 0.004).abs() < 1e-9 && (times[1] - 0.006).abs() < 1e-9);
        for (_, file) in &entries {
            assert!(file.is_file(), "{series} lists {}", file.display());
        }
    }
    let s = read_summary(&same);
    assert_eq!(s["status"], "ok");
    assert_eq!(
        s["coupling"]["windows"], 8,
        "the fork counts its own windows"
    );
    let fj: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(same.join("fork.json")).unwrap()).unwrap();
    assert_eq!(fj["start"]["t"], 0.004);
    assert!(fj["start"]["reset"].as_array().unwrap().is_empty());

    // A doubled window: 4 windows of 1 ms, predictor and acceleration reset.
    let wide = dir.join("wide");
    let o = fork(&wide, &["coupling.window=0.001"]);
    assert!(o.status.success(), "{}", text(&o));
    let s = read_summary(&wide);
    assert_eq!(s["coupling"]["windows"], 4);
    let fj = std::fs::read_to_string(wide.join("fork.json")).unwrap();
    assert!(fj.contains("predictor history"), "{fj}");
    assert!(fj.contains("\"window\": 4"), "{fj}");
}

/// A fork may change the fluid's sound speed: it runs, its density field is rescaled to keep
/// the parent's pressure (fork.json says so; the rescaling itself is tested in
/// fluid-sph/tests/driven_body.rs), and it names the change. (Its forces are not compared with
/// the parent's: at t = 4 ms the parent's flow is still the acoustic start-up, which a faster
/// sound speed changes within the first window.)
#[test]
fn a_fork_may_change_the_sound_speed_and_rescales_the_density() {
    let dir = scratch_dir("sweep-c0");
    let case = fsi_cases::Case::load(&parent().join("case.toml"), &[]).unwrap();
    let c0 = case.fluid.as_ref().unwrap().resolved_sound_speed();
    let fast = dir.join("fast");
    let set = format!("fluid.sound_speed={}", 2.0 * c0);
    let o = fork(&fast, &[&set, "run.end_time=0.005"]);
    assert!(o.status.success(), "{}", text(&o));
    let fj: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(fast.join("fork.json")).unwrap()).unwrap();
    let reset = fj["start"]["reset"].to_string();
    assert!(reset.contains("density field rescaled"), "{fj}");
    assert!(
        fj["changes"].to_string().contains("fluid.sound_speed"),
        "{fj}"
    );
    let s = read_summary(&fast);
    assert_eq!(s["status"], "ok");
    assert_eq!(s["coupling"]["windows"], 2);
}

#[test]
fn a_fork_refuses_state_defining_keys_and_windows_off_the_checkpoint() {
    let dir = scratch_dir("sweep-refuse");
    let o = fork(&dir.join("dx"), &["fluid.dx=0.005"]);
    assert!(!o.status.success());
    let t = text(&o);
    assert!(t.contains("`fluid.dx`") && t.contains("coupling.*"), "{t}");
    let o = fork(&dir.join("w"), &["coupling.window=0.0007"]);
    assert!(!o.status.success());
    let t = text(&o);
    assert!(t.contains("not a multiple of coupling.window"), "{t}");
    let o = fork(&dir.join("end"), &["run.end_time=0.003"]);
    assert!(!o.status.success());
    assert!(text(&o).contains("set a later end time"), "{}", text(&o));
}

#[test]
fn a_two_point_sweep_writes_the_table_and_is_not_rerun() {
    let dir = scratch_dir("sweep-grid").join("study");
    let case = parent().join("case.toml");
    let args = [
        "sweep",
        case.to_str().unwrap(),
        "--from",
        parent().to_str().unwrap(),
        "--grid",
        "coupling.rel_tol=0.001,0.00001",
        "--set",
        "run.end_time=0.006",
        "--threads",
        "1",
        "--out",
        dir.to_str().unwrap(),
    ];
    let o = run_fsi(&args, LIMIT);
    assert!(o.status.success(), "{}", text(&o));
    let table = std::fs::read_to_string(dir.join("sweep.csv")).unwrap();
    let lines: Vec<&str> = table.lines().collect();
    assert_eq!(lines.len(), 3, "{table}");
    let header: Vec<&str> = lines[0].split(',').collect();
    let col = |row: &str, name: &str| -> String {
        let i = header.iter().position(|h| *h == name).unwrap();
        row.split(',').nth(i).unwrap().to_owned()
    };
    let row_of = |name: &str| -> &str {
        lines[1..]
            .iter()
            .find(|l| l.starts_with(&format!("{name},")))
            .unwrap_or_else(|| panic!("no row {name} in {table}"))
    };
    let (loose, tight) = (row_of("rel_tol-0.001"), row_of("rel_tol-0.00001"));
    for (row, tol) in [(loose, "0.001"), (tight, "0.00001")] {
        assert_eq!(col(row, "status"), "ok", "{row}");
        assert_eq!(col(row, "windows"), "4", "{row}");
        assert!(col(row, "fluid_steps").parse::<u64>().unwrap() > 0, "{row}");
        assert!(col(row, "wall_s").parse::<f64>().unwrap() > 0.0, "{row}");
        assert_eq!(
            col(row, "rel_tol").parse::<f64>().unwrap(),
            tol.parse::<f64>().unwrap()
        );
    }
    // The tighter tolerance needs at least as many sub-iterations.
    let it = |r: &str| col(r, "it_mean").parse::<f64>().unwrap();
    assert!(it(tight) >= it(loose), "{table}");
    for f in ["sweep.md", "sweep.svg", "sweep.png"] {
        assert!(dir.join(f).is_file(), "{f}");
    }
    let summary = dir.join("points/rel_tol-0.001/summary.json");
    let before = std::fs::metadata(&summary).unwrap().modified().unwrap();
    let o = run_fsi(&args, LIMIT);
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(text(&o).matches("not rerun").count(), 2, "{}", text(&o));
    assert_eq!(
        std::fs::metadata(&summary).unwrap().modified().unwrap(),
        before
    );

    let mut bad = args.to_vec();
    bad[5] = "coupling.scheme=aitken,iqn";
    let o = run_fsi(&bad, LIMIT);
    assert!(!o.status.success());
    let t = text(&o);
    assert!(
        t.contains("coupling.scheme") && t.contains("explicit, constant, aitken"),
        "{t}"
    );
}

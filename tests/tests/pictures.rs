//! `fsi report RUN_DIR` renders the phase pictures from the run's snapshots, and a corrupt
//! snapshot is named on stderr while report.md and summary.json are still written.

use std::time::Duration;

use fsi_tests::{read_summary, run_fsi, scratch_dir, text};

#[path = "../../reference/tests/common/synthetic_run.rs"]
mod synthetic;

#[test]
fn fsi_report_renders_pictures_and_names_a_corrupt_snapshot() {
    let dir = scratch_dir("pictures").join("run");
    synthetic::synthetic_run(&dir);
    let d = dir.to_str().unwrap();
    let o = run_fsi(&["report", d], Duration::from_secs(120));
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("pictures: 4"), "{}", text(&o));
    for k in 0..4 {
        assert!(
            dir.join(format!("pictures/vorticity_phase{k}.png"))
                .is_file()
        );
    }
    let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(md.contains("## Pictures"), "{md}");

    // Corrupt one of the pictured snapshots (the one of phase 0: the last full u_y(A) period
    // starts at t = 1.5 s, snapshot 30).
    let victim = dir.join("vtk/fluid_000030.vtp");
    std::fs::write(&victim, b"<?xml version=\"1.0\"?>\n<VTKFile").unwrap();
    std::fs::remove_file(dir.join("report.md")).unwrap();
    let o = run_fsi(&["report", d], Duration::from_secs(120));
    assert!(o.status.success(), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("pictures not rendered"), "{err}");
    assert!(err.contains("fluid_000030.vtp"), "{err}");
    let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(md.contains("Pictures not rendered"), "{md}");
    assert!(md.contains("fluid_000030.vtp"), "{md}");
    assert_eq!(read_summary(&dir)["case"], "fsi2");
}

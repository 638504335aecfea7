//! Phase pictures: colours at known pixels of a synthetic snapshot, the phase picker, and a
//! corrupt snapshot that is reported by name while the rest of the report is written.

use fsi_reference::analysis::Cycle;
use fsi_reference::pictures::{
    Frame, Geometry, Limits, PictureParams, Snapshot, limits, pick_phases, render_frame, view_of,
};
use fsi_reference::plot::Colormap;
use std::path::PathBuf;

#[path = "common/synthetic_run.rs"]
mod synthetic;
use synthetic::{CASE, particles, synthetic_run, write_vtp, write_vtu};

fn scratch(tag: &str) -> PathBuf {
    let p = std::env::temp_dir().join(format!("fsi-ref-pictures-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&p);
    std::fs::create_dir_all(&p).unwrap();
    p
}

fn pixel(pm: &tiny_skia::Pixmap, (c, r): (u32, u32)) -> (u8, u8, u8) {
    let p = pm.pixel(c, r).unwrap();
    (p.red(), p.green(), p.blue())
}

#[test]
fn synthetic_snapshot_has_the_expected_colours() {
    let dir = scratch("colours");
    std::fs::write(dir.join("case.toml"), CASE).unwrap();
    let (pts, w) = particles();
    write_vtp(&dir.join("f.vtp"), &pts, &w);
    write_vtu(&dir.join("p.vtu"));
    let g = Geometry::from_case_toml(&dir.join("case.toml")).unwrap();
    assert!((g.h - 0.013).abs() < 1e-12);
    let frame = Frame::load(&Snapshot {
        t: 1.0,
        fluid: dir.join("f.vtp"),
        plate: Some(dir.join("p.vtu")),
    })
    .unwrap();
    let params = PictureParams::default();
    let lim = limits(std::slice::from_ref(&frame), view_of(&g, &params), &params);
    // 99th percentile of |ω| = 50 (already a round number); 95th percentile of |σ11| = 10 kPa.
    assert_eq!(
        lim,
        Limits {
            vorticity: 50.0,
            sigma: 1e4
        }
    );
    let t0 = std::time::Instant::now();
    let (pm, map) = render_frame(&frame, &g, &lim, "synthetic", &params).unwrap();
    eprintln!("render: {:?}", t0.elapsed());
    assert_eq!(pm.width(), 1400);
    let rgb = |c: fsi_reference::plot::Color| (c.r, c.g, c.b);
    // Inside the fluid, away from edges: the ends of the diverging map.
    assert_eq!(
        pixel(&pm, map.pixel(0.35, 0.35)),
        rgb(Colormap::CoolWarm.color(1.0))
    );
    assert_eq!(
        pixel(&pm, map.pixel(0.8, 0.1)),
        rgb(Colormap::CoolWarm.color(0.0))
    );
    // Cylinder grey; plate halfway between the mid-plane and the faces: σ11 = ±5 kPa, i.e.
    // the quarter points of the purple–orange map.
    assert_eq!(pixel(&pm, map.pixel(0.2, 0.2)), (190, 190, 190));
    assert_eq!(
        pixel(&pm, map.pixel(0.45, 0.205)),
        rgb(Colormap::PurpleOrange.color(0.75))
    );
    assert_eq!(
        pixel(&pm, map.pixel(0.45, 0.195)),
        rgb(Colormap::PurpleOrange.color(0.25))
    );
    // The colour bar's top is the vorticity maximum (red), its bottom the minimum (blue).
    // (Rows inside the bar's outline: within 4 levels per channel of the map's ends.)
    let near = |a: (u8, u8, u8), b: (u8, u8, u8)| {
        let d = |x: u8, y: u8| (x as i32 - y as i32).abs();
        d(a.0, b.0) <= 4 && d(a.1, b.1) <= 4 && d(a.2, b.2) <= 4
    };
    let (c, r) = map.pixel(1.0, 0.41);
    let top = pixel(&pm, (c + 26 + 9, r + 2));
    assert!(near(top, rgb(Colormap::CoolWarm.color(1.0))), "{top:?}");
    let (_, rb) = map.pixel(1.0, 0.0);
    let bottom = pixel(&pm, (c + 26 + 9, rb - 3));
    assert!(
        near(bottom, rgb(Colormap::CoolWarm.color(0.0))),
        "{bottom:?}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn phase_picker_takes_the_last_covered_period_and_nearest_snapshots() {
    let times: Vec<f64> = (0..=40).map(|k| k as f64 * 0.05).collect();
    let cycles: Vec<Cycle> = (0..4)
        .map(|k| Cycle {
            t_start: 0.26 + 0.52 * k as f64,
            t_end: 0.78 + 0.52 * k as f64,
            max: 1.0,
            min: -1.0,
        })
        .collect();
    // The last cycle (1.82–2.34 s) runs past the last snapshot (2.0 s): the one before is used.
    let (c, picks) = pick_phases(&times, &cycles, &[0.0, 0.25, 0.5, 0.75]).unwrap();
    assert!((c.t_start - 1.30).abs() < 1e-12);
    let targets: Vec<f64> = picks.iter().map(|p| p.target_t).collect();
    for (t, e) in targets.iter().zip([1.30, 1.43, 1.56, 1.69]) {
        assert!((t - e).abs() < 1e-12, "{targets:?}");
    }
    let idx: Vec<usize> = picks.iter().map(|p| p.snapshot).collect();
    assert_eq!(idx, vec![26, 29, 31, 34]);
    assert!((picks[1].t - 1.45).abs() < 1e-12);
    // No cycle inside the snapshots.
    assert!(pick_phases(&times[..5], &cycles, &[0.0, 0.5]).is_none());
    assert!(pick_phases(&[], &cycles, &[0.0]).is_none());
}

#[test]
fn report_renders_pictures_and_survives_a_corrupt_snapshot() {
    let dir = scratch("report");
    synthetic_run(&dir);
    let out = fsi_reference::report(&dir).unwrap();
    assert_eq!(out.picture_error, None);
    let p = out.pictures.as_ref().unwrap();
    assert_eq!(p.files.len(), 4);
    for f in &p.files {
        let png = tiny_skia::Pixmap::decode_png(&std::fs::read(f).unwrap()).unwrap();
        assert_eq!(png.width(), 1400);
    }
    let md = std::fs::read_to_string(&out.report).unwrap();
    assert!(
        md.contains("![phase 1/4](pictures/vorticity_phase1.png)"),
        "{md}"
    );
    // u_y(A) = 0.08 sin(4πt) up to 2.4 s: the last full period is 1.5–2.0 s.
    assert!((p.cycle.t_start - 1.5).abs() < 2e-3, "{:?}", p.cycle);

    // Truncate the snapshot picked for phase 1/2: the error names it, the report is written.
    let victim = dir.join(format!("vtk/fluid_{:06}.vtp", p.picks[2].snapshot));
    let bytes = std::fs::read(&victim).unwrap();
    std::fs::write(&victim, &bytes[..bytes.len() / 2]).unwrap();
    std::fs::remove_file(dir.join("report.md")).unwrap();
    let out = fsi_reference::report(&dir).unwrap();
    let e = out.picture_error.unwrap();
    assert!(
        e.contains(victim.file_name().unwrap().to_str().unwrap()),
        "{e}"
    );
    assert!(e.contains("truncated"), "{e}");
    let md = std::fs::read_to_string(&out.report).unwrap();
    assert!(md.contains("Pictures not rendered"), "{md}");
    assert!(md.contains("| u_y(A) amplitude [mm] |"), "{md}");
    // A missing snapshot likewise.
    std::fs::remove_file(&victim).unwrap();
    let out = fsi_reference::report(&dir).unwrap();
    let e = out.picture_error.unwrap();
    assert!(e.contains(victim.to_str().unwrap()), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

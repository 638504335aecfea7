//! The standalone run: a short CFD2 run writes a complete run directory; bad input and
//! blow-ups stop with a message.

use fluid_sph::geometry::{ChannelEnds, ChannelGeometry};
use fluid_sph::params::FluidParams;
use fluid_sph::standalone::{self, StandaloneOptions};
use fluid_sph::{FluidSolver, Scene, SphError};

fn temp_dir(tag: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("fluid_sph_{tag}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn short_cfd2_run_writes_the_run_directory() {
    let path = fsi_cases::bundled_case_path("cfd2");
    let case = fsi_cases::Case::load(
        &path,
        &[
            "run.end_time=0.01".to_string(),
            "run.output_interval=0.005".to_string(),
            "run.probe_interval=0.002".to_string(),
        ],
    )
    .unwrap();
    let dir = temp_dir("cfd2");
    let run_dir = fsi_reference::RunDir::create(&dir).unwrap();
    run_dir.write_case(&case.to_toml_string()).unwrap();
    let opts = StandaloneOptions {
        progress: false,
        ..StandaloneOptions::default()
    };
    let out = standalone::run(&case, &run_dir, &opts).unwrap();
    let s = &out.summary;
    assert_eq!(s.status, fsi_reference::RunStatus::Ok);
    let f = s.fluid.unwrap();
    assert!(f.particles > 9_000 && f.dx == 0.01 && f.steps > 10);
    assert!((s.sim_time_s - 0.01).abs() < 1e-9);
    let drag = s.drag.unwrap().mean();
    assert!(drag.is_finite() && drag > 0.0, "drag {drag}");
    let probes = std::fs::read_to_string(dir.join("probes.csv")).unwrap();
    assert!(probes.starts_with("t,ux_A,uy_A,drag,lift"));
    assert_eq!(probes.lines().count(), 1 + 6, "{probes}");
    // per body: cylinder and plate, each with its viscous part; they add up to the totals
    let header: Vec<&str> = probes.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).expect(name);
    let (drag_c, lift_c) = (col("drag"), col("lift"));
    let bodies = ["cylinder", "plate"];
    for row in probes.lines().skip(2) {
        let v: Vec<f64> = row
            .split(',')
            .map(|x| x.parse().unwrap_or(f64::NAN))
            .collect();
        let (mut sum_drag, mut sum_lift) = (0.0, 0.0);
        for b in bodies {
            sum_drag += v[col(&format!("{b}_drag"))];
            sum_lift += v[col(&format!("{b}_lift"))];
            let viscous = v[col(&format!("{b}_drag_viscous"))];
            assert!(
                viscous.is_finite() && viscous != 0.0,
                "{b}: viscous drag {viscous} in {row}"
            );
        }
        let scale = v[drag_c].abs() + v[lift_c].abs() + 1.0;
        assert!(
            (sum_drag - v[drag_c]).abs() < 1e-9 * scale
                && (sum_lift - v[lift_c]).abs() < 1e-9 * scale,
            "bodies {sum_drag}, {sum_lift} against totals in {row}"
        );
    }
    let json = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    assert!(!json.contains("NaN") && json.contains("\"fluid\""));
    let summary: serde_json::Value = serde_json::from_str(&json).unwrap();
    let per_body: f64 = bodies
        .iter()
        .map(|b| summary["fluid_sph"]["bodies"][b]["drag"].as_f64().expect(b))
        .sum();
    assert!(
        (per_body - drag).abs() < 1e-9 * drag.abs(),
        "summary: bodies' drag {per_body} against the total {drag}"
    );
    for f in [
        "fluid.pvd",
        "walls.pvd",
        "fluid_000000.vtp",
        "fluid_000002.vtp",
    ] {
        assert!(dir.join("vtk").join(f).exists(), "{f}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn elastic_plate_is_refused_standalone() {
    let case = fsi_cases::Case::load(&fsi_cases::bundled_case_path("fsi2"), &[]).unwrap();
    let dir = temp_dir("fsi2");
    let run_dir = fsi_reference::RunDir::create(&dir).unwrap();
    let err = standalone::run(
        &case,
        &run_dir,
        &StandaloneOptions {
            progress: false,
            ..Default::default()
        },
    )
    .unwrap_err();
    assert!(err.to_string().contains("rigid"), "{err}");
    let json = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    assert!(json.contains("\"failed\""));
    let _ = std::fs::remove_dir_all(&dir);
}

/// A step far beyond the acoustic limit is caught in that step, with time, position and the
/// violated quantity.
#[test]
fn blow_up_is_detected_with_its_cause() {
    let params = FluidParams {
        dx: 0.01,
        u_ref: 1.0,
        sound_speed: 10.0,
        ..FluidParams::default()
    };
    let geom = ChannelGeometry {
        length: 0.1,
        height: 0.1,
        cylinder: None,
        plate: None,
        ends: ChannelEnds::Closed,
    };
    let mut s = FluidSolver::new(Scene::channel(&geom, &params).unwrap(), params).unwrap();
    for (k, v) in s.velocities_mut().iter_mut().enumerate() {
        *v = [if k % 2 == 0 { 1.0 } else { -1.0 }, 0.0];
    }
    let e = s.step_dt(0.01).unwrap_err();
    match &e {
        SphError::BlowUp {
            time,
            quantity,
            x,
            y,
            ..
        } => {
            assert!((*time - 0.01).abs() < 1e-12);
            assert!(quantity.contains("CFL"), "{quantity}");
            assert!(x.is_finite() && y.is_finite());
        }
        other => panic!("unexpected {other}"),
    }
    assert!(e.to_string().contains("t = 0.010000 s"), "{e}");
}

#[test]
fn plate_too_thin_for_the_kernel_is_refused() {
    let params = FluidParams {
        dx: 0.01,
        h_over_dx: 1.6,
        ..FluidParams::default()
    };
    let geom = ChannelGeometry::turek_hron(1.0, true);
    let e = Scene::channel(&geom, &params).unwrap_err();
    assert!(e.to_string().contains("reaches across the plate"), "{e}");
}

/// A fluid particle driven through the bottom wall (past the first dummy layer) within one
/// step is reported as having left the channel, with its position.
#[test]
fn escape_through_a_wall_is_detected() {
    let params = FluidParams {
        dx: 0.01,
        u_ref: 1.0,
        sound_speed: 10.0,
        ..FluidParams::default()
    };
    let geom = ChannelGeometry {
        length: 0.1,
        height: 0.1,
        cylinder: None,
        plate: None,
        ends: ChannelEnds::Closed,
    };
    let mut s = FluidSolver::new(Scene::channel(&geom, &params).unwrap(), params).unwrap();
    let dt = 1e-5;
    let target = s
        .state()
        .pos
        .iter()
        .position(|p| p[1] < 0.01 && p[0] > 0.04 && p[0] < 0.06)
        .unwrap();
    // 1.2 Δx downwards in one step: from y = Δx/2 to 0.7 Δx below the surface
    s.velocities_mut()[target] = [0.0, -0.012 / dt];
    let e = s.step_dt(dt).unwrap_err();
    match &e {
        SphError::BlowUp { quantity, y, .. } => {
            assert!(
                quantity.contains("left the channel through a wall"),
                "{quantity}"
            );
            assert!(*y < -0.005, "{y}");
        }
        other => panic!("unexpected {other}"),
    }
}

#[test]
fn a_raised_stop_flag_ends_the_run_with_an_interrupted_summary() {
    let case = fsi_cases::Case::load(
        &fsi_cases::bundled_case_path("cfd2"),
        &["run.end_time=1".to_string()],
    )
    .unwrap();
    let dir = temp_dir("stop");
    let run_dir = fsi_reference::RunDir::create(&dir).unwrap();
    run_dir.write_case(&case.to_toml_string()).unwrap();
    let flag = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(true));
    let opts = StandaloneOptions {
        progress: false,
        vtk: false,
        stop: Some(flag),
        ..StandaloneOptions::default()
    };
    let out = standalone::run(&case, &run_dir, &opts).unwrap();
    assert_eq!(out.summary.status, fsi_reference::RunStatus::Interrupted);
    assert_eq!(out.steps, 0);
    assert!(out.summary.error.as_deref().unwrap().contains("t = 0 s"));
    let json = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    assert!(json.contains("\"interrupted\""), "{json}");
    // the initial probe row is written before the flag is seen
    let probes = std::fs::read_to_string(dir.join("probes.csv")).unwrap();
    assert_eq!(probes.lines().count(), 2, "{probes}");
    let _ = std::fs::remove_dir_all(&dir);
}

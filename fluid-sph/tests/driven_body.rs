//! Driven bodies: interface points, kinematics windows, window-averaged forces, checkpoints.

use fluid_sph::coupling::BodyKinematics;
use fluid_sph::geometry::{BodyMotion, ChannelEnds, ChannelGeometry, Cylinder, Plate};
use fluid_sph::params::FluidParams;
use fluid_sph::{FluidSolver, Scene};

/// A short closed box with the cylinder and a short plate, fluid at rest.
fn scene(motion: BodyMotion) -> (Scene, FluidParams) {
    let params = FluidParams {
        dx: 0.01,
        u_ref: 0.5,
        sound_speed: 5.0,
        nu: 1e-3,
        ..FluidParams::default()
    };
    let geom = ChannelGeometry {
        length: 0.6,
        height: 0.41,
        cylinder: Some(Cylinder {
            centre: [0.2, 0.2],
            radius: 0.05,
        }),
        plate: Some(Plate {
            length: 0.15,
            thickness: 0.02,
            y_offset: 0.0,
            motion,
        }),
        ends: ChannelEnds::Closed,
    };
    (Scene::channel(&geom, &params).unwrap(), params)
}

fn rest(points: &[fluid_sph::coupling::InterfacePoint]) -> BodyKinematics {
    BodyKinematics {
        pos: points.iter().map(|p| p.x).collect(),
        vel: vec![[0.0; 2]; points.len()],
        acc: vec![[0.0; 2]; points.len()],
    }
}

/// Translated by `d` in y, moving with velocity `v` in y.
fn moved(points: &[fluid_sph::coupling::InterfacePoint], d: f64, v: f64) -> BodyKinematics {
    BodyKinematics {
        pos: points.iter().map(|p| [p.x[0], p.x[1] + d]).collect(),
        vel: vec![[0.0, v]; points.len()],
        acc: vec![[0.0; 2]; points.len()],
    }
}

#[test]
fn interface_points_are_the_plate_particles() {
    let (s, p) = scene(BodyMotion::Driven);
    let solver = FluidSolver::new(s, p).unwrap();
    let plate = solver.body_index("plate").unwrap();
    let pts = solver.interface_points(plate).unwrap();
    // 0.02 × (0.6 − 0.249): two rows at Δx = 0.01, total volume ≈ the plate area outside the disc
    assert!(
        pts.iter()
            .all(|q| q.x[1] > 0.19 && q.x[1] < 0.21 && q.x[0] < 0.4)
    );
    let area: f64 = pts.iter().map(|q| q.volume).sum();
    assert!((area - 0.02 * 0.15).abs() < 0.02 * 0.02, "area {area}");
    let cyl = solver.body_index("cylinder").unwrap();
    assert!(solver.interface_points(cyl).is_err());
}

/// A driven plate held at rest gives bit-for-bit the forces of the fixed plate.
#[test]
fn driven_at_rest_equals_fixed() {
    let (s, p) = scene(BodyMotion::Fixed);
    let mut fixed = FluidSolver::new(s, p).unwrap();
    let (s, p) = scene(BodyMotion::Driven);
    let mut driven = FluidSolver::new(s, p).unwrap();
    let plate = driven.body_index("plate").unwrap();
    let pts = driven.interface_points(plate).unwrap();
    // start both with the same small flow so that forces are not zero
    for s in [&mut fixed, &mut driven] {
        let v = s.velocities_mut();
        for (k, x) in v.iter_mut().enumerate() {
            x[0] = 0.05 * ((k % 7) as f64 / 7.0);
        }
    }
    driven
        .set_body_kinematics(plate, 0.0, rest(&pts), 0.01, rest(&pts))
        .unwrap();
    let w = driven.advance_window(plate, 0.01).unwrap();
    fixed.advance_to(0.01).unwrap();
    assert_eq!(fixed.steps(), w.steps);
    assert_eq!(fixed.body_forces(), driven.body_forces());
    let sum: [f64; 2] = w
        .per_particle
        .iter()
        .fold([0.0; 2], |a, f| [a[0] + f[0], a[1] + f[1]]);
    assert!((sum[0] - w.total[0]).abs() <= 1e-12 * w.total[0].abs().max(1e-12));
    assert!((sum[1] - w.total[1]).abs() <= 1e-12 * w.total[1].abs().max(1e-12));
    assert!(w.total[0].abs() > 0.0);
}

/// Moving the plate up through still fluid: the fluid resists (force against the motion), and
/// restoring a checkpoint repeats the window exactly.
#[test]
fn moving_plate_resisted_and_checkpoint_repeats() {
    let (s, p) = scene(BodyMotion::Driven);
    let mut solver = FluidSolver::new(s, p).unwrap();
    let plate = solver.body_index("plate").unwrap();
    let pts = solver.interface_points(plate).unwrap();
    let v = 0.2;
    let dt_w = 0.005;
    let mut t = 0.0;
    let mut d = 0.0;
    let mut last = None;
    for _ in 0..4 {
        let cp = solver.checkpoint();
        let start = moved(&pts, d, v);
        let end = moved(&pts, d + v * dt_w, v);
        solver
            .set_body_kinematics(plate, t, start.clone(), t + dt_w, end.clone())
            .unwrap();
        let w1 = solver.advance_window(plate, dt_w).unwrap();
        solver.restore(&cp);
        solver
            .set_body_kinematics(plate, t, start, t + dt_w, end)
            .unwrap();
        let w2 = solver.advance_window(plate, dt_w).unwrap();
        assert_eq!(w1, w2, "restore must repeat the window exactly");
        t += dt_w;
        d += v * dt_w;
        last = Some(w2);
    }
    let w = last.unwrap();
    assert!(
        w.total[1] < 0.0,
        "fluid force on a plate moving up: {:?}",
        w.total
    );
    assert!((solver.time() - 4.0 * dt_w).abs() < 1e-12);
}

#[test]
fn bad_kinematics_rejected() {
    let (s, p) = scene(BodyMotion::Driven);
    let mut solver = FluidSolver::new(s, p).unwrap();
    let plate = solver.body_index("plate").unwrap();
    let pts = solver.interface_points(plate).unwrap();
    let mut k = rest(&pts);
    k.pos.pop();
    assert!(
        solver
            .set_body_kinematics(plate, 0.0, k.clone(), 0.1, rest(&pts))
            .is_err()
    );
    let mut k = rest(&pts);
    k.vel[0][1] = f64::NAN;
    assert!(
        solver
            .set_body_kinematics(plate, 0.0, k, 0.1, rest(&pts))
            .is_err()
    );
}

/// A checkpoint re-expressed for another sound speed keeps every particle's pressure, and
/// the solver built with that sound speed restores it.
#[test]
fn rescaled_checkpoint_keeps_the_pressure_field() {
    let (s, p) = scene(BodyMotion::Fixed);
    let mut slow = FluidSolver::new(s, p.clone()).unwrap();
    for (k, x) in slow.velocities_mut().iter_mut().enumerate() {
        x[0] = 0.05 * ((k % 7) as f64 / 7.0);
    }
    slow.advance_to(0.01).unwrap();
    let p_slow: Vec<f64> = slow
        .state()
        .rho
        .iter()
        .map(|&r| slow.pressure_of(r))
        .collect();
    let spread = p_slow.iter().fold(0.0f64, |a, &q| a.max(q.abs()));
    assert!(spread > 0.0, "the flow made no pressure");

    let mut cp = slow.checkpoint();
    cp.rescale_sound_speed(p.rho0, p.sound_speed, 2.0 * p.sound_speed);
    let (s, _) = scene(BodyMotion::Fixed);
    let fast_params = FluidParams {
        sound_speed: 2.0 * p.sound_speed,
        ..p
    };
    let mut fast = FluidSolver::new(s, fast_params).unwrap();
    fast.restore_checked(&cp).unwrap();
    let st = fast.state();
    assert_eq!(st.vel, slow.state().vel);
    assert_eq!(st.pos, slow.state().pos);
    for (k, (&r, &q)) in st.rho.iter().zip(&p_slow).enumerate() {
        let q_fast = fast.pressure_of(r);
        assert!(
            (q_fast - q).abs() <= 1e-9 * spread,
            "particle {k}: pressure {q_fast} Pa after rescaling, {q} Pa before"
        );
    }
    // The density deviations are a quarter of the slow fluid's.
    let dev = |rho: &[f64]| rho.iter().map(|r| (r - p.rho0).abs()).sum::<f64>();
    let ratio = dev(&fast.state().rho) / dev(&slow.state().rho);
    assert!((ratio - 0.25).abs() < 1e-9, "deviation ratio {ratio}");
}

/// The viscous part of the window forces: over a one-step window its sum is the step's viscous
/// body force, and for a plate sliding along its length through still fluid it opposes the
/// motion (no-slip drags the fluid along).
#[test]
fn viscous_part_of_window_forces() {
    let (s, p) = scene(BodyMotion::Driven);
    let mut solver = FluidSolver::new(s, p).unwrap();
    let plate = solver.body_index("plate").unwrap();
    let pts = solver.interface_points(plate).unwrap();
    let sliding = |d: f64, v: f64| BodyKinematics {
        pos: pts.iter().map(|q| [q.x[0] + d, q.x[1]]).collect(),
        vel: vec![[v, 0.0]; pts.len()],
        acc: vec![[0.0; 2]; pts.len()],
    };
    let v = 0.2;
    let (mut t, mut d) = (0.0, 0.0);
    let dt_w = 0.005;
    for _ in 0..4 {
        solver
            .set_body_kinematics(plate, t, sliding(d, v), t + dt_w, sliding(d + v * dt_w, v))
            .unwrap();
        let w = solver.advance_window(plate, dt_w).unwrap();
        assert_eq!(w.per_particle_viscous.len(), w.per_particle.len());
        let fv = w
            .per_particle_viscous
            .iter()
            .fold([0.0; 2], |a, f| [a[0] + f[0], a[1] + f[1]]);
        assert!(
            fv[0] < 0.0,
            "viscous force on a plate sliding in +x: {fv:?}"
        );
        t += dt_w;
        d += v * dt_w;
    }
    // one fluid step: the window average is that step's force
    let dt_one = 1e-6;
    solver
        .set_body_kinematics(
            plate,
            t,
            sliding(d, v),
            t + dt_one,
            sliding(d + v * dt_one, v),
        )
        .unwrap();
    let w = solver.advance_window(plate, dt_one).unwrap();
    assert_eq!(w.steps, 1);
    let fv = w
        .per_particle_viscous
        .iter()
        .fold([0.0; 2], |a, f| [a[0] + f[0], a[1] + f[1]]);
    let step = solver.body_forces_viscous()[plate];
    let scale = step[0].hypot(step[1]);
    assert!(scale > 0.0);
    for k in 0..2 {
        assert!(
            (fv[k] - step[k]).abs() <= 1e-10 * scale,
            "component {k}: window {} against step {}",
            fv[k],
            step[k]
        );
    }
}

/// The gauge weights are the wall force's response to a uniform pressure: a solver whose
/// equation of state carries a background pressure p_b gives each plate particle the force of
/// the solver without it plus p_b q_p, on the same state. On the initial lattice the plate's
/// weights add up to the open root face (the plate alone is not a closed body; its 0.02 m root
/// face lies inside the cylinder, so a uniform pressure p pushes it by −0.02 p in x): Σ q ≈
/// (−0.02, 0) m.
#[test]
fn gauge_weights_are_the_force_of_a_uniform_pressure() {
    let p_b = 1000.0;
    let forces = |background_pressure: f64| {
        let (s, p) = scene(BodyMotion::Driven);
        let p = FluidParams {
            background_pressure,
            ..p
        };
        let mut solver = FluidSolver::new(s, p).unwrap();
        let plate = solver.body_index("plate").unwrap();
        let n = solver.interface_points(plate).unwrap().len();
        let q = solver.gauge_weights(plate).unwrap();
        let ev = solver.evaluate_forces();
        // sorted boundary order → interface-point order of the plate
        let st = solver.state();
        let first = (0..st.wall_pos.len())
            .filter(|&k| st.wall_body[k] as usize == plate)
            .map(|k| st.wall_original[k] as usize)
            .min()
            .unwrap();
        let mut f = vec![[0.0; 2]; n];
        for k in 0..st.wall_pos.len() {
            if st.wall_body[k] as usize == plate {
                f[st.wall_original[k] as usize - first] = ev.wall[k];
            }
        }
        (f, q)
    };
    let (f0, q0) = forces(0.0);
    let (f1, q1) = forces(p_b);
    assert_eq!(q0, q1, "the weights do not depend on the pressure");
    let scale = q0
        .iter()
        .map(|q| q[0].abs().max(q[1].abs()))
        .fold(0.0, f64::max)
        * p_b;
    for ((a, b), q) in f0.iter().zip(&f1).zip(&q0) {
        for c in 0..2 {
            let expected = a[c] + p_b * q[c];
            assert!(
                (b[c] - expected).abs() <= 1e-9 * scale,
                "force {} against {expected} (p_b q = {})",
                b[c],
                p_b * q[c]
            );
        }
    }
    let s = q0.iter().fold([0.0; 2], |s, q| [s[0] + q[0], s[1] + q[1]]);
    // measured: (−0.01954, 0): the lattice is symmetric about the plate's mid-line
    assert!((s[0] + 0.02).abs() < 0.001, "closure of the plate {s:?}");
    assert!(s[1].abs() < 1e-6, "closure of the plate {s:?}");
}

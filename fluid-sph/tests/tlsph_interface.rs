//! TLSPH plate as a coupling participant: conservative force spreading (the transpose rule),
//! consistent kinematics, checkpoint/restore and the errors of the contract.

use fluid_sph::total_lagrangian::params::InterfaceVelocity;
use fluid_sph::total_lagrangian::{SphSolidParams, TlsphError, TlsphSolid};
use solid_fem::coupling::{InterfaceKinematics, SolidParticipant};

/// Deterministic pseudo-random numbers in [0, 1) (64-bit LCG, Knuth's MMIX constants).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Points at arbitrary material positions in the free plate (surfaces, tip and root region
/// included).
fn points(rng: &mut Lcg, n: usize) -> Vec<[f64; 2]> {
    let mut p: Vec<[f64; 2]> = (0..n)
        .map(|_| [0.2505 + 0.3495 * rng.next(), 0.19 + 0.02 * rng.next()])
        .collect();
    p.extend([
        [0.6, 0.19],
        [0.6, 0.21],
        [0.6, 0.2],
        [0.25, 0.2],
        [0.4, 0.21],
    ]);
    p
}

#[test]
fn spreading_conserves_force_and_power() {
    let mut rng = Lcg(7);
    let mut solid = TlsphSolid::new(&SphSolidParams::csm3()).unwrap();
    let pts = points(&mut rng, 300);
    solid.setup(&pts).unwrap();
    assert_eq!(solid.n_points(), pts.len());
    let h = solid.interface().unwrap();
    let plate = solid.plate();
    let f: Vec<[f64; 2]> = pts
        .iter()
        .map(|_| [rng.next() - 0.5, 3.0 * rng.next() - 1.0])
        .collect();
    let mut spread = vec![[0.0; 2]; plate.n_particles()];
    h.spread(&f, &mut spread);
    let sum = |v: &[[f64; 2]]| v.iter().fold([0.0, 0.0], |s, x| [s[0] + x[0], s[1] + x[1]]);
    let (fs, fp) = (sum(&spread), sum(&f));
    let mag: f64 = f.iter().map(|x| x[0].abs() + x[1].abs()).sum();
    assert!(
        (fs[0] - fp[0]).abs() < 1e-13 * mag && (fs[1] - fp[1]).abs() < 1e-13 * mag,
        "{fs:?} vs {fp:?}"
    );
    // Power: any particle velocities, interpolated with the same weights.
    let v: Vec<[f64; 2]> = (0..plate.n_particles())
        .map(|_| [rng.next() - 0.5, rng.next() - 0.5])
        .collect();
    let mut vp = vec![[0.0; 2]; pts.len()];
    h.interpolate(&v, &mut vp);
    let p_particles: f64 = spread
        .iter()
        .zip(&v)
        .map(|(a, b)| a[0] * b[0] + a[1] * b[1])
        .sum();
    let p_points: f64 = f
        .iter()
        .zip(&vp)
        .map(|(a, b)| a[0] * b[0] + a[1] * b[1])
        .sum();
    assert!(
        (p_particles - p_points).abs() < 1e-13 * mag,
        "{p_particles} vs {p_points}"
    );
    // Consistency: linear fields are interpolated exactly (X itself, and an affine motion).
    let x0 = plate.reference_positions();
    let lin: Vec<[f64; 2]> = x0
        .iter()
        .map(|x| [0.3 * x[0] - x[1] + 0.1, 2.0 * x[1] - 0.5])
        .collect();
    let mut lp = vec![[0.0; 2]; pts.len()];
    h.interpolate(&lin, &mut lp);
    for (p, l) in pts.iter().zip(&lp) {
        assert!((l[0] - (0.3 * p[0] - p[1] + 0.1)).abs() < 1e-13);
        assert!((l[1] - (2.0 * p[1] - 0.5)).abs() < 1e-13);
    }
}

/// The total force the plate receives in `advance` is the point forces' total: with the
/// particle loads `m g + Hᵀ f`, Σ loads = weight + Σ f.
#[test]
fn advance_applies_the_spread_forces() {
    let mut rng = Lcg(11);
    let mut solid = TlsphSolid::new(&SphSolidParams::csm3()).unwrap();
    let pts = points(&mut rng, 50);
    solid.setup(&pts).unwrap();
    let f: Vec<[f64; 2]> = pts.iter().map(|_| [0.0, 0.1 * rng.next()]).collect();
    solid.advance(1e-3, &f).unwrap();
    let plate = solid.plate();
    let weight: f64 = plate.body_forces().iter().map(|b| b[1]).sum();
    let expected = weight + f.iter().map(|x| x[1]).sum::<f64>();
    let got: f64 = solid.particle_loads().iter().map(|x| x[1]).sum();
    assert!((got - expected).abs() < 1e-12 * expected.abs());
    // The free particles carry ρ g V each; the clamped ones' share goes straight to the support.
    let free_volume: f64 = plate.volumes()[..plate.n_free()].iter().sum();
    assert!((weight + 1000.0 * 2.0 * free_volume).abs() < 1e-12);
    let report = solid.last_report();
    assert_eq!(
        report.substeps,
        (1e-3 / plate.max_time_step()).ceil() as usize
    );
    assert!((report.dt * report.substeps as f64 - 1e-3).abs() < 1e-15);
    assert!((solid.time() - 1e-3).abs() < 1e-15);
}

#[test]
fn checkpoint_and_restore_are_bit_identical() {
    let mut rng = Lcg(3);
    let mut solid = TlsphSolid::new(&SphSolidParams::csm3()).unwrap();
    let pts = points(&mut rng, 40);
    solid.setup(&pts).unwrap();
    let zero = vec![[0.0; 2]; pts.len()];
    for _ in 0..5 {
        solid.advance(2e-3, &zero).unwrap();
    }
    let cp = solid.checkpoint();
    let f1: Vec<[f64; 2]> = pts.iter().map(|_| [rng.next(), -rng.next()]).collect();
    let f2: Vec<[f64; 2]> = pts.iter().map(|_| [-rng.next(), rng.next()]).collect();
    let run = |solid: &mut TlsphSolid, f: &[[f64; 2]]| {
        solid.advance(2e-3, f).unwrap();
        solid.advance(2e-3, f).unwrap();
        let mut k = InterfaceKinematics::default();
        solid.interface_kinematics(&mut k).unwrap();
        (k, solid.state().clone())
    };
    let (k1, s1) = run(&mut solid, &f1);
    solid.restore(&cp);
    assert_eq!(solid.state(), &cp);
    let (k2, s2) = run(&mut solid, &f2);
    assert_ne!(k1, k2, "different forces must change the window");
    solid.restore(&cp);
    let (k3, s3) = run(&mut solid, &f1);
    assert_eq!(k1, k3, "restore + same forces is bit-identical");
    assert_eq!(s1, s3);
    assert_ne!(s1, s2);
    assert_eq!(k1.displacement.len(), pts.len());
    assert_eq!(k1.acceleration.len(), pts.len());
}

/// The reported velocity is by default the window mean `(u(t + Δt_c) − u(t))/Δt_c` at the
/// points, the velocity of the straight path on which the fluid moves its dummies; with
/// `InterfaceVelocity::EndOfWindow` it is the particles' velocity after the last sub-step.
/// The two differ (the plate is still accelerating under gravity), and a restore falls back
/// to the state's velocity until the next advance.
#[test]
fn interface_velocity_is_the_window_mean_by_default() {
    let mut rng = Lcg(5);
    let pts = points(&mut rng, 60);
    let dt = 2e-3;
    let kinematics = |velocity: InterfaceVelocity| {
        let mut params = SphSolidParams::csm3();
        params.interface.velocity = velocity;
        let mut solid = TlsphSolid::new(&params).unwrap();
        solid.setup(&pts).unwrap();
        let zero = vec![[0.0; 2]; pts.len()];
        let mut before = InterfaceKinematics::default();
        let mut after = InterfaceKinematics::default();
        solid.advance(dt, &zero).unwrap();
        solid.interface_kinematics(&mut before).unwrap();
        let cp = solid.checkpoint();
        solid.advance(dt, &zero).unwrap();
        solid.interface_kinematics(&mut after).unwrap();
        let mut end = InterfaceKinematics::default();
        solid.restore(&cp);
        solid.interface_kinematics(&mut end).unwrap();
        (before, after, end)
    };
    let (before, after, restored) = kinematics(InterfaceVelocity::WindowMean);
    let mut largest: f64 = 0.0;
    for p in 0..pts.len() {
        for c in 0..2 {
            let mean = (after.displacement[p][c] - before.displacement[p][c]) / dt;
            let got = after.velocity[p][c];
            assert!(
                (got - mean).abs() <= 1e-9 * mean.abs().max(1e-6),
                "point {p}: velocity {got} against the window mean {mean}"
            );
            largest = largest.max(mean.abs());
        }
    }
    assert!(largest > 1e-3, "the plate moved: {largest} m/s");
    let (_, end_after, _) = kinematics(InterfaceVelocity::EndOfWindow);
    assert_eq!(end_after.displacement, after.displacement);
    assert_ne!(end_after.velocity, after.velocity);
    // After a restore to the first window's end and before any advance: the state's velocity,
    // which is what EndOfWindow reported at that point.
    let (end_before, _, _) = kinematics(InterfaceVelocity::EndOfWindow);
    assert_eq!(restored.velocity, end_before.velocity);
}

#[test]
fn contract_errors() {
    let mut solid = TlsphSolid::new(&SphSolidParams::csm3()).unwrap();
    let mut k = InterfaceKinematics::default();
    assert!(matches!(
        solid.advance(1e-3, &[]),
        Err(TlsphError::NotSetUp)
    ));
    assert!(matches!(
        solid.interface_kinematics(&mut k),
        Err(TlsphError::NotSetUp)
    ));
    for bad in [[0.61, 0.2], [0.4, 0.2105], [f64::NAN, 0.2]] {
        let err = solid.setup(&[[0.4, 0.2], bad]).unwrap_err();
        assert!(
            matches!(err, TlsphError::PointOutsidePlate { index: 1, .. }),
            "{err}"
        );
    }
    solid.setup(&[[0.4, 0.2], [0.5, 0.19]]).unwrap();
    assert!(matches!(
        solid.advance(1e-3, &[[0.0; 2]]),
        Err(TlsphError::InterfaceSize {
            expected: 2,
            got: 1,
            ..
        })
    ));
    assert!(matches!(
        solid.advance(1e-3, &[[0.0; 2], [f64::INFINITY, 0.0]]),
        Err(TlsphError::NonFiniteForce { index: 1, .. })
    ));
    assert!(matches!(
        solid.advance(-1.0, &[[0.0; 2]; 2]),
        Err(TlsphError::InvalidWindow(_))
    ));
    assert_eq!(solid.time(), 0.0);
    solid.advance(1e-3, &[[0.0; 2]; 2]).unwrap();
    solid.interface_kinematics(&mut k).unwrap();
    // Under gravity alone the plate starts to fall: a_p = g at t → 0 (no stress yet).
    assert!(k.velocity.iter().all(|v| v[1] < 0.0));
}

//! Fast physics tests of the fluid core: conservation, still water, Poiseuille flow.

use fluid_sph::FluidSolver;
use fluid_sph::coupling::BodyKinematics;
use fluid_sph::geometry::{ChannelEnds, ChannelGeometry};
use fluid_sph::kernel::Kernel;
use fluid_sph::params::{
    FluidParams, ShiftingParams, ViscousForm, WallExtrapolation, WallViscosity,
};
use fluid_sph::scene::{AnnulusWall, ParticleKind, Scene};

fn rng(seed: &mut u64) -> f64 {
    *seed = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *seed;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 53) as f64 - 0.5
}

fn closed_box(width: f64, height: f64, params: &FluidParams) -> Scene {
    let geom = ChannelGeometry {
        length: width,
        height,
        cylinder: None,
        plate: None,
        ends: ChannelEnds::Closed,
    };
    Scene::channel(&geom, params).unwrap()
}

/// A 0.2 × 0.1 m closed box whose particles are displaced by up to 0.15 Δx, with random
/// velocities (±0.5 m/s) and densities (±0.5 %), from `seed`.
fn disordered_box(params: &FluidParams, seed: u64) -> Scene {
    let mut scene = closed_box(0.2, 0.1, params);
    let mut seed = seed;
    for (p, (v, r)) in scene
        .pos
        .iter_mut()
        .zip(scene.vel.iter_mut().zip(scene.rho.iter_mut()))
    {
        p[0] += 0.3 * params.dx * rng(&mut seed);
        p[1] += 0.3 * params.dx * rng(&mut seed);
        *v = [rng(&mut seed), rng(&mut seed)];
        *r = 1000.0 * (1.0 + 0.01 * rng(&mut seed));
    }
    scene
}

/// Σ of all pair forces (fluid–fluid and fluid–wall, pressure + viscous) vanishes to round-off
/// on a disordered particle set with random velocities and densities (TIC off: it is the only
/// non-conservative term, by design).
#[test]
fn pair_forces_sum_to_zero() {
    let params = FluidParams {
        dx: 0.01,
        tensile_instability_control: false,
        nu: 1e-2,
        ..FluidParams::default()
    };
    let scene = disordered_box(&params, 3);
    let mut solver = FluidSolver::new(scene, params).unwrap();
    let forces = solver.evaluate_forces();
    let (ff, wf) = (forces.fluid, forces.wall);
    let mut sum = [0.0; 2];
    let mut mag = 0.0;
    for f in ff.iter().chain(&wf) {
        sum[0] += f[0];
        sum[1] += f[1];
        mag += f[0].abs() + f[1].abs();
    }
    let wall_total: f64 = wf.iter().map(|f| f[0].abs() + f[1].abs()).sum();
    assert!(
        wall_total > 1e-3 * mag,
        "walls must take part: {wall_total} vs {mag}"
    );
    assert!(
        sum[0].abs() < 1e-13 * mag && sum[1].abs() < 1e-13 * mag,
        "Σ f = {sum:?}, Σ|f| = {mag}"
    );
}

/// With `tic_beside_walls = false` TIC acts only away from walls: on a disordered box whose
/// pressures straddle zero, each fluid particle with a boundary particle within its support
/// gets exactly the force of the solver without TIC, every other particle exactly that of the
/// solver with TIC, and both groups hold particles for which the two solvers differ.
#[test]
fn tic_left_out_beside_walls() {
    let tic = FluidParams {
        dx: 0.005,
        nu: 1e-2,
        ..FluidParams::default()
    };
    let off = FluidParams {
        tensile_instability_control: false,
        ..tic.clone()
    };
    let beside_off = FluidParams {
        tic_beside_walls: false,
        ..tic.clone()
    };
    let scene = disordered_box(&tic, 5);
    let mut with_tic = FluidSolver::new(scene.clone(), tic).unwrap();
    let mut without = FluidSolver::new(scene.clone(), off).unwrap();
    let mut solver = FluidSolver::new(scene, beside_off).unwrap();
    let (a, b, c) = (
        with_tic.evaluate_forces().fluid,
        without.evaluate_forces().fluid,
        solver.evaluate_forces().fluid,
    );
    let state = solver.state();
    let support2 = solver.kernel().support_radius().powi(2);
    let (mut beside_differing, mut away_differing) = (0, 0);
    for i in 0..state.pos.len() {
        if state.kind[i] != ParticleKind::Fluid {
            continue;
        }
        let x = state.pos[i];
        let beside = state.wall_pos.iter().any(|w| {
            let r2 = (x[0] - w[0]).powi(2) + (x[1] - w[1]).powi(2);
            r2 < support2 && r2 > 0.0
        });
        let expected = if beside { b[i] } else { a[i] };
        assert_eq!(
            c[i], expected,
            "particle {i} at {x:?} (beside a wall: {beside})"
        );
        if a[i] != b[i] {
            if beside {
                beside_differing += 1;
            } else {
                away_differing += 1;
            }
        }
    }
    assert!(
        beside_differing > 10 && away_differing > 10,
        "TIC must matter in both groups: {beside_differing} beside walls, {away_differing} away"
    );
}

/// The viscous part of the wall forces is what the no-slip term adds: on the same disordered
/// state, the wall forces with no-slip walls minus those with free-slip walls equal the no-slip
/// run's viscous part, particle by particle, and a free-slip wall has no viscous part.
#[test]
fn wall_force_viscous_part_is_the_no_slip_term() {
    let no_slip = FluidParams {
        dx: 0.01,
        nu: 1e-2,
        ..FluidParams::default()
    };
    let free_slip = FluidParams {
        wall_viscosity: WallViscosity::FreeSlip,
        ..no_slip.clone()
    };
    let scene = disordered_box(&no_slip, 11);
    let a = FluidSolver::new(scene.clone(), no_slip)
        .unwrap()
        .evaluate_forces();
    let b = FluidSolver::new(scene, free_slip)
        .unwrap()
        .evaluate_forces();
    let scale: f64 =
        a.wall.iter().map(|f| f[0].abs() + f[1].abs()).sum::<f64>() / a.wall.len() as f64;
    let viscous: f64 = a.wall_viscous.iter().map(|f| f[0].abs() + f[1].abs()).sum();
    assert!(
        viscous > 1e-2 * scale,
        "the no-slip walls must carry a viscous force: {viscous}"
    );
    for k in 0..a.wall.len() {
        for d in 0..2 {
            let difference = a.wall[k][d] - b.wall[k][d];
            assert!(
                (difference - a.wall_viscous[k][d]).abs() < 1e-12 * scale,
                "boundary particle {k}, component {d}: no-slip − free-slip = {difference}, viscous part {}",
                a.wall_viscous[k][d]
            );
            assert_eq!(b.wall_viscous[k][d], 0.0, "free slip has no viscous part");
        }
    }
}

/// Still fluid in a closed box without gravity stays still (from a disordered start the
/// particles settle, but velocities stay tiny).
#[test]
fn still_box_without_gravity() {
    let params = FluidParams {
        dx: 0.01,
        u_ref: 1.0,
        sound_speed: 10.0,
        ..FluidParams::default()
    };
    let scene = closed_box(0.2, 0.2, &params);
    let mut solver = FluidSolver::new(scene, params).unwrap();
    for _ in 0..300 {
        solver.step().unwrap();
    }
    let vmax = solver.state().max_speed;
    assert!(vmax < 1e-10, "max speed {vmax}");
}

/// A background pressure p_b enters the equation of state (p(ρ0) = p_b) and, on the lattice of
/// a closed box at rest, exerts no net force on any fluid particle or wall particle: the
/// pairwise dummy pressure carries it up to the walls, and the lattice closes every particle's
/// unit-pressure sum Σ_j V_j ∇W_ij. (Under time stepping a large p_b does not keep the square
/// lattice: the particles rearrange, as they do under any strong uniform compression.)
#[test]
fn background_pressure_is_uniform_on_the_lattice() {
    let p_b = 1.0e4;
    let params = FluidParams {
        dx: 0.01,
        sound_speed: 10.0,
        background_pressure: p_b,
        ..FluidParams::default()
    };
    let v = params.dx * params.dx;
    let mut solver = FluidSolver::new(closed_box(0.2, 0.2, &params), params).unwrap();
    assert_eq!(solver.pressure_of(1000.0), p_b, "p(ρ0) = p_b");
    let forces = solver.evaluate_forces();
    // scale of one pair force: p_b V² |∇W| ~ p_b V
    let scale = p_b * v;
    let worst = forces
        .fluid
        .iter()
        .map(|f| f[0].hypot(f[1]))
        .fold(0.0, f64::max);
    assert!(
        worst < 1e-10 * scale,
        "largest net force on a fluid particle {worst} N/m against {scale}"
    );
    // the walls: pushed outwards, nothing in total; the dummy particles below the fluid
    // (corners included) carry p_b × width downwards, the lattice quadrature being exact for a
    // flat wall with the first fluid row Δx/2 from it
    let walls = &solver.state().wall_pos;
    let (mut total, mut below) = ([0.0; 2], 0.0);
    for (x, f) in walls.iter().zip(&forces.wall) {
        total = [total[0] + f[0], total[1] + f[1]];
        if x[1] < 0.0 {
            below += f[1];
        }
    }
    assert!(
        total[0].hypot(total[1]) < 1e-9 * p_b,
        "net force on the walls {total:?}"
    );
    let expected = -p_b * 0.2;
    assert!(
        (below - expected).abs() < 1e-9 * p_b,
        "bottom wall {below} N/m, expected {expected}"
    );
}

/// Hydrostatic water column (Antuono diffusion, no shifting: with gravity the shifting drives a
/// slow spurious near-wall drift, see docs/validation.md): after the start-up acoustic transient
/// has decayed (2 s ≈ 140 acoustic crossings) the spurious velocities are below 0.5 % of √(gH),
/// no particle approached the bottom closer than Δx/4, and the bottom pressure is ρ0 g H within
/// 3 %. With either dummy-wall extrapolation.
#[test]
fn hydrostatic_box_stays_still() {
    check_hydrostatic(WallExtrapolation::Pairwise);
}

/// As [`hydrostatic_box_stays_still`] with Adami's Shepard-averaged dummy pressure, whose
/// hydrostatic term ρ_f g·(r_k − r_f) must carry the right sign to hold the column up.
#[test]
fn hydrostatic_box_stays_still_with_shepard_walls() {
    check_hydrostatic(WallExtrapolation::Shepard);
}

fn check_hydrostatic(wall_extrapolation: WallExtrapolation) {
    let g: f64 = 9.81;
    let height: f64 = 0.2;
    let params = FluidParams {
        dx: 0.01,
        u_ref: (g * height).sqrt(),
        sound_speed: 10.0 * (g * height).sqrt(),
        gravity: [0.0, -g],
        density_diffusion: fluid_sph::params::DensityDiffusion::Antuono { delta: 0.1 },
        shifting: None,
        wall_extrapolation,
        ..FluidParams::default()
    };
    let mut scene = closed_box(0.2, height, &params);
    scene.set_hydrostatic(&params, height);
    let mut solver = FluidSolver::new(scene, params.clone()).unwrap();
    solver.advance_to(2.0).unwrap();
    let st = solver.state();
    let vmax = st.vel.iter().map(|v| v[0].hypot(v[1])).fold(0.0, f64::max);
    let scale = (g * height).sqrt();
    assert!(vmax < 0.005 * scale, "max speed {vmax} vs √(gH) = {scale}");
    let ymin = st.pos.iter().map(|p| p[1]).fold(1.0, f64::min);
    assert!(ymin > 0.25 * params.dx, "lowest particle at y = {ymin}");
    let bottom: Vec<f64> = st
        .pos
        .iter()
        .zip(&st.rho)
        .filter(|(p, _)| p[1] < params.dx)
        .map(|(_, &r)| solver.pressure_of(r))
        .collect();
    let p_bottom = bottom.iter().sum::<f64>() / bottom.len() as f64;
    let expected = 1000.0 * g * (height - 0.5 * params.dx);
    assert!(
        (p_bottom / expected - 1.0).abs() < 0.03,
        "bottom pressure {p_bottom} vs {expected}"
    );
}

/// The Couette cell of the two tests below: a fixed inner cylinder (R1 = 0.05 m, the
/// Turek–Hron one, at R1/Δx = 20) and an outer one (R2 = 0.1 m) turning at U = 1 m/s, started
/// from the exact profile u_θ = A r + B/r and run for 1 s (four viscous times (R2 − R1)²/ν).
struct CouetteCell {
    /// Torque on the fixed inner cylinder (tangential forces of its boundary particles times
    /// R1, mean over the last 0.5 s) [N m/m].
    torque_inner: f64,
    /// |torque| on the turning outer cylinder, likewise [N m/m].
    torque_outer: f64,
    /// The exact torque 4π μ |B| [N m/m].
    exact: f64,
    /// The torque T + 2π μ U R2 of the traction μ ∂u_θ/∂r [N m/m].
    laplacian_traction: f64,
    /// Mean u_θ minus the exact one, over U, in each radial bin of Δx, inner to outer.
    profile_error: Vec<f64>,
}

fn couette_cell(viscous_form: ViscousForm) -> CouetteCell {
    let (r1, r2, u_wall, nu) = (0.05, 0.1, 1.0, 0.01);
    let params = FluidParams {
        dx: 0.0025,
        nu,
        u_ref: u_wall,
        sound_speed: 10.0 * u_wall,
        threads: 1,
        viscous_form,
        ..FluidParams::default()
    };
    let omega2 = u_wall / r2;
    let b = -omega2 * r1 * r1 * r2 * r2 / (r2 * r2 - r1 * r1);
    let a = omega2 * r2 * r2 / (r2 * r2 - r1 * r1);
    let mut scene = Scene::annulus(r1, r2, AnnulusWall::Outer, &params).unwrap();
    let c = [0.5 * scene.box_extent[0], 0.5 * scene.box_extent[1]];
    for (p, v) in scene.pos.iter().zip(scene.vel.iter_mut()) {
        let (x, y) = (p[0] - c[0], p[1] - c[1]);
        let r = x.hypot(y);
        let u = a * r + b / r;
        *v = [-u * y / r, u * x / r];
    }
    let mut fluid = FluidSolver::new(scene, params.clone()).unwrap();
    let outer = fluid.body_index("outer").unwrap();
    let (inner, outer_body) = (fluid.body_index("inner").unwrap() as u16, outer as u16);
    let pts = fluid.interface_points(outer).unwrap();
    let tangent = |x: [f64; 2], s: f64| {
        let (rx, ry) = (x[0] - c[0], x[1] - c[1]);
        let r = rx.hypot(ry);
        [-s * ry / r, s * rx / r]
    };
    let kin = BodyKinematics {
        pos: pts.iter().map(|q| q.x).collect(),
        vel: pts.iter().map(|q| tangent(q.x, u_wall)).collect(),
        acc: pts
            .iter()
            .map(|q| {
                let (rx, ry) = (q.x[0] - c[0], q.x[1] - c[1]);
                [-omega2 * omega2 * rx, -omega2 * omega2 * ry]
            })
            .collect(),
    };
    fluid
        .set_body_kinematics(outer, 0.0, kin.clone(), 1.0, kin)
        .unwrap();
    let (mut torque, mut torque_outer, mut samples) = (0.0, 0.0, 0);
    while fluid.time() < 1.0 {
        fluid.step().unwrap();
        if fluid.time() > 0.5 {
            let st = fluid.state();
            for ((x, f), body) in st.wall_pos.iter().zip(&st.wall_force).zip(&st.wall_body) {
                let t = tangent(*x, 1.0);
                if *body == inner {
                    torque += r1 * (f[0] * t[0] + f[1] * t[1]);
                } else if *body == outer_body {
                    torque_outer += r2 * (f[0] * t[0] + f[1] * t[1]);
                }
            }
            samples += 1;
        }
    }
    let mu = params.rho0 * nu;
    let exact = 4.0 * std::f64::consts::PI * mu * b.abs();
    let st = fluid.state();
    let nb = ((r2 - r1) / params.dx).round() as usize;
    let mut bins = vec![(0.0, 0usize); nb];
    for (p, v) in st.pos.iter().zip(&st.vel) {
        let (x, y) = (p[0] - c[0], p[1] - c[1]);
        let r = x.hypot(y);
        let k = (((r - r1) / params.dx).floor().max(0.0) as usize).min(nb - 1);
        bins[k].0 += (-v[0] * y + v[1] * x) / r;
        bins[k].1 += 1;
    }
    let profile_error = bins
        .iter()
        .enumerate()
        .map(|(k, (sum, n))| {
            let r = r1 + (k as f64 + 0.5) * params.dx;
            (sum / *n as f64 - (a * r + b / r)) / u_wall
        })
        .collect();
    let cell = CouetteCell {
        torque_inner: torque / samples as f64,
        torque_outer: torque_outer.abs() / samples as f64,
        exact,
        laplacian_traction: exact + 2.0 * std::f64::consts::PI * mu * u_wall * r2,
        profile_error,
    };
    eprintln!(
        "{viscous_form:?}: inner torque {:.5} N m/m, exact {:.5}; outer torque {:.5}, with the \
         Laplacian's traction {:.5}; profile errors {:?}",
        cell.torque_inner,
        cell.exact,
        cell.torque_outer,
        cell.laplacian_traction,
        cell.profile_error
    );
    cell
}

/// Circular Couette flow ([`couette_cell`]) with Morris' viscous form: the profile is within
/// 1 % of the wall speed in every radial bin of Δx, and the torque on the fixed inner cylinder
/// is within 5 % of 4π μ |B| (it converges from below: −10.8 / −4.6 / −3.0 % at R1/Δx = 5 /
/// 10 / 20, `taylor_couette` example). The torque on the turning outer wall is that of the
/// traction μ ∂u_θ/∂r which Morris' viscous term μ∇²u transmits through a wall, not of the
/// shear stress μ r ∂(u_θ/r)/∂r: the two differ by μ u_θ/r, so the outer wall's torque is
/// T + 2π μ U R2 = 2.5 T; checked within 5 % of that (docs/validation.md, session 17).
#[test]
fn couette_cell_fixed_inner_cylinder_torque() {
    let cell = couette_cell(ViscousForm::Morris);
    assert!(
        (cell.torque_inner / cell.exact - 1.0).abs() < 0.05,
        "torque on the fixed inner cylinder {} N m/m against {}",
        cell.torque_inner,
        cell.exact
    );
    assert!(
        (cell.torque_outer / cell.laplacian_traction - 1.0).abs() < 0.05,
        "torque on the turning outer cylinder {} N m/m against {} (T + 2π μ U R2)",
        cell.torque_outer,
        cell.laplacian_traction
    );
    for (k, err) in cell.profile_error.iter().enumerate() {
        assert!(
            err.abs() < 0.01,
            "u_θ in radial bin {k} off by {err} of the wall speed"
        );
    }
}

/// The Couette cell ([`couette_cell`]) with Monaghan's central form for the fluid–wall pairs
/// (`ViscousForm::MonaghanWallPairs`): the torque on the fixed inner cylinder is within 5 % of
/// 4π μ |B| (measured −2.2 %, Morris' form −3.0 %). Its no-slip is weaker: the fluid slips
/// forward beside the fixed wall and lags the turning one, by up to 1.1 and 2.7 % of the wall
/// speed (Morris' form: under 0.9 % everywhere), so the profile is checked within 3 %
/// (docs/validation.md, session 18).
#[test]
fn couette_cell_with_central_wall_pairs() {
    let cell = couette_cell(ViscousForm::MonaghanWallPairs);
    assert!(
        (cell.torque_inner / cell.exact - 1.0).abs() < 0.05,
        "torque on the fixed inner cylinder {} N m/m against {}",
        cell.torque_inner,
        cell.exact
    );
    for (k, err) in cell.profile_error.iter().enumerate() {
        assert!(
            err.abs() < 0.03,
            "u_θ in radial bin {k} off by {err} of the wall speed"
        );
    }
}

/// A Couette cell too narrow for three spacings is refused with the radii in the message; a
/// valid one has the fluid inside its two ring walls and the driven wall as asked.
#[test]
fn couette_cell_checks_its_radii() {
    let params = FluidParams {
        dx: 0.01,
        ..FluidParams::default()
    };
    let err = Scene::annulus(0.05, 0.07, AnnulusWall::Outer, &params).unwrap_err();
    assert!(
        err.to_string().contains("0.05 and 0.07 m"),
        "unexpected message: {err}"
    );
    let scene = Scene::annulus(0.05, 0.1, AnnulusWall::Inner, &params).unwrap();
    let c = [0.5 * scene.box_extent[0], 0.5 * scene.box_extent[1]];
    for p in &scene.pos {
        let r = (p[0] - c[0]).hypot(p[1] - c[1]);
        assert!(
            (0.055 - 1e-12..=0.095 + 1e-12).contains(&r),
            "fluid at r = {r}"
        );
    }
    let names: Vec<(&str, fluid_sph::BodyMotion)> = scene
        .bodies
        .iter()
        .map(|b| (b.name.as_str(), b.motion))
        .collect();
    assert_eq!(
        names,
        [
            ("outer", fluid_sph::BodyMotion::Fixed),
            ("inner", fluid_sph::BodyMotion::Driven)
        ]
    );
}

/// Body-force driven Poiseuille flow in a periodic channel reaches the parabolic profile
/// u(y) = g y (H − y)/(2ν) within 2 % of its peak.
#[test]
fn poiseuille_profile() {
    check_poiseuille(WallExtrapolation::Pairwise);
}

/// As [`poiseuille_profile`] with Adami's Shepard-extrapolated no-slip velocity.
#[test]
fn poiseuille_profile_with_shepard_walls() {
    check_poiseuille(WallExtrapolation::Shepard);
}

fn check_poiseuille(wall_extrapolation: WallExtrapolation) {
    let height = 1.0;
    let nu = 0.1;
    let u_max = 1.0;
    let g = 8.0 * nu * u_max / (height * height);
    let params = FluidParams {
        dx: 0.05,
        rho0: 1000.0,
        nu,
        u_ref: u_max,
        sound_speed: 10.0 * u_max,
        gravity: [g, 0.0],
        shifting: Some(ShiftingParams::default()),
        wall_extrapolation,
        ..FluidParams::default()
    };
    let geom = ChannelGeometry {
        length: 0.4,
        height,
        cylinder: None,
        plate: None,
        ends: ChannelEnds::Periodic,
    };
    let scene = Scene::channel(&geom, &params).unwrap();
    let mut solver = FluidSolver::new(scene, params.clone()).unwrap();
    solver.advance_to(8.0).unwrap();
    let st = solver.state();
    let nrow = (height / params.dx).round() as usize;
    let mut sum = vec![0.0; nrow];
    let mut cnt = vec![0usize; nrow];
    for ((p, v), k) in st.pos.iter().zip(&st.vel).zip(&st.kind) {
        assert_eq!(*k, ParticleKind::Fluid);
        let r = ((p[1] / params.dx).floor() as usize).min(nrow - 1);
        sum[r] += v[0];
        cnt[r] += 1;
    }
    let mut worst: f64 = 0.0;
    for r in 0..nrow {
        let y = (r as f64 + 0.5) * params.dx;
        let exact = g * y * (height - y) / (2.0 * nu);
        let sph = sum[r] / cnt[r].max(1) as f64;
        worst = worst.max((sph - exact).abs() / u_max);
        eprintln!("y = {y:.3}: sph {sph:.5} exact {exact:.5}");
    }
    eprintln!("worst Poiseuille error {worst:.4} of u_max");
    assert!(worst < 0.02, "worst profile error {worst} of u_max");
}

/// Shepard-averaged walls are refused where a plate dummy particle would average the fluid of
/// both sides (Δx = 0.01: two rows, the inner one 1.5 Δx from the farther face, against
/// 2h = 2.6 Δx), and accepted at Δx = 0.005 (four rows, 2.5 Δx); the pairwise walls take both.
#[test]
fn shepard_walls_refuse_a_plate_whose_sides_they_would_mix() {
    let geom = ChannelGeometry::turek_hron(1.0, true);
    for (dx, wall_extrapolation, ok) in [
        (0.01, WallExtrapolation::Shepard, false),
        (0.005, WallExtrapolation::Shepard, true),
        (0.01, WallExtrapolation::Pairwise, true),
    ] {
        let params = FluidParams {
            dx,
            wall_extrapolation,
            ..FluidParams::default()
        };
        match Scene::channel(&geom, &params) {
            Ok(_) => assert!(ok, "Δx = {dx}, {wall_extrapolation:?}: accepted"),
            Err(e) => {
                assert!(!ok, "Δx = {dx}, {wall_extrapolation:?}: {e}");
                let msg = e.to_string();
                assert!(
                    msg.contains("wall_extrapolation") && msg.contains("both sides"),
                    "{msg}"
                );
            }
        }
    }
}

/// The velocity gradient of the shift's Taylor correction differentiates a linear field
/// exactly on the lattice, away from the walls (the first-moment normalisation makes the
/// lattice moment the identity), and to within 15 % on a disordered set of particles.
#[test]
fn shift_velocity_gradient_of_a_linear_field() {
    let a = [[0.3, 1.0], [-0.5, -0.2]];
    let params = FluidParams {
        dx: 0.01,
        ..FluidParams::default()
    };
    let h = params.h_over_dx * params.dx;
    for (disorder, tol) in [(0.0, 1e-9), (0.3, 0.15)] {
        let mut scene = closed_box(0.2, 0.1, &params);
        let mut seed = 11;
        for p in scene.pos.iter_mut() {
            p[0] += disorder * params.dx * rng(&mut seed);
            p[1] += disorder * params.dx * rng(&mut seed);
        }
        for (p, v) in scene.pos.iter().zip(scene.vel.iter_mut()) {
            *v = [
                a[0][0] * p[0] + a[0][1] * p[1],
                a[1][0] * p[0] + a[1][1] * p[1],
            ];
        }
        let mut solver = FluidSolver::new(scene, params.clone()).unwrap();
        let g = solver.velocity_gradients();
        let pos = &solver.state().pos;
        let mut checked = 0;
        let mut worst: f64 = 0.0;
        for (x, gi) in pos.iter().zip(&g) {
            let interior =
                x[0] > 2.0 * h && x[0] < 0.2 - 2.0 * h && x[1] > 2.0 * h && x[1] < 0.1 - 2.0 * h;
            if !interior {
                continue;
            }
            checked += 1;
            let exact = [a[0][0], a[0][1], a[1][0], a[1][1]];
            for (c, e) in gi.iter().zip(exact) {
                worst = worst.max((c - e).abs());
            }
        }
        assert!(checked > 50, "{checked} interior particles");
        assert!(
            worst < tol,
            "disorder {disorder}: largest error of a gradient component {worst} > {tol} 1/s"
        );
    }
}

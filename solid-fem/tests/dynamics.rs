//! Time integration, checkpoint/restore, and what happens when Newton or the tangent fails.

use solid_fem::error::{Analysis, StepFailureCause};
use solid_fem::{
    FemError, FemParams, FemSolid, GeneralizedAlpha, MeshParams, PlateGeometry, PlateModel,
    SolidParticipant, StVenantKirchhoff, solve_static, static_workspace,
};

fn small(params: FemParams) -> FemParams {
    params.with_mesh(10, 1)
}

/// Free-dof norm of `M a + f_int(u) − f_ext`.
fn equilibrium_defect(integrator: &GeneralizedAlpha<StVenantKirchhoff>, f_ext: &[f64]) -> f64 {
    let model = integrator.model();
    let state = integrator.state();
    let dofs = model.dofs();
    let n = model.n_free();
    let (mut a, mut ma, mut f, mut fe) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    dofs.gather(&state.a, &mut a);
    model.assembler().matvec(model.mass_values(), &a, &mut ma);
    let mut f_int = vec![0.0; model.n_full()];
    model.internal_force(&state.u, &mut f_int, None);
    dofs.gather(&f_int, &mut f);
    dofs.gather(f_ext, &mut fe);
    (0..n)
        .map(|i| (ma[i] + f[i] - fe[i]).powi(2))
        .sum::<f64>()
        .sqrt()
        / fe.iter().map(|v| v * v).sum::<f64>().sqrt()
}

#[test]
fn rho_inf_one_is_newmark_with_equilibrium_at_every_step() {
    let params = small(FemParams::csm3());
    let model = PlateModel::new(&params).unwrap();
    let load = model.body_load().to_vec();
    let mut integrator = GeneralizedAlpha::new(model, params.time, params.newton).unwrap();
    let c = integrator.coefficients();
    assert_eq!(
        (c.alpha_m, c.alpha_f, c.beta, c.gamma),
        (0.5, 0.5, 0.25, 0.5)
    );
    assert!(equilibrium_defect(&integrator, &load) < 1e-12);
    for _ in 0..40 {
        integrator.advance(params.time.dt, &load).unwrap();
        let defect = equilibrium_defect(&integrator, &load);
        assert!(
            defect < 1e-7,
            "defect {defect:e} at t = {}",
            integrator.state().t
        );
    }
}

/// Global error at t = 0.4 s against a fine-step run, under gravity ramped up smoothly as
/// `sin²(π t / 0.8)` (so that the unresolved high modes are not excited and the error is that
/// of the resolved ones): halving Δt must divide it by ≈4 for every ρ∞ (second order).
#[test]
fn generalized_alpha_is_second_order_for_every_rho_inf() {
    for rho_inf in [1.0, 0.8, 0.5] {
        let tip = |dt: f64| {
            let mut p = small(FemParams::csm3());
            p.time.dt = dt;
            p.time.rho_inf = rho_inf;
            let model = PlateModel::new(&p).unwrap();
            let gravity = model.body_load().to_vec();
            let mut integrator = GeneralizedAlpha::new(model, p.time, p.newton).unwrap();
            integrator
                .equilibrate_acceleration(&vec![0.0; gravity.len()])
                .unwrap();
            let steps = (0.4 / dt).round() as usize;
            for n in 1..=steps {
                let ramp = (std::f64::consts::PI * n as f64 * dt / 0.8).sin().powi(2);
                let load: Vec<f64> = gravity.iter().map(|g| g * ramp).collect();
                integrator.advance(dt, &load).unwrap();
            }
            integrator.model().point_a(&integrator.state().u)[1]
        };
        let reference = tip(0.4 / 1280.0);
        let errors: Vec<f64> = [0.02, 0.01, 0.005]
            .iter()
            .map(|&dt| (tip(dt) - reference).abs())
            .collect();
        let (r1, r2) = (errors[0] / errors[1], errors[1] / errors[2]);
        println!("ρ∞ = {rho_inf}: errors {errors:?}, ratios {r1:.2} {r2:.2}");
        assert!(
            (3.5..4.5).contains(&r1) && (3.5..4.5).contains(&r2),
            "ρ∞ = {rho_inf}"
        );
    }
}

#[test]
fn at_rest_without_load_nothing_moves_and_newton_needs_one_iteration() {
    let mut params = small(FemParams::csm3());
    params.solid.gravity = [0.0, 0.0];
    let mut solid = FemSolid::new(&params).unwrap();
    solid.setup(&[[0.6, 0.2], [0.4, 0.195]]).unwrap();
    for _ in 0..3 {
        solid.advance(0.01, &[[0.0; 2]; 2]).unwrap();
        assert_eq!(solid.last_report().newton_iterations, 2); // 2 sub-steps of 0.005
    }
    let state = solid.checkpoint();
    assert!(
        state
            .u
            .iter()
            .chain(&state.v)
            .chain(&state.a)
            .all(|&x| x == 0.0)
    );
}

#[test]
fn checkpoint_advance_restore_advance_is_bit_identical() {
    let params = small(FemParams::csm3());
    let mut solid = FemSolid::new(&params).unwrap();
    let points = [[0.6, 0.2], [0.45, 0.21], [0.3, 0.19]];
    solid.setup(&points).unwrap();
    let forces = |k: usize| -> Vec<[f64; 2]> {
        (0..points.len())
            .map(|p| [0.1 * (k + p) as f64, -0.3 + 0.05 * (k * p) as f64])
            .collect()
    };
    for k in 0..3 {
        solid.advance(0.0075, &forces(k)).unwrap();
    }
    let checkpoint = solid.checkpoint();
    let mut first = solid_fem::InterfaceKinematics::default();
    solid.advance(0.0075, &forces(7)).unwrap();
    solid.advance(0.0075, &forces(8)).unwrap();
    solid.interface_kinematics(&mut first).unwrap();
    let after_first = solid.checkpoint();
    // A different sub-iteration in between, then back.
    solid.restore(&checkpoint);
    solid.advance(0.0075, &forces(1)).unwrap();
    solid.restore(&checkpoint);
    assert_eq!(solid.checkpoint(), checkpoint);
    solid.advance(0.0075, &forces(7)).unwrap();
    solid.advance(0.0075, &forces(8)).unwrap();
    let mut second = solid_fem::InterfaceKinematics::default();
    solid.interface_kinematics(&mut second).unwrap();
    assert_eq!(
        solid.checkpoint(),
        after_first,
        "state differs after restore"
    );
    assert_eq!(first, second, "interface kinematics differ after restore");
    assert!(first.displacement[0][1] != 0.0);
}

#[test]
fn static_step_that_fails_is_retried_with_smaller_increments() {
    let params = small(FemParams::csm1());
    let model = PlateModel::new(&params).unwrap();
    let mut ws = static_workspace(&model).unwrap();
    let reference = solve_static(&model, None, &params.statics, &params.newton, &mut ws).unwrap();
    let mut tight = params;
    tight.statics.load_steps = 1;
    tight.newton.max_iter = 4;
    let sol = solve_static(&model, None, &tight.statics, &tight.newton, &mut ws).unwrap();
    assert!(sol.report.cutbacks > 0, "{:?}", sol.report);
    let (a, b) = (model.point_a(&sol.u), model.point_a(&reference.u));
    assert!((a[1] - b[1]).abs() < 1e-9 * b[1].abs(), "{a:?} vs {b:?}");
}

#[test]
fn static_step_that_keeps_failing_reports_step_load_and_residuals() {
    let mut params = small(FemParams::csm1());
    params.newton.max_iter = 1;
    let model = PlateModel::new(&params).unwrap();
    let mut ws = static_workspace(&model).unwrap();
    let err = solve_static(&model, None, &params.statics, &params.newton, &mut ws).unwrap_err();
    let FemError::StepFailed(failure) = &err else {
        panic!("{err:?}")
    };
    assert_eq!(failure.analysis, Analysis::Static);
    assert_eq!(failure.cause, StepFailureCause::NotConverged);
    assert_eq!(failure.cutbacks, params.newton.max_cutbacks);
    assert!((failure.step_size - 0.25 / 16.0).abs() < 1e-15);
    assert_eq!(failure.residual_history.len(), 2);
    let msg = err.to_string();
    for needle in [
        "load step",
        "load factor = 0.0",
        "4 cutback",
        "residual history [",
    ] {
        assert!(msg.contains(needle), "{needle:?} missing in: {msg}");
    }
}

#[test]
fn time_step_that_keeps_failing_reports_time_step_and_residuals() {
    let mut params = small(FemParams::csm3());
    params.newton.max_iter = 1;
    params.newton.max_cutbacks = 2;
    let model = PlateModel::new(&params).unwrap();
    let load = model.body_load().to_vec();
    let mut integrator = GeneralizedAlpha::new(model, params.time, params.newton).unwrap();
    let err = integrator.advance(0.005, &load).unwrap_err();
    let FemError::StepFailed(failure) = &err else {
        panic!("{err:?}")
    };
    assert_eq!(failure.analysis, Analysis::Dynamic);
    assert_eq!(failure.start, 0.0);
    assert!((failure.step_size - 0.005 / 4.0).abs() < 1e-15);
    let msg = err.to_string();
    for needle in [
        "time step 1 failed at t [s] = 0",
        "dt [s] = 1.250e-3",
        "2 cutback",
    ] {
        assert!(msg.contains(needle), "{needle:?} missing in: {msg}");
    }
    // The state stays at the last converged level.
    assert_eq!(integrator.state().t, 0.0);
}

#[test]
fn time_step_that_fails_is_retried_with_half_steps() {
    // CSM3 needs 3 Newton iterations at Δt = 0.01 from rest; allow 2, so steps are halved.
    let mut params = small(FemParams::csm3());
    params.time.dt = 0.01;
    let model = PlateModel::new(&params).unwrap();
    let load = model.body_load().to_vec();
    let mut strict = params.newton;
    strict.max_iter = 2;
    let mut reference = GeneralizedAlpha::new(model.clone(), params.time, params.newton).unwrap();
    let mut integrator = GeneralizedAlpha::new(model, params.time, strict).unwrap();
    let report = integrator.advance(0.05, &load).unwrap();
    assert!(report.cutbacks > 0, "{report:?}");
    assert!(report.steps > 5);
    reference.advance(0.05, &load).unwrap();
    let (a, b) = (
        integrator.model().point_a(&integrator.state().u),
        reference.model().point_a(&reference.state().u),
    );
    // Same time, smaller steps: agree to the time-discretisation error.
    assert!((a[1] - b[1]).abs() < 0.02 * b[1].abs(), "{a:?} vs {b:?}");
    assert!((integrator.state().t - 0.05).abs() < 1e-15);
}

/// Beyond the buckling load the straight compressed plate has an indefinite tangent:
/// Cholesky fails and the pivoted LU takes over (and is reported).
#[test]
fn indefinite_tangent_falls_back_to_lu() {
    let mut params = small(FemParams::csm1());
    params.solid.gravity = [0.0, 0.0];
    let model = PlateModel::new(&params).unwrap();
    // Euler load of the plane-strain cantilever π² E' I / (4 l²) ≈ 22 N/m; push with 60 N/m.
    let h = solid_fem::interface::InterfaceOperator::new(model.mesh(), &[[0.6, 0.2]]).unwrap();
    let mut load = vec![0.0; model.n_full()];
    h.add_nodal_forces(&[[-60.0, 0.0]], &mut load);
    let mut ws = static_workspace(&model).unwrap();
    let sol = solve_static(
        &model,
        Some(&load),
        &params.statics,
        &params.newton,
        &mut ws,
    )
    .unwrap();
    assert!(!sol.report.lu_fallbacks.is_empty(), "{:?}", sol.report);
    assert!(sol.report.lu_fallbacks[0].2.contains("NonPositivePivot"));
    let a = model.point_a(&sol.u);
    assert!(a[0] < 0.0 && a[1].abs() < 1e-12, "straight branch: {a:?}");
}

#[test]
fn singular_tangent_is_a_clear_error() {
    let geometry = PlateGeometry::turek_hron();
    let material = StVenantKirchhoff {
        lambda: 0.0,
        mu: 0.0,
    };
    let model = PlateModel::with_material(
        &geometry,
        &MeshParams::new(4, 1),
        1000.0,
        [0.0, -2.0],
        material,
    )
    .unwrap();
    let mut ws = static_workspace(&model).unwrap();
    let params = FemParams::csm1();
    let err = solve_static(&model, None, &params.statics, &params.newton, &mut ws).unwrap_err();
    let FemError::StepFailed(failure) = &err else {
        panic!("{err:?}")
    };
    assert!(matches!(
        failure.cause,
        StepFailureCause::SingularTangent(_)
    ));
    assert!(err.to_string().contains("singular tangent"), "{err}");
}

/// A residual tolerance below the double-precision floor (‖R‖/‖f‖ stalls near 1e-10) must not
/// make Newton fail: the increment test stops it once the update is at round-off.
#[test]
fn a_tolerance_below_the_round_off_floor_still_converges() {
    let mut params = FemParams::csm1().with_mesh(40, 4);
    params.newton.rtol = 1e-15;
    let model = PlateModel::new(&params).unwrap();
    let mut ws = static_workspace(&model).unwrap();
    let sol = solve_static(&model, None, &params.statics, &params.newton, &mut ws).unwrap();
    assert!(
        sol.report.newton_iterations.iter().all(|&n| n <= 8),
        "{:?}",
        sol.report
    );
    let mut loose = params;
    loose.newton.rtol = 1e-8;
    let reference = solve_static(&model, None, &loose.statics, &loose.newton, &mut ws).unwrap();
    let (a, b) = (model.point_a(&sol.u), model.point_a(&reference.u));
    assert!((a[1] - b[1]).abs() < 1e-9 * b[1].abs());
}

/// A coupling repeats each window from its start with new loads; the coupled plate keeps the
/// factorised Jacobian of the window's first Newton iteration for those repetitions. The
/// states are bitwise those of an integrator that refactorises every time.
#[test]
fn reusing_the_start_factorisation_in_repeated_windows_changes_no_bit() {
    let params = small(FemParams::csm3());
    let mut coupled = FemSolid::new(&params).unwrap();
    let points = [[0.6, 0.2], [0.45, 0.21], [0.3, 0.19]];
    coupled.setup(&points).unwrap();
    let model = PlateModel::new(&params).unwrap();
    let mut plain = GeneralizedAlpha::new(model, params.time, params.newton).unwrap();
    let window = params.time.dt; // one step per window
    let mut reused = 0;
    for w in 0..6 {
        let start_coupled = coupled.checkpoint();
        let start_plain = plain.state().clone();
        for k in 0..3 {
            if k > 0 {
                coupled.restore(&start_coupled);
                plain.set_state(&start_plain);
            }
            let forces: Vec<[f64; 2]> = (0..points.len())
                .map(|p| [20.0 * (w + k + p) as f64, -60.0 + 15.0 * (k * p + w) as f64])
                .collect();
            coupled.advance(window, &forces).unwrap();
            plain.advance(window, coupled.nodal_load()).unwrap();
            reused += coupled.last_report().reused_start_tangents;
            assert_eq!(
                coupled.checkpoint(),
                *plain.state(),
                "window {w}, sub-iteration {k}"
            );
        }
    }
    // the second and third sub-iteration of every window reused the first's factorisation
    assert_eq!(reused, 6 * 2);
    assert!(coupled.checkpoint().u.iter().any(|&u| u != 0.0));
}

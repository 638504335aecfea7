//! The coupling loop and its accelerations on a linear fixed-point problem with a known
//! solution and a known optimal constant relaxation.
//!
//! Model of the added-mass problem: the "fluid" returns loads f = A x + b_n, the "solid" returns
//! x̃ = f, so H(x) = A x + b_n. A = P D P with a Householder reflection P and a diagonal D of
//! negative eigenvalues λ_i = −m/(i+1)² (a few strong added-mass modes, many weak ones; the
//! plain iteration diverges because |λ_0| = m > 1). With μ = 1 − λ ∈ [μ_min, μ_max], the best
//! constant relaxation is ω_opt = 2/(μ_min + μ_max) with contraction
//! (μ_max − μ_min)/(μ_max + μ_min); any ω > 2/μ_max diverges. The solution of window n is
//! x* = P (I − D)⁻¹ P b_n.

use std::sync::mpsc;

use fsi_coupler::acceleration::{
    AccelerationParams, CapPolicy, CouplingError, CouplingLoop, CouplingParams, InterfaceLayout,
    Partitioned, Predictor, RemotePair, Scheme, StaggeringParams, Window, WindowStatus,
};
use fsi_coupler::protocol::Command;
use fsi_coupler::transport::in_process::InProcessHub;
use fsi_coupler::transport::{
    CouplerLink, HandlerError, ParticipantServer, ReplyTimeouts, TransportError,
};

const N: usize = 40;
const ADDED_MASS: f64 = 17.0; // ≈ FSI3's M_a/M_s (coupling.md §8.3)

struct Problem {
    v: Vec<f64>, // Householder vector, ‖v‖ = 1
    d: Vec<f64>, // eigenvalues of A
    b0: Vec<f64>,
    b1: Vec<f64>,
}

impl Problem {
    fn new() -> Self {
        let mut v: Vec<f64> = (0..N).map(|i| ((i * 37 % 11) as f64 - 5.0) + 0.5).collect();
        let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        v.iter_mut().for_each(|x| *x /= norm);
        Self {
            v,
            d: (0..N)
                .map(|i| -ADDED_MASS / ((i + 1) * (i + 1)) as f64)
                .collect(),
            b0: (0..N).map(|i| 1.0 + (i as f64 * 0.7).sin()).collect(),
            b1: (0..N).map(|i| 0.1 * (i as f64 * 0.3).cos()).collect(),
        }
    }

    /// P y = y − 2 v (vᵀ y).
    fn reflect(&self, y: &[f64]) -> Vec<f64> {
        let s: f64 = self.v.iter().zip(y).map(|(a, b)| a * b).sum();
        y.iter()
            .zip(&self.v)
            .map(|(yi, vi)| yi - 2.0 * s * vi)
            .collect()
    }

    fn b(&self, window: u64) -> Vec<f64> {
        let n = window as f64;
        self.b0
            .iter()
            .zip(&self.b1)
            .map(|(a, c)| a + n * c)
            .collect()
    }

    /// f = A x + b_n = P D P x + b_n.
    fn apply(&self, window: u64, x: &[f64]) -> Vec<f64> {
        let px = self.reflect(x);
        let dpx: Vec<f64> = px.iter().zip(&self.d).map(|(a, l)| a * l).collect();
        self.reflect(&dpx)
            .iter()
            .zip(self.b(window))
            .map(|(a, b)| a + b)
            .collect()
    }

    /// x* = P (I − D)⁻¹ P b_n.
    fn solution(&self, window: u64) -> Vec<f64> {
        let pb = self.reflect(&self.b(window));
        let y: Vec<f64> = pb.iter().zip(&self.d).map(|(a, l)| a / (1.0 - l)).collect();
        self.reflect(&y)
    }

    /// A stationary problem (b_n = b₀) for explicit staggering, x̃_n = A x̃_{n−1} + b₀ with
    /// the constant predictor: its error in eigenmode i is multiplied by λ_i = −m/(i+1)² per
    /// window, so the staggering is stable for m < 1 and unstable in mode 0 for m > 1. b₀ has
    /// the component `seed` along mode 0 (and 1 + sin(0.7 i) along mode i ≥ 1), so an
    /// instability starts from far below the solution and grows as mᵏ (noise seeds the
    /// added-mass instability of a real run the same way).
    fn stationary(added_mass: f64, seed: f64) -> Self {
        let mut p = Self::new();
        p.d = (0..N)
            .map(|i| -added_mass / ((i + 1) * (i + 1)) as f64)
            .collect();
        let c: Vec<f64> = (0..N)
            .map(|i| {
                if i == 0 {
                    seed
                } else {
                    1.0 + (i as f64 * 0.7).sin()
                }
            })
            .collect();
        p.b0 = p.reflect(&c);
        p.b1 = vec![0.0; N];
        p
    }

    fn omega_opt(&self) -> f64 {
        let mu_max = 1.0 - self.d.iter().cloned().fold(f64::INFINITY, f64::min);
        let mu_min = 1.0 - self.d.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        2.0 / (mu_min + mu_max)
    }
}

/// The two "participants" in one object, counting the calls; with `fail_at`, the fluid fails
/// (a solver failure, as a blow-up is reported) at that sub-iteration of every window.
struct LinearPair<'a> {
    p: &'a Problem,
    fluid_calls: usize,
    solid_calls: usize,
    restores: usize,
    accepts: usize,
    fail_at: Option<u64>,
}

impl<'a> LinearPair<'a> {
    fn new(p: &'a Problem) -> Self {
        Self {
            p,
            fluid_calls: 0,
            solid_calls: 0,
            restores: 0,
            accepts: 0,
            fail_at: None,
        }
    }
}

impl Partitioned for LinearPair<'_> {
    fn fluid_name(&self) -> &str {
        "fluid"
    }
    fn solid_name(&self) -> &str {
        "solid"
    }
    fn advance_fluid(
        &mut self,
        w: &Window,
        k: u64,
        x: &[f64],
        loads: &mut Vec<f64>,
    ) -> Result<(), TransportError> {
        if self.fail_at == Some(k) {
            return Err(TransportError::Remote {
                participant: "fluid".into(),
                command: "advance",
                code: fsi_coupler::protocol::ErrorCode::SolverFailure,
                message: "fluid blow-up".into(),
            });
        }
        self.fluid_calls += 1;
        // A sub-iteration k ≥ 1 starts again from the window's start.
        self.restores += usize::from(k > 0);
        *loads = self.p.apply(w.index, x);
        Ok(())
    }
    fn advance_solid(
        &mut self,
        _w: &Window,
        _k: u64,
        loads: &[f64],
        x_tilde: &mut Vec<f64>,
    ) -> Result<(), TransportError> {
        self.solid_calls += 1;
        x_tilde.clear();
        x_tilde.extend_from_slice(loads);
        Ok(())
    }
    fn accept(&mut self, _w: &Window) -> Result<(), TransportError> {
        self.accepts += 1;
        Ok(())
    }
}

fn params(acceleration: AccelerationParams) -> CouplingParams {
    CouplingParams {
        scheme: Scheme::Implicit,
        acceleration,
        rel_tol: 1e-8,
        abs_tol: 0.0,
        max_iterations: 2000,
        on_cap: CapPolicy::Lenient,
        predictor: Predictor::Constant,
        staggering: StaggeringParams::default(),
    }
}

fn window(n: u64) -> Window {
    Window {
        index: n,
        t: n as f64 * 1e-3,
        dt: 1e-3,
    }
}

fn rel_error(x: &[f64], y: &[f64]) -> f64 {
    let e: f64 = x
        .iter()
        .zip(y)
        .map(|(a, b)| (a - b).powi(2))
        .sum::<f64>()
        .sqrt();
    e / y.iter().map(|b| b * b).sum::<f64>().sqrt()
}

/// Iterations of window 0 from x₀ = 0, and the relative error to x*.
fn solve_one_window(p: &Problem, acc: AccelerationParams) -> (usize, WindowStatus, f64) {
    let mut pair = LinearPair::new(p);
    let mut cl = CouplingLoop::new(params(acc), InterfaceLayout::single(N), vec![0.0; N]).unwrap();
    let rec = cl.advance_window(&mut pair, window(0)).unwrap();
    assert_eq!(pair.fluid_calls, rec.iterations);
    assert_eq!(pair.restores, rec.iterations - 1);
    assert_eq!(pair.accepts, 1);
    (
        rec.iterations,
        rec.status,
        rel_error(cl.interface(), &p.solution(0)),
    )
}

#[test]
fn aitken_converges_to_the_solution_faster_than_the_best_constant_omega() {
    let p = Problem::new();
    let (aitken_its, status, err) =
        solve_one_window(&p, AccelerationParams::Aitken { omega_init: 0.1 });
    assert_eq!(status, WindowStatus::Converged);
    assert!(err < 1e-7, "Aitken error {err:e}");

    let w_opt = p.omega_opt();
    let (opt_its, status, err) =
        solve_one_window(&p, AccelerationParams::Constant { omega: w_opt });
    assert_eq!(status, WindowStatus::Converged);
    assert!(err < 1e-7, "constant ω_opt error {err:e}");
    // The analysis' optimum is not beaten by any other constant on a fine grid.
    let mut grid_best = (usize::MAX, 0.0);
    for i in 1..=44 {
        let w = 0.0025 * i as f64;
        let (its, status, _) = solve_one_window(&p, AccelerationParams::Constant { omega: w });
        if status == WindowStatus::Converged && its < grid_best.0 {
            grid_best = (its, w);
        }
    }
    eprintln!(
        "Aitken {aitken_its} iterations; constant ω_opt = {w_opt:.4}: {opt_its}; best on grid ω = {:.4}: {}",
        grid_best.1, grid_best.0
    );
    assert!(
        opt_its <= grid_best.0 + 2,
        "ω_opt {opt_its} vs grid {grid_best:?}"
    );
    assert!(
        aitken_its < opt_its.min(grid_best.0),
        "Aitken {aitken_its} not faster than the best constant ω ({opt_its}, grid {grid_best:?})"
    );
}

#[test]
fn constant_relaxation_converges_below_the_stability_limit_and_not_above() {
    let p = Problem::new();
    let (its, status, err) = solve_one_window(&p, AccelerationParams::Constant { omega: 0.08 });
    assert_eq!(status, WindowStatus::Converged);
    assert!(err < 1e-7, "{err:e}");
    // 2/μ_max = 2/18 ≈ 0.111: above it the relaxed iteration diverges and hits the cap.
    let mut pair = LinearPair::new(&p);
    let mut prm = params(AccelerationParams::Constant { omega: 0.12 });
    prm.max_iterations = 60;
    let mut cl = CouplingLoop::new(prm, InterfaceLayout::single(N), vec![0.0; N]).unwrap();
    let rec = cl.advance_window(&mut pair, window(0)).unwrap();
    assert_eq!(rec.status, WindowStatus::CapReached);
    // (‖r‖₂ itself: the relative residual saturates as x̃ grows with it.)
    let first = rec.history[5].fields[0].residual;
    let last = rec.history.last().unwrap().fields[0].residual;
    assert!(
        last > 10.0 * first,
        "residual did not grow: {first:e} → {last:e}"
    );
    eprintln!("constant ω = 0.08: {its} iterations");
}

#[test]
fn explicit_scheme_does_one_pass_per_window() {
    let p = Problem::new();
    let mut pair = LinearPair::new(&p);
    let prm = CouplingParams {
        scheme: Scheme::Explicit,
        ..params(AccelerationParams::Aitken { omega_init: 0.5 })
    };
    let mut cl = CouplingLoop::new(prm, InterfaceLayout::single(N), vec![0.0; N]).unwrap();
    let mut expected = vec![0.0; N];
    for n in 0..3 {
        let rec = cl.advance_window(&mut pair, window(n)).unwrap();
        assert_eq!(rec.status, WindowStatus::Explicit);
        assert_eq!(rec.iterations, 1);
        assert_eq!(rec.omega, None);
        // x_{n+1} = H_n(x_n): the staggered value, not the coupled solution.
        expected = p.apply(n, &expected);
        assert_eq!(cl.interface(), expected.as_slice());
    }
    assert_eq!(
        (
            pair.fluid_calls,
            pair.solid_calls,
            pair.restores,
            pair.accepts
        ),
        (3, 3, 0, 3)
    );
    assert_eq!(cl.stats().iterations_max, 1);
}

#[test]
fn iteration_cap_strict_is_an_error_lenient_is_logged() {
    let p = Problem::new();
    let mut prm = params(AccelerationParams::Constant { omega: 0.08 });
    prm.max_iterations = 5;
    prm.on_cap = CapPolicy::Strict;
    let mut pair = LinearPair::new(&p);
    let mut cl = CouplingLoop::new(prm, InterfaceLayout::single(N), vec![0.0; N]).unwrap();
    let err = cl.advance_window(&mut pair, window(3)).unwrap_err();
    assert!(
        matches!(
            err,
            CouplingError::NotConverged {
                window: 3,
                iterations: 5,
                ..
            }
        ),
        "{err}"
    );
    assert!(err.to_string().contains("window 3"), "{err}");
    assert_eq!(pair.accepts, 0);

    prm.on_cap = CapPolicy::Lenient;
    let mut pair = LinearPair::new(&p);
    let mut cl = CouplingLoop::new(prm, InterfaceLayout::single(N), vec![0.0; N]).unwrap();
    let rec = cl.advance_window(&mut pair, window(0)).unwrap();
    assert_eq!(rec.status, WindowStatus::CapReached);
    assert!(!rec.converged());
    assert_eq!(rec.iterations, 5);
    assert!(rec.residual > 1e-8);
    assert_eq!(pair.accepts, 1);
    // The run goes on with the next window.
    let rec1 = cl.advance_window(&mut pair, window(1)).unwrap();
    assert_eq!(cl.stats().unconverged_windows, 2);
    assert_eq!(cl.stats().windows, 2);
    // Logged as unconverged in coupling.csv.
    let path = std::env::temp_dir().join(format!("coupling-{}.csv", std::process::id()));
    let mut log = fsi_reference::CouplingLogWriter::create(&path).unwrap();
    log.write(&rec.coupling_record()).unwrap();
    log.write(&rec1.coupling_record()).unwrap();
    drop(log);
    let text = std::fs::read_to_string(&path).unwrap();
    std::fs::remove_file(&path).unwrap();
    let rows: Vec<&str> = text.lines().collect();
    assert_eq!(rows[0], "window,t,iterations,residual,omega,converged");
    assert!(
        rows[1].starts_with("0,") && rows[1].ends_with(",false"),
        "{text}"
    );
    assert!(
        rows[2].starts_with("1,") && rows[2].ends_with(",false"),
        "{text}"
    );
}

#[test]
fn aitken_carries_omega_across_windows() {
    let p = Problem::new();
    let omega_init = 0.1;
    let mut pair = LinearPair::new(&p);
    let mut prm = params(AccelerationParams::Aitken { omega_init });
    prm.rel_tol = 1e-6;
    let mut cl = CouplingLoop::new(prm, InterfaceLayout::single(N), vec![0.0; N]).unwrap();
    let mut last: Option<f64> = None;
    let mut its = Vec::new();
    for n in 0..6 {
        let rec = cl.advance_window(&mut pair, window(n)).unwrap();
        assert!(rec.converged());
        let err = rel_error(cl.interface(), &p.solution(n));
        assert!(err < 1e-5, "window {n}: {err:e}");
        let first = rec.history[0].omega.unwrap();
        let expect = match last {
            None => omega_init,
            Some(w) => w.signum() * omega_init.min(w.abs()),
        };
        assert_eq!(first, expect, "window {n}");
        last = rec.omega;
        its.push(rec.iterations);
    }
    eprintln!("Aitken iterations per window: {its:?}");
}

#[test]
fn iqn_ils_converges_faster_than_aitken_and_reuses_columns() {
    let p = Problem::new();
    let (qn_its, status, err) = solve_one_window(&p, AccelerationParams::iqn_ils_default());
    assert_eq!(status, WindowStatus::Converged);
    assert!(err < 1e-7, "{err:e}");
    let (aitken_its, _, _) = solve_one_window(&p, AccelerationParams::Aitken { omega_init: 0.1 });
    assert!(
        qn_its < aitken_its,
        "IQN-ILS {qn_its} vs Aitken {aitken_its}"
    );

    let mut pair = LinearPair::new(&p);
    let mut prm = params(AccelerationParams::iqn_ils_default());
    prm.rel_tol = 1e-6;
    let mut cl = CouplingLoop::new(prm, InterfaceLayout::single(N), vec![0.0; N]).unwrap();
    let its: Vec<usize> = (0..5)
        .map(|n| {
            let rec = cl.advance_window(&mut pair, window(n)).unwrap();
            assert!(rec.converged());
            assert!(rel_error(cl.interface(), &p.solution(n)) < 1e-5);
            rec.iterations
        })
        .collect();
    eprintln!("IQN-ILS {qn_its} iterations (Aitken {aitken_its}); per window with reuse: {its:?}");
    assert!(its[1..].iter().all(|&k| k < its[0]), "{its:?}");
}

#[test]
fn linear_predictor_saves_iterations_on_a_linearly_moving_solution() {
    let p = Problem::new();
    let run = |predictor| {
        let mut pair = LinearPair::new(&p);
        let mut prm = params(AccelerationParams::Aitken { omega_init: 0.1 });
        prm.rel_tol = 1e-6;
        prm.predictor = predictor;
        let mut cl = CouplingLoop::new(prm, InterfaceLayout::single(N), vec![0.0; N]).unwrap();
        (0..6)
            .map(|n| cl.advance_window(&mut pair, window(n)).unwrap().iterations)
            .sum::<usize>()
    };
    let constant = run(Predictor::Constant);
    let linear = run(Predictor::Linear);
    eprintln!("iterations over 6 windows: constant predictor {constant}, linear {linear}");
    assert!(linear < constant, "{linear} vs {constant}");
}

/// The same loop through the in-process transport, with participant threads serving the
/// protocol: same iterates, and the participants see Setup, then per window Advance(k = 0),
/// Advance(1), …, Advance(k), and Finish: one request per participant and sub-iteration, none
/// to accept (protocol version 4). The monitors kept per window are those of its last
/// Advance replies.
#[test]
fn remote_pair_over_in_process_transport_matches_the_local_pair() {
    let p = Problem::new();
    let (log_tx, log_rx) = mpsc::channel::<(String, Command)>();
    let mut hub = InProcessHub::new();
    let mut workers = Vec::new();
    for name in ["fluid", "solid"] {
        let end = hub.add_participant(name);
        let log = log_tx.clone();
        let p = Problem::new();
        workers.push(std::thread::spawn(move || {
            let mut server = ParticipantServer::new(end, 99);
            let mut last: Option<(u64, u64)> = None;
            server.serve(|cmd, input, output| {
                log.send((name.to_owned(), *cmd)).unwrap();
                if let Command::Advance {
                    window, iteration, ..
                } = *cmd
                {
                    let follows = match last {
                        Some((w, k)) if w == window => iteration == k + 1,
                        Some((w, _)) => iteration == 0 && window == w + 1,
                        None => iteration == 0 && window == 0,
                    };
                    if !follows {
                        return Err(HandlerError::solver("sub-iterations out of order"));
                    }
                    last = Some((window, iteration));
                    if name == "fluid" {
                        output.extend(p.apply(window, input));
                    } else {
                        output.extend_from_slice(input);
                    }
                    let tag = if name == "fluid" { 0.0 } else { 1.0 };
                    output.extend_from_slice(&[window as f64, iteration as f64, tag]);
                }
                Ok(())
            })
        }));
    }
    drop(log_tx);
    let link = CouplerLink::new(hub, 99, ReplyTimeouts::default());
    let mut remote = RemotePair::new(link, "fluid", "solid");
    let mut scratch = Vec::new();
    remote
        .link
        .call("fluid", &Command::Setup, &[], &mut scratch)
        .unwrap();
    remote
        .link
        .call("solid", &Command::Setup, &[], &mut scratch)
        .unwrap();

    let acc = AccelerationParams::Aitken { omega_init: 0.1 };
    let mut prm = params(acc);
    prm.rel_tol = 1e-6;
    let mut remote_loop = CouplingLoop::new(prm, InterfaceLayout::single(N), vec![0.0; N]).unwrap();
    let mut local_loop = CouplingLoop::new(prm, InterfaceLayout::single(N), vec![0.0; N]).unwrap();
    let mut local = LinearPair::new(&p);
    let mut iterations = Vec::new();
    for n in 0..3 {
        let r = remote_loop.advance_window(&mut remote, window(n)).unwrap();
        let l = local_loop.advance_window(&mut local, window(n)).unwrap();
        assert_eq!(r, l);
        let last = (r.iterations - 1) as f64;
        let (f, s) = remote.accepted();
        assert_eq!(f, [n as f64, last, 0.0], "fluid monitors of window {n}");
        assert_eq!(s, [n as f64, last, 1.0], "solid monitors of window {n}");
        assert_eq!(remote_loop.interface(), local_loop.interface());
        iterations.push(r.iterations);
    }
    remote
        .link
        .call("fluid", &Command::Finish, &[], &mut scratch)
        .unwrap();
    remote
        .link
        .call("solid", &Command::Finish, &[], &mut scratch)
        .unwrap();
    for w in workers {
        w.join().unwrap().unwrap();
    }
    let log: Vec<(String, Command)> = log_rx.iter().collect();
    for name in ["fluid", "solid"] {
        let cmds: Vec<Command> = log
            .iter()
            .filter(|(p, _)| p == name)
            .map(|(_, c)| *c)
            .collect();
        let mut expected = vec![Command::Setup];
        for (n, &its) in iterations.iter().enumerate() {
            let w = window(n as u64);
            for k in 0..its as u64 {
                expected.push(Command::Advance {
                    window: w.index,
                    t: w.t,
                    dt: w.dt,
                    iteration: k,
                });
            }
        }
        expected.push(Command::Finish);
        assert_eq!(cmds, expected, "{name}");
    }
}

/// The error of a participant that fails at sub-iteration `fail_at` of window 0 under
/// constant relaxation `omega`.
fn failure_at(p: &Problem, omega: f64, fail_at: u64) -> CouplingError {
    let mut pair = LinearPair {
        fail_at: Some(fail_at),
        ..LinearPair::new(p)
    };
    let prm = params(AccelerationParams::Constant { omega });
    let mut cl = CouplingLoop::new(prm, InterfaceLayout::single(N), vec![0.0; N]).unwrap();
    cl.advance_window(&mut pair, window(0)).unwrap_err()
}

#[test]
fn a_participant_failing_in_a_diverging_window_is_reported_with_the_residuals() {
    let p = Problem::new();
    // Above the stability limit (2/18): the residual grows before the fluid fails.
    let err = failure_at(&p, 0.12, 40);
    let CouplingError::Participant {
        iteration, trend, ..
    } = &err
    else {
        panic!("not a participant failure: {err}");
    };
    assert_eq!(*iteration, 40);
    assert_eq!(trend.iterations, 40, "{trend:?}");
    assert!(trend.diverging(), "{trend:?}");
    let said = err.to_string();
    assert!(said.contains("fluid blow-up"), "{said}");
    assert!(
        said.contains("before that the coupling iteration was diverging")
            && said.contains(&format!("at iteration {}", trend.smallest.1))
            && said.contains("at iteration 39"),
        "{said}"
    );
    // Below it the residual falls: the failure is the participant's own, said as before.
    let err = failure_at(&p, 0.08, 10);
    let said = err.to_string();
    assert!(said.contains("fluid blow-up"), "{said}");
    assert!(!said.contains("diverging"), "{said}");
    // At the first iteration there is no trend to report.
    assert!(!failure_at(&p, 0.12, 0).to_string().contains("diverging"));
}

/// `windows` explicit windows of `p` from x = 0 with the staggering watch at `limit`: the
/// error, if any, and the loop.
fn staggered(p: &Problem, limit: f64, windows: u64) -> (Option<CouplingError>, CouplingLoop) {
    let mut pair = LinearPair::new(p);
    let prm = CouplingParams {
        scheme: Scheme::Explicit,
        staggering: StaggeringParams {
            limit,
            ..StaggeringParams::default()
        },
        ..params(AccelerationParams::Constant { omega: 1.0 })
    };
    let mut cl = CouplingLoop::new(prm, InterfaceLayout::single(N), vec![0.0; N]).unwrap();
    let err = (0..windows).find_map(|n| cl.advance_window(&mut pair, window(n)).err());
    (err, cl)
}

#[test]
fn explicit_staggering_that_turns_unstable_is_stopped_with_the_rise() {
    // Stable (m = 0.9): the staggered values converge to x*, the staggering residual falls
    // to round-off, the watch stays quiet.
    let stable = Problem::stationary(0.9, 1e-9);
    let (err, cl) = staggered(&stable, 1e-2, 400);
    assert!(err.is_none(), "{err:?}");
    assert!(rel_error(cl.interface(), &stable.solution(0)) < 1e-12);
    assert!(cl.staggering_median().is_some_and(|m| m < 1e-12));

    // Unstable (m = 1.2) from a 1e-9 seed: the stable modes die out within 20 windows while
    // mode 0 grows 1.2× per window from ≈ 2e-10 of ‖x*‖, so the first 50-window median (its
    // middle is window 25) is the lowest, ≈ 1e-7; r passes 1e-2 near window 97 and the median
    // 25 windows later.
    let unstable = Problem::stationary(1.2, 1e-9);
    let (err, cl) = staggered(&unstable, 1e-2, 400);
    let Some(CouplingError::ExplicitUnstable { window, t, rise }) = &err else {
        panic!("not stopped by the watch: {err:?}");
    };
    assert!((100..160).contains(window), "window {window}");
    assert!(
        rise.median > 1e-2 && rise.lowest.0 < 1e-6 && rise.lowest.1 == 0.05,
        "{rise:?}"
    );
    assert!((t - *window as f64 * 1e-3).abs() < 1e-12);
    // Still finite and not far off: stopped long before the interface data blows up.
    assert!(cl.interface().iter().all(|v| v.is_finite()));
    assert!(rel_error(cl.interface(), &unstable.solution(0)) < 1.0);
    let said = err.as_ref().map(ToString::to_string).unwrap_or_default();
    assert!(
        said.contains("explicit coupling is unstable")
            && said.contains("over the last 50 windows")
            && said.contains("coupling.scheme = \"aitken\""),
        "{said}"
    );

    // Switched off, the same run goes on to 400 windows with a staggered value that is no
    // solution at all.
    let (err, cl) = staggered(&unstable, 0.0, 400);
    assert!(err.is_none(), "{err:?}");
    assert!(cl.staggering_median().is_some_and(|m| m > 1.0));
    assert!(rel_error(cl.interface(), &unstable.solution(0)) > 1e6);
}

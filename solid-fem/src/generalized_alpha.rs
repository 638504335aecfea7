//! Generalized-α time integration of `M ü + f_int(u) = f_ext(t)` (Chung & Hulbert, "A time
//! integration algorithm for structural dynamics with improved numerical dissipation: the
//! generalized-α method", J. Appl. Mech. 60 (1993) 371–375).
//!
//! Newmark updates with unknown `u_{n+1}`:
//!
//! * `a_{n+1} = (u_{n+1} − u_n − Δt v_n) / (β Δt²) − (1/(2β) − 1) a_n`
//! * `v_{n+1} = v_n + Δt [(1 − γ) a_n + γ a_{n+1}]`
//!
//! and the balance at the intermediate levels, with the internal force in the generalized
//! *trapezoidal* form (Erlicher, Bonaventura & Bursi, Comput. Mech. 28 (2002) 83–104; Kuhl &
//! Crisfield, IJNME 45 (1999) 569–599):
//!
//! `M [(1−α_m) a_{n+1} + α_m a_n] + (1−α_f) f_int(u_{n+1}) + α_f f_int(u_n)
//!   = (1−α_f) f_ext,{n+1} + α_f f_ext,n`,
//!
//! `α_m = (2ρ∞ − 1)/(ρ∞ + 1)`, `α_f = ρ∞/(ρ∞ + 1)`, `γ = ½ − α_m + α_f`,
//! `β = ¼ (1 − α_m + α_f)²`. It is second-order accurate for every ρ∞ ∈ [0, 1], and at ρ∞ = 1
//! (`α_m = α_f = ½`, β = ¼, γ = ½) with an equilibrated start it is exactly Newmark's average
//! acceleration (trapezoidal) rule, equilibrium enforced at `t_{n+1}`. Solved for `u_{n+1}` by
//! Newton with the Jacobian `(1−α_m)/(β Δt²) M + (1−α_f) K_T(u_{n+1})` (divided by `1−α_f`
//! below, so the residual is in force units and the Jacobian is SPD for small Δt).

use crate::error::{Analysis, FemError};
use crate::material::HyperelasticMaterial;
use crate::model::PlateModel;
use crate::newton::{NewtonFailure, NewtonReport, NewtonSystem, NewtonWorkspace, norm2};
use crate::params::{NewtonParams, TimeParams};
use crate::static_solve::{static_workspace, step_failure};

/// The four parameters of the scheme.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AlphaCoefficients {
    /// α_m (inertia level).
    pub alpha_m: f64,
    /// α_f (force level).
    pub alpha_f: f64,
    /// Newmark β.
    pub beta: f64,
    /// Newmark γ.
    pub gamma: f64,
}

impl AlphaCoefficients {
    /// Chung–Hulbert coefficients for the spectral radius ρ∞ ∈ [0, 1].
    pub fn from_rho_inf(rho_inf: f64) -> Self {
        let alpha_m = (2.0 * rho_inf - 1.0) / (rho_inf + 1.0);
        let alpha_f = rho_inf / (rho_inf + 1.0);
        let gamma = 0.5 - alpha_m + alpha_f;
        Self {
            alpha_m,
            alpha_f,
            beta: 0.25 * (1.0 - alpha_m + alpha_f).powi(2),
            gamma,
        }
    }
}

/// State at one time level: everything needed to continue bit-identically (serializable for
/// restart files).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DynamicState {
    /// Time t \[s\].
    pub t: f64,
    /// Displacement on all dofs \[m\].
    pub u: Vec<f64>,
    /// Velocity on all dofs \[m/s\].
    pub v: Vec<f64>,
    /// Acceleration on all dofs \[m/s²\].
    pub a: Vec<f64>,
    /// External load at this level, on all dofs \[N/m\] (enters the α-blend of the next step).
    pub f_ext: Vec<f64>,
    /// `f_int(u)` on all dofs \[N/m\] (derived from `u`; kept so a restore need not recompute).
    pub f_int: Vec<f64>,
    /// Steps taken so far (including cutback sub-steps).
    pub steps: usize,
}

/// Counters of one `advance`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct AdvanceReport {
    /// Time steps taken (sub-steps and cutbacks included).
    pub steps: usize,
    /// Newton iterations summed over the steps.
    pub newton_iterations: usize,
    /// Failed attempts retried with half the step.
    pub cutbacks: usize,
    /// `(t, step, iteration, reason)` of every Cholesky failure that fell back to LU.
    pub lu_fallbacks: Vec<(f64, usize, usize, String)>,
    /// Steps whose first Newton iteration reused the previous start factorisation
    /// ([`GeneralizedAlpha::set_reuse_start_tangent`]).
    pub reused_start_tangents: usize,
}

impl AdvanceReport {
    fn absorb(&mut self, other: AdvanceReport) {
        self.steps += other.steps;
        self.newton_iterations += other.newton_iterations;
        self.cutbacks += other.cutbacks;
        self.lu_fallbacks.extend(other.lu_fallbacks);
        self.reused_start_tangents += other.reused_start_tangents;
    }
}

/// Generalized-α integrator owning the plate, its state and the Newton workspace.
#[derive(Debug)]
pub struct GeneralizedAlpha<M: HyperelasticMaterial> {
    model: PlateModel<M>,
    time: TimeParams,
    coefficients: AlphaCoefficients,
    newton: NewtonParams,
    workspace: NewtonWorkspace,
    state: DynamicState,
    scratch: StepScratch,
    reuse_start_tangent: bool,
}

#[derive(Debug, Clone)]
struct StepScratch {
    x: Vec<f64>,
    u_full: Vec<f64>,
    a_full: Vec<f64>,
    f_int: Vec<f64>,
    inertia_free: Vec<f64>,
    mass_inertia: Vec<f64>,
    rhs_free: Vec<f64>,
    base_free: Vec<f64>,
    /// `[Δt, u_n…]`: what the Jacobian at the predictor `u_n` depends on.
    start_key: Vec<f64>,
}

impl<M: HyperelasticMaterial> GeneralizedAlpha<M> {
    /// Starts from rest (`u = v = 0`) at `t = 0` with the equilibrated initial acceleration
    /// `M a₀ = f_ext − f_int(0)` under the model's body load.
    pub fn new(
        model: PlateModel<M>,
        time: TimeParams,
        newton: NewtonParams,
    ) -> Result<Self, FemError> {
        let workspace = static_workspace(&model)?;
        Self::with_workspace(model, time, newton, workspace)
    }

    /// [`Self::new`] with a given Newton workspace (built on the model's pattern, e.g. with
    /// another Cholesky kernel).
    pub fn with_workspace(
        model: PlateModel<M>,
        time: TimeParams,
        newton: NewtonParams,
        workspace: NewtonWorkspace,
    ) -> Result<Self, FemError> {
        time.validate()?;
        newton.validate()?;
        let n_full = model.n_full();
        let n_free = model.n_free();
        let zeros = vec![0.0; n_full];
        let state = DynamicState {
            t: 0.0,
            u: zeros.clone(),
            v: zeros.clone(),
            a: zeros.clone(),
            f_ext: model.body_load().to_vec(),
            f_int: zeros.clone(),
            steps: 0,
        };
        let scratch = StepScratch {
            x: vec![0.0; n_free],
            u_full: zeros.clone(),
            a_full: zeros.clone(),
            f_int: zeros,
            inertia_free: vec![0.0; n_free],
            mass_inertia: vec![0.0; n_free],
            rhs_free: vec![0.0; n_free],
            base_free: vec![0.0; n_free],
            start_key: Vec::with_capacity(n_full + 1),
        };
        let mut this = Self {
            model,
            time,
            coefficients: AlphaCoefficients::from_rho_inf(time.rho_inf),
            newton,
            workspace,
            state,
            scratch,
            reuse_start_tangent: false,
        };
        let load = this.model.body_load().to_vec();
        this.equilibrate_acceleration(&load)?;
        Ok(this)
    }

    /// Replaces the load of the current level by `f_ext` (all dofs) and recomputes
    /// `a = M⁻¹ (f_ext − f_int(u))`, so the state is in equilibrium with it.
    pub fn equilibrate_acceleration(&mut self, f_ext: &[f64]) -> Result<(), FemError> {
        let model = &self.model;
        model.internal_force(&self.state.u, &mut self.state.f_int, None);
        let dofs = model.dofs();
        let mut rhs = vec![0.0; model.n_free()];
        let mut f_int = vec![0.0; model.n_free()];
        dofs.gather(f_ext, &mut rhs);
        dofs.gather(&self.state.f_int, &mut f_int);
        rhs.iter_mut().zip(&f_int).for_each(|(r, f)| *r -= f);
        self.workspace
            .jacobian
            .val_mut()
            .copy_from_slice(model.mass_values());
        let solve = self
            .workspace
            .solver
            .factorize(self.workspace.jacobian.as_ref())
            .and_then(|_| self.workspace.solver.solve_in_place(&mut rhs));
        solve.map_err(|source| FemError::LinearSolver {
            during: "the initial acceleration (mass matrix)",
            source,
        })?;
        self.state.a.fill(0.0);
        dofs.scatter(&rhs, &mut self.state.a);
        self.state.f_ext.copy_from_slice(f_ext);
        Ok(())
    }

    /// The plate.
    pub fn model(&self) -> &PlateModel<M> {
        &self.model
    }

    /// Current state.
    pub fn state(&self) -> &DynamicState {
        &self.state
    }

    /// Replaces the state (restore from a checkpoint).
    pub fn set_state(&mut self, state: &DynamicState) {
        self.state.clone_from(state);
    }

    /// Time parameters.
    pub fn time_params(&self) -> &TimeParams {
        &self.time
    }

    /// Scheme coefficients.
    pub fn coefficients(&self) -> &AlphaCoefficients {
        &self.coefficients
    }

    /// Newton workspace (timings, solver statistics).
    pub fn workspace(&self) -> &NewtonWorkspace {
        &self.workspace
    }

    /// Keep the factorised Jacobian of a step's first Newton iteration and reuse it when the
    /// next step starts from the same state with the same Δt (an implicit coupling repeats
    /// each window from its start with new loads): the Jacobian `w_i/(β Δt²) M + K_T(u_n)` at
    /// the predictor `u_n` does not depend on the load. Results are bitwise the same; off by
    /// default (a run that never repeats a step would only pay for the key comparison).
    pub fn set_reuse_start_tangent(&mut self, on: bool) {
        self.reuse_start_tangent = on;
    }

    /// Advances by `duration` \[s\] under the load `f_ext` (all dofs, held at this value over
    /// the interval), in equal sub-steps no longer than `TimeParams::dt`. A step whose Newton
    /// solve fails is replaced by two half steps, recursively up to
    /// `NewtonParams::max_cutbacks` levels; beyond that the error gives the time, the step
    /// size and the residual history. On error the state is left at the last converged step.
    pub fn advance(&mut self, duration: f64, f_ext: &[f64]) -> Result<AdvanceReport, FemError> {
        self.advance_to(self.state.t + duration, f_ext)
    }

    /// [`Self::advance`] to the time `t_end` \[s\], which the state's time then equals exactly
    /// (no round-off accumulates over many steps).
    pub fn advance_to(&mut self, t_end: f64, f_ext: &[f64]) -> Result<AdvanceReport, FemError> {
        let duration = t_end - self.state.t;
        if !(duration.is_finite() && duration > 0.0) {
            return Err(FemError::invalid(
                "advance.duration",
                duration,
                "must be positive and finite",
            ));
        }
        if f_ext.len() != self.model.n_full() {
            return Err(FemError::InterfaceSize {
                what: "full load vector",
                expected: self.model.n_full(),
                got: f_ext.len(),
            });
        }
        let substeps = (duration / self.time.dt * (1.0 - 1e-12)).ceil().max(1.0) as usize;
        let dt = duration / substeps as f64;
        let mut report = AdvanceReport::default();
        for k in 0..substeps {
            let r = self.step_with_cutbacks(dt, f_ext, 0)?;
            report.absorb(r);
            if k + 1 == substeps {
                self.state.t = t_end;
            }
        }
        Ok(report)
    }

    fn step_with_cutbacks(
        &mut self,
        dt: f64,
        f_ext: &[f64],
        depth: usize,
    ) -> Result<AdvanceReport, FemError> {
        match self.try_step(dt, f_ext) {
            Ok(newton) => {
                self.state.steps += 1;
                Ok(AdvanceReport {
                    steps: 1,
                    newton_iterations: newton.iterations,
                    cutbacks: 0,
                    reused_start_tangents: usize::from(newton.reused_start_tangent),
                    lu_fallbacks: newton
                        .lu_fallbacks
                        .into_iter()
                        .map(|(i, why)| (self.state.t, self.state.steps, i, why))
                        .collect(),
                })
            }
            Err(failure) if depth < self.newton.max_cutbacks => {
                let _ = failure;
                let mut report = self.step_with_cutbacks(0.5 * dt, f_ext, depth + 1)?;
                report.absorb(self.step_with_cutbacks(0.5 * dt, f_ext, depth + 1)?);
                report.cutbacks += 1;
                Ok(report)
            }
            Err(failure) => Err(step_failure(
                Analysis::Dynamic,
                self.state.steps + 1,
                self.state.t,
                dt,
                depth,
                failure,
            )),
        }
    }

    /// One step of size `dt` to the load `f_ext`; the state is updated only on success.
    fn try_step(&mut self, dt: f64, f_ext: &[f64]) -> Result<NewtonReport, NewtonFailure> {
        let AlphaCoefficients {
            alpha_m,
            alpha_f,
            beta,
            gamma,
        } = self.coefficients;
        let model = &self.model;
        let dofs = model.dofs();
        let s = &mut self.scratch;
        let state = &self.state;
        let c_f = alpha_f / (1.0 - alpha_f);
        // base = [f_ext,{n+1} + c_f (f_ext,n − f_int(u_n))] on the free dofs
        s.a_full.iter_mut().enumerate().for_each(|(i, b)| {
            *b = f_ext[i] + c_f * (state.f_ext[i] - state.f_int[i]);
        });
        dofs.gather(&s.a_full, &mut s.base_free);
        // Predictor: the previous displacement.
        dofs.gather(&state.u, &mut s.x);
        let mut system = AlphaSystem {
            model,
            state,
            dt,
            beta,
            inertia_weight: (1.0 - alpha_m) / (1.0 - alpha_f),
            history_weight: alpha_m / (1.0 - alpha_f),
            scratch: StepBuffers {
                u_full: &mut s.u_full,
                a_full: &mut s.a_full,
                f_int: &mut s.f_int,
                inertia_free: &mut s.inertia_free,
                mass_inertia: &mut s.mass_inertia,
                rhs_free: &mut s.rhs_free,
                base_free: &s.base_free,
            },
        };
        let key = if self.reuse_start_tangent {
            s.start_key.clear();
            s.start_key.push(dt);
            s.start_key.extend_from_slice(&state.u);
            Some(s.start_key.as_slice())
        } else {
            None
        };
        let report = self
            .workspace
            .solve_from(&mut system, &mut s.x, &self.newton, key)?;
        // Commit: u, a from the Newmark relation, v, t, loads, f_int(u_{n+1}).
        let state = &mut self.state;
        dofs.scatter(&s.x, &mut s.u_full);
        for i in 0..model.n_full() {
            if dofs.free_index(i).is_none() {
                continue;
            }
            let a_n = state.a[i];
            let a_new = (s.u_full[i] - state.u[i] - dt * state.v[i]) / (beta * dt * dt)
                - (0.5 / beta - 1.0) * a_n;
            state.v[i] += dt * ((1.0 - gamma) * a_n + gamma * a_new);
            state.a[i] = a_new;
        }
        state.u.copy_from_slice(&s.u_full);
        state.t += dt;
        state.f_ext.copy_from_slice(f_ext);
        if report.converged_on_residual {
            // the last evaluation was at u_{n+1}: its f_int is the one of the new state
            state.f_int.copy_from_slice(&s.f_int);
        } else {
            model.internal_force(&state.u, &mut state.f_int, None);
        }
        Ok(report)
    }
}

struct StepBuffers<'a> {
    u_full: &'a mut [f64],
    a_full: &'a mut [f64],
    f_int: &'a mut [f64],
    inertia_free: &'a mut [f64],
    mass_inertia: &'a mut [f64],
    rhs_free: &'a mut [f64],
    base_free: &'a [f64],
}

/// `R(u) = M [w_i a_{n+1}(u) + w_h a_n] + f_int(u) − base`, with `w_i = (1−α_m)/(1−α_f)`,
/// `w_h = α_m/(1−α_f)` and `base = f_ext,{n+1} + α_f/(1−α_f) (f_ext,n − f_int(u_n))`;
/// Jacobian `w_i/(β Δt²) M + K_T(u)`.
struct AlphaSystem<'a, M: HyperelasticMaterial> {
    model: &'a PlateModel<M>,
    state: &'a DynamicState,
    dt: f64,
    beta: f64,
    inertia_weight: f64,
    history_weight: f64,
    scratch: StepBuffers<'a>,
}

impl<M: HyperelasticMaterial> NewtonSystem for AlphaSystem<'_, M> {
    fn evaluate(&mut self, x: &[f64], residual: &mut [f64], jacobian: Option<&mut [f64]>) -> f64 {
        let model = self.model;
        let dofs = model.dofs();
        let s = &mut self.scratch;
        let (dt, beta) = (self.dt, self.beta);
        dofs.scatter(x, s.u_full);
        // Inertia combination w_i a_{n+1} + w_h a_n on the free dofs.
        let st = self.state;
        for (i, a) in s.a_full.iter_mut().enumerate() {
            let a_new = (s.u_full[i] - st.u[i] - dt * st.v[i]) / (beta * dt * dt)
                - (0.5 / beta - 1.0) * st.a[i];
            *a = self.inertia_weight * a_new + self.history_weight * st.a[i];
        }
        dofs.gather(s.a_full, s.inertia_free);
        model
            .assembler()
            .matvec(model.mass_values(), s.inertia_free, s.mass_inertia);
        let mut jacobian = jacobian;
        model.internal_force(s.u_full, s.f_int, jacobian.as_deref_mut());
        if let Some(j) = jacobian {
            let c_mass = self.inertia_weight / (beta * dt * dt);
            j.iter_mut()
                .zip(model.mass_values())
                .for_each(|(j, m)| *j += c_mass * m);
        }
        dofs.gather(s.f_int, s.rhs_free);
        let f_int_norm = norm2(s.rhs_free);
        for i in 0..residual.len() {
            residual[i] = s.mass_inertia[i] + s.rhs_free[i] - s.base_free[i];
        }
        f_int_norm
            .max(norm2(s.mass_inertia))
            .max(norm2(s.base_free))
    }

    fn length_scale(&self) -> f64 {
        self.model.mesh().geometry.thickness
    }
}

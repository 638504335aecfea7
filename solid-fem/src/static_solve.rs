//! Static equilibrium `f_int(u) = λ f_ext` by load stepping: λ goes from 0 to 1 in equal
//! increments, each solved by Newton from the previous equilibrium. A failed increment is
//! halved (up to `NewtonParams::max_cutbacks` times within one nominal increment) and the rest
//! of the nominal increment is then taken with the reduced size.

use crate::error::{Analysis, FemError, StepFailure, StepFailureCause};
use crate::material::HyperelasticMaterial;
use crate::model::PlateModel;
use crate::newton::{NewtonFailure, NewtonSystem, NewtonWorkspace, norm2};
use crate::params::{NewtonParams, StaticParams};

/// `R(u) = f_int(u) − λ f_ext` on the free dofs, Jacobian `K_T(u)`.
pub struct StaticSystem<'a, M: HyperelasticMaterial> {
    model: &'a PlateModel<M>,
    load: &'a [f64],
    load_factor: f64,
    u_full: Vec<f64>,
    f_int: Vec<f64>,
    load_free: Vec<f64>,
}

impl<'a, M: HyperelasticMaterial> StaticSystem<'a, M> {
    /// The balance under `load_factor · load` (`load` on all dofs).
    pub fn new(model: &'a PlateModel<M>, load: &'a [f64], load_factor: f64) -> Self {
        let mut load_free = vec![0.0; model.n_free()];
        model.dofs().gather(load, &mut load_free);
        load_free.iter_mut().for_each(|f| *f *= load_factor);
        Self {
            model,
            load,
            load_factor,
            u_full: vec![0.0; model.n_full()],
            f_int: vec![0.0; model.n_full()],
            load_free,
        }
    }

    /// Changes the load factor λ.
    pub fn set_load_factor(&mut self, load_factor: f64) {
        self.load_factor = load_factor;
        self.model.dofs().gather(self.load, &mut self.load_free);
        self.load_free.iter_mut().for_each(|f| *f *= load_factor);
    }
}

impl<M: HyperelasticMaterial> NewtonSystem for StaticSystem<'_, M> {
    fn evaluate(&mut self, x: &[f64], residual: &mut [f64], jacobian: Option<&mut [f64]>) -> f64 {
        self.model.dofs().scatter(x, &mut self.u_full);
        self.model
            .internal_force(&self.u_full, &mut self.f_int, jacobian);
        self.model.dofs().gather(&self.f_int, residual);
        let f_int_norm = norm2(residual);
        residual
            .iter_mut()
            .zip(&self.load_free)
            .for_each(|(r, f)| *r -= f);
        f_int_norm.max(norm2(&self.load_free))
    }

    fn length_scale(&self) -> f64 {
        self.model.mesh().geometry.thickness
    }
}

/// What the static solve did.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct StaticReport {
    /// Newton iterations of every accepted increment, in order.
    pub newton_iterations: Vec<usize>,
    /// Failed attempts that were retried with half the increment.
    pub cutbacks: usize,
    /// `(load factor, iteration, reason)` for every Cholesky failure that fell back to LU.
    pub lu_fallbacks: Vec<(f64, usize, String)>,
}

/// Converged static solution.
#[derive(Debug, Clone)]
pub struct StaticSolution {
    /// Displacement on all dofs \[m\].
    pub u: Vec<f64>,
    /// Iteration counts and fallbacks.
    pub report: StaticReport,
}

/// Solves `f_int(u) = f_ext` with `f_ext = load` (all dofs; the body load when `None`).
/// `workspace` must be built on the model's pattern (see [`static_workspace`]); passing it in
/// lets callers reuse the symbolic factorisation and read the timings.
pub fn solve_static<M: HyperelasticMaterial>(
    model: &PlateModel<M>,
    load: Option<&[f64]>,
    params: &StaticParams,
    newton: &NewtonParams,
    workspace: &mut NewtonWorkspace,
) -> Result<StaticSolution, FemError> {
    params.validate()?;
    newton.validate()?;
    let load = load.unwrap_or(model.body_load());
    let mut system = StaticSystem::new(model, load, 0.0);
    let mut x = vec![0.0; model.n_free()];
    let mut trial = x.clone();
    let mut report = StaticReport::default();
    let nominal = 1.0 / params.load_steps as f64;
    let mut step = 0;
    for k in 1..=params.load_steps {
        let target = if k == params.load_steps {
            1.0
        } else {
            k as f64 * nominal
        };
        let mut lambda = (k - 1) as f64 * nominal;
        let mut increment = nominal;
        let mut cutbacks = 0;
        while lambda < target {
            step += 1;
            let next = (lambda + increment).min(target);
            system.set_load_factor(next);
            trial.copy_from_slice(&x);
            match workspace.solve(&mut system, &mut trial, newton) {
                Ok(r) => {
                    report.newton_iterations.push(r.iterations);
                    report
                        .lu_fallbacks
                        .extend(r.lu_fallbacks.into_iter().map(|(i, why)| (next, i, why)));
                    x.copy_from_slice(&trial);
                    lambda = next;
                }
                Err(failure) if cutbacks < newton.max_cutbacks => {
                    let _ = failure;
                    cutbacks += 1;
                    report.cutbacks += 1;
                    increment *= 0.5;
                }
                Err(failure) => {
                    return Err(step_failure(
                        Analysis::Static,
                        step,
                        lambda,
                        next - lambda,
                        cutbacks,
                        failure,
                    ));
                }
            }
        }
    }
    let mut u = vec![0.0; model.n_full()];
    model.dofs().scatter(&x, &mut u);
    Ok(StaticSolution { u, report })
}

/// A Newton workspace on the model's pattern.
pub fn static_workspace<M: HyperelasticMaterial>(
    model: &PlateModel<M>,
) -> Result<NewtonWorkspace, FemError> {
    NewtonWorkspace::new(model.assembler().zero_matrix()).map_err(|source| FemError::LinearSolver {
        during: "the symbolic analysis of the tangent",
        source,
    })
}

pub(crate) fn step_failure(
    analysis: Analysis,
    step: usize,
    start: f64,
    step_size: f64,
    cutbacks: usize,
    failure: NewtonFailure,
) -> FemError {
    let (residual_history, cause) = match failure {
        NewtonFailure::NotConverged { residual_history } => {
            (residual_history, StepFailureCause::NotConverged)
        }
        NewtonFailure::Singular {
            residual_history,
            source,
        } => (
            residual_history,
            StepFailureCause::SingularTangent(source.to_string()),
        ),
    };
    FemError::StepFailed(Box::new(StepFailure {
        analysis,
        step,
        start,
        step_size,
        cutbacks,
        residual_history,
        cause,
    }))
}

//! The serial Dirichlet–Neumann coupling loop of one window (DESIGN §5, coupling.md §0).
//!
//! Per window [t, t + Δt]:
//!
//! 1. x₀ from the [`Predictor`](super::Predictor) (last converged interface data, or a linear
//!    extrapolation);
//! 2. the fluid advances the window with x_k and returns its loads f_k;
//! 3. the solid advances with f_k and returns x̃_k;
//! 4. the residual r_k = x̃_k − x_k is measured before any relaxation; if every field passes
//!    ‖r‖₂ ≤ ε_rel ‖x̃‖₂ (or the absolute floor), the window is accepted and x̃_k becomes
//!    its value (over [`RemotePair`] this sends nothing: the participants commit the window
//!    at their next request);
//! 5. otherwise the [`Acceleration`] gives x_{k+1} and the loop goes back to 2 with k + 1 (an
//!    advance with k ≥ 1 starts again from the window's checkpoint, so no separate restore
//!    request is needed); at the iteration cap the window is an error
//!    ([`CapPolicy::Strict`]) or accepted and marked unconverged ([`CapPolicy::Lenient`]).
//!
//! The explicit scheme is steps 1–3 and the acceptance. Its residual is still measured and
//! logged (the staggering residual: how far the staggered solution is from the coupled one),
//! and a [`StaggeringWatch`] stops the run with [`CouplingError::ExplicitUnstable`] once it
//! has risen past its limit.

use super::convergence::{FieldResidual, measure};
use super::predictor::History;
use super::staggering::{StaggeringRise, StaggeringWatch};
use super::{Acceleration, CapPolicy, CouplingParams, InterfaceLayout, Scheme};
use crate::protocol::{ADVANCE_MONITORS, Command, ProtocolError};
use crate::transport::{CouplerLink, CouplerTransport, TransportError};

/// One coupling window.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Window {
    /// Window index n (from 0).
    pub index: u64,
    /// Start time (s).
    pub t: f64,
    /// Length Δt_c (s).
    pub dt: f64,
}

/// The two participants of a serial coupling, as the loop sees them.
pub trait Partitioned {
    /// Name of the participant that takes the interface data and returns loads (the fluid).
    fn fluid_name(&self) -> &str;
    /// Name of the participant that takes loads and returns interface data (the solid).
    fn solid_name(&self) -> &str;
    /// Fluid: advance `window` (sub-iteration `iteration`) with interface data `x`, write the
    /// loads into `loads`. Iteration k ≥ 1 starts again from the state at the window's start.
    fn advance_fluid(
        &mut self,
        window: &Window,
        iteration: u64,
        x: &[f64],
        loads: &mut Vec<f64>,
    ) -> Result<(), TransportError>;
    /// Solid: advance `window` with `loads`, write the new interface data into `x_tilde`.
    /// Iteration k ≥ 1 starts again from the state at the window's start.
    fn advance_solid(
        &mut self,
        window: &Window,
        iteration: u64,
        loads: &[f64],
        x_tilde: &mut Vec<f64>,
    ) -> Result<(), TransportError>;
    /// Both: commit `window`.
    fn accept(&mut self, window: &Window) -> Result<(), TransportError>;
}

/// [`Partitioned`] over a [`CouplerLink`]: two participants in other processes (or threads).
/// Every `Advance` reply ends with [`ADVANCE_MONITORS`] monitor values (e.g. forces and a
/// monitored displacement), which are split off the interface data; those of the iteration
/// accepted are kept in [`RemotePair::accepted`]. Accepting sends nothing: the participants
/// commit the window at their next request (protocol version 4), which saves one round trip
/// to each per window.
pub struct RemotePair<T: CouplerTransport> {
    /// The link to both participants (also for Setup, Write and Finish).
    pub link: CouplerLink<T>,
    fluid: String,
    solid: String,
    /// Monitors of the last `Advance` replies `(fluid, solid)`.
    latest: (Vec<f64>, Vec<f64>),
    accepted: (Vec<f64>, Vec<f64>),
}

/// Moves the trailing [`ADVANCE_MONITORS`] values of `reply` (an `Advance` reply of
/// `participant`) into `monitors`.
fn split_monitors(
    participant: &str,
    reply: &mut Vec<f64>,
    monitors: &mut Vec<f64>,
) -> Result<(), TransportError> {
    let m = reply
        .len()
        .checked_sub(ADVANCE_MONITORS)
        .ok_or_else(|| TransportError::Protocol {
            participant: participant.to_owned(),
            source: ProtocolError::MissingMonitors {
                received: reply.len(),
            },
        })?;
    monitors.clear();
    monitors.extend_from_slice(&reply[m..]);
    reply.truncate(m);
    Ok(())
}

impl<T: CouplerTransport> RemotePair<T> {
    /// The pair `fluid`, `solid` reached through `link`.
    pub fn new(link: CouplerLink<T>, fluid: &str, solid: &str) -> Self {
        Self {
            link,
            fluid: fluid.to_owned(),
            solid: solid.to_owned(),
            latest: (Vec::new(), Vec::new()),
            accepted: (Vec::new(), Vec::new()),
        }
    }

    /// Sends `command` (without payload) to both participants at once and returns their
    /// replies' payloads `(fluid, solid)`.
    pub fn both(&mut self, command: Command) -> Result<(Vec<f64>, Vec<f64>), TransportError> {
        let (mut f, mut s) = (Vec::new(), Vec::new());
        self.link.start(&self.fluid, &command, &[])?;
        self.link.start(&self.solid, &command, &[])?;
        let fluid = self.link.finish(&self.fluid, &mut f);
        let solid = self.link.finish(&self.solid, &mut s);
        fluid?;
        solid?;
        Ok((f, s))
    }

    /// The monitor values `(fluid, solid)` of the last accepted window (those of its last
    /// `Advance` replies).
    pub fn accepted(&self) -> (&[f64], &[f64]) {
        (&self.accepted.0, &self.accepted.1)
    }
}

impl<T: CouplerTransport> Partitioned for RemotePair<T> {
    fn fluid_name(&self) -> &str {
        &self.fluid
    }

    fn solid_name(&self) -> &str {
        &self.solid
    }

    fn advance_fluid(
        &mut self,
        window: &Window,
        iteration: u64,
        x: &[f64],
        loads: &mut Vec<f64>,
    ) -> Result<(), TransportError> {
        let cmd = Command::Advance {
            window: window.index,
            t: window.t,
            dt: window.dt,
            iteration,
        };
        self.link.call(&self.fluid, &cmd, x, loads)?;
        split_monitors(&self.fluid, loads, &mut self.latest.0)
    }

    fn advance_solid(
        &mut self,
        window: &Window,
        iteration: u64,
        loads: &[f64],
        x_tilde: &mut Vec<f64>,
    ) -> Result<(), TransportError> {
        let cmd = Command::Advance {
            window: window.index,
            t: window.t,
            dt: window.dt,
            iteration,
        };
        self.link.call(&self.solid, &cmd, loads, x_tilde)?;
        split_monitors(&self.solid, x_tilde, &mut self.latest.1)
    }

    /// Keeps the last monitors; the participants commit `_window` at their next request.
    fn accept(&mut self, _window: &Window) -> Result<(), TransportError> {
        self.accepted.clone_from(&self.latest);
        Ok(())
    }
}

/// Why the coupling stopped.
#[derive(Debug, thiserror::Error)]
pub enum CouplingError {
    /// A participant failed or died (the source names it). If the window's sub-iterations
    /// were diverging before that, `trend` says so: the failure is then most likely the
    /// coupling's, not the participant's own.
    #[error("window {window} (t = {t:.6} s), iteration {iteration}: {source}{trend}")]
    Participant {
        /// Window index.
        window: u64,
        /// Window start (s).
        t: f64,
        /// Sub-iteration.
        iteration: u64,
        /// What the transport reported.
        #[source]
        source: TransportError,
        /// The residuals of the window's sub-iterations before the failure (boxed: it would
        /// make every `Result` of the coupling large).
        trend: Box<ResidualTrend>,
    },
    /// The iteration cap was reached under [`CapPolicy::Strict`].
    #[error(
        "window {window} (t = {t:.6} s) did not converge in {iterations} iterations: relative residual {residual:.3e} > {rel_tol:.1e} (strict iteration cap)"
    )]
    NotConverged {
        /// Window index.
        window: u64,
        /// Window start (s).
        t: f64,
        /// Iterations done.
        iterations: usize,
        /// Largest relative residual over the fields at the last iteration.
        residual: f64,
        /// The tolerance.
        rel_tol: f64,
    },
    /// Interface data became infinite or NaN: the coupling diverged.
    #[error(
        "window {window} (t = {t:.6} s), iteration {iteration}: {what} is not finite – the coupling diverged"
    )]
    Diverged {
        /// Window index.
        window: u64,
        /// Window start (s).
        t: f64,
        /// Sub-iteration.
        iteration: u64,
        /// Which quantity.
        what: String,
    },
    /// Explicit scheme: the staggering residual rose past its limit (the added-mass
    /// instability of the staggered scheme; [`super::staggering`]).
    #[error(
        "window {window} (t = {t:.6} s): explicit coupling is unstable: {rise}; the solid's \
         answer is that far from the interface the fluid was moved with, so loads and motion \
         no longer belong to one solution (the added-mass instability of explicit staggering). \
         Iterate the windows (coupling.scheme = \"aitken\" or \"iqn-ils\"), or set \
         coupling.staggering_limit = 0 to run on"
    )]
    ExplicitUnstable {
        /// Window index.
        window: u64,
        /// Window start (s).
        t: f64,
        /// The rise of the staggering residual.
        rise: StaggeringRise,
    },
    /// A non-finite coefficient inside an acceleration.
    #[error("non-finite value in the acceleration: {0}")]
    NonFinite(String),
    /// A participant returned a vector of the wrong length.
    #[error("window {window}: `{participant}` returned {got} values, expected {expected}")]
    Length {
        /// Participant name.
        participant: String,
        /// Window index.
        window: u64,
        /// Values returned.
        got: usize,
        /// Values expected.
        expected: usize,
    },
    /// An invalid interface layout.
    #[error("interface layout: {0}")]
    Layout(String),
    /// An invalid coupling parameter.
    #[error("coupling parameter: {0}")]
    Parameter(String),
}

/// The residuals of one window's sub-iterations so far, as an error reports them: its
/// [`Display`](std::fmt::Display) is empty unless the iteration was diverging, that is the last
/// residual ‖r‖₂ = ‖x̃ − x‖₂ (over the primary fields) is more than
/// [`ResidualTrend::DIVERGING`] times the smallest one before it. (The absolute residual, not
/// the relative one: as a diverging mode takes over x̃, ‖r‖₂/‖x̃‖₂ levels off near 1.) A
/// secant method (Aitken, IQN-ILS) whose residuals reach the level at which a participant's
/// answer stops being smooth can do that; docs/sweep.md ("Windows down to one fluid step")
/// shows Aitken's factor changing sign from iteration to iteration there until the fluid blew
/// up.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ResidualTrend {
    /// Iterations measured (0: none).
    pub iterations: usize,
    /// ‖r‖₂ of iteration 0 (units of the interface data, m).
    pub first: f64,
    /// The smallest ‖r‖₂, and its iteration.
    pub smallest: (f64, usize),
    /// ‖r‖₂ of the last measured iteration.
    pub last: f64,
    /// Relative residual ‖r‖₂/‖x̃‖₂ of the last measured iteration (the largest over the
    /// primary fields).
    pub last_relative: f64,
}

impl ResidualTrend {
    /// Growth of ‖r‖₂ over its smallest value that counts as diverging.
    pub const DIVERGING: f64 = 10.0;

    /// The trend of `history` (the window's iterations so far).
    pub fn of(history: &[IterationRecord]) -> Self {
        let norm = |r: &IterationRecord| {
            r.fields
                .iter()
                .filter(|f| f.primary)
                .map(|f| f.residual * f.residual)
                .sum::<f64>()
                .sqrt()
        };
        let (Some(first), Some(last)) = (history.first(), history.last()) else {
            return Self::default();
        };
        let smallest = history
            .iter()
            .enumerate()
            .map(|(k, r)| (norm(r), k))
            .fold((f64::INFINITY, 0), |a, b| if b.0 < a.0 { b } else { a });
        Self {
            iterations: history.len(),
            first: norm(first),
            smallest,
            last: norm(last),
            last_relative: last.max_relative,
        }
    }

    /// Whether the last ‖r‖₂ is more than [`Self::DIVERGING`] times the smallest.
    pub fn diverging(&self) -> bool {
        self.iterations >= 2 && self.last > Self::DIVERGING * self.smallest.0
    }
}

impl std::fmt::Display for ResidualTrend {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if !self.diverging() {
            return Ok(());
        }
        write!(
            f,
            "; before that the coupling iteration was diverging: residual ‖x̃ − x‖₂ {:.1e} at \
             iteration 0, {:.1e} at iteration {}, {:.1e} at iteration {} (relative {:.1e}): a \
             relaxation too large for the added mass, or a secant acceleration fed with \
             residuals below what the participants resolve (docs/sweep.md, \"Windows down to \
             one fluid step\": where Aitken lost its way at windows of one or two fluid steps, \
             IQN-ILS and windows of 0.25 ms or longer held)",
            self.first,
            self.smallest.0,
            self.smallest.1,
            self.last,
            self.iterations - 1,
            self.last_relative
        )
    }
}

/// The measures of one sub-iteration.
#[derive(Debug, Clone, PartialEq)]
pub struct IterationRecord {
    /// Sub-iteration k.
    pub iteration: u64,
    /// Per field of the layout: ‖r‖₂, ‖x̃‖₂, passed.
    pub fields: Vec<FieldResidual>,
    /// Largest relative residual over the fields.
    pub max_relative: f64,
    /// The relaxation factor applied after this iteration (None: accepted here, or a
    /// quasi-Newton step).
    pub omega: Option<f64>,
}

/// How a window ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WindowStatus {
    /// The convergence test passed.
    Converged,
    /// Accepted unconverged at the iteration cap ([`CapPolicy::Lenient`]).
    CapReached,
    /// Explicit scheme: one pass, no test.
    Explicit,
}

/// The log entry of one window (a `coupling.csv` row, plus the per-iteration history).
#[derive(Debug, Clone, PartialEq)]
pub struct WindowRecord {
    /// The window.
    pub window: Window,
    /// How it ended.
    pub status: WindowStatus,
    /// Sub-iterations done (fluid + solid passes).
    pub iterations: usize,
    /// Largest relative residual over the fields at the last iteration.
    pub residual: f64,
    /// The last relaxation factor applied in the window (None if none was applied).
    pub omega: Option<f64>,
    /// Every iteration's measures.
    pub history: Vec<IterationRecord>,
}

impl WindowRecord {
    /// Whether the window passed the convergence test.
    pub fn converged(&self) -> bool {
        self.status == WindowStatus::Converged
    }

    /// The row of `coupling.csv` (`fsi_reference::CouplingLogWriter`): t is the window's end
    /// time, ω is empty (`None`) where none was applied (explicit scheme, quasi-Newton steps, a window
    /// converged at its first iteration), `converged` is false only for a window accepted at
    /// the iteration cap (explicit windows are not tested and count as done).
    pub fn coupling_record(&self) -> fsi_reference::CouplingRecord {
        fsi_reference::CouplingRecord {
            window: self.window.index,
            t: self.window.t + self.window.dt,
            iterations: u32::try_from(self.iterations).unwrap_or(u32::MAX),
            residual: self.residual,
            omega: self.omega,
            converged: self.status != WindowStatus::CapReached,
        }
    }
}

/// Totals over the windows done so far (for `summary.json`).
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CouplingStats {
    /// Windows done.
    pub windows: usize,
    /// Sub-iterations over all windows.
    pub iterations_total: usize,
    /// Most sub-iterations in one window.
    pub iterations_max: usize,
    /// Windows accepted at the cap without converging.
    pub unconverged_windows: usize,
}

impl CouplingStats {
    /// Mean sub-iterations per window (0 before the first window).
    pub fn iterations_mean(&self) -> f64 {
        if self.windows == 0 {
            0.0
        } else {
            self.iterations_total as f64 / self.windows as f64
        }
    }
}

/// The state of a [`CouplingLoop`] between windows (see [`CouplingLoop::export_state`]).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CouplingLoopState {
    /// Converged interface data of the last window, x_n.
    pub last: Vec<f64>,
    /// Of the window before, x_{n−1} (linear and quadratic predictors).
    pub before: Option<Vec<f64>>,
    /// Of the window before that, x_{n−2} (quadratic predictor).
    #[serde(default)]
    pub before2: Option<Vec<f64>>,
    /// The acceleration's carried state (None: explicit scheme).
    pub acceleration: Option<super::AccelerationState>,
    /// Totals so far.
    pub stats: CouplingStats,
}

/// The coupling driver: owns the scheme's state across windows (acceleration, converged
/// history, statistics).
pub struct CouplingLoop {
    params: CouplingParams,
    layout: InterfaceLayout,
    acceleration: Option<Box<dyn Acceleration>>,
    /// The explicit scheme's watch (None: implicit).
    watch: Option<StaggeringWatch>,
    history: History,
    stats: CouplingStats,
    x: Vec<f64>,
    x_tilde: Vec<f64>,
    x_next: Vec<f64>,
    loads: Vec<f64>,
}

impl CouplingLoop {
    /// A loop with `params` over an interface of `layout`, starting from the interface data
    /// `initial` at t = 0 (e.g. zero displacement and velocity).
    pub fn new(
        params: CouplingParams,
        layout: InterfaceLayout,
        initial: Vec<f64>,
    ) -> Result<Self, CouplingError> {
        params.validate()?;
        if initial.len() != layout.len() {
            return Err(CouplingError::Layout(format!(
                "initial interface data has {} values, the layout {}",
                initial.len(),
                layout.len()
            )));
        }
        let (acceleration, watch) = match params.scheme {
            Scheme::Explicit => (None, Some(StaggeringWatch::new(params.staggering))),
            Scheme::Implicit => (Some(params.acceleration.build(&layout)?), None),
        };
        Ok(Self {
            params,
            layout,
            acceleration,
            watch,
            history: History::new(initial),
            stats: CouplingStats::default(),
            x: Vec::new(),
            x_tilde: Vec::new(),
            x_next: Vec::new(),
            loads: Vec::new(),
        })
    }

    /// The parameters.
    pub fn params(&self) -> &CouplingParams {
        &self.params
    }

    /// The interface data the last window ended with (the initial data before the first).
    pub fn interface(&self) -> &[f64] {
        self.history.last()
    }

    /// The fluid loads of the last sub-iteration.
    pub fn loads(&self) -> &[f64] {
        &self.loads
    }

    /// Totals so far.
    pub fn stats(&self) -> &CouplingStats {
        &self.stats
    }

    /// Explicit scheme: the median staggering residual ‖x̃ − x‖₂/‖x̃‖₂ over the last
    /// [`StaggeringParams::span`](super::StaggeringParams::span) windows (None for the
    /// implicit scheme, and before that many windows since the start or the restart).
    pub fn staggering_median(&self) -> Option<f64> {
        self.watch.as_ref().and_then(StaggeringWatch::median)
    }

    /// Everything the next window depends on (restart files): the converged interface data
    /// of the last three windows (predictor), the acceleration's carried state and the totals.
    /// Call between windows.
    pub fn export_state(&self) -> CouplingLoopState {
        CouplingLoopState {
            last: self.history.last().to_vec(),
            before: self.history.before().map(<[f64]>::to_vec),
            before2: self.history.before2().map(<[f64]>::to_vec),
            acceleration: self.acceleration.as_ref().map(|a| a.export_state()),
            stats: self.stats,
        }
    }

    /// Continues from a state of [`CouplingLoop::export_state`] of a loop with the same
    /// parameters and layout.
    pub fn import_state(&mut self, state: CouplingLoopState) -> Result<(), CouplingError> {
        let n = self.layout.len();
        if state.last.len() != n
            || [&state.before, &state.before2]
                .iter()
                .any(|b| b.as_ref().is_some_and(|b| b.len() != n))
        {
            return Err(CouplingError::Layout(format!(
                "restart: saved interface data of {} values, the layout has {n}",
                state.last.len()
            )));
        }
        match (self.acceleration.as_mut(), state.acceleration) {
            (Some(acc), Some(s)) => acc.import_state(s)?,
            (None, None) => {}
            _ => {
                return Err(CouplingError::Parameter(
                    "restart: the saved scheme is explicit/implicit, the case's is not".into(),
                ));
            }
        }
        self.history = History::from_parts(state.last, state.before, state.before2);
        self.stats = state.stats;
        Ok(())
    }

    /// Couples `pair` over `window` and returns the window's record.
    pub fn advance_window<P: Partitioned>(
        &mut self,
        pair: &mut P,
        window: Window,
    ) -> Result<WindowRecord, CouplingError> {
        let n = self.layout.len();
        let participant = |iteration: u64, history: &[IterationRecord]| {
            let trend = Box::new(ResidualTrend::of(history));
            move |source| CouplingError::Participant {
                window: window.index,
                t: window.t,
                iteration,
                source,
                trend,
            }
        };
        self.history.predict(self.params.predictor, &mut self.x);
        let mut history: Vec<IterationRecord> = Vec::new();
        let mut k = 0usize;
        let status = loop {
            let it = k as u64;
            pair.advance_fluid(&window, it, &self.x, &mut self.loads)
                .map_err(participant(it, &history))?;
            if let Some(bad) = self.loads.iter().position(|v| !v.is_finite()) {
                return Err(CouplingError::Diverged {
                    window: window.index,
                    t: window.t,
                    iteration: it,
                    what: format!("load {bad} from `{}`", pair.fluid_name()),
                });
            }
            pair.advance_solid(&window, it, &self.loads, &mut self.x_tilde)
                .map_err(participant(it, &history))?;
            if self.x_tilde.len() != n {
                return Err(CouplingError::Length {
                    participant: pair.solid_name().to_owned(),
                    window: window.index,
                    got: self.x_tilde.len(),
                    expected: n,
                });
            }
            let m = measure(
                &self.layout,
                &self.x,
                &self.x_tilde,
                self.params.rel_tol,
                self.params.abs_tol,
            );
            if !m.is_finite() || self.x_tilde.iter().any(|v| !v.is_finite()) {
                return Err(CouplingError::Diverged {
                    window: window.index,
                    t: window.t,
                    iteration: it,
                    what: format!("interface data from `{}`", pair.solid_name()),
                });
            }
            let max_relative = m.max_relative();
            history.push(IterationRecord {
                iteration: it,
                fields: m.fields.clone(),
                max_relative,
                omega: None,
            });
            k += 1;
            let Some(acc) = self.acceleration.as_mut() else {
                if let Some(rise) = self
                    .watch
                    .as_mut()
                    .and_then(|w| w.push(window.t + window.dt, max_relative))
                {
                    return Err(CouplingError::ExplicitUnstable {
                        window: window.index,
                        t: window.t,
                        rise,
                    });
                }
                break WindowStatus::Explicit;
            };
            if m.converged {
                break WindowStatus::Converged;
            }
            if k >= self.params.max_iterations {
                if self.params.on_cap == CapPolicy::Strict {
                    return Err(CouplingError::NotConverged {
                        window: window.index,
                        t: window.t,
                        iterations: k,
                        residual: max_relative,
                        rel_tol: self.params.rel_tol,
                    });
                }
                break WindowStatus::CapReached;
            }
            self.x_next.resize(n, 0.0);
            acc.next(k - 1, &self.x, &self.x_tilde, &mut self.x_next)
                .map_err(|e| match e {
                    CouplingError::NonFinite(what) => CouplingError::Diverged {
                        window: window.index,
                        t: window.t,
                        iteration: it,
                        what,
                    },
                    e => e,
                })?;
            if let Some(last) = history.last_mut() {
                last.omega = acc.last_omega();
            }
            std::mem::swap(&mut self.x, &mut self.x_next);
        };
        pair.accept(&window)
            .map_err(participant(k.saturating_sub(1) as u64, &[]))?;
        if let Some(acc) = self.acceleration.as_mut() {
            acc.accept_window();
        }
        self.history.push(&self.x_tilde);
        self.stats.windows += 1;
        self.stats.iterations_total += k;
        self.stats.iterations_max = self.stats.iterations_max.max(k);
        if status == WindowStatus::CapReached {
            self.stats.unconverged_windows += 1;
        }
        let residual = history.last().map_or(0.0, |r| r.max_relative);
        let omega = history.iter().rev().find_map(|r| r.omega);
        Ok(WindowRecord {
            window,
            status,
            iterations: k,
            residual,
            omega,
            history,
        })
    }
}

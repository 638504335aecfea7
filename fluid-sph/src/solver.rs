//! The fluid driver: state, kick–drift–kick time integration, open-boundary buffers, body
//! forces and the blow-up checks.
//!
//! Time integration is the kick–drift–kick (position-Verlet split) scheme of SPHinXsys' acoustic
//! step (Zhang, Rezavand & Hu, JCP 404 (2020) 109135), one momentum and one continuity pass per
//! step:
//!
//! 1. ρ^{n+½} = ρⁿ + ½Δt Dρⁿ, r^{n+½} = rⁿ + ½Δt vⁿ; rebuild the cell list (counting sort);
//!    buffer transitions; inflow density / outflow velocity extrapolated from the fluid;
//! 2. pass A at (r^{n+½}, ρ^{n+½}, vⁿ): a; body forces; v^{n+1} = vⁿ + Δt a;
//! 3. r^{n+1} = r^{n+½} + ½Δt v^{n+1}; pass B: Dρ and the shifting sums;
//!    ρ^{n+1} = ρ^{n+½} + ½Δt Dρ; particle shifting.

use crate::SphError;
use crate::awake_workers::serial_with_workers_awake;
use crate::cell_list::{CellList, DROP, Grid, permute};
use crate::delta_plus_sph::{Coefficients, ContinuityOutputs, View};
use crate::geometry::BodyMotion;
use crate::kernel::Kernel;
use crate::params::{DensityDiffusion, FluidParams, WallExtrapolation, WallViscosity};
use crate::particle_shifting;
use crate::scene::{BodyInfo, Confinement, OpenBoundary, ParticleKind, Scene};
use crate::time_step::TimeStepLimits;
use crate::wendland_c2::WendlandC2;
use rayon::prelude::*;

/// The complete, restorable fluid state.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct FluidState {
    /// Simulated time \[s\].
    pub t: f64,
    /// Steps taken.
    pub step: u64,
    /// Moving particles (fluid and buffers), sorted by cell: positions \[m\].
    pub pos: Vec<[f64; 2]>,
    /// Velocities [m/s].
    pub vel: Vec<[f64; 2]>,
    /// Densities [kg/m³].
    pub rho: Vec<f64>,
    /// dρ/dt of the last continuity pass [kg/m³/s].
    pub drho: Vec<f64>,
    /// Kinds.
    pub kind: Vec<ParticleKind>,
    /// Laplacian normalisation factors of the last continuity pass.
    pub visc_norm: Vec<f64>,
    /// Gradient normalisation factors of the last continuity pass.
    pub grad_norm: Vec<f64>,
    /// Shift velocities δr/Δt of the last step when they enter continuity, else 0 [m/s].
    pub shift_vel: Vec<[f64; 2]>,
    /// Cell of each moving particle.
    pub cell_of: Vec<u32>,
    /// Cell list of the moving particles.
    pub cells: CellList,
    /// Boundary particles, sorted by cell: positions \[m\].
    pub wall_pos: Vec<[f64; 2]>,
    /// Velocities [m/s].
    pub wall_vel: Vec<[f64; 2]>,
    /// Accelerations [m/s²].
    pub wall_acc: Vec<[f64; 2]>,
    /// Volumes \[m²\].
    pub wall_vol: Vec<f64>,
    /// Body index.
    pub wall_body: Vec<u16>,
    /// Index in the scene's (original) boundary list.
    pub wall_original: Vec<u32>,
    /// Cell list of the boundary particles.
    pub wall_cells: CellList,
    /// Force of the fluid on each boundary particle at the last step [N/m], sorted order.
    pub wall_force: Vec<[f64; 2]>,
    /// Force per body at the last step [N/m].
    pub body_force: Vec<[f64; 2]>,
    /// Largest speed and fluid acceleration at the last step (for Δt).
    pub max_speed: f64,
    /// Largest fluid acceleration [m/s²].
    pub max_acc: f64,
    /// Last step size \[s\].
    pub last_dt: f64,
    /// Mass created at the inlet [kg/m].
    pub mass_in: f64,
    /// Mass deleted at the end of the outlet buffer [kg/m].
    pub mass_out: f64,
    /// Mass of fluid particles deleted because they moved back into the inflow buffer [kg/m].
    pub mass_backflow: f64,
    /// Mass that crossed the outlet interface x = L (fluid → outflow buffer) [kg/m].
    pub mass_through_outlet: f64,
    /// Mass that crossed the inlet interface x = 0 (inflow buffer → fluid) [kg/m].
    pub mass_through_inlet: f64,
}

/// Forces of one momentum pass, from [`FluidSolver::evaluate_forces`] [N/m].
#[derive(Clone, Debug)]
pub struct EvaluatedForces {
    /// m a of each moving particle, gravity excluded (zero for buffer particles).
    pub fluid: Vec<[f64; 2]>,
    /// Force of the fluid on each boundary particle (pressure + viscous), in sorted order.
    pub wall: Vec<[f64; 2]>,
    /// Viscous (no-slip) part of `wall`.
    pub wall_viscous: Vec<[f64; 2]>,
}

/// Scratch arrays reused every step.
#[derive(Default)]
struct Scratch {
    p: Vec<f64>,
    vol: Vec<f64>,
    acc: Vec<[f64; 2]>,
    shift: Vec<[f64; 2]>,
    grad_rho: Vec<[f64; 2]>,
    cells: Vec<u32>,
    order: Vec<u32>,
    tmp2: Vec<[f64; 2]>,
    wall_normal: Vec<[f64; 2]>,
    /// Velocity gradients [∂u/∂x, ∂u/∂y, ∂v/∂x, ∂v/∂y] [1/s] for the shift's Taylor correction
    /// (zero unless `ShiftingParams::velocity_correction`).
    vel_grad: Vec<[f64; 4]>,
    /// Viscous part of the force on each boundary particle at the last step [N/m].
    wall_force_viscous: Vec<[f64; 2]>,
    /// Shepard-averaged dummy pressures [Pa] (with `WallExtrapolation::Shepard`).
    wall_p: Vec<f64>,
    /// Shepard-extrapolated no-slip dummy velocities [m/s] (with `WallExtrapolation::Shepard`).
    wall_v_no_slip: Vec<[f64; 2]>,
    /// Whether a boundary particle lies within each moving particle's support (with
    /// `FluidParams::tic_beside_walls = false`; empty otherwise).
    beside_wall: Vec<bool>,
    /// Viscous part of the force on each body at the last step [N/m] (zero for bodies whose
    /// force is not tracked).
    body_force_viscous: Vec<[f64; 2]>,
    /// Indices of the particles in the cell columns of the two buffers (the buffer particles
    /// and the fluid beside the interfaces).
    buffer_candidates: Vec<u32>,
    /// Second buffers of the moving particles' arrays, filled by the sort's permutation.
    reordered: Reordered,
}

/// The per-particle arrays of the moving particles that the counting sort permutes, as a
/// second buffer: the sort writes all of them in one parallel pass (one fork–join instead of
/// one per array) and swaps them with the state's. The capacities persist between steps.
#[derive(Default)]
struct Reordered {
    pos: Vec<[f64; 2]>,
    vel: Vec<[f64; 2]>,
    shift_vel: Vec<[f64; 2]>,
    rho: Vec<f64>,
    drho: Vec<f64>,
    visc_norm: Vec<f64>,
    grad_norm: Vec<f64>,
    kind: Vec<ParticleKind>,
    cell_of: Vec<u32>,
}

/// Time spent in each part of the step since the timing was switched on
/// ([`FluidSolver::set_pass_timing`]) \[s\], on the chosen [`PassClock`]. On the thread CPU clock
/// with one worker thread this is the whole cost; with more it is the share of the thread that
/// drives the step. On the wall clock it is the elapsed time of each pass at any thread count,
/// so that the per-pass speed-up from 1 to 2 threads can be read off.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct PassTimes {
    /// First half density step and half drift, driven-body updates.
    pub drift: f64,
    /// Buffer transitions, spawning, deletion and the counting sort with the permutation.
    pub sort: f64,
    /// Buffer extrapolation (ghost points) and the outlet pressure.
    pub extrapolate: f64,
    /// Pressures and volumes.
    pub pressure: f64,
    /// Momentum pass (pass A), fluid and wall pairs.
    pub momentum: f64,
    /// Body forces (wall-centric pass) and their sums.
    pub body_forces: f64,
    /// Kick, the acceleration maximum and the second half drift.
    pub kick: f64,
    /// Continuity pass (pass B) with the shifting sums and the normalisation, Antuono gradients.
    pub continuity: f64,
    /// Density update, shifting, the speed maximum and the blow-up checks.
    pub shift: f64,
    /// Steps timed.
    pub steps: u64,
}

/// Particles per rayon task in the per-particle passes, from `PARTICLE_MIN_LEN` to
/// `PARTICLE_MAX_LEN` (3–30 µs of work): small enough that a worker woken late still finds
/// work to take (waking a sleeping worker costs tens of µs on a VM), large enough that
/// splitting costs nothing measurable. Rayon splits a range further only when part of it is
/// stolen; the upper bound keeps the last task of a pass short, so the two workers finish
/// together (without it the 10k shift pass gained 1.4× from the second thread).
const PARTICLE_MIN_LEN: usize = 512;
const PARTICLE_MAX_LEN: usize = 1024;

/// A change of particle kind at a buffer interface.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum BufferTransition {
    /// Crossed the inlet interface: becomes fluid, and a new inflow particle is spawned one
    /// buffer length upstream.
    InflowToFluid,
    /// Crossed the outlet interface downstream.
    FluidToOutflow,
    /// Came back upstream across the outlet interface.
    OutflowToFluid,
}

/// What one chunk of the sort's first pass found.
struct SortPiece {
    /// Buffer transitions, in index order.
    transitions: Vec<(usize, BufferTransition)>,
    /// Outflow particles past the end of the outlet buffer (dropped).
    n_out: u32,
    /// Fluid particles upstream of the inlet interface (dropped as backflow).
    n_backflow: u32,
}

/// Which clock the per-pass timing reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PassClock {
    /// CPU time of the thread that drives the step (Linux `/proc/thread-self/schedstat`, wall
    /// clock elsewhere): insensitive to other load on the machine, but blind to the other
    /// workers.
    ThreadCpu,
    /// Elapsed wall time of each pass, all workers included.
    Wall,
}

/// A lap timer on a [`PassClock`]; off when `clock` is `None`.
struct Lap {
    clock: Option<PassClock>,
    last: f64,
    wall: std::time::Instant,
}

impl Lap {
    fn new(clock: Option<PassClock>) -> Self {
        let mut l = Self {
            clock,
            last: 0.0,
            wall: std::time::Instant::now(),
        };
        if clock.is_some() {
            l.last = l.now();
        }
        l
    }
    fn now(&self) -> f64 {
        let wall = || self.wall.elapsed().as_secs_f64();
        match self.clock {
            Some(PassClock::ThreadCpu) => std::fs::read_to_string("/proc/thread-self/schedstat")
                .ok()
                .and_then(|t| t.split_whitespace().next()?.parse::<f64>().ok())
                .map(|ns| ns * 1e-9)
                .unwrap_or_else(wall),
            _ => wall(),
        }
    }
    /// Add the time since the last lap to `slot`.
    fn lap(&mut self, slot: &mut f64) {
        if self.clock.is_some() {
            let t = self.now();
            *slot += t - self.last;
            self.last = t;
        }
    }
}

/// What one step did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepInfo {
    /// Step size \[s\].
    pub dt: f64,
    /// Time after the step \[s\].
    pub t: f64,
}

/// Time-integrated (window) forces of driven bodies.
#[derive(Clone, Debug, Default)]
pub(crate) struct Accumulator {
    pub(crate) duration: f64,
    /// ∫ F dt per boundary particle, original order.
    pub(crate) wall_impulse: Vec<[f64; 2]>,
    /// ∫ F_viscous dt per boundary particle (the viscous part of `wall_impulse`), original order.
    pub(crate) wall_impulse_viscous: Vec<[f64; 2]>,
    /// ∫ F dt per body.
    pub(crate) body_impulse: Vec<[f64; 2]>,
}

/// The δ+-SPH fluid solver.
pub struct FluidSolver<K: Kernel = WendlandC2> {
    pub(crate) params: FluidParams,
    pub(crate) kernel: K,
    coeffs: Coefficients,
    pool: std::sync::Arc<rayon::ThreadPool>,
    pub(crate) bodies: Vec<BodyInfo>,
    pub(crate) open: Option<OpenBoundary>,
    confinement: Confinement,
    /// Particle mass m = ρ0 Δx² [kg/m].
    pub(crate) mass: f64,
    pub(crate) state: FluidState,
    scratch: Scratch,
    /// Original boundary list order → range per body.
    pub(crate) body_ranges: Vec<std::ops::Range<usize>>,
    pub(crate) driven: crate::coupling::DrivenBodies,
    /// Boundary positions at construction, original order (material coordinates).
    pub(crate) wall_reference: Vec<[f64; 2]>,
    pub(crate) accumulator: Option<Accumulator>,
    timing: Option<PassClock>,
    times: PassTimes,
}

impl FluidSolver<WendlandC2> {
    /// A solver with the Wendland C2 kernel at h = (h/Δx) Δx.
    pub fn new(scene: Scene, params: FluidParams) -> Result<Self, SphError> {
        let kernel = WendlandC2::new(params.h());
        Self::with_kernel(scene, params, kernel)
    }
}

impl<K: Kernel> FluidSolver<K> {
    /// A solver with a given kernel (its support must not exceed 2h).
    pub fn with_kernel(scene: Scene, params: FluidParams, kernel: K) -> Result<Self, SphError> {
        params.validate()?;
        if (scene.dx - params.dx).abs() > 1e-12 * params.dx {
            return Err(SphError::Setup(format!(
                "scene Δx {} differs from the parameters' Δx {}",
                scene.dx, params.dx
            )));
        }
        let pool = std::sync::Arc::new(
            rayon::ThreadPoolBuilder::new()
                .num_threads(params.threads)
                .build()
                .map_err(|e| SphError::Setup(format!("thread pool: {e}")))?,
        );
        let support = kernel.support_radius();
        let grid = Grid::new(
            scene.box_origin,
            scene.box_extent,
            support,
            scene.periodic_x,
        )?;
        let h = kernel.smoothing_length();
        let mass = params.rho0 * params.dx * params.dx;
        let (delta, antuono) = match params.density_diffusion {
            DensityDiffusion::None => (0.0, false),
            DensityDiffusion::MolteniColagrossi { delta } => (delta, false),
            DensityDiffusion::Antuono { delta } => (delta, true),
        };
        let coeffs = Coefficients {
            mass,
            two_mu: 2.0 * params.mu(),
            eta_h2: params.viscosity_eta * h * h,
            gravity: params.gravity,
            tic: params.tensile_instability_control,
            tic_at_walls: params.tic_at_walls,
            tic_beside_walls: params.tic_beside_walls,
            tic_switch_pressure: params.tic_switch_pressure,
            delta_h_c0: delta * h * params.sound_speed,
            antuono: antuono && delta > 0.0,
            shifting: params
                .shifting
                .map(|s| (s.r, s.n, 1.0 / kernel.w(params.dx))),
            no_slip: params.wall_viscosity == WallViscosity::Mirror,
            inv_c0sq: 1.0 / (params.sound_speed * params.sound_speed),
            wall_continuity_factor: if params.mirror_wall_continuity {
                2.0
            } else {
                1.0
            },
            laplacian_normalisation: params.laplacian_normalisation,
            gradient_normalisation: params.gradient_normalisation,
            shepard_walls: params.wall_extrapolation == WallExtrapolation::Shepard,
            central_viscosity: params.viscous_form.central_fluid_pairs(),
            central_wall_viscosity: params.viscous_form.central_wall_pairs(),
        };
        // bodies are contiguous in the scene's boundary list
        let mut body_ranges = vec![0..0; scene.bodies.len()];
        for (b, range) in body_ranges.iter_mut().enumerate() {
            let first = scene.wall_body.iter().position(|&x| x as usize == b);
            let last = scene.wall_body.iter().rposition(|&x| x as usize == b);
            if let (Some(f), Some(l)) = (first, last) {
                if scene.wall_body[f..=l].iter().any(|&x| x as usize != b) {
                    return Err(SphError::Setup(format!("body {b} is not contiguous")));
                }
                *range = f..l + 1;
            }
        }
        let n = scene.pos.len();
        let nw = scene.wall_pos.len();
        let wall_reference = scene.wall_pos.clone();
        let state = FluidState {
            t: 0.0,
            step: 0,
            pos: scene.pos,
            vel: scene.vel,
            rho: scene.rho,
            drho: vec![0.0; n],
            kind: scene.kind,
            visc_norm: vec![1.0; n],
            grad_norm: vec![1.0; n],
            shift_vel: vec![[0.0; 2]; n],
            cell_of: vec![],
            cells: CellList::new(grid.clone()),
            wall_pos: scene.wall_pos,
            wall_vel: vec![[0.0; 2]; nw],
            wall_acc: vec![[0.0; 2]; nw],
            wall_vol: scene.wall_volume,
            wall_body: scene.wall_body,
            wall_original: (0..nw as u32).collect(),
            wall_cells: CellList::new(grid),
            wall_force: vec![[0.0; 2]; nw],
            body_force: vec![[0.0; 2]; scene.bodies.len()],
            max_speed: 0.0,
            max_acc: 0.0,
            last_dt: 0.0,
            mass_in: 0.0,
            mass_out: 0.0,
            mass_backflow: 0.0,
            mass_through_outlet: 0.0,
            mass_through_inlet: 0.0,
        };
        let n_bodies = scene.bodies.len();
        let mut solver = Self {
            params,
            kernel,
            coeffs,
            pool,
            bodies: scene.bodies,
            open: scene.open,
            confinement: scene.confinement,
            mass,
            state,
            scratch: Scratch::default(),
            body_ranges,
            driven: crate::coupling::DrivenBodies::new(n_bodies),
            wall_reference,
            accumulator: None,
            timing: None,
            times: PassTimes::default(),
        };
        solver.state.max_speed = solver
            .state
            .vel
            .iter()
            .map(|v| v[0].hypot(v[1]))
            .fold(0.0, f64::max);
        solver.sort_walls();
        solver.sort_moving(0.0);
        solver.init_normalisation();
        Ok(solver)
    }

    /// Parameters.
    pub fn params(&self) -> &FluidParams {
        &self.params
    }
    /// The state (read-only).
    pub fn state(&self) -> &FluidState {
        &self.state
    }
    /// Simulated time \[s\].
    pub fn time(&self) -> f64 {
        self.state.t
    }
    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.state.step
    }
    /// Bodies of the scene.
    pub fn bodies(&self) -> &[BodyInfo] {
        &self.bodies
    }
    /// Open boundaries.
    pub fn open_boundary(&self) -> Option<&OpenBoundary> {
        self.open.as_ref()
    }
    /// Particle mass [kg/m].
    pub fn particle_mass(&self) -> f64 {
        self.mass
    }
    /// Number of fluid particles (without buffers).
    pub fn fluid_count(&self) -> usize {
        self.state
            .kind
            .iter()
            .filter(|&&k| k == ParticleKind::Fluid)
            .count()
    }
    /// Number of moving particles (fluid and buffers).
    pub fn moving_count(&self) -> usize {
        self.state.pos.len()
    }
    /// Number of boundary particles.
    pub fn boundary_count(&self) -> usize {
        self.state.wall_pos.len()
    }
    /// Fluid force on each body at the last step [N/m] (pressure + viscous, reciprocal of the
    /// fluid–wall pair forces).
    pub fn body_forces(&self) -> &[[f64; 2]] {
        &self.state.body_force
    }
    /// Index and name of every body whose force is tracked (cylinder, plate), in body order.
    pub fn tracked_bodies(&self) -> Vec<(usize, String)> {
        self.bodies
            .iter()
            .enumerate()
            .filter(|(_, b)| b.track_force)
            .map(|(i, b)| (i, b.name.clone()))
            .collect()
    }
    /// Viscous (no-slip) part of [`Self::body_forces`] at the last step [N/m]; the pressure part
    /// is the difference. Empty before the first step; not part of the checkpoint, so also
    /// empty right after a restore.
    pub fn body_forces_viscous(&self) -> &[[f64; 2]] {
        &self.scratch.body_force_viscous
    }
    /// Σ of [`Self::body_forces`] over the bodies with `track_force` (cylinder + plate in the
    /// Turek–Hron scenes: the benchmark's drag and lift) [N/m], summed in body order.
    pub fn tracked_force(&self) -> [f64; 2] {
        self.bodies
            .iter()
            .zip(&self.state.body_force)
            .filter(|(b, _)| b.track_force)
            .fold([0.0; 2], |a, (_, f)| [a[0] + f[0], a[1] + f[1]])
    }
    /// Pressure p = c0²(ρ − ρ0) + p_b \[Pa\].
    pub fn pressure_of(&self, rho: f64) -> f64 {
        self.params.sound_speed * self.params.sound_speed * (rho - self.params.rho0)
            + self.params.background_pressure
    }
    /// The kernel.
    pub fn kernel(&self) -> &K {
        &self.kernel
    }
    /// Run a closure on this solver's thread pool.
    pub fn install<R: Send>(&self, f: impl FnOnce() -> R + Send) -> R {
        self.pool.install(f)
    }

    /// Switch the per-pass timing on (with the clock to read) or off with `None` (off by
    /// default; the times restart from zero).
    pub fn set_pass_timing(&mut self, clock: Option<PassClock>) {
        self.timing = clock;
        self.times = PassTimes::default();
    }

    /// Time spent per pass since the timing was switched on.
    pub fn pass_times(&self) -> PassTimes {
        self.times
    }

    /// Step-size limits for the current state.
    pub fn time_step_limits(&self) -> TimeStepLimits {
        TimeStepLimits::new(&self.params, self.state.max_speed, self.state.max_acc)
    }

    /// One step of the stable size.
    pub fn step(&mut self) -> Result<StepInfo, SphError> {
        let dt = self.time_step_limits().dt();
        self.step_dt(dt)
    }

    /// Advance to `t_end` with stable steps (the last one shortened to land on it), all on
    /// this solver's pool (see [`FluidSolver::in_pool`]).
    pub fn advance_to(&mut self, t_end: f64) -> Result<(), SphError> {
        self.in_pool(|solver| {
            while solver.state.t < t_end - 1e-12 * t_end.abs().max(1.0) {
                let dt = solver.time_step_limits().dt().min(t_end - solver.state.t);
                solver.step_dt(dt)?;
            }
            Ok(())
        })
    }

    /// Run `f` on a worker of this solver's thread pool, so that the steps it makes enter the
    /// pool once rather than once per step: a step called from outside the pool hands its work
    /// to a (possibly sleeping) worker and waits to be woken, two wake-ups per step.
    pub fn in_pool<R: Send>(&mut self, f: impl FnOnce(&mut Self) -> R + Send) -> R {
        let pool = self.pool.clone();
        pool.install(|| f(self))
    }

    /// Re-sort the boundary particles by cell after they moved.
    pub(crate) fn resort_walls(&mut self) {
        self.sort_walls();
    }

    fn sort_walls(&mut self) {
        let st = &mut self.state;
        let grid = st.wall_cells.grid.clone();
        let cells: Vec<u32> = st.wall_pos.iter().map(|&p| grid.cell_index(p)).collect();
        let mut order = Vec::new();
        st.wall_cells.sort(&cells, &mut order);
        let mut t2 = Vec::new();
        permute(&st.wall_pos, &order, &mut t2);
        std::mem::swap(&mut st.wall_pos, &mut t2);
        permute(&st.wall_vel, &order, &mut t2);
        std::mem::swap(&mut st.wall_vel, &mut t2);
        permute(&st.wall_acc, &order, &mut t2);
        std::mem::swap(&mut st.wall_acc, &mut t2);
        permute(&st.wall_force, &order, &mut t2);
        std::mem::swap(&mut st.wall_force, &mut t2);
        let mut t1 = Vec::new();
        permute(&st.wall_vol, &order, &mut t1);
        st.wall_vol = t1;
        let mut tb = Vec::new();
        permute(&st.wall_body, &order, &mut tb);
        st.wall_body = tb;
        let mut to = Vec::new();
        permute(&st.wall_original, &order, &mut to);
        st.wall_original = to;
    }

    /// Buffer transitions, spawning and deletion, then the counting sort of the moving set.
    fn sort_moving(&mut self, t: f64) {
        let st = &mut self.state;
        let sc = &mut self.scratch;
        let grid = st.cells.grid.clone();
        // One parallel pass: buffer transitions (the kind a particle has after crossing an
        // interface) and the cell of every particle, DROP for those leaving the domain. The few
        // transitions come back in index order and are replayed serially, so the mass sums and
        // the spawned particles do not depend on the thread count; every drop adds the same
        // mass, so the drop counts suffice.
        let open = self.open;
        sc.cells.resize(st.pos.len(), 0);
        // a few chunks per thread (balanced), none below 1 024 particles
        let chunk = st
            .pos
            .len()
            .div_ceil(4 * rayon::current_num_threads())
            .max(1024);
        let pieces: Vec<SortPiece> = st
            .kind
            .par_chunks_mut(chunk)
            .zip(st.pos.par_chunks(chunk))
            .zip(sc.cells.par_chunks_mut(chunk))
            .enumerate()
            .map(|(c, ((kinds, xs), cells))| {
                let (mut transitions, mut n_out, mut n_backflow) = (Vec::new(), 0u32, 0u32);
                for (j, ((kind, x), cell)) in kinds.iter_mut().zip(xs).zip(cells).enumerate() {
                    let mut drop = false;
                    if let Some(ob) = open {
                        let changed = match *kind {
                            ParticleKind::Inflow if x[0] >= ob.inlet_x => {
                                Some((ParticleKind::Fluid, BufferTransition::InflowToFluid))
                            }
                            ParticleKind::Fluid if x[0] >= ob.outlet_x => {
                                Some((ParticleKind::Outflow, BufferTransition::FluidToOutflow))
                            }
                            ParticleKind::Outflow if x[0] < ob.outlet_x => {
                                Some((ParticleKind::Fluid, BufferTransition::OutflowToFluid))
                            }
                            _ => None,
                        };
                        if let Some((to, what)) = changed {
                            *kind = to;
                            transitions.push((c * chunk + j, what));
                        }
                        match *kind {
                            ParticleKind::Outflow if x[0] >= ob.outlet_x + ob.buffer_length => {
                                n_out += 1;
                                drop = true;
                            }
                            ParticleKind::Fluid if x[0] < ob.inlet_x => {
                                n_backflow += 1;
                                drop = true;
                            }
                            _ => {}
                        }
                    }
                    *cell = if drop { DROP } else { grid.cell_index(*x) };
                }
                SortPiece {
                    transitions,
                    n_out,
                    n_backflow,
                }
            })
            .collect();
        let mass = self.mass;
        // the replay and (below 4 096 particles) the counting sort are serial: the other
        // workers spin through them, so the permutation pass finds them awake
        let sorted = serial_with_workers_awake(|| {
            replay_buffer_transitions(st, &mut sc.cells, pieces, open, mass, t, &grid);
            let serial_sort = !CellList::sort_is_parallel(sc.cells.len());
            if serial_sort {
                st.cells.sort(&sc.cells, &mut sc.order);
            }
            serial_sort
        });
        if !sorted {
            st.cells.sort(&sc.cells, &mut sc.order);
        }
        // all arrays in one parallel pass: out[new] = src[order[new]]
        let order = &sc.order;
        let cells = &sc.cells;
        let b = &mut sc.reordered;
        let m = order.len();
        // the buffers hold the previous step's arrays, so this writes only a short tail
        b.pos.resize(m, [0.0; 2]);
        b.vel.resize(m, [0.0; 2]);
        b.shift_vel.resize(m, [0.0; 2]);
        b.rho.resize(m, 0.0);
        b.drho.resize(m, 0.0);
        b.visc_norm.resize(m, 0.0);
        b.grad_norm.resize(m, 0.0);
        b.kind.resize(m, ParticleKind::Fluid);
        b.cell_of.resize(m, 0);
        (
            b.pos.par_iter_mut(),
            b.vel.par_iter_mut(),
            b.shift_vel.par_iter_mut(),
            b.rho.par_iter_mut(),
            b.drho.par_iter_mut(),
            b.visc_norm.par_iter_mut(),
            b.grad_norm.par_iter_mut(),
            b.kind.par_iter_mut(),
            b.cell_of.par_iter_mut(),
            order.par_iter(),
        )
            .into_par_iter()
            .with_min_len(PARTICLE_MIN_LEN)
            .with_max_len(PARTICLE_MAX_LEN)
            .for_each(|(x, v, sv, r, dr, vn, gn, k, co, &o)| {
                let o = o as usize;
                *x = st.pos[o];
                *v = st.vel[o];
                *sv = st.shift_vel[o];
                *r = st.rho[o];
                *dr = st.drho[o];
                *vn = st.visc_norm[o];
                *gn = st.grad_norm[o];
                *k = st.kind[o];
                *co = cells[o];
            });
        std::mem::swap(&mut st.pos, &mut b.pos);
        std::mem::swap(&mut st.vel, &mut b.vel);
        std::mem::swap(&mut st.shift_vel, &mut b.shift_vel);
        std::mem::swap(&mut st.rho, &mut b.rho);
        std::mem::swap(&mut st.drho, &mut b.drho);
        std::mem::swap(&mut st.visc_norm, &mut b.visc_norm);
        std::mem::swap(&mut st.grad_norm, &mut b.grad_norm);
        std::mem::swap(&mut st.kind, &mut b.kind);
        std::mem::swap(&mut st.cell_of, &mut b.cell_of);
    }

    /// Zeroth-order (Shepard) extrapolation into the buffers from ghost points mirrored across
    /// the interfaces (Tafuni, Domínguez, Vacondio, Crespo, CMAME 342 (2018) 604): inflow
    /// particles take the fluid density, outflow particles the fluid's streamwise velocity
    /// (v_y = 0: a CFD3 run failed when outflow particles drifted onto the top wall, turned
    /// back into fluid there and were found outside the channel) and the characteristic
    /// outlet pressure.
    fn extrapolate_buffers(&mut self, t: f64) {
        let Some(ob) = self.open else { return };
        let st = &mut self.state;
        let kernel = self.kernel;
        let support2 = kernel.support_radius().powi(2);
        let rho0 = self.params.rho0;
        let pos = &st.pos;
        let kind = &st.kind;
        let cells = &st.cells;
        let rho_in = &st.rho;
        let vel_in = &st.vel;
        let (wall_cells, wall_pos, wall_vol, wall_vel) =
            (&st.wall_cells, &st.wall_pos, &st.wall_vol, &st.wall_vel);
        let inv_mass = 1.0 / self.mass;
        // The sort has just made every particle left of the inlet interface an inflow particle
        // and every one right of the outlet interface an outflow particle, so all buffer
        // particles lie in the cell columns up to the inlet's and from the outlet's: one index
        // range per row and buffer, without a scan of all particles.
        let mut candidates = std::mem::take(&mut self.scratch.buffer_candidates);
        candidates.clear();
        {
            let g = &cells.grid;
            let (ix_in, _) = g.cell_coords([ob.inlet_x, g.origin[1]]);
            let (ix_out, _) = g.cell_coords([ob.outlet_x, g.origin[1]]);
            let start = &cells.cell_start;
            for row in 0..g.ny {
                let base = row * g.nx;
                candidates.extend(start[base]..start[base + ix_in + 1]);
                candidates.extend(start[base + ix_out.max(ix_in + 1)]..start[base + g.nx]);
            }
        }
        debug_assert_eq!(
            candidates
                .iter()
                .filter(|&&i| kind[i as usize] != ParticleKind::Fluid)
                .count(),
            kind.iter().filter(|&&k| k != ParticleKind::Fluid).count(),
            "a buffer particle outside the buffer columns"
        );
        let updates: Vec<(usize, f64, [f64; 2])> = candidates
            .par_iter()
            .with_min_len(32)
            .filter_map(|&i| {
                let i = i as usize;
                let (ghost, inflow) = match kind[i] {
                    ParticleKind::Fluid => return None,
                    ParticleKind::Inflow => ([2.0 * ob.inlet_x - pos[i][0], pos[i][1]], true),
                    ParticleKind::Outflow => ([2.0 * ob.outlet_x - pos[i][0], pos[i][1]], false),
                };
                let mut sw = 0.0;
                let mut srho = 0.0;
                let mut sv = [0.0; 2];
                for r in cells.ranges_at(ghost).as_slice() {
                    for j in r.start as usize..r.end as usize {
                        if kind[j] != ParticleKind::Fluid {
                            continue;
                        }
                        let d = [ghost[0] - pos[j][0] - r.shift_x, ghost[1] - pos[j][1]];
                        let r2 = d[0] * d[0] + d[1] * d[1];
                        if r2 < support2 {
                            let w = kernel.w(r2.sqrt()) / rho_in[j];
                            sw += w;
                            srho += w * rho_in[j];
                            sv[0] += w * vel_in[j][0];
                            sv[1] += w * vel_in[j][1];
                        }
                    }
                }
                if sw <= 0.0 {
                    return Some((i, rho0, if inflow { vel_in[i] } else { [0.0; 2] }));
                }
                if inflow {
                    return Some((i, srho / sw, vel_in[i]));
                }
                // No-slip walls in the outflow extrapolation: each dummy particle k within the
                // support of the ghost g carries the mirrored velocity 2 v_k − u_g of the wall
                // model (crate::dummy_walls), so u_g = Σ_f w u_f + Σ_k w_k (2 v_k − u_g) over
                // Σ_f w + Σ_k w_k, i.e. u_g = (Σ_f w u_f + 2 Σ_k w_k v_k)/(Σ_f w + 2 Σ_k w_k).
                // Exact for a linear profile at the wall; fluid alone (one-sided) overestimated
                // the first row's speed by ~50 %, the buffer row next to the wall ran away from
                // the fluid, and the corner particles were drawn onto the wall.
                let (mut sk, mut skv) = (0.0, 0.0);
                for r in wall_cells.ranges_at(ghost).as_slice() {
                    for k in r.start as usize..r.end as usize {
                        // like the fluid sum, only the part of the support upstream of the
                        // outlet interface
                        if wall_pos[k][0] >= ob.outlet_x {
                            continue;
                        }
                        let d = [
                            ghost[0] - wall_pos[k][0] - r.shift_x,
                            ghost[1] - wall_pos[k][1],
                        ];
                        let r2 = d[0] * d[0] + d[1] * d[1];
                        if r2 < support2 {
                            let w = kernel.w(r2.sqrt()) * wall_vol[k] * inv_mass;
                            sk += w;
                            skv += w * wall_vel[k][0];
                        }
                    }
                }
                // unidirectional outflow: the wall-normal (y) velocity is not extrapolated,
                // so buffer particles keep their rows and never drift into the walls
                Some((i, rho0, [(sv[0] + 2.0 * skv) / (sw + 2.0 * sk), 0.0]))
            })
            .collect();
        // Outlet pressure from the outgoing characteristic of the bulk (plane-wave) mode:
        // p_out = ρ0 c0 (ū − Ū(t)), ū the mean extrapolated outflow velocity, Ū(t) the mean
        // inflow (Poinsot & Lele, JCP 101 (1992) 104, for the 1D acoustic mode; the transverse
        // structure of the wake is not touched). A plane wave p' = ρ0 c0 u' leaving the channel
        // then meets the pressure it carries and is not reflected.
        // the outlet pressure and the writes are serial: the other workers spin through them
        let params = &self.params;
        serial_with_workers_awake(|| {
            let mut p_out = 0.0;
            if params.non_reflecting_outlet {
                let (mut sum, mut n) = (0.0, 0usize);
                for &(i, _, v) in &updates {
                    if st.kind[i] == ParticleKind::Outflow {
                        sum += v[0];
                        n += 1;
                    }
                }
                if n > 0 {
                    let u_bar = sum / n as f64;
                    let target = ob.inflow.flux(t) / ob.inflow.height;
                    p_out = params.rho0 * params.sound_speed * (u_bar - target);
                }
            }
            let rho_out = rho0 + p_out / (params.sound_speed * params.sound_speed);
            for (i, rho, v) in updates {
                st.rho[i] = if st.kind[i] == ParticleKind::Outflow {
                    rho_out
                } else {
                    rho
                };
                st.vel[i] = v;
            }
        });
        self.scratch.buffer_candidates = candidates;
    }

    pub(crate) fn view(&self) -> View<'_, K> {
        let st = &self.state;
        View {
            kernel: self.kernel,
            c: self.coeffs,
            cells: &st.cells,
            cell_of: &st.cell_of,
            pos: &st.pos,
            vel: &st.vel,
            rho: &st.rho,
            p: &self.scratch.p,
            vol: &self.scratch.vol,
            kind: &st.kind,
            visc_norm: &st.visc_norm,
            grad_norm: &st.grad_norm,
            shift_vel: &st.shift_vel,
            wall_cells: &st.wall_cells,
            wall_pos: &st.wall_pos,
            wall_vel: &st.wall_vel,
            wall_acc: &st.wall_acc,
            wall_vol: &st.wall_vol,
            wall_p: &self.scratch.wall_p,
            wall_v_no_slip: &self.scratch.wall_v_no_slip,
            beside_wall: &self.scratch.beside_wall,
        }
    }

    fn update_pressure_and_volume(&mut self) {
        let c0sq = self.params.sound_speed * self.params.sound_speed;
        let rho0 = self.params.rho0;
        let p_b = self.params.background_pressure;
        let m = self.mass;
        let sc = &mut self.scratch;
        let rho = &self.state.rho;
        sc.p.resize(rho.len(), 0.0);
        sc.vol.resize(rho.len(), 0.0);
        sc.p.par_iter_mut()
            .zip(sc.vol.par_iter_mut())
            .zip(rho.par_iter())
            .with_min_len(PARTICLE_MIN_LEN)
            .with_max_len(PARTICLE_MAX_LEN)
            .for_each(|((p, v), &r)| {
                *p = c0sq * (r - rho0) + p_b;
                *v = m / r;
            });
        if self.coeffs.shepard_walls {
            let nw = self.state.wall_pos.len();
            let mut wp = std::mem::take(&mut self.scratch.wall_p);
            let mut wv = std::mem::take(&mut self.scratch.wall_v_no_slip);
            wp.resize(nw, 0.0);
            wv.resize(nw, [0.0; 2]);
            self.view().wall_shepard(&mut wp, &mut wv);
            self.scratch.wall_p = wp;
            self.scratch.wall_v_no_slip = wv;
        }
        if self.coeffs.tic && !self.coeffs.tic_beside_walls {
            let mut beside = std::mem::take(&mut self.scratch.beside_wall);
            beside.resize(self.state.pos.len(), false);
            self.view().beside_walls(&mut beside);
            self.scratch.beside_wall = beside;
        }
    }

    /// One step of size `dt` \[s\].
    pub fn step_dt(&mut self, dt: f64) -> Result<StepInfo, SphError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(SphError::BlowUp {
                time: self.state.t,
                step: self.state.step,
                x: f64::NAN,
                y: f64::NAN,
                quantity: format!("non-positive or non-finite time step {dt}"),
            });
        }
        let pool = self.pool.clone();
        pool.install(|| self.step_inner(dt))
    }

    fn step_inner(&mut self, dt: f64) -> Result<StepInfo, SphError> {
        let t0 = self.state.t;
        let half = 0.5 * dt;
        let mut lap = Lap::new(self.timing);
        let mut tm = self.times;
        tm.steps += 1;
        // 1. half density step and half drift, in one pass
        {
            let grid = self.state.cells.grid.clone();
            let st = &mut self.state;
            st.rho
                .par_iter_mut()
                .zip(st.drho.par_iter())
                .zip(st.pos.par_iter_mut())
                .zip(st.vel.par_iter())
                .with_min_len(PARTICLE_MIN_LEN)
                .with_max_len(PARTICLE_MAX_LEN)
                .for_each(|(((r, d), x), v)| {
                    *r += half * d;
                    *x = grid.wrap([x[0] + half * v[0], x[1] + half * v[1]]);
                });
        }
        if self
            .driven
            .apply(&mut self.state, &self.body_ranges, t0 + half)
        {
            self.sort_walls();
        }
        lap.lap(&mut tm.drift);
        self.sort_moving(t0 + half);
        lap.lap(&mut tm.sort);
        self.extrapolate_buffers(t0 + half);
        lap.lap(&mut tm.extrapolate);
        self.update_pressure_and_volume();
        lap.lap(&mut tm.pressure);

        // 2. momentum, body forces, kick
        let n = self.state.pos.len();
        let mut acc = std::mem::take(&mut self.scratch.acc);
        acc.resize(n, [0.0; 2]);
        self.view().momentum(&mut acc);
        lap.lap(&mut tm.momentum);
        let tracked: Vec<bool> = self
            .state
            .wall_body
            .iter()
            .map(|&b| self.bodies[b as usize].track_force)
            .collect();
        let mut wf = std::mem::take(&mut self.state.wall_force);
        let mut wv = std::mem::take(&mut self.scratch.wall_force_viscous);
        wf.resize(self.state.wall_pos.len(), [0.0; 2]);
        wv.resize(self.state.wall_pos.len(), [0.0; 2]);
        self.view().wall_forces(&tracked, &mut wf, &mut wv);
        self.state.wall_force = wf;
        self.scratch.wall_force_viscous = wv;
        // the sums are serial: the other workers spin through them, so the kick finds them awake
        serial_with_workers_awake(|| {
            let mut bf = vec![[0.0; 2]; self.bodies.len()];
            let mut bv = vec![[0.0; 2]; self.bodies.len()];
            for (k, (f, fv)) in self
                .state
                .wall_force
                .iter()
                .zip(&self.scratch.wall_force_viscous)
                .enumerate()
            {
                let b = self.state.wall_body[k] as usize;
                bf[b][0] += f[0];
                bf[b][1] += f[1];
                bv[b][0] += fv[0];
                bv[b][1] += fv[1];
            }
            self.state.body_force = bf;
            self.scratch.body_force_viscous = bv;
            if let Some(accu) = self.accumulator.as_mut() {
                accu.duration += dt;
                for (k, (f, fv)) in self
                    .state
                    .wall_force
                    .iter()
                    .zip(&self.scratch.wall_force_viscous)
                    .enumerate()
                {
                    let o = self.state.wall_original[k] as usize;
                    accu.wall_impulse[o][0] += f[0] * dt;
                    accu.wall_impulse[o][1] += f[1] * dt;
                    accu.wall_impulse_viscous[o][0] += fv[0] * dt;
                    accu.wall_impulse_viscous[o][1] += fv[1] * dt;
                }
                for (b, f) in self.state.body_force.iter().enumerate() {
                    accu.body_impulse[b][0] += f[0] * dt;
                    accu.body_impulse[b][1] += f[1] * dt;
                }
            }
        });
        lap.lap(&mut tm.body_forces);
        let t1 = t0 + dt;
        {
            let inflow = self.open.map(|o| o.inflow);
            let grid = self.state.cells.grid.clone();
            let st = &mut self.state;
            let kind = &st.kind;
            // kick, the largest fluid acceleration and the second half drift in one pass
            st.max_acc = st
                .vel
                .par_iter_mut()
                .zip(st.pos.par_iter_mut())
                .zip(acc.par_iter())
                .enumerate()
                .with_min_len(PARTICLE_MIN_LEN)
                .with_max_len(PARTICLE_MAX_LEN)
                .map(|(i, ((v, x), a))| {
                    let a2 = match kind[i] {
                        ParticleKind::Fluid => {
                            v[0] += dt * a[0];
                            v[1] += dt * a[1];
                            a[0] * a[0] + a[1] * a[1]
                        }
                        ParticleKind::Inflow => {
                            if let Some(inf) = inflow {
                                *v = [inf.velocity(x[1], t1), 0.0];
                            }
                            0.0
                        }
                        ParticleKind::Outflow => 0.0,
                    };
                    *x = grid.wrap([x[0] + half * v[0], x[1] + half * v[1]]);
                    a2
                })
                .reduce(|| 0.0, f64::max)
                .sqrt();
        }
        self.scratch.acc = acc;
        lap.lap(&mut tm.kick);

        // 3. continuity, shifting (the second half drift is in the kick's pass)
        // driven bodies move by much less than a cell per half step: update in place
        self.driven.apply(&mut self.state, &self.body_ranges, t1);
        lap.lap(&mut tm.drift);
        let grad = if self.coeffs.antuono {
            let mut g = std::mem::take(&mut self.scratch.grad_rho);
            g.resize(n, [0.0; 2]);
            self.view().density_gradient(&mut g);
            Some(g)
        } else {
            None
        };
        let mut drho = std::mem::take(&mut self.state.drho);
        let mut shift = std::mem::take(&mut self.scratch.shift);
        let mut norm = std::mem::take(&mut self.scratch.tmp2);
        drho.resize(n, 0.0);
        shift.resize(n, [0.0; 2]);
        norm.resize(n, [1.0; 2]);
        let mut wall_normal = std::mem::take(&mut self.scratch.wall_normal);
        wall_normal.resize(n, [0.0; 2]);
        let correct_velocity = self.params.shifting.is_some_and(|s| s.velocity_correction);
        let mut vel_grad = std::mem::take(&mut self.scratch.vel_grad);
        if correct_velocity {
            vel_grad.resize(n, [0.0; 4]);
            self.view().velocity_gradient(&mut vel_grad);
        }
        self.view().continuity(
            grad.as_deref(),
            ContinuityOutputs {
                drho: &mut drho,
                shift_sum: &mut shift,
                norms: &mut norm,
                wall_normal: &mut wall_normal,
            },
        );
        self.scratch.wall_normal = wall_normal;
        self.scratch.vel_grad = vel_grad;
        if let Some(g) = grad {
            self.scratch.grad_rho = g;
        }
        self.state.drho = drho;
        lap.lap(&mut tm.continuity);
        // density update, normalisation factors, shift, the speed maximum and the blow-up
        // checks of every particle in one pass
        let first_fault = {
            let h = self.kernel.smoothing_length();
            let dxp = self.params.dx;
            let u_ref = self.params.u_ref;
            let open = self.open;
            let grid = self.state.cells.grid.clone();
            let shifting = self.params.shifting.map(|s| {
                (
                    s.coefficient * dt * u_ref * (2.0 * h).powi(2) / (2.0 * dxp),
                    s.max_shift_over_dx * dxp,
                    if s.volume_consistent { 1.0 / dt } else { 0.0 },
                    s.tangential_at_walls,
                )
            });
            let margin = 2.0 * h;
            let wall_normal = &self.scratch.wall_normal;
            let vel_grad = &self.scratch.vel_grad;
            let st = &mut self.state;
            st.grad_norm.resize(n, 1.0);
            st.visc_norm.resize(n, 1.0);
            let limits = BlowUpLimits {
                params: &self.params,
                confinement: &self.confinement,
                h,
                dt,
            };
            let (max_speed2, first_fault) = (
                st.rho.par_iter_mut(),
                st.pos.par_iter_mut(),
                st.shift_vel.par_iter_mut(),
                st.grad_norm.par_iter_mut(),
                st.visc_norm.par_iter_mut(),
                st.drho.par_iter(),
                shift.par_iter(),
                norm.par_iter(),
                st.vel.par_iter_mut(),
                st.kind.par_iter(),
                wall_normal.par_iter(),
            )
                .into_par_iter()
                .enumerate()
                .with_min_len(PARTICLE_MIN_LEN)
                .with_max_len(PARTICLE_MAX_LEN)
                .map(|(i, (r, x, du, gn, vn, d, sum, nm, v, kind, wn))| {
                    *r += half * d;
                    *gn = nm[0];
                    *vn = nm[1];
                    if let Some((c, max_shift, inv_dt, tangential)) = shifting {
                        *du = [0.0; 2];
                        // Not within 2h of the inlet, where a shift upstream would delete the
                        // particle as backflow and the inflow buffer is a lattice anyway. Up to
                        // the outlet interface it is applied (the outflow buffer completes the
                        // support): without it, the slow particles beside a wall drifted
                        // unshifted through the last 2h for ~0.2 s and reached the wall surface
                        // (FSI2, CFD3 blow-ups at the outlet corners).
                        let near_inlet = open.is_some_and(|ob| x[0] < ob.inlet_x + margin);
                        if *kind == ParticleKind::Fluid && !near_inlet {
                            let mut d = particle_shifting::shift(*sum, c, max_shift);
                            if tangential {
                                d = particle_shifting::tangential(d, *wn);
                            }
                            *du = [d[0] * inv_dt, d[1] * inv_dt];
                            *x = grid.wrap([x[0] + d[0], x[1] + d[1]]);
                            if correct_velocity {
                                // u_i ← u_i + (∇u)_i·δr_i
                                let vg = vel_grad[i];
                                v[0] += vg[0] * d[0] + vg[1] * d[1];
                                v[1] += vg[2] * d[0] + vg[3] * d[1];
                            }
                        }
                    }
                    let faulty = limits.fault(*x, *v, *r, *kind).is_some();
                    (
                        v[0] * v[0] + v[1] * v[1],
                        if faulty { i } else { usize::MAX },
                    )
                })
                .reduce(|| (0.0, usize::MAX), |a, b| (a.0.max(b.0), a.1.min(b.1)));
            st.max_speed = max_speed2.sqrt();
            first_fault
        };
        self.scratch.tmp2 = norm;
        self.scratch.shift = shift;
        lap.lap(&mut tm.shift);
        self.state.t = t1;
        self.state.step += 1;
        self.state.last_dt = dt;
        let checked = match first_fault {
            usize::MAX => Ok(()),
            i => self.blow_up(i, dt),
        };
        if self.timing.is_some() {
            self.times = tm;
        }
        checked.map(|_| StepInfo { dt, t: t1 })
    }

    /// Laplacian normalisation of the initial state (a continuity pass whose dρ/dt is dropped).
    fn init_normalisation(&mut self) {
        self.update_pressure_and_volume();
        let n = self.state.pos.len();
        let mut d = vec![0.0; n];
        let mut s = vec![[0.0; 2]; n];
        let mut c = vec![[1.0; 2]; n];
        let mut wn = vec![[0.0; 2]; n];
        let pool = self.pool.clone();
        pool.install(|| {
            self.view().continuity(
                None,
                ContinuityOutputs {
                    drho: &mut d,
                    shift_sum: &mut s,
                    norms: &mut c,
                    wall_normal: &mut wn,
                },
            )
        });
        self.state.grad_norm = c.iter().map(|x| x[0]).collect();
        self.state.visc_norm = c.iter().map(|x| x[1]).collect();
    }

    /// The blow-up error of particle `i`, the first (lowest index) that failed
    /// [`BlowUpLimits::fault`], which the density update and shift pass applies to every
    /// particle after the step.
    fn blow_up(&self, i: usize, dt: f64) -> Result<(), SphError> {
        let st = &self.state;
        let limits = BlowUpLimits {
            params: &self.params,
            confinement: &self.confinement,
            h: self.kernel.smoothing_length(),
            dt,
        };
        match limits.fault(st.pos[i], st.vel[i], st.rho[i], st.kind[i]) {
            None => Ok(()),
            Some(quantity) => Err(SphError::BlowUp {
                time: st.t,
                step: st.step,
                x: st.pos[i][0],
                y: st.pos[i][1],
                quantity,
            }),
        }
    }

    /// Whether body `b` is driven from outside.
    pub fn is_driven(&self, b: usize) -> bool {
        self.bodies.get(b).map(|x| x.motion) == Some(BodyMotion::Driven)
    }

    /// Total mass of fluid particles [kg/m].
    pub fn fluid_mass(&self) -> f64 {
        self.fluid_count() as f64 * self.mass
    }

    /// Kinetic energy of the fluid particles ½ Σ m |v|² [J/m].
    pub fn kinetic_energy(&self) -> f64 {
        let st = &self.state;
        st.vel
            .iter()
            .zip(&st.kind)
            .filter(|(_, k)| **k == ParticleKind::Fluid)
            .map(|(v, _)| 0.5 * self.mass * (v[0] * v[0] + v[1] * v[1]))
            .sum()
    }

    /// Accelerations of the last momentum pass (sorted order; zero for buffers) [m/s²].
    pub fn last_accelerations(&self) -> &[[f64; 2]] {
        &self.scratch.acc
    }

    /// Evaluate the momentum pass on the current state without advancing: per-particle fluid
    /// forces m a (gravity excluded), the forces on every boundary particle, and their viscous
    /// parts. For tests of conservation and of the force split.
    pub fn evaluate_forces(&mut self) -> EvaluatedForces {
        self.update_pressure_and_volume();
        let n = self.state.pos.len();
        let mut acc = vec![[0.0; 2]; n];
        let all = vec![true; self.state.wall_pos.len()];
        let mut wf = vec![[0.0; 2]; self.state.wall_pos.len()];
        let mut wv = vec![[0.0; 2]; self.state.wall_pos.len()];
        let g = self.params.gravity;
        let m = self.mass;
        self.pool.install(|| {
            self.view().momentum(&mut acc);
            self.view().wall_forces(&all, &mut wf, &mut wv);
        });
        let fluid = acc
            .iter()
            .map(|a| [m * (a[0] - g[0]), m * (a[1] - g[1])])
            .collect();
        EvaluatedForces {
            fluid,
            wall: wf,
            wall_viscous: wv,
        }
    }

    /// The velocity gradients of the shift's Taylor correction on the current state
    /// ([`crate::params::ShiftingParams::velocity_correction`], sorted order, zero for buffers),
    /// [∂u/∂x, ∂u/∂y, ∂v/∂x, ∂v/∂y] [1/s], whether the correction is switched on or not. For
    /// tests.
    pub fn velocity_gradients(&mut self) -> Vec<[f64; 4]> {
        self.update_pressure_and_volume();
        let mut vg = vec![[0.0; 4]; self.state.pos.len()];
        let view = self.view();
        self.pool.install(|| view.velocity_gradient(&mut vg));
        vg
    }

    /// Mutable access to the moving particles' velocities (tests and initial conditions).
    pub fn velocities_mut(&mut self) -> &mut [[f64; 2]] {
        &mut self.state.vel
    }
}

impl<K: Kernel> FluidSolver<K> {
    /// Shepard-interpolated velocity at a point from the fluid and buffer particles,
    /// v(x) = Σ_j v_j W_j V_j / Σ_j W_j V_j; `None` when no particle is within the support.
    pub fn velocity_at(&self, x: [f64; 2]) -> Option<[f64; 2]> {
        let st = &self.state;
        let support2 = self.kernel.support_radius().powi(2);
        let (mut sw, mut sv) = (0.0, [0.0; 2]);
        for r in st.cells.ranges_at(x).as_slice() {
            for j in r.start as usize..r.end as usize {
                let d = [x[0] - st.pos[j][0] - r.shift_x, x[1] - st.pos[j][1]];
                let r2 = d[0] * d[0] + d[1] * d[1];
                if r2 < support2 {
                    let w = self.kernel.w(r2.sqrt()) / st.rho[j];
                    sw += w;
                    sv[0] += w * st.vel[j][0];
                    sv[1] += w * st.vel[j][1];
                }
            }
        }
        (sw > 0.0).then(|| [sv[0] / sw, sv[1] / sw])
    }

    /// Vorticity ω = ∂v/∂x − ∂u/∂y of every moving particle (sorted order), from
    /// ∇u_i ≈ Σ_j V_j (u_j − u_i) ⊗ ∇_iW_ij with mirrored no-slip velocities at walls [1/s].
    pub fn vorticity(&self) -> Vec<f64> {
        let st = &self.state;
        let support2 = self.kernel.support_radius().powi(2);
        let kernel = self.kernel;
        let m = self.mass;
        self.pool.install(|| {
            (0..st.pos.len())
                .into_par_iter()
                .with_min_len(1024)
                .map(|i| {
                    let xi = st.pos[i];
                    let vi = st.vel[i];
                    let mut w = 0.0;
                    let (ix, iy) = {
                        let c = st.cell_of[i] as usize;
                        (c % st.cells.grid.nx, c / st.cells.grid.nx)
                    };
                    for r in st.cells.ranges(ix, iy).as_slice() {
                        for j in r.start as usize..r.end as usize {
                            let d = [xi[0] - st.pos[j][0] - r.shift_x, xi[1] - st.pos[j][1]];
                            let r2 = d[0] * d[0] + d[1] * d[1];
                            if r2 < support2 && r2 > 0.0 {
                                let g = kernel.grad_factor(r2.sqrt()) * m / st.rho[j];
                                let dv = [st.vel[j][0] - vi[0], st.vel[j][1] - vi[1]];
                                w += g * (dv[1] * d[0] - dv[0] * d[1]);
                            }
                        }
                    }
                    for r in st.wall_cells.ranges(ix, iy).as_slice() {
                        for k in r.start as usize..r.end as usize {
                            let d = [
                                xi[0] - st.wall_pos[k][0] - r.shift_x,
                                xi[1] - st.wall_pos[k][1],
                            ];
                            let r2 = d[0] * d[0] + d[1] * d[1];
                            if r2 < support2 && r2 > 0.0 {
                                let g = kernel.grad_factor(r2.sqrt()) * st.wall_vol[k];
                                let vk = st.wall_vel[k];
                                let dv = [2.0 * (vk[0] - vi[0]), 2.0 * (vk[1] - vi[1])];
                                w += g * (dv[1] * d[0] - dv[0] * d[1]);
                            }
                        }
                    }
                    w
                })
                .collect()
        })
    }

    /// Number of worker threads of this solver.
    pub fn threads(&self) -> usize {
        self.pool.current_num_threads()
    }
}

impl<K: Kernel> FluidSolver<K> {
    /// Bytes held by the state and the scratch arrays (capacities).
    pub fn memory_bytes(&self) -> usize {
        fn b<T>(v: &[T], cap: usize) -> usize {
            let _ = v;
            cap * std::mem::size_of::<T>()
        }
        let st = &self.state;
        let sc = &self.scratch;
        b(&st.pos, st.pos.capacity())
            + b(&st.vel, st.vel.capacity())
            + b(&st.rho, st.rho.capacity())
            + b(&st.drho, st.drho.capacity())
            + b(&st.kind, st.kind.capacity())
            + b(&st.visc_norm, st.visc_norm.capacity())
            + b(&st.grad_norm, st.grad_norm.capacity())
            + b(&st.shift_vel, st.shift_vel.capacity())
            + b(&st.cell_of, st.cell_of.capacity())
            + st.cells.cell_start.capacity() * 8
            + st.wall_cells.cell_start.capacity() * 8
            + b(&st.wall_pos, st.wall_pos.capacity()) * 3
            + b(&st.wall_vol, st.wall_vol.capacity())
            + b(&st.wall_force, st.wall_force.capacity())
            + b(&sc.p, sc.p.capacity())
            + b(&sc.vol, sc.vol.capacity())
            + b(&sc.acc, sc.acc.capacity())
            + b(&sc.shift, sc.shift.capacity())
            + b(&sc.grad_rho, sc.grad_rho.capacity())
            + b(&sc.cells, sc.cells.capacity())
            + b(&sc.order, sc.order.capacity())
            + b(&sc.tmp2, sc.tmp2.capacity())
            + b(&sc.reordered.pos, sc.reordered.pos.capacity())
            + b(&sc.reordered.vel, sc.reordered.vel.capacity())
            + b(&sc.reordered.shift_vel, sc.reordered.shift_vel.capacity())
            + b(&sc.reordered.rho, sc.reordered.rho.capacity())
            + b(&sc.reordered.drho, sc.reordered.drho.capacity())
            + b(&sc.reordered.visc_norm, sc.reordered.visc_norm.capacity())
            + b(&sc.reordered.grad_norm, sc.reordered.grad_norm.capacity())
            + b(&sc.reordered.kind, sc.reordered.kind.capacity())
            + b(&sc.reordered.cell_of, sc.reordered.cell_of.capacity())
            + b(&sc.wall_normal, sc.wall_normal.capacity())
            + b(&sc.vel_grad, sc.vel_grad.capacity())
    }
}
/// Replays the buffer transitions found by the sort's parallel pass, in index order: an inflow
/// particle that entered the fluid spawns a new inflow particle one buffer length upstream
/// (its cell appended to `cells`), and every transition and drop books its mass flux. Serial
/// and in index order, so that the mass sums and the spawned particles do not depend on the
/// thread count; every drop adds the same mass, so the drop counts suffice.
fn replay_buffer_transitions(
    st: &mut FluidState,
    cells: &mut Vec<u32>,
    pieces: Vec<SortPiece>,
    open: Option<OpenBoundary>,
    mass: f64,
    t: f64,
    grid: &Grid,
) {
    let (n_out, n_backflow) = pieces
        .iter()
        .fold((0, 0), |(o, b), p| (o + p.n_out, b + p.n_backflow));
    // the pieces are in index order, and so are the transitions within each
    let transitions = pieces.into_iter().flat_map(|p| p.transitions);
    // one addition per drop, as before the pass was parallel: the same rounding
    for _ in 0..n_out {
        st.mass_out += mass;
    }
    for _ in 0..n_backflow {
        st.mass_backflow += mass;
    }
    if let Some(ob) = open {
        for (i, what) in transitions {
            match what {
                BufferTransition::InflowToFluid => {
                    st.mass_through_inlet += mass;
                    let p = [st.pos[i][0] - ob.buffer_length, st.pos[i][1]];
                    st.pos.push(p);
                    st.vel.push([ob.inflow.velocity(p[1], t), 0.0]);
                    st.rho.push(st.rho[i]);
                    st.drho.push(0.0);
                    st.visc_norm.push(1.0);
                    st.grad_norm.push(1.0);
                    st.shift_vel.push([0.0; 2]);
                    st.kind.push(ParticleKind::Inflow);
                    st.mass_in += mass;
                    // a new inflow particle lies inside the inlet buffer: never dropped
                    cells.push(grid.cell_index(p));
                }
                BufferTransition::FluidToOutflow => st.mass_through_outlet += mass,
                BufferTransition::OutflowToFluid => st.mass_through_outlet -= mass,
            }
        }
    }
}

/// The bounds of the blow-up checks after a step of size `dt`.
struct BlowUpLimits<'a> {
    params: &'a FluidParams,
    confinement: &'a Confinement,
    /// Smoothing length [m].
    h: f64,
    /// The step just made [s].
    dt: f64,
}

impl BlowUpLimits<'_> {
    /// What is out of bounds for one particle after the step, if anything.
    #[inline(always)]
    fn fault(&self, x: [f64; 2], v: [f64; 2], rho: f64, kind: ParticleKind) -> Option<String> {
        let (p, conf, h, dt) = (self.params, self.confinement, self.h, self.dt);
        let c0 = p.sound_speed;
        if !(x[0].is_finite()
            && x[1].is_finite()
            && v[0].is_finite()
            && v[1].is_finite()
            && rho.is_finite())
        {
            return Some("non-finite position, velocity or density".to_string());
        }
        let fluid = kind == ParticleKind::Fluid;
        if fluid {
            // a particle has left through a wall when it is past the first dummy layer (Δx/2
            // behind the surface): closer to the surface it is still held by the wall's pressure,
            // and the surface is defined only to within Δx there
            let tol = 0.5 * p.dx;
            if x[1] < conf.y.0 - tol || x[1] > conf.y.1 + tol {
                return Some(format!(
                    "fluid particle left the channel through a wall (y = {:.5} m outside [{:.5}, {:.5}])",
                    x[1], conf.y.0, conf.y.1
                ));
            }
            if let Some((a, b)) = conf.x
                && (x[0] < a - tol || x[0] > b + tol)
            {
                return Some(format!(
                    "fluid particle left the box through a wall (x = {:.5} m outside [{a:.5}, {b:.5}])",
                    x[0]
                ));
            }
            for o in &conf.obstacles {
                let d = o.signed_distance(x);
                if d < -tol {
                    return Some(format!(
                        "fluid particle entered a solid body (signed distance {d:.3e} m, beyond the first dummy layer)"
                    ));
                }
            }
        }
        let speed = (v[0] * v[0] + v[1] * v[1]).sqrt();
        let courant = (c0 + speed) * dt / h;
        if courant > p.max_courant {
            return Some(format!(
                "acoustic CFL violated: (c0 + |v|) Δt/h = {courant:.3} > {} (|v| = {speed:.4} m/s, Δt = {dt:.3e} s)",
                p.max_courant
            ));
        }
        if !fluid {
            return None;
        }
        let dev = rho / p.rho0 - 1.0;
        if dev.abs() > p.max_density_deviation {
            return Some(format!(
                "density ρ = {rho:.3} kg/m³ (p = {:.1} Pa), |ρ/ρ0 − 1| = {:.3} > {}",
                c0 * c0 * (rho - p.rho0),
                dev.abs(),
                p.max_density_deviation
            ));
        }
        None
    }
}

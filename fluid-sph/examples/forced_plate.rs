//! `cargo run --release -p fluid-sph --example forced_plate -- CASE.toml OUT_PREFIX SETTLE_S MOTION HOLD_CYCLES AMPLITUDES [KEY=VALUE]... [FIELD:=JSON]...`
//!
//! The fluid of a coupled case alone, with the elastic plate moved along a prescribed periodic
//! motion instead of by the structural solver: a diagnostic that separates the fluid's response
//! to a given plate motion from the coupled dynamics. In a periodic state of the undamped
//! coupled system the fluid does no net work on the plate over a cycle, so the net work per
//! cycle W of a motion says which way the free plate would go from it (W > 0: the fluid feeds
//! the motion, the free plate would swing further). Comparing W of one motion across
//! resolutions asks whether a resolution's larger free amplitude comes from the fluid's
//! forcing alone (docs/fsi.md, "FSI2: the fluid's work on a prescribed plate motion").
//!
//! `MOTION` is one of ([`PlateMotion`]):
//! - `replay:SHAPE.csv`: a coupled run's plate motion, fitted per FEM node as a Fourier series
//!   by `docs/scripts/plate_shape_fit.py` ([`Replayed`]); the amplitudes are scale factors
//!   (1 = the fitted motion);
//! - `mode1:FREQ_HZ`: the first cantilever mode of an Euler–Bernoulli beam, a standing wave
//!   ([`FirstMode`]); the amplitudes are tip amplitudes [m].
//!
//! First mode, clamped where the plate leaves the cylinder (x₀ = c_x + √(r² − (t/2)²)) and free
//! at the tip (length L):
//!   w(x, t) = A(t) φ(ξ)/φ(1) sin(2π f τ),  ξ = (x − x₀)/L,  τ = t − t_settle,
//!   φ(ξ) = cosh βξ − cos βξ − σ (sinh βξ − sin βξ),  β = 1.875104,
//!   σ = (cosh β + cos β)/(sinh β + sin β)
//! (e.g. Meirovitch, "Fundamentals of Vibrations", 2001, §8.6). A material point (X, Y) of the
//! plate moves by
//!   u_x = −(Y − y_c) ∂w/∂x − ½ ∫_{x₀}^{X} (∂w/∂x)² dx,   u_y = w(X, t)
//! (plane sections stay plane and normal to the mid-line; the second term keeps the mid-line
//! inextensible to second order, which gives the tip its u_x(A) ≈ −0.58 A²/L). Points with
//! X ≤ x₀ (inside the cylinder) stay fixed.
//!
//! Schedule ([`Schedule`]): the plate is held still until `SETTLE_S` (the inflow's ramp and the
//! wake's start), then for each amplitude of `AMPLITUDES` (comma-separated) one cycle blends
//! the amplitude from the previous one (0 for the first) with a cosine, and `HOLD_CYCLES`
//! cycles hold it. Windows are the case's `coupling.window`; the kinematics are set at every
//! window end, linear in time inside the window as in a coupled run.
//!
//! Writes `OUT_PREFIX.windows.csv` (per window: t, tip u_x, u_y, plate force, obstacle force,
//! fluid power on the plate) and `OUT_PREFIX.cycles.csv` (per cycle: amplitude, net fluid work
//! on the plate W = Σ_windows Σ_p F̄_p·Δx_p [J/m], split into the particles above and below the
//! mid-line and the last tenth of the length, mean and half-range of the plate's lift and drag
//! and of the whole obstacle's, the tip's mean u_x and half-range of u_y [mm], and last the
//! viscous part of W, from the viscous pair forces of the fluid–wall pairs, and the work per
//! pascal of gauge, Σ Σ_p q̄_p·Δx_p with q_p the force a uniform unit pressure would add to
//! particle p (`FluidSolver::gauge_weights`; zero in the continuum), so that a background
//! pressure's share of W is p_b times it), and prints the cycle rows. `KEY=VALUE` overrides a case key as `--set` does (`fluid.dx=0.005`),
//! `FIELD:=JSON` a fluid knob that the case schema does not expose, by its serde name in
//! [`FluidParams`] (`shifting:=null`, `shifting.r:=0`; `FluidParams::with_overrides`); the
//! fluid's thread count is the environment variable `FORCED_PLATE_THREADS` (default 1).

use fluid_sph::coupling::BodyKinematics;
use fluid_sph::params::FluidParams;
use fluid_sph::{FluidSolver, Scene, from_case};
use std::f64::consts::PI;
use std::io::Write;

/// β L of the first cantilever mode (cos β cosh β = −1).
const BETA: f64 = 1.875_104_068_711_961;

/// φ(ξ) of the first cantilever mode and its derivative dφ/dξ.
fn mode(xi: f64) -> (f64, f64) {
    let s = (BETA.cosh() + BETA.cos()) / (BETA.sinh() + BETA.sin());
    let b = BETA;
    let phi = (b * xi).cosh() - (b * xi).cos() - s * ((b * xi).sinh() - (b * xi).sin());
    let dphi = b * ((b * xi).sinh() + (b * xi).sin() - s * ((b * xi).cosh() - (b * xi).cos()));
    (phi, dphi)
}

/// A prescribed periodic plate motion: the displacement of given material points at a phase
/// time τ, for an amplitude `scale` (what the schedule ramps and holds).
trait PlateMotion {
    /// Displacements u [m] of the points at phase time τ [s].
    fn displacement(&self, scale: f64, tau: f64) -> Vec<[f64; 2]>;
    /// Flapping frequency f [Hz].
    fn frequency(&self) -> f64;
}

/// The first cantilever mode: `scale` is the tip amplitude A [m]. Per point: (Y, w/A,
/// (∂w/∂x)/A, ∫(∂w/∂x)² dx / A²) at unit tip amplitude.
struct FirstMode {
    /// Mid-line height y_c [m].
    yc: f64,
    /// Flapping frequency f [Hz].
    freq: f64,
    points: Vec<[f64; 4]>,
}

impl FirstMode {
    fn new(material: &[[f64; 2]], x0: f64, length: f64, yc: f64, freq: f64) -> Self {
        let (phi1, _) = mode(1.0);
        let points = material
            .iter()
            .map(|&[x, y]| {
                if x <= x0 {
                    return [y, 0.0, 0.0, 0.0];
                }
                let xi = ((x - x0) / length).min(1.0);
                let (phi, dphi) = mode(xi);
                // ∫_0^ξ φ'(s)² ds / L by the midpoint rule on 400 intervals
                let n = 400;
                let h = xi / n as f64;
                let integral: f64 = (0..n)
                    .map(|k| mode((k as f64 + 0.5) * h).1.powi(2) * h)
                    .sum::<f64>()
                    / length;
                [
                    y,
                    phi / phi1,
                    dphi / (phi1 * length),
                    integral / (phi1 * phi1),
                ]
            })
            .collect();
        Self { yc, freq, points }
    }
}

impl PlateMotion for FirstMode {
    fn displacement(&self, scale: f64, tau: f64) -> Vec<[f64; 2]> {
        let q = scale * (2.0 * PI * self.freq * tau).sin(); // tip deflection
        self.points
            .iter()
            .map(|&[y, w, slope, integral]| {
                [-(y - self.yc) * q * slope - 0.5 * q * q * integral, q * w]
            })
            .collect()
    }

    fn frequency(&self) -> f64 {
        self.freq
    }
}

/// A coupled run's plate motion, fitted as a Fourier series per FEM node by
/// `docs/scripts/plate_shape_fit.py`, interpolated bilinearly to the points in the mesh's
/// parametric coordinates (ξ along the plate from the clamp arc x_root(Y) = c_x + √(r² −
/// (Y − c_y)²) to the tip, η across). `scale` s multiplies the odd harmonics by s and the
/// mean and even harmonics by s² (the deflection and the section rotation are odd in the
/// flapping, the inextensible mid-line's shortening even), so s = 1 is the fitted motion.
/// Per point: the interpolated coefficients [a0, c1, s1, …] of u_x and of u_y.
struct Replayed {
    freq: f64,
    harmonics: usize,
    points: Vec<[Vec<f64>; 2]>,
}

impl Replayed {
    /// Reads the fit and interpolates it to `material`. `clamp` gives x_root(Y), `tip` the
    /// tip's x, `bottom`/`thickness` the plate's lower face and thickness [m].
    fn load(
        path: &str,
        material: &[[f64; 2]],
        clamp: impl Fn(f64) -> f64,
        tip: f64,
        bottom: f64,
        thickness: f64,
    ) -> Result<Self, Box<dyn std::error::Error>> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("shape file {path}: {e}"))?;
        let mut lines = text.lines();
        let meta = lines.next().ok_or_else(|| format!("{path}: empty"))?;
        let field = |key: &str| -> Result<f64, Box<dyn std::error::Error>> {
            let v = meta
                .split_whitespace()
                .find_map(|kv| kv.strip_prefix(&format!("{key}=")))
                .ok_or_else(|| format!("{path}: first line has no `{key}=`"))?;
            Ok(v.parse::<f64>()
                .map_err(|e| format!("{path}: `{key}={v}`: {e}"))?)
        };
        let freq = field("frequency_hz")?;
        let harmonics = field("harmonics")? as usize;
        let nx = field("nx")? as usize;
        let ny = field("ny")? as usize;
        lines.next(); // column names
        let per = 2 * harmonics + 1;
        let mut nodes: Vec<(f64, f64, Vec<f64>)> = vec![];
        for (k, line) in lines.enumerate() {
            let v: Vec<f64> = line
                .split(',')
                .map(|s| s.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|e| format!("{path}: row {}: {e}", k + 3))?;
            if v.len() != 2 + 2 * per {
                return Err(format!(
                    "{path}: row {} has {} values, expected {}",
                    k + 3,
                    v.len(),
                    2 + 2 * per
                )
                .into());
            }
            nodes.push((v[0], v[1], v[2..].to_vec()));
        }
        if nodes.len() != (nx + 1) * (ny + 1) {
            return Err(format!(
                "{path}: {} nodes, expected (nx + 1)(ny + 1) = {}",
                nodes.len(),
                (nx + 1) * (ny + 1)
            )
            .into());
        }
        // the mesh must be the structured one the parametric map assumes
        for (n, (x, y, _)) in nodes.iter().enumerate() {
            let (i, j) = (n / (ny + 1), n % (ny + 1));
            let ye = bottom + thickness * j as f64 / ny as f64;
            let xe = clamp(ye) + (tip - clamp(ye)) * i as f64 / nx as f64;
            if (x - xe).abs() > 1e-6 || (y - ye).abs() > 1e-6 {
                return Err(format!(
                    "{path}: node {n} at ({x}, {y}) is not the structured mesh's ({xe}, {ye})"
                )
                .into());
            }
        }
        let coeff = |i: usize, j: usize| &nodes[i * (ny + 1) + j].2;
        let points = material
            .iter()
            .map(|&[x, y]| {
                let eta = ((y - bottom) / thickness).clamp(0.0, 1.0);
                let root = clamp(bottom + thickness * eta);
                if x <= root {
                    return [vec![0.0; per], vec![0.0; per]];
                }
                let xi = ((x - root) / (tip - root)).clamp(0.0, 1.0);
                let (fi, fj) = (xi * nx as f64, eta * ny as f64);
                let (i, j) = ((fi as usize).min(nx - 1), (fj as usize).min(ny - 1));
                let (a, b) = (fi - i as f64, fj - j as f64);
                let mut c = [vec![0.0; per], vec![0.0; per]];
                for (w, ii, jj) in [
                    ((1.0 - a) * (1.0 - b), i, j),
                    (a * (1.0 - b), i + 1, j),
                    ((1.0 - a) * b, i, j + 1),
                    (a * b, i + 1, j + 1),
                ] {
                    let node = coeff(ii, jj);
                    for (comp, cc) in c.iter_mut().enumerate() {
                        for (ck, nk) in cc.iter_mut().zip(&node[comp * per..(comp + 1) * per]) {
                            *ck += w * nk;
                        }
                    }
                }
                c
            })
            .collect();
        Ok(Self {
            freq,
            harmonics,
            points,
        })
    }
}

impl PlateMotion for Replayed {
    fn displacement(&self, scale: f64, tau: f64) -> Vec<[f64; 2]> {
        let w = 2.0 * PI * self.freq;
        let factor = |k: usize| if k % 2 == 1 { scale } else { scale * scale };
        self.points
            .iter()
            .map(|c| {
                let mut u = [0.0; 2];
                for comp in 0..2 {
                    let mut v = factor(0) * c[comp][0];
                    for k in 1..=self.harmonics {
                        let (sin, cos) = (k as f64 * w * tau).sin_cos();
                        v += factor(k) * (c[comp][2 * k - 1] * cos + c[comp][2 * k] * sin);
                    }
                    u[comp] = v;
                }
                u
            })
            .collect()
    }

    fn frequency(&self) -> f64 {
        self.freq
    }
}

/// The schedule: still until `settle`, then per amplitude one cosine blend cycle from the
/// previous amplitude and `hold` cycles at it.
struct Schedule {
    /// Plate held still until this time [s].
    settle: f64,
    /// Hold cycles per amplitude.
    hold: usize,
    /// The amplitudes (the motion's `scale`).
    amps: Vec<f64>,
    /// Flapping frequency f [Hz].
    freq: f64,
}

impl Schedule {
    /// Cycles per amplitude step (one blend cycle and the hold).
    fn step_cycles(&self) -> usize {
        1 + self.hold
    }

    /// Time at which the schedule ends [s].
    fn end(&self) -> f64 {
        self.settle + (self.amps.len() * self.step_cycles()) as f64 / self.freq
    }

    /// The amplitude at time t.
    fn amplitude(&self, t: f64) -> f64 {
        if t <= self.settle {
            return 0.0;
        }
        let cycles = (t - self.settle) * self.freq;
        let k = ((cycles / self.step_cycles() as f64) as usize).min(self.amps.len() - 1);
        let within = cycles - (k * self.step_cycles()) as f64;
        let from = if k == 0 { 0.0 } else { self.amps[k - 1] };
        let to = self.amps[k];
        if within < 1.0 {
            from + (to - from) * 0.5 * (1.0 - (PI * within).cos())
        } else {
            to
        }
    }
}

/// Positions, velocities and accelerations of the points at time t (central differences in
/// time of the displacement, step 1e-5 s: the motion is smooth on its 0.5 s period).
fn kinematics(
    motion: &dyn PlateMotion,
    schedule: &Schedule,
    material: &[[f64; 2]],
    t: f64,
) -> BodyKinematics {
    let h = 1e-5;
    let u = |t: f64| motion.displacement(schedule.amplitude(t), t - schedule.settle);
    let (um, u0, up) = (u(t - h), u(t), u(t + h));
    let n = material.len();
    let mut k = BodyKinematics {
        pos: Vec::with_capacity(n),
        vel: Vec::with_capacity(n),
        acc: Vec::with_capacity(n),
    };
    for p in 0..n {
        let [x, y] = material[p];
        k.pos.push([x + u0[p][0], y + u0[p][1]]);
        k.vel.push([
            (up[p][0] - um[p][0]) / (2.0 * h),
            (up[p][1] - um[p][1]) / (2.0 * h),
        ]);
        k.acc.push([
            (up[p][0] - 2.0 * u0[p][0] + um[p][0]) / (h * h),
            (up[p][1] - 2.0 * u0[p][1] + um[p][1]) / (h * h),
        ]);
    }
    k
}

/// Accumulates one cycle's work and force statistics.
#[derive(Default)]
struct Cycle {
    work: f64,
    work_top: f64,
    work_bottom: f64,
    work_tip: f64,
    /// The viscous part of `work` (the pressure part is the rest).
    work_viscous: f64,
    /// Σ_windows Σ_p q̄_p · Δx_p: the work that a uniform unit pressure would do through the
    /// discrete wall force (gauge weights q_p, trapezoidal over the window) [J/m per Pa].
    work_per_pascal: f64,
    time: f64,
    plate: Vec<[f64; 2]>,
    obstacle: Vec<[f64; 2]>,
    tip: Vec<[f64; 2]>,
}

fn mean_half_range(v: &[f64]) -> (f64, f64) {
    let max = v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let min = v.iter().cloned().fold(f64::INFINITY, f64::min);
    (v.iter().sum::<f64>() / v.len() as f64, 0.5 * (max - min))
}

/// Prints the error with its message (`Display`), not its `Debug` form, and exits with 1.
fn main() -> std::process::ExitCode {
    match run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("forced_plate: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let a: Vec<String> = std::env::args().skip(1).collect();
    if a.len() < 6 {
        return Err(
            "usage: CASE OUT_PREFIX SETTLE_S MOTION HOLD_CYCLES AMPLITUDES [KEY=VALUE]... [FIELD:=JSON]... \
             (MOTION: mode1:FREQ_HZ or replay:SHAPE.csv)"
                .into(),
        );
    }
    let (case_sets, field_sets) = FluidParams::split_overrides(&a[6..]);
    let case = fsi_cases::Case::load(std::path::Path::new(&a[0]), &case_sets)?;
    let settle: f64 = a[2].parse()?;
    let hold: usize = a[4].parse()?;
    let amps: Vec<f64> = a[5]
        .split(',')
        .map(|s| s.parse::<f64>())
        .collect::<Result<_, _>>()?;
    if amps.is_empty() || settle.is_nan() || settle < 0.0 {
        return Err("need settle ≥ 0 and at least one amplitude".into());
    }
    let threads = std::env::var("FORCED_PLATE_THREADS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1);
    let geom = from_case::geometry_from_case(&case)?;
    let params = FluidParams {
        threads,
        ..from_case::params_from_case(&case)?
    }
    .with_overrides(&field_sets)?;
    if !field_sets.is_empty() {
        eprintln!(
            "forced plate: fluid parameters {}",
            serde_json::to_string(&params)?
        );
    }
    let plate = geom.plate.ok_or("the case has no plate")?;
    let cyl = geom.cylinder.ok_or("the case has no cylinder")?;
    let window = case
        .coupling
        .as_ref()
        .ok_or("the case has no [coupling]")?
        .window;
    let mut fluid = FluidSolver::new(Scene::channel(&geom, &params)?, params)?;
    let body = (0..fluid.bodies().len())
        .find(|&b| fluid.is_driven(b))
        .ok_or("the case's plate is not elastic (driven)")?;
    let reference: Vec<[f64; 2]> = fluid.interface_points(body)?.iter().map(|p| p.x).collect();
    let yc = cyl.centre[1] + plate.y_offset;
    let clamp = |y: f64| cyl.centre[0] + (cyl.radius.powi(2) - (y - cyl.centre[1]).powi(2)).sqrt();
    let x0 = clamp(yc + 0.5 * plate.thickness);
    let x_tip = cyl.centre[0] + cyl.radius + plate.length;
    // the motion is evaluated at the fluid's plate particles and, last, at the tip point A
    let mut material = reference.clone();
    material.push([x_tip, yc]);
    let tip = material.len() - 1;
    let motion: Box<dyn PlateMotion> = match a[3].split_once(':') {
        Some(("mode1", f)) => {
            let freq: f64 = f.parse()?;
            if freq.is_nan() || freq <= 0.0 {
                return Err(format!("mode1 frequency {f} must be positive").into());
            }
            Box::new(FirstMode::new(&material, x0, x_tip - x0, yc, freq))
        }
        Some(("replay", path)) => Box::new(Replayed::load(
            path,
            &material,
            clamp,
            x_tip,
            yc - 0.5 * plate.thickness,
            plate.thickness,
        )?),
        _ => {
            return Err(format!(
                "MOTION `{}`: expected mode1:FREQ_HZ or replay:SHAPE.csv",
                a[3]
            )
            .into());
        }
    };
    let freq = motion.frequency();
    let schedule = Schedule {
        settle,
        hold,
        amps,
        freq,
    };
    let tracked: Vec<usize> = (0..fluid.bodies().len())
        .filter(|&b| fluid.bodies()[b].track_force)
        .collect();
    eprintln!(
        "forced plate: {} fluid particles, {} plate points, x0 = {x0:.5} m, L = {:.5} m, f = {freq} Hz, window {window} s, end {:.4} s, {threads} thread(s)",
        fluid.fluid_count(),
        reference.len(),
        x_tip - x0,
        schedule.end()
    );
    let mut windows_csv =
        std::io::BufWriter::new(std::fs::File::create(format!("{}.windows.csv", a[1]))?);
    writeln!(
        windows_csv,
        "t,amplitude,tip_ux,tip_uy,plate_fx,plate_fy,obstacle_fx,obstacle_fy,power"
    )?;
    let mut cycles_csv =
        std::io::BufWriter::new(std::fs::File::create(format!("{}.cycles.csv", a[1]))?);
    let header = "cycle,t_start,amplitude,work,work_top,work_bottom,work_tip_tenth,plate_lift_mean,plate_lift_half_range,plate_drag_mean,plate_drag_half_range,lift_mean,lift_half_range,drag_mean,drag_half_range,tip_ux_mean_mm,tip_uy_half_range_mm,work_viscous,work_per_pascal";
    writeln!(cycles_csv, "{header}")?;
    println!("{header}");

    let n = reference.len();
    let at = |t: f64| {
        let mut k = kinematics(motion.as_ref(), &schedule, &material, t);
        let tip_u = [
            k.pos[tip][0] - material[tip][0],
            k.pos[tip][1] - material[tip][1],
        ];
        k.pos.truncate(n);
        k.vel.truncate(n);
        k.acc.truncate(n);
        (k, tip_u)
    };
    let (mut start, _) = at(fluid.time());
    fluid.set_body_kinematics(
        body,
        fluid.time(),
        start.clone(),
        fluid.time(),
        start.clone(),
    )?;
    let mut q_start = fluid.gauge_weights(body)?;
    let mut cycle = Cycle::default();
    let mut cycle_index: Option<usize> = None;
    let wall = std::time::Instant::now();
    let n_windows = (schedule.end() / window).round() as usize;
    for w in 0..n_windows {
        let t0 = fluid.time();
        let t1 = (w + 1) as f64 * window;
        let (end, tip_u) = at(t1);
        fluid.set_body_kinematics(body, t0, start.clone(), t1, end.clone())?;
        let f = fluid.advance_window(body, t1 - t0)?;
        let q_end = fluid.gauge_weights(body)?;
        // work of the window-averaged forces along the window's displacement
        let (mut work, mut top, mut bottom, mut tipw, mut visc) = (0.0, 0.0, 0.0, 0.0, 0.0);
        let mut per_pascal = 0.0;
        for (p, (fp, fv)) in f
            .per_particle
            .iter()
            .zip(&f.per_particle_viscous)
            .enumerate()
        {
            let dx = [
                end.pos[p][0] - start.pos[p][0],
                end.pos[p][1] - start.pos[p][1],
            ];
            let dw = fp[0] * dx[0] + fp[1] * dx[1];
            work += dw;
            visc += fv[0] * dx[0] + fv[1] * dx[1];
            per_pascal += 0.5
                * ((q_start[p][0] + q_end[p][0]) * dx[0] + (q_start[p][1] + q_end[p][1]) * dx[1]);
            if reference[p][1] > yc {
                top += dw;
            } else {
                bottom += dw;
            }
            if reference[p][0] > x_tip - 0.1 * (x_tip - x0) {
                tipw += dw;
            }
        }
        let obstacle = tracked.iter().fold([0.0; 2], |s, &b| {
            [s[0] + f.bodies[b][0], s[1] + f.bodies[b][1]]
        });
        let amp = schedule.amplitude(t1);
        writeln!(
            windows_csv,
            "{t1:.6},{amp:.6},{:.6e},{:.6e},{},{},{},{},{}",
            tip_u[0],
            tip_u[1],
            f.total[0],
            f.total[1],
            obstacle[0],
            obstacle[1],
            work / (t1 - t0)
        )?;
        // cycles count from the settle time; windows before it belong to none
        let tm = 0.5 * (t0 + t1);
        let index = (tm > settle).then_some(((tm - settle) * freq) as usize);
        if index != cycle_index {
            if let Some(c) = cycle_index {
                emit(c, &cycle, &schedule, &mut cycles_csv)?;
            }
            cycle = Cycle::default();
            cycle_index = index;
        }
        cycle.work += work;
        cycle.work_top += top;
        cycle.work_bottom += bottom;
        cycle.work_tip += tipw;
        cycle.work_viscous += visc;
        cycle.work_per_pascal += per_pascal;
        cycle.time += t1 - t0;
        cycle.plate.push(f.total);
        cycle.obstacle.push(obstacle);
        cycle.tip.push(tip_u);
        start = end;
        q_start = q_end;
        if w % 500 == 0 {
            windows_csv.flush()?;
            eprintln!(
                "t = {t1:.3} s, amplitude {amp:.4}, {:.0} s elapsed",
                wall.elapsed().as_secs_f64()
            );
        }
    }
    // the last cycle ends with the schedule
    if let Some(c) = cycle_index
        && cycle.time * freq > 0.999
    {
        emit(c, &cycle, &schedule, &mut cycles_csv)?;
    }
    windows_csv.flush()?;
    Ok(())
}

/// Writes and prints the row of cycle `c`.
fn emit(
    c: usize,
    cycle: &Cycle,
    schedule: &Schedule,
    out: &mut impl Write,
) -> Result<(), Box<dyn std::error::Error>> {
    let t_start = schedule.settle + c as f64 / schedule.freq;
    let column = |v: &[[f64; 2]], k: usize| v.iter().map(|f| f[k]).collect::<Vec<f64>>();
    let (lm, lr) = mean_half_range(&column(&cycle.plate, 1));
    let (dm, dr) = mean_half_range(&column(&cycle.plate, 0));
    let (olm, olr) = mean_half_range(&column(&cycle.obstacle, 1));
    let (odm, odr) = mean_half_range(&column(&cycle.obstacle, 0));
    let (uxm, _) = mean_half_range(&column(&cycle.tip, 0));
    let (_, uyr) = mean_half_range(&column(&cycle.tip, 1));
    let row = format!(
        "{c},{t_start:.4},{:.5},{:.6e},{:.6e},{:.6e},{:.6e},{lm:.4},{lr:.4},{dm:.4},{dr:.4},{olm:.4},{olr:.4},{odm:.4},{odr:.4},{:.3},{:.3},{:.6e},{:.6e}",
        schedule.amplitude(t_start + 0.5 / schedule.freq),
        cycle.work,
        cycle.work_top,
        cycle.work_bottom,
        cycle.work_tip,
        uxm * 1e3,
        uyr * 1e3,
        cycle.work_viscous,
        cycle.work_per_pascal
    );
    writeln!(out, "{row}")?;
    out.flush()?;
    println!("{row}");
    Ok(())
}

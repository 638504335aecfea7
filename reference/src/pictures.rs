//! Pictures of a coupled run in the manner of the Turek–Hron benchmark figures (S. Turek,
//! J. Hron, "Proposal for numerical benchmarking of fluid–structure interaction between an
//! elastic object and laminar incompressible flow", LNCSE 53, Springer 2006, 371–385): the flow
//! around the cylinder and the deformed plate, here the fluid's vorticity and the plate's
//! Cauchy stress σ11, at the phases 0, 1/4, 1/2 and 3/4 of the last full period of u_y(A).
//!
//! * Snapshots: `vtk/fluid.pvd` (particles: `vorticity`) and `vtk/plate.pvd` (Q2 plate, or the
//!   SPH plate's particles as vertex cells with `volume`, in the current configuration:
//!   `sigma_xx`), paired by time ([`list_snapshots`]).
//! * Phases ([`pick_phases`]): the targets t = t₀ + φT of the last full u_y(A) cycle whose four
//!   targets lie within the snapshots' time range (so a run whose last snapshots stop before
//!   the probes' last cycle falls back to an earlier cycle); each target takes the nearest
//!   snapshot, whose time is reported next to the target.
//! * Fluid ([`render_frame`]): the particle vorticity is interpolated at every pixel centre with
//!   the Wendland C2 kernel (H. Wendland, Adv. Comput. Math. 4, 1995, 389–396),
//!   W(q) = 7/(4πh²) (1 − q/2)⁴ (2q + 1), q = r/h ≤ 2, Shepard-normalised:
//!   ω(x) = Σⱼ ωⱼ W(x − xⱼ) Vⱼ / Σⱼ W(x − xⱼ) Vⱼ with Vⱼ = Δx²; pixels where the kernel sum
//!   Σⱼ W Vⱼ (1 inside the fluid, ½ on its edge) is below [`PictureParams::fluid_threshold`]
//!   are outside the fluid and stay white. Colours: diverging blue–white–red
//!   ([`Colormap::CoolWarm`]) with symmetric limits ±L_ω, L_ω the
//!   [`PictureParams::vorticity_quantile`] of |ω| over the particles in view in the four
//!   snapshots, rounded up to 1, 2, 2.5 or 5 × 10ᵏ, the same for the four pictures.
//! * Plate: each biquadratic element (VTK cell 28) is drawn as
//!   [`PictureParams::plate_subdivisions`]² small quadrilaterals mapped with the element's
//!   shape functions, coloured by σ11 interpolated the same way (purple–white–orange,
//!   [`Colormap::PurpleOrange`], symmetric limits ±L_σ, L_σ the
//!   [`PictureParams::sigma_quantile`] of the nodal |σ11| over the four snapshots, rounded up),
//!   and outlined along the mesh boundary. An SPH plate is drawn as one disc per particle,
//!   radius 0.8 × the median √V, in the same colours.
//! * Geometry from the run's case.toml: the channel walls, the cylinder (grey), the view
//!   [`PictureParams::view`]; colour bars with labelled values; a title with the time and
//!   phase. Drawn with tiny-skia and the built-in bitmap font ([`crate::plot::font`]).

use crate::analysis::Cycle;
use crate::plot::png::draw_text;
use crate::plot::{Anchor, Color, Colormap, tick_labels, ticks};
use crate::vtk_read::{VtkData, VtkReadError, read_pvd, read_vtk};
use std::path::{Path, PathBuf};
use tiny_skia::{FillRule, Paint, PathBuilder, Pixmap, Rect, Stroke, Transform};

/// The four phases of one period that are pictured.
pub const PHASES: [f64; 4] = [0.0, 0.25, 0.5, 0.75];
/// Names of the phases in titles and reports.
pub const PHASE_NAMES: [&str; 4] = ["0", "1/4", "1/2", "3/4"];

/// Knobs of the pictures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PictureParams {
    /// Picture width [px] (the height follows from the view's aspect ratio). Default 1400.
    pub width: u32,
    /// Shown region [x₀, x₁, y₀, y₁] in m; default (`None`): x from 0 to min(1 m, channel
    /// length), the full channel height — the cylinder, the plate and the near wake.
    pub view: Option<[f64; 4]>,
    /// Quantile of |ω| that sets the vorticity colour limit, in (0, 1]. Default 0.99 (the
    /// strongest 1 % of particles, at the cylinder's surface, saturate).
    pub vorticity_quantile: f64,
    /// Quantile of the nodal |σ11| that sets the stress colour limit, in (0, 1]. Default 0.95
    /// (the clamped root's stress concentration, a few nodes, saturates).
    pub sigma_quantile: f64,
    /// Kernel sum Σ W V below which a pixel is outside the fluid, in (0, 1). Default 0.3.
    pub fluid_threshold: f64,
    /// Sub-quadrilaterals per element edge for the plate. Default 6.
    pub plate_subdivisions: usize,
    /// Bitmap font scale (2: 10 × 14 px glyphs). Default 2.
    pub text_scale: u32,
}

impl Default for PictureParams {
    fn default() -> Self {
        Self {
            width: 1400,
            view: None,
            vorticity_quantile: 0.99,
            sigma_quantile: 0.95,
            fluid_threshold: 0.3,
            plate_subdivisions: 6,
            text_scale: 2,
        }
    }
}

/// Why pictures could not be made; names the file concerned.
#[derive(Debug, thiserror::Error)]
pub enum PictureError {
    /// A VTK file is missing, unreadable or corrupt.
    #[error(transparent)]
    Vtk(#[from] VtkReadError),
    /// case.toml lacks or has a bad geometry value.
    #[error("{path}: {message}")]
    Case {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// No snapshot covers a full period.
    #[error(
        "{pvd}: the snapshots ({first:.4}–{last:.4} s) cover none of the {cycles} full u_y(A) periods (the last is {t0:.4}–{t1:.4} s)"
    )]
    NoCoveredPeriod {
        /// The fluid collection.
        pvd: PathBuf,
        /// First snapshot time [s].
        first: f64,
        /// Last snapshot time [s].
        last: f64,
        /// Cycles available.
        cycles: usize,
        /// Last cycle start [s].
        t0: f64,
        /// Last cycle end [s].
        t1: f64,
    },
    /// A parameter is out of range.
    #[error("picture parameter {name} = {value} is out of range: {allowed}")]
    Param {
        /// Name.
        name: &'static str,
        /// Value.
        value: f64,
        /// Allowed range.
        allowed: &'static str,
    },
    /// The picture cannot be encoded or written.
    #[error("writing {path}: {message}")]
    Write {
        /// The file.
        path: PathBuf,
        /// What failed.
        message: String,
    },
}

/// The geometry needed for a picture, from the run's case.toml.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Geometry {
    /// Channel length [m].
    pub length: f64,
    /// Channel height [m].
    pub height: f64,
    /// Cylinder centre [m].
    pub cylinder_centre: [f64; 2],
    /// Cylinder radius [m].
    pub cylinder_radius: f64,
    /// Particle spacing Δx [m].
    pub dx: f64,
    /// Kernel smoothing length h [m].
    pub h: f64,
}

impl Geometry {
    /// Reads `[channel] length, height`, `[cylinder] centre, radius`, `[fluid] dx,
    /// h_over_dx` (default 1.3) from a case.toml.
    pub fn from_case_toml(path: &Path) -> Result<Geometry, PictureError> {
        let bad = |message: String| PictureError::Case {
            path: path.to_path_buf(),
            message,
        };
        let text = std::fs::read_to_string(path).map_err(|e| bad(format!("cannot read: {e}")))?;
        let table: toml::Table = toml::from_str(&text).map_err(|e| bad(e.to_string()))?;
        let num = |section: &str, key: &str| -> Result<f64, PictureError> {
            table
                .get(section)
                .and_then(|s| s.get(key))
                .and_then(|v| v.as_float().or_else(|| v.as_integer().map(|i| i as f64)))
                .filter(|v| v.is_finite() && *v > 0.0)
                .ok_or_else(|| bad(format!("{section}.{key} missing or not a positive number")))
        };
        let centre = table
            .get("cylinder")
            .and_then(|s| s.get("centre"))
            .and_then(|v| v.as_array())
            .and_then(|a| {
                let c: Vec<f64> = a
                    .iter()
                    .filter_map(|v| v.as_float().or_else(|| v.as_integer().map(|i| i as f64)))
                    .collect();
                (c.len() == 2).then(|| [c[0], c[1]])
            })
            .ok_or_else(|| bad("cylinder.centre missing or not [x, y]".into()))?;
        let dx = num("fluid", "dx")?;
        let h_over_dx = num("fluid", "h_over_dx").unwrap_or(1.3);
        Ok(Geometry {
            length: num("channel", "length")?,
            height: num("channel", "height")?,
            cylinder_centre: centre,
            cylinder_radius: num("cylinder", "radius")?,
            dx,
            h: h_over_dx * dx,
        })
    }
}

/// One written snapshot: the fluid file and the plate file of the same time.
#[derive(Debug, Clone, PartialEq)]
pub struct Snapshot {
    /// Time [s].
    pub t: f64,
    /// The fluid's `.vtp`.
    pub fluid: PathBuf,
    /// The plate's `.vtu` of the same time, if any.
    pub plate: Option<PathBuf>,
}

/// The snapshots of `vtk_dir`: `fluid.pvd` entries, each paired with the `plate.pvd` entry of
/// the same time (within 10⁻⁶ s), when that collection exists.
pub fn list_snapshots(vtk_dir: &Path) -> Result<Vec<Snapshot>, PictureError> {
    let fluid = read_pvd(&vtk_dir.join("fluid.pvd"))?;
    let plate_pvd = vtk_dir.join("plate.pvd");
    let plate = if plate_pvd.exists() {
        read_pvd(&plate_pvd)?
    } else {
        Vec::new()
    };
    Ok(fluid
        .into_iter()
        .map(|(t, f)| Snapshot {
            t,
            fluid: f,
            plate: plate
                .iter()
                .find(|(tp, _)| (tp - t).abs() <= 1e-6)
                .map(|(_, p)| p.clone()),
        })
        .collect())
}

/// A picked snapshot for one phase.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhasePick {
    /// Phase φ in [0, 1).
    pub phase: f64,
    /// Target time t₀ + φT [s].
    pub target_t: f64,
    /// Index of the nearest snapshot.
    pub snapshot: usize,
    /// Its time [s].
    pub t: f64,
}

/// The last cycle of `cycles` whose targets t₀ + φT (φ in `phases`) all lie within the
/// snapshot times `times` (sorted) extended by half their median interval, and the nearest
/// snapshot to each target. `None` when no cycle is covered.
pub fn pick_phases(
    times: &[f64],
    cycles: &[Cycle],
    phases: &[f64],
) -> Option<(Cycle, Vec<PhasePick>)> {
    let (first, last) = (*times.first()?, *times.last()?);
    let mut gaps: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
    gaps.sort_by(f64::total_cmp);
    let half = gaps.get(gaps.len() / 2).map_or(0.0, |g| 0.5 * g);
    cycles.iter().rev().find_map(|c| {
        let period = c.period();
        let picks: Vec<PhasePick> = phases
            .iter()
            .map(|&phase| {
                let target_t = c.t_start + phase * period;
                let (snapshot, t) = times
                    .iter()
                    .copied()
                    .enumerate()
                    .min_by(|a, b| (a.1 - target_t).abs().total_cmp(&(b.1 - target_t).abs()))
                    .unwrap_or((0, first));
                PhasePick {
                    phase,
                    target_t,
                    snapshot,
                    t,
                }
            })
            .collect();
        let covered = picks
            .iter()
            .all(|p| p.target_t >= first - half && p.target_t <= last + half);
        covered.then_some((*c, picks))
    })
}

/// The colour limits shared by the pictures of one run: ±`vorticity` [1/s], ±`sigma` [Pa].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Vorticity limit L_ω [1/s].
    pub vorticity: f64,
    /// σ11 limit [Pa].
    pub sigma: f64,
}

/// A loaded snapshot.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Particle positions [m].
    pub points: Vec<[f64; 2]>,
    /// Particle vorticity [1/s].
    pub vorticity: Vec<f64>,
    /// The plate, if any: 9-node elements (VTK order), node positions [m], nodal σ11 [Pa].
    pub plate: Option<Plate>,
}

/// The deformed plate of one snapshot.
#[derive(Debug, Clone, PartialEq)]
pub struct Plate {
    /// Node positions (current configuration) [m].
    pub nodes: Vec<[f64; 2]>,
    /// Nodal σ11 [Pa].
    pub sigma_xx: Vec<f64>,
    /// Elements: 9 node indices each, in VTK_BIQUADRATIC_QUAD order (FEM plate; empty for a
    /// particle plate).
    pub elements: Vec<[usize; 9]>,
    /// Particle plate (SPH solid, one vertex cell per particle): the radius of the disc drawn
    /// at each node, r = 0.8 × the median of √V over the particles' `volume` V [m], so that
    /// neighbouring discs overlap into a band. `None` for an element plate.
    pub particle_radius: Option<f64>,
}

impl Frame {
    /// Loads the fluid (`vorticity`) and plate ([`Plate::load`]) files of `s`.
    pub fn load(s: &Snapshot) -> Result<Frame, PictureError> {
        let fluid: VtkData = read_vtk(&s.fluid)?;
        let vorticity = fluid.scalar("vorticity", &s.fluid)?.to_vec();
        let plate = s.plate.as_deref().map(Plate::load).transpose()?;
        Ok(Frame {
            points: fluid.points,
            vorticity,
            plate,
        })
    }
}

impl Plate {
    /// Loads a plate snapshot (`sigma_xx`): biquadratic cells (VTK type 28) of the FEM plate,
    /// or vertex cells with `volume` of the SPH plate.
    pub fn load(p: &Path) -> Result<Plate, PictureError> {
        let d = read_vtk(p)?;
        let sigma_xx = d.scalar("sigma_xx", p)?.to_vec();
        let cells = d.cells(p)?;
        if !cells.is_empty() && cells.iter().all(|c| c.len() == 1) {
            // One radius for all: the surface rows carry smaller volumes (quadrature weights),
            // which would leave gaps along the edges.
            let mut spacing: Vec<f64> = d
                .scalar("volume", p)?
                .iter()
                .map(|v| v.max(0.0).sqrt())
                .collect();
            return Ok(Plate {
                particle_radius: Some(0.8 * quantile_of(&mut spacing, 0.5)),
                nodes: d.points,
                sigma_xx,
                elements: Vec::new(),
            });
        }
        let mut elements = Vec::with_capacity(cells.len());
        for (k, c) in cells.iter().enumerate() {
            let ty = d.types.get(k).copied().unwrap_or(0);
            let e: [usize; 9] = c.to_vec().try_into().map_err(|_| VtkReadError::Format {
                path: p.to_path_buf(),
                message: format!("cell {k} has {} nodes, expected 9 (VTK type 28)", c.len()),
            })?;
            if ty != 28 {
                return Err(VtkReadError::Format {
                    path: p.to_path_buf(),
                    message: format!("cell {k} has VTK type {ty}, expected 28 (biquadratic quad)"),
                }
                .into());
            }
            elements.push(e);
        }
        Ok(Plate {
            nodes: d.points,
            sigma_xx,
            elements,
            particle_radius: None,
        })
    }
}

/// 1, 2, 2.5, 5 × 10ᵏ: the smallest of these ≥ `v` (1 for v ≤ 0 or non-finite).
pub fn nice_ceil(v: f64) -> f64 {
    if !(v.is_finite() && v > 0.0) {
        return 1.0;
    }
    let mag = 10f64.powf(v.log10().floor());
    [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|c| *c >= v * (1.0 - 1e-12))
        .unwrap_or(10.0 * mag)
}

/// The `quantile` of `v` (sorted in place; 0 when empty).
fn quantile_of(v: &mut [f64], quantile: f64) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    v.sort_by(f64::total_cmp);
    let k = ((quantile * v.len() as f64).ceil() as usize).clamp(1, v.len()) - 1;
    v[k]
}

/// The shared limits of `frames` in `view` (module docs).
pub fn limits(frames: &[Frame], view: [f64; 4], params: &PictureParams) -> Limits {
    let mut w: Vec<f64> = frames
        .iter()
        .flat_map(|f| {
            f.points
                .iter()
                .zip(&f.vorticity)
                .filter(|(p, v)| {
                    v.is_finite()
                        && p[0] >= view[0]
                        && p[0] <= view[1]
                        && p[1] >= view[2]
                        && p[1] <= view[3]
                })
                .map(|(_, v)| v.abs())
        })
        .collect();
    let mut s: Vec<f64> = frames
        .iter()
        .filter_map(|f| f.plate.as_ref())
        .flat_map(|p| p.sigma_xx.iter().map(|v| v.abs()))
        .filter(|v| v.is_finite())
        .collect();
    Limits {
        vorticity: nice_ceil(quantile_of(&mut w, params.vorticity_quantile)),
        sigma: nice_ceil(quantile_of(&mut s, params.sigma_quantile)),
    }
}

/// The default view of `g` (module docs) unless `params.view` is set.
pub fn view_of(g: &Geometry, params: &PictureParams) -> [f64; 4] {
    params
        .view
        .unwrap_or([0.0, g.length.min(1.0), 0.0, g.height])
}

/// Wendland C2 kernel in 2D, W(q) = 7/(4πh²) (1 − q/2)⁴ (2q + 1) for q = r/h ≤ 2.
fn wendland_c2(r: f64, h: f64) -> f64 {
    let q = r / h;
    if q >= 2.0 {
        return 0.0;
    }
    let a = 1.0 - 0.5 * q;
    7.0 / (4.0 * std::f64::consts::PI * h * h) * a * a * a * a * (2.0 * q + 1.0)
}

/// Quadratic Lagrange polynomials at ξ for the nodes −1, 0, 1.
fn lagrange(x: f64) -> [f64; 3] {
    [0.5 * x * (x - 1.0), 1.0 - x * x, 0.5 * x * (x + 1.0)]
}

/// (ξ, η) node positions of VTK_BIQUADRATIC_QUAD, as indices into [−1, 0, 1].
const Q2_NODES: [(usize, usize); 9] = [
    (0, 0),
    (2, 0),
    (2, 2),
    (0, 2),
    (1, 0),
    (2, 1),
    (1, 2),
    (0, 1),
    (1, 1),
];

/// The nine shape functions at (ξ, η).
fn q2_shape(xi: f64, eta: f64) -> [f64; 9] {
    let (a, b) = (lagrange(xi), lagrange(eta));
    let mut n = [0.0; 9];
    for (k, &(i, j)) in Q2_NODES.iter().enumerate() {
        n[k] = a[i] * b[j];
    }
    n
}

fn interp(
    e: &[usize; 9],
    nodes: &[[f64; 2]],
    values: &[f64],
    xi: f64,
    eta: f64,
) -> ([f64; 2], f64) {
    let n = q2_shape(xi, eta);
    let mut p = [0.0; 2];
    let mut v = 0.0;
    for (k, &node) in e.iter().enumerate() {
        p[0] += n[k] * nodes[node][0];
        p[1] += n[k] * nodes[node][1];
        v += n[k] * values[node];
    }
    (p, v)
}

fn paint(c: Color, anti_alias: bool) -> Paint<'static> {
    let mut p = Paint::default();
    p.set_color_rgba8(c.r, c.g, c.b, c.a);
    p.anti_alias = anti_alias;
    p
}

/// σ11 display unit and factor for a limit [Pa].
fn stress_unit(limit: f64) -> (&'static str, f64) {
    if limit >= 1e6 {
        ("MPa", 1e-6)
    } else if limit >= 1e3 {
        ("kPa", 1e-3)
    } else {
        ("Pa", 1.0)
    }
}

/// Where the view lies in a rendered picture.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PixelMap {
    /// Left edge of the view [px].
    pub left: f32,
    /// Top edge of the view [px].
    pub top: f32,
    /// Pixel size [m].
    pub pixel_m: f64,
    /// The view [x₀, x₁, y₀, y₁] [m].
    pub view: [f64; 4],
}

impl PixelMap {
    /// The pixel (column, row) containing the point (x, y) [m].
    pub fn pixel(&self, x: f64, y: f64) -> (u32, u32) {
        let c = self.left as f64 + (x - self.view[0]) / self.pixel_m;
        let r = self.top as f64 + (self.view[3] - y) / self.pixel_m;
        (c.floor().max(0.0) as u32, r.floor().max(0.0) as u32)
    }
}

/// Renders one picture of `frame` (module docs) with the colour limits `lim` and `title`;
/// returns it with the placement of the view.
pub fn render_frame(
    frame: &Frame,
    g: &Geometry,
    lim: &Limits,
    title: &str,
    params: &PictureParams,
) -> Result<(Pixmap, PixelMap), PictureError> {
    let view = view_of(g, params);
    let [x0, x1, y0, y1] = view;
    if !(x1 > x0 && y1 > y0) {
        return Err(PictureError::Param {
            name: "view",
            value: x1 - x0,
            allowed: "x1 > x0 and y1 > y0",
        });
    }
    let s = params.text_scale.max(1);
    let ch = crate::plot::font::text_height(s) as f32;
    let tw = |t: &str| crate::plot::font::text_width(t, s) as f32;
    let (xt, xstep) = ticks(x0, x1, 8);
    let (yt, ystep) = ticks(y0, y1, 4);
    let (xl, yl) = (tick_labels(&xt, xstep), tick_labels(&yt, ystep));
    let (wt, wstep) = ticks(-lim.vorticity, lim.vorticity, 4);
    let wl = tick_labels(&wt, wstep);
    let (sunit, sf) = stress_unit(lim.sigma);
    let (st, sstep) = ticks(-lim.sigma * sf, lim.sigma * sf, 4);
    let sl = tick_labels(&st, sstep);
    let label_w = |l: &[String]| l.iter().map(|t| tw(t)).fold(0.0, f32::max);
    let bar_w = 18.0;
    let bar_block = |l: &[String]| 26.0 + bar_w + 5.0 + 4.0 + label_w(l) + 8.0 + ch + 6.0;
    let left = (10.0 + ch + 10.0 + label_w(&yl) + 9.0).round();
    let right = (bar_block(&wl) + bar_block(&sl) + 10.0).round();
    let top = (12.0 + ch + 14.0).round();
    let bottom = (5.0 + 5.0 + ch + 8.0 + ch + 12.0).round();
    let pw = (params.width as f32 - left - right).floor();
    if pw < 50.0 {
        return Err(PictureError::Param {
            name: "width",
            value: params.width as f64,
            allowed: "wide enough for the margins and colour bars (≥ 600 px)",
        });
    }
    let ph = (pw as f64 * (y1 - y0) / (x1 - x0)).round() as f32;
    let (wpx, hpx) = (pw as usize, ph as usize);
    let height = (top + ph + bottom) as u32;
    let mut pm = Pixmap::new(params.width, height).ok_or(PictureError::Param {
        name: "width",
        value: params.width as f64,
        allowed: "a picture size tiny-skia can allocate",
    })?;
    pm.fill(tiny_skia::Color::WHITE);
    let (px, py) = (left, top);
    let d = (x1 - x0) / wpx as f64; // pixel size [m]
    let sx = |x: f64| px + ((x - x0) / d) as f32;
    let sy = |y: f64| py + ((y1 - y) / d) as f32;

    // Fluid: Shepard-normalised kernel interpolation on the pixel centres.
    let (mut num, mut den) = (vec![0.0f64; wpx * hpx], vec![0.0f64; wpx * hpx]);
    let support = 2.0 * g.h;
    let vol = g.dx * g.dx;
    for (p, &w) in frame.points.iter().zip(&frame.vorticity) {
        if !w.is_finite()
            || p[0] < x0 - support
            || p[0] > x1 + support
            || p[1] < y0 - support
            || p[1] > y1 + support
        {
            continue;
        }
        let i0 = (((p[0] - support - x0) / d).floor().max(0.0)) as usize;
        let i1 = (((p[0] + support - x0) / d).ceil().max(0.0) as usize).min(wpx);
        let k0 = (((y1 - p[1] - support) / d).floor().max(0.0)) as usize;
        let k1 = (((y1 - p[1] + support) / d).ceil().max(0.0) as usize).min(hpx);
        let support2 = support * support;
        for k in k0..k1 {
            let dy = y1 - (k as f64 + 0.5) * d - p[1];
            for i in i0..i1 {
                let dx = x0 + (i as f64 + 0.5) * d - p[0];
                let r2 = dx * dx + dy * dy;
                if r2 < support2 {
                    let wv = wendland_c2(r2.sqrt(), g.h) * vol;
                    num[k * wpx + i] += wv * w;
                    den[k * wpx + i] += wv;
                }
            }
        }
    }
    let mut raster = Pixmap::new(wpx as u32, hpx as u32).ok_or(PictureError::Param {
        name: "width",
        value: params.width as f64,
        allowed: "a picture size tiny-skia can allocate",
    })?;
    {
        let data = raster.data_mut();
        for (k, (n, dd)) in num.iter().zip(&den).enumerate() {
            let c = if *dd >= params.fluid_threshold {
                Colormap::CoolWarm.color(0.5 + 0.5 * (n / dd) / lim.vorticity)
            } else {
                Color::WHITE
            };
            data[4 * k..4 * k + 4].copy_from_slice(&[c.r, c.g, c.b, 255]);
        }
    }
    pm.draw_pixmap(
        px as i32,
        py as i32,
        raster.as_ref(),
        &tiny_skia::PixmapPaint::default(),
        Transform::identity(),
        None,
    );
    let clip_rect = Rect::from_xywh(px, py, pw, ph);
    let mut clip = tiny_skia::Mask::new(params.width, height).ok_or(PictureError::Param {
        name: "width",
        value: params.width as f64,
        allowed: "a picture size tiny-skia can allocate",
    })?;
    if let Some(r) = clip_rect {
        clip.fill_path(
            &PathBuilder::from_rect(r),
            FillRule::Winding,
            false,
            Transform::identity(),
        );
    }

    // Cylinder.
    let [cx, cy] = g.cylinder_centre;
    if let Some(circle) = PathBuilder::from_circle(sx(cx), sy(cy), (g.cylinder_radius / d) as f32) {
        pm.fill_path(
            &circle,
            &paint(Color::rgb(190, 190, 190), true),
            FillRule::Winding,
            Transform::identity(),
            Some(&clip),
        );
        let st = Stroke {
            width: 1.5,
            ..Stroke::default()
        };
        pm.stroke_path(
            &circle,
            &paint(Color::BLACK, true),
            &st,
            Transform::identity(),
            Some(&clip),
        );
    }

    // Particle plate: discs coloured by σ11.
    if let Some((plate, r)) = frame
        .plate
        .as_ref()
        .and_then(|p| p.particle_radius.map(|r| (p, r)))
    {
        let radius = ((r / d) as f32).max(0.75);
        for (x, sigma) in plate.nodes.iter().zip(&plate.sigma_xx) {
            let c = Colormap::PurpleOrange.color(0.5 + 0.5 * sigma / lim.sigma);
            if let Some(disc) = PathBuilder::from_circle(sx(x[0]), sy(x[1]), radius) {
                pm.fill_path(
                    &disc,
                    &paint(c, true),
                    FillRule::Winding,
                    Transform::identity(),
                    Some(&clip),
                );
            }
        }
    }

    // Plate: sub-quadrilaterals coloured by σ11, then the mesh boundary.
    if let Some(plate) = frame.plate.as_ref().filter(|p| p.particle_radius.is_none()) {
        let n = params.plate_subdivisions.max(1);
        let step = 2.0 / n as f64;
        for e in &plate.elements {
            for a in 0..n {
                for b in 0..n {
                    let (xa, xb) = (-1.0 + a as f64 * step, -1.0 + (a + 1) as f64 * step);
                    let (ea, eb) = (-1.0 + b as f64 * step, -1.0 + (b + 1) as f64 * step);
                    let corners = [(xa, ea), (xb, ea), (xb, eb), (xa, eb)]
                        .map(|(u, v)| interp(e, &plate.nodes, &plate.sigma_xx, u, v).0);
                    let (_, sigma) = interp(
                        e,
                        &plate.nodes,
                        &plate.sigma_xx,
                        0.5 * (xa + xb),
                        0.5 * (ea + eb),
                    );
                    let c = Colormap::PurpleOrange.color(0.5 + 0.5 * sigma / lim.sigma);
                    let mut pb = PathBuilder::new();
                    pb.move_to(sx(corners[0][0]), sy(corners[0][1]));
                    for q in &corners[1..] {
                        pb.line_to(sx(q[0]), sy(q[1]));
                    }
                    pb.close();
                    if let Some(path) = pb.finish() {
                        pm.fill_path(
                            &path,
                            &paint(c, false),
                            FillRule::Winding,
                            Transform::identity(),
                            Some(&clip),
                        );
                        // A hairline of the same colour closes the seams between neighbours.
                        let st = Stroke {
                            width: 1.0,
                            ..Stroke::default()
                        };
                        pm.stroke_path(
                            &path,
                            &paint(c, false),
                            &st,
                            Transform::identity(),
                            Some(&clip),
                        );
                    }
                }
            }
        }
        // Boundary edges: corner pairs used by one element only.
        let edges = [
            (0usize, 1usize, [(-1.0, -1.0), (1.0, -1.0)]),
            (1, 2, [(1.0, -1.0), (1.0, 1.0)]),
            (2, 3, [(1.0, 1.0), (-1.0, 1.0)]),
            (3, 0, [(-1.0, 1.0), (-1.0, -1.0)]),
        ];
        let mut count = std::collections::HashMap::new();
        for e in &plate.elements {
            for (a, b, _) in &edges {
                let key = (e[*a].min(e[*b]), e[*a].max(e[*b]));
                *count.entry(key).or_insert(0usize) += 1;
            }
        }
        let st = Stroke {
            width: 1.5,
            ..Stroke::default()
        };
        for e in &plate.elements {
            for (a, b, ends) in &edges {
                let key = (e[*a].min(e[*b]), e[*a].max(e[*b]));
                if count.get(&key) != Some(&1) {
                    continue;
                }
                let mut pb = PathBuilder::new();
                for k in 0..=8 {
                    let s = k as f64 / 8.0;
                    let u = ends[0].0 + s * (ends[1].0 - ends[0].0);
                    let v = ends[0].1 + s * (ends[1].1 - ends[0].1);
                    let (p, _) = interp(e, &plate.nodes, &plate.sigma_xx, u, v);
                    if k == 0 {
                        pb.move_to(sx(p[0]), sy(p[1]));
                    } else {
                        pb.line_to(sx(p[0]), sy(p[1]));
                    }
                }
                if let Some(path) = pb.finish() {
                    pm.stroke_path(
                        &path,
                        &paint(Color::BLACK, true),
                        &st,
                        Transform::identity(),
                        Some(&clip),
                    );
                }
            }
        }
    }

    // Channel walls (thick) and the frame of the view.
    let line = |pm: &mut Pixmap, pts: &[(f32, f32)], c: Color, w: f32| {
        let mut pb = PathBuilder::new();
        pb.move_to(pts[0].0, pts[0].1);
        for p in &pts[1..] {
            pb.line_to(p.0, p.1);
        }
        if let Some(path) = pb.finish() {
            let st = Stroke {
                width: w,
                ..Stroke::default()
            };
            pm.stroke_path(&path, &paint(c, true), &st, Transform::identity(), None);
        }
    };
    if let Some(r) = clip_rect {
        let path = PathBuilder::from_rect(r);
        let st = Stroke {
            width: 1.0,
            ..Stroke::default()
        };
        pm.stroke_path(
            &path,
            &paint(Color::BLACK, true),
            &st,
            Transform::identity(),
            None,
        );
    }
    for wall in [0.0, g.height] {
        if wall >= y0 && wall <= y1 {
            let y = sy(wall).clamp(py, py + ph);
            line(&mut pm, &[(px, y), (px + pw, y)], Color::BLACK, 4.0);
        }
    }
    if (x0..=x1).contains(&0.0) {
        line(
            &mut pm,
            &[
                (sx(0.0), sy(g.height.min(y1))),
                (sx(0.0), sy(0.0f64.max(y0))),
            ],
            Color::BLACK,
            2.0,
        );
    }

    // Axes ticks and labels.
    let txt = |pm: &mut Pixmap, x: f32, y: f32, t: &str, a: Anchor, vertical: bool| {
        draw_text(pm, x, y, t, a, vertical, Color::BLACK, s);
    };
    for (v, l) in xt.iter().zip(&xl) {
        let x = sx(*v).round() + 0.5;
        line(
            &mut pm,
            &[(x, py + ph), (x, py + ph + 5.0)],
            Color::BLACK,
            1.0,
        );
        txt(
            &mut pm,
            x,
            py + ph + 10.0 + 0.5 * ch,
            l,
            Anchor::Middle,
            false,
        );
    }
    for (v, l) in yt.iter().zip(&yl) {
        let y = sy(*v).round() + 0.5;
        line(&mut pm, &[(px - 5.0, y), (px, y)], Color::BLACK, 1.0);
        txt(&mut pm, px - 9.0, y, l, Anchor::End, false);
    }
    txt(
        &mut pm,
        px + 0.5 * pw,
        py + ph + 10.0 + ch + 8.0 + 0.5 * ch,
        "x [m]",
        Anchor::Middle,
        false,
    );
    txt(
        &mut pm,
        10.0 + 0.5 * ch,
        py + 0.5 * ph,
        "y [m]",
        Anchor::Middle,
        true,
    );
    txt(&mut pm, px, 12.0 + 0.5 * ch, title, Anchor::Start, false);

    // Colour bars.
    let mut bx = px + pw + 26.0;
    for (map, lo, hi, tv, tl, label) in [
        (
            Colormap::CoolWarm,
            -lim.vorticity,
            lim.vorticity,
            &wt,
            &wl,
            "vorticity ω [1/s]".to_string(),
        ),
        (
            Colormap::PurpleOrange,
            -lim.sigma * sf,
            lim.sigma * sf,
            &st,
            &sl,
            format!("plate σ11 [{sunit}]"),
        ),
    ] {
        let bh = ph as u32;
        if let Some(mut bar) = Pixmap::new(bar_w as u32, bh) {
            let data = bar.data_mut();
            for yy in 0..bh {
                let c = map.color(1.0 - yy as f64 / (bh.max(2) - 1) as f64);
                for xx in 0..bar_w as u32 {
                    let k = 4 * (yy * bar_w as u32 + xx) as usize;
                    data[k..k + 4].copy_from_slice(&[c.r, c.g, c.b, 255]);
                }
            }
            pm.draw_pixmap(
                bx as i32,
                py as i32,
                bar.as_ref(),
                &tiny_skia::PixmapPaint::default(),
                Transform::identity(),
                None,
            );
        }
        if let Some(r) = Rect::from_xywh(bx + 0.5, py + 0.5, bar_w - 1.0, ph - 1.0) {
            let st = Stroke {
                width: 1.0,
                ..Stroke::default()
            };
            pm.stroke_path(
                &PathBuilder::from_rect(r),
                &paint(Color::BLACK, true),
                &st,
                Transform::identity(),
                None,
            );
        }
        for (v, l) in tv.iter().zip(tl.iter()) {
            let y = (py as f64 + ph as f64 * (hi - v) / (hi - lo)) as f32;
            let y = y.round() + 0.5;
            line(
                &mut pm,
                &[(bx + bar_w, y), (bx + bar_w + 5.0, y)],
                Color::BLACK,
                1.0,
            );
            txt(&mut pm, bx + bar_w + 9.0, y, l, Anchor::Start, false);
        }
        let lx = bx + bar_w + 9.0 + label_w(tl) + 8.0 + 0.5 * ch;
        txt(&mut pm, lx, py + 0.5 * ph, &label, Anchor::Middle, true);
        bx = lx + 0.5 * ch + 6.0 + 26.0;
    }
    let map = PixelMap {
        left: px,
        top: py,
        pixel_m: d,
        view,
    };
    Ok((pm, map))
}

/// What [`render_pictures`] made.
#[derive(Debug, Clone, PartialEq)]
pub struct PicturesOutcome {
    /// The pictured u_y(A) cycle.
    pub cycle: Cycle,
    /// The picked snapshots, one per phase of [`PHASES`].
    pub picks: Vec<PhasePick>,
    /// The colour limits.
    pub limits: Limits,
    /// The PNG files, one per phase (`pictures/vorticity_phase{k}.png`).
    pub files: Vec<PathBuf>,
    /// Wall time of loading and rendering [s].
    pub seconds: f64,
}

/// Renders the four phase pictures of the run in `run_dir` (case name `case` for the titles)
/// for the u_y(A) cycles `cycles` (time order) into `run_dir/pictures/` (module docs).
pub fn render_pictures(
    run_dir: &Path,
    case: &str,
    cycles: &[Cycle],
    params: &PictureParams,
) -> Result<PicturesOutcome, PictureError> {
    let started = std::time::Instant::now();
    for (name, value) in [
        ("vorticity_quantile", params.vorticity_quantile),
        ("sigma_quantile", params.sigma_quantile),
    ] {
        if !(value > 0.0 && value <= 1.0) {
            return Err(PictureError::Param {
                name,
                value,
                allowed: "0 < value <= 1",
            });
        }
    }
    if !(params.fluid_threshold > 0.0 && params.fluid_threshold < 1.0) {
        return Err(PictureError::Param {
            name: "fluid_threshold",
            value: params.fluid_threshold,
            allowed: "0 < value < 1",
        });
    }
    let g = Geometry::from_case_toml(&run_dir.join(crate::rundir::CASE_FILE))?;
    let vtk_dir = run_dir.join("vtk");
    let snaps = list_snapshots(&vtk_dir)?;
    let times: Vec<f64> = snaps.iter().map(|s| s.t).collect();
    let Some((cycle, picks)) = pick_phases(&times, cycles, &PHASES) else {
        let last = cycles.last().copied();
        return Err(PictureError::NoCoveredPeriod {
            pvd: vtk_dir.join("fluid.pvd"),
            first: times.first().copied().unwrap_or(f64::NAN),
            last: times.last().copied().unwrap_or(f64::NAN),
            cycles: cycles.len(),
            t0: last.map_or(f64::NAN, |c| c.t_start),
            t1: last.map_or(f64::NAN, |c| c.t_end),
        });
    };
    let frames = picks
        .iter()
        .map(|p| Frame::load(&snaps[p.snapshot]))
        .collect::<Result<Vec<_>, _>>()?;
    let view = view_of(&g, params);
    let lim = limits(&frames, view, params);
    let out_dir = run_dir.join("pictures");
    std::fs::create_dir_all(&out_dir).map_err(|e| PictureError::Write {
        path: out_dir.clone(),
        message: e.to_string(),
    })?;
    let mut files = Vec::new();
    for (k, (pick, frame)) in picks.iter().zip(&frames).enumerate() {
        let title = format!(
            "{}  t = {:.3} s: phase {} of the u_y(A) period {:.3}-{:.3} s (target {:.3} s)",
            case.to_uppercase(),
            pick.t,
            PHASE_NAMES[k],
            cycle.t_start,
            cycle.t_end,
            pick.target_t
        );
        let (pm, _) = render_frame(frame, &g, &lim, &title, params)?;
        let path = out_dir.join(format!("vorticity_phase{k}.png"));
        let png = pm.encode_png().map_err(|e| PictureError::Write {
            path: path.clone(),
            message: e.to_string(),
        })?;
        crate::rundir::write_atomic(&path, &png).map_err(|e| PictureError::Write {
            path: path.clone(),
            message: e.to_string(),
        })?;
        files.push(path);
    }
    Ok(PicturesOutcome {
        cycle,
        picks,
        limits: lim,
        files,
        seconds: started.elapsed().as_secs_f64(),
    })
}

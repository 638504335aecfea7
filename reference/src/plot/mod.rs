//! A small plotting module: a figure model (axes with ticks and labels, polylines with colours
//! and dash styles, a legend, a title, an optional scalar field drawn as coloured cells with a
//! colour bar), rendered to SVG text and to PNG with tiny-skia. PNG text uses the built-in
//! bitmap font of [`font`], so no system fonts are needed; SVG text uses `<text>` elements in a
//! monospace font sized to the same metrics.
//!
//! ```no_run
//! use fsi_reference::plot::{Color, Figure, Line, LineStyle};
//! let mut fig = Figure::new(960, 540);
//! fig.title = "FSI2: u_y(A)".into();
//! fig.x_label = "t [s]".into();
//! fig.y_label = "u_y(A) [mm]".into();
//! fig.add_line(Line::new(vec![0.0, 1.0], vec![0.0, 80.0]).label("this run"));
//! fig.add_line(Line::new(vec![0.0, 1.0], vec![0.0, 81.6]).label("Featflow")
//!     .color(Color::BLACK).style(LineStyle::Dashed));
//! let svg: String = fig.to_svg()?;
//! let png: Vec<u8> = fig.to_png()?;
//! # Ok::<(), fsi_reference::plot::PlotError>(())
//! ```
//!
//! The scene is laid out once ([`Figure`] → display list of primitives in pixel coordinates);
//! both back ends draw the same display list, so SVG and PNG agree in geometry.

pub mod colormap;
pub mod font;
pub(crate) mod png;
mod svg;

pub use colormap::Colormap;

use std::path::{Path, PathBuf};
use thiserror::Error;

/// An sRGB colour with alpha.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Color {
    /// Red.
    pub r: u8,
    /// Green.
    pub g: u8,
    /// Blue.
    pub b: u8,
    /// Alpha (255 = opaque).
    pub a: u8,
}

impl Color {
    /// An opaque colour.
    pub const fn rgb(r: u8, g: u8, b: u8) -> Color {
        Color { r, g, b, a: 255 }
    }
    /// Black.
    pub const BLACK: Color = Color::rgb(0, 0, 0);
    /// White.
    pub const WHITE: Color = Color::rgb(255, 255, 255);
    /// Mid grey (reference bands).
    pub const GREY: Color = Color::rgb(120, 120, 120);
    /// Light grey (grid lines).
    pub const LIGHT_GREY: Color = Color::rgb(225, 225, 225);
    /// Blue (first series).
    pub const BLUE: Color = Color::rgb(31, 119, 180);
    /// Orange.
    pub const ORANGE: Color = Color::rgb(255, 127, 14);
    /// Green.
    pub const GREEN: Color = Color::rgb(44, 160, 44);
    /// Red.
    pub const RED: Color = Color::rgb(214, 39, 40);
    /// Purple.
    pub const PURPLE: Color = Color::rgb(148, 103, 189);
    /// A cycle of distinguishable line colours.
    pub const PALETTE: [Color; 5] = [
        Color::BLUE,
        Color::ORANGE,
        Color::GREEN,
        Color::RED,
        Color::PURPLE,
    ];

    /// `#rrggbb`.
    pub fn hex(self) -> String {
        format!("#{:02x}{:02x}{:02x}", self.r, self.g, self.b)
    }
}

/// Dash pattern of a line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LineStyle {
    /// Continuous.
    #[default]
    Solid,
    /// Long dashes.
    Dashed,
    /// Dots.
    Dotted,
}

impl LineStyle {
    /// Dash array in pixels (on, off, …) for a line of `width`, `None` for solid.
    fn dash(self, width: f32) -> Option<Vec<f32>> {
        let w = width.max(1.0);
        match self {
            LineStyle::Solid => None,
            LineStyle::Dashed => Some(vec![6.0 * w, 4.0 * w]),
            LineStyle::Dotted => Some(vec![1.5 * w, 2.5 * w]),
        }
    }
}

/// A polyline through (x, y) in data coordinates. Non-finite points break the line.
#[derive(Debug, Clone, PartialEq)]
pub struct Line {
    /// Legend text (`None`: not in the legend).
    pub label: Option<String>,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ordinates.
    pub y: Vec<f64>,
    /// Colour.
    pub color: Color,
    /// Width in pixels.
    pub width: f32,
    /// Dash style.
    pub style: LineStyle,
}

impl Line {
    /// A solid blue 2 px line without a label.
    pub fn new(x: Vec<f64>, y: Vec<f64>) -> Line {
        Line {
            label: None,
            x,
            y,
            color: Color::BLUE,
            width: 2.0,
            style: LineStyle::Solid,
        }
    }
    /// A horizontal line y = `y` from x0 to x1.
    pub fn horizontal(y: f64, x0: f64, x1: f64) -> Line {
        Line::new(vec![x0, x1], vec![y, y])
    }
    /// Sets the legend label.
    pub fn label(mut self, label: impl Into<String>) -> Line {
        self.label = Some(label.into());
        self
    }
    /// Sets the colour.
    pub fn color(mut self, color: Color) -> Line {
        self.color = color;
        self
    }
    /// Sets the width [px].
    pub fn width(mut self, width: f32) -> Line {
        self.width = width;
        self
    }
    /// Sets the dash style.
    pub fn style(mut self, style: LineStyle) -> Line {
        self.style = style;
        self
    }
}

/// A scalar field on scattered points (particles, cell centres, Gauss points), drawn as square
/// cells of side `cell_size` centred on the points, coloured by `colormap`, with a colour bar.
#[derive(Debug, Clone, PartialEq)]
pub struct ScalarField {
    /// Point positions (x, y) in data coordinates.
    pub points: Vec<[f64; 2]>,
    /// One value per point (non-finite values are skipped).
    pub values: Vec<f64>,
    /// Colour map.
    pub colormap: Colormap,
    /// Cell side in data units; default √(bounding-box area / number of points), i.e. the
    /// spacing of a uniform particle arrangement.
    pub cell_size: Option<f64>,
    /// Value range mapped onto the colour map; default the data range (symmetric ±max|v| for
    /// diverging maps).
    pub range: Option<(f64, f64)>,
    /// Colour-bar label (e.g. `vorticity [1/s]`).
    pub label: String,
}

/// A figure: one set of axes.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// Width [px] (also the SVG's user units).
    pub width: u32,
    /// Height [px].
    pub height: u32,
    /// Title above the axes (empty: none).
    pub title: String,
    /// x-axis label (empty: none).
    pub x_label: String,
    /// y-axis label (empty: none).
    pub y_label: String,
    /// Lines, drawn in order.
    pub lines: Vec<Line>,
    /// Optional scalar field, drawn below the lines.
    pub field: Option<ScalarField>,
    /// Fixed x range (default: data range).
    pub x_range: Option<(f64, f64)>,
    /// Fixed y range (default: data range padded by 5 %).
    pub y_range: Option<(f64, f64)>,
    /// Same scale on both axes (for geometry and fields): the plot area shrinks to the data's
    /// aspect ratio and the image is cropped to it (the output may be smaller than
    /// `width` × `height`).
    pub equal_aspect: bool,
    /// Integer scale of the bitmap font (2: 10×14 px glyphs).
    pub text_scale: u32,
    /// Draw grid lines at the ticks.
    pub grid: bool,
}

/// Errors of plotting.
#[derive(Debug, Error)]
pub enum PlotError {
    /// Figure too small for its margins.
    #[error(
        "figure {width}×{height} px too small for its labels (plot area would be {plot_w}×{plot_h})"
    )]
    TooSmall {
        /// Figure width.
        width: u32,
        /// Figure height.
        height: u32,
        /// Plot area width that remained.
        plot_w: i64,
        /// Plot area height that remained.
        plot_h: i64,
    },
    /// A line or field has mismatched coordinate/value lengths.
    #[error("{what}: {a} coordinates but {b} values")]
    Length {
        /// Which item.
        what: String,
        /// Coordinates.
        a: usize,
        /// Values.
        b: usize,
    },
    /// PNG encoding failed.
    #[error("PNG encoding: {0}")]
    Png(String),
    /// Writing a file failed.
    #[error("writing {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        #[source]
        source: std::io::Error,
    },
}

impl Figure {
    /// An empty figure of `width` × `height` pixels (text scale 2, grid on).
    pub fn new(width: u32, height: u32) -> Figure {
        Figure {
            width,
            height,
            title: String::new(),
            x_label: String::new(),
            y_label: String::new(),
            lines: Vec::new(),
            field: None,
            x_range: None,
            y_range: None,
            equal_aspect: false,
            text_scale: 2,
            grid: true,
        }
    }

    /// Adds a line.
    pub fn add_line(&mut self, line: Line) -> &mut Figure {
        self.lines.push(line);
        self
    }

    /// Sets the scalar field (replacing any previous one) and returns it for further settings
    /// (`cell_size`, `range`, `label`).
    pub fn add_scatter_field(
        &mut self,
        points: Vec<[f64; 2]>,
        values: Vec<f64>,
        colormap: Colormap,
    ) -> &mut ScalarField {
        self.field.insert(ScalarField {
            points,
            values,
            colormap,
            cell_size: None,
            range: None,
            label: String::new(),
        })
    }

    /// Renders to SVG text.
    pub fn to_svg(&self) -> Result<String, PlotError> {
        svg::render(&layout(self)?)
    }

    /// Renders to a tiny-skia pixmap of `width` × `height`.
    pub fn to_pixmap(&self) -> Result<tiny_skia::Pixmap, PlotError> {
        png::render(&layout(self)?)
    }

    /// Renders to PNG bytes.
    pub fn to_png(&self) -> Result<Vec<u8>, PlotError> {
        self.to_pixmap()?
            .encode_png()
            .map_err(|e| PlotError::Png(e.to_string()))
    }

    /// Writes `<stem>.svg` and `<stem>.png`; returns both paths.
    pub fn save(&self, stem: &Path) -> Result<(PathBuf, PathBuf), PlotError> {
        write_svg_png(stem, &self.to_svg()?, &self.to_png()?)
    }
}

/// Writes `svg` to `<stem>.svg` and `png` to `<stem>.png`; returns both paths.
fn write_svg_png(stem: &Path, svg: &str, png: &[u8]) -> Result<(PathBuf, PathBuf), PlotError> {
    let svg_path = stem.with_extension("svg");
    let png_path = stem.with_extension("png");
    let write = |p: &Path, bytes: &[u8]| {
        std::fs::write(p, bytes).map_err(|source| PlotError::Io {
            path: p.to_path_buf(),
            source,
        })
    };
    write(&svg_path, svg.as_bytes())?;
    write(&png_path, png)?;
    Ok((svg_path, png_path))
}

// ---------------------------------------------------------------------------------------------
// Layout: figure → display list in pixel coordinates.

/// Horizontal anchoring of text at its reference point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Anchor {
    Start,
    Middle,
    End,
}

/// One drawing primitive in pixel coordinates (y down).
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Prim {
    Polyline {
        pts: Vec<(f32, f32)>,
        color: Color,
        width: f32,
        dash: Option<Vec<f32>>,
        clip: bool,
    },
    Rect {
        x: f32,
        y: f32,
        w: f32,
        h: f32,
        fill: Option<Color>,
        stroke: Option<(Color, f32)>,
    },
    /// Text centred vertically on `y`; `vertical` reads bottom to top, anchored along the run.
    Text {
        x: f32,
        y: f32,
        text: String,
        anchor: Anchor,
        vertical: bool,
        color: Color,
        scale: u32,
    },
    /// Premultiplied RGBA raster placed at integer pixel position.
    Image {
        x: i32,
        y: i32,
        w: u32,
        h: u32,
        rgba: Vec<u8>,
    },
}

/// A laid-out figure.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Scene {
    pub width: u32,
    pub height: u32,
    /// Plot area (x, y, w, h): the clip rectangle of lines.
    pub clip: (f32, f32, f32, f32),
    pub prims: Vec<Prim>,
}

/// Tick positions of a "nice" step (1, 2, 2.5 or 5 × 10ᵏ) with about `target` ticks in [lo, hi].
pub(crate) fn ticks(lo: f64, hi: f64, target: usize) -> (Vec<f64>, f64) {
    let span = hi - lo;
    let raw = span / target.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    // The candidate step whose tick count span/step is closest to the target.
    let step = [0.5, 1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .min_by(|a, b| {
            let da = (span / a - target as f64).abs();
            let db = (span / b - target as f64).abs();
            da.total_cmp(&db)
        })
        .unwrap_or(raw);
    let mut out = Vec::new();
    let mut k = (lo / step - 1e-9).ceil();
    loop {
        let v = k * step;
        if v > hi + 1e-9 * step || out.len() > 100 {
            break;
        }
        out.push(if v.abs() < 1e-9 * step { 0.0 } else { v });
        k += 1.0;
    }
    (out, step)
}

/// Tick labels with as many decimals as the step needs; exponent form for very small or
/// large magnitudes.
pub(crate) fn tick_labels(values: &[f64], step: f64) -> Vec<String> {
    let big = values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if big >= 1e5 || (big > 0.0 && big < 1e-3) {
        let e = big.log10().floor() as i32;
        let scale = 10f64.powi(e);
        let d = decimals(step / scale);
        return values
            .iter()
            .map(|v| {
                if *v == 0.0 {
                    "0".to_string()
                } else {
                    format!("{:.*}e{}", d, v / scale, e)
                }
            })
            .collect();
    }
    let d = decimals(step);
    values.iter().map(|v| format!("{v:.d$}")).collect()
}

/// The fewest decimals that print multiples of `step` exactly (0.25 → 2, 0.5 → 1, 20 → 0).
fn decimals(step: f64) -> usize {
    (0..12)
        .find(|&d| {
            let x = step * 10f64.powi(d as i32);
            (x - x.round()).abs() <= 1e-6 * x.abs().max(1.0)
        })
        .unwrap_or(12)
}

fn finite_range(it: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) = it
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    (lo <= hi).then_some((lo, hi))
}

fn union(a: Option<(f64, f64)>, b: Option<(f64, f64)>) -> Option<(f64, f64)> {
    match (a, b) {
        (Some(a), Some(b)) => Some((a.0.min(b.0), a.1.max(b.1))),
        (a, None) => a,
        (None, b) => b,
    }
}

fn widen_degenerate((lo, hi): (f64, f64)) -> (f64, f64) {
    if hi > lo {
        (lo, hi)
    } else {
        let d = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
        (lo - d, hi + d)
    }
}

impl ScalarField {
    fn cell(&self) -> f64 {
        if let Some(c) = self.cell_size {
            return c;
        }
        let bx = finite_range(self.points.iter().map(|p| p[0])).unwrap_or((0.0, 1.0));
        let by = finite_range(self.points.iter().map(|p| p[1])).unwrap_or((0.0, 1.0));
        let area = ((bx.1 - bx.0) * (by.1 - by.0)).max(0.0);
        let n = self.points.len().max(1) as f64;
        let c = (area / n).sqrt();
        if c > 0.0 {
            c
        } else {
            ((bx.1 - bx.0).max(by.1 - by.0) / n).max(1e-12)
        }
    }

    fn value_range(&self) -> (f64, f64) {
        if let Some(r) = self.range {
            return widen_degenerate(r);
        }
        let r = finite_range(self.values.iter().copied()).unwrap_or((0.0, 1.0));
        if self.colormap.is_diverging() {
            let m = r.0.abs().max(r.1.abs());
            widen_degenerate((-m, m))
        } else {
            widen_degenerate(r)
        }
    }
}

/// Keeps at most ~4 points per pixel column (first, min, max, last of each column, in order),
/// which draws identically to the full polyline at this resolution.
fn decimate(pts: Vec<(f32, f32)>, columns: f32) -> Vec<(f32, f32)> {
    if (pts.len() as f32) <= 4.0 * columns.max(1.0) {
        return pts;
    }
    let mut out = Vec::with_capacity((4.0 * columns) as usize + 8);
    let mut bucket: Vec<(f32, f32)> = Vec::new();
    let mut col = f32::NAN;
    let flush = |bucket: &mut Vec<(f32, f32)>, out: &mut Vec<(f32, f32)>| {
        if bucket.is_empty() {
            return;
        }
        let (mut imin, mut imax) = (0, 0);
        for (i, p) in bucket.iter().enumerate() {
            if p.1 < bucket[imin].1 {
                imin = i;
            }
            if p.1 > bucket[imax].1 {
                imax = i;
            }
        }
        let mut keep = vec![0, imin, imax, bucket.len() - 1];
        keep.sort_unstable();
        keep.dedup();
        out.extend(keep.into_iter().map(|i| bucket[i]));
        bucket.clear();
    };
    for p in pts {
        let c = p.0.floor();
        if c != col {
            flush(&mut bucket, &mut out);
            col = c;
        }
        bucket.push(p);
    }
    flush(&mut bucket, &mut out);
    out
}

pub(crate) fn layout(fig: &Figure) -> Result<Scene, PlotError> {
    for (i, l) in fig.lines.iter().enumerate() {
        if l.x.len() != l.y.len() {
            return Err(PlotError::Length {
                what: format!("line {i}"),
                a: l.x.len(),
                b: l.y.len(),
            });
        }
    }
    if let Some(f) = &fig.field
        && f.points.len() != f.values.len()
    {
        return Err(PlotError::Length {
            what: "scalar field".into(),
            a: f.points.len(),
            b: f.values.len(),
        });
    }
    let s = fig.text_scale.max(1);
    let ch = font::text_height(s) as f32;
    let tw = |t: &str| font::text_width(t, s) as f32;

    // Data ranges.
    let line_x = fig
        .lines
        .iter()
        .map(|l| finite_range(l.x.iter().copied()))
        .fold(None, union);
    let line_y = fig
        .lines
        .iter()
        .map(|l| finite_range(l.y.iter().copied()))
        .fold(None, union);
    let (field_x, field_y) = match &fig.field {
        Some(f) => {
            let c = 0.5 * f.cell();
            (
                finite_range(f.points.iter().map(|p| p[0])).map(|(a, b)| (a - c, b + c)),
                finite_range(f.points.iter().map(|p| p[1])).map(|(a, b)| (a - c, b + c)),
            )
        }
        None => (None, None),
    };
    let (xlo, xhi) = widen_degenerate(fig.x_range.or(union(line_x, field_x)).unwrap_or((0.0, 1.0)));
    let (ylo, yhi) = widen_degenerate(match fig.y_range {
        Some(r) => r,
        None => {
            let padded = line_y.map(|(a, b)| {
                let p = 0.05 * (b - a);
                (a - p, b + p)
            });
            union(padded, field_y).unwrap_or((0.0, 1.0))
        }
    });
    let (xt, xstep) = ticks(xlo, xhi, 6);
    let (yt, ystep) = ticks(ylo, yhi, 6);
    let xl = tick_labels(&xt, xstep);
    let yl = tick_labels(&yt, ystep);
    let field_info = fig.field.as_ref().map(|f| {
        let (vlo, vhi) = f.value_range();
        let (ct, cstep) = ticks(vlo, vhi, 5);
        let cl = tick_labels(&ct, cstep);
        (f, vlo, vhi, ct, cl)
    });

    // Margins.
    let tick_len = 5.0;
    let mut left = 10.0 + tick_len + 4.0 + yl.iter().map(|t| tw(t)).fold(0.0, f32::max);
    if !fig.y_label.is_empty() {
        left += ch + 10.0;
    }
    let mut right = 18.0;
    if let Some((f, _, _, _, cl)) = &field_info {
        right += 14.0 + 18.0 + tick_len + 4.0 + cl.iter().map(|t| tw(t)).fold(0.0, f32::max);
        if !f.label.is_empty() {
            right += 10.0 + ch;
        }
    }
    // The outermost x tick labels are centred on the plot edges: leave room for half of each.
    let half_label = |l: Option<&String>| l.map_or(0.0, |t| 0.5 * tw(t) + 6.0);
    left = left.max(half_label(xl.first()));
    right = right.max(half_label(xl.last()));
    let mut bottom = tick_len + 5.0 + ch + 8.0;
    if !fig.x_label.is_empty() {
        bottom += ch + 10.0;
    }
    let mut top = 12.0;
    let title_y = top + 0.5 * ch;
    if !fig.title.is_empty() {
        top += ch + 12.0;
    }
    // Legend rows between title and axes.
    let avail = fig.width as f32 - left - right;
    let sample = 28.0;
    let mut legend: Vec<(f32, usize, &Line)> = Vec::new(); // (x offset, row, line)
    let (mut lx, mut row) = (0.0f32, 0usize);
    for l in &fig.lines {
        if let Some(label) = &l.label {
            let w = sample + 6.0 + tw(label);
            if lx > 0.0 && lx + w > avail {
                lx = 0.0;
                row += 1;
            }
            legend.push((lx, row, l));
            lx += w + 20.0;
        }
    }
    let legend_top = top;
    if !legend.is_empty() {
        top += (row + 1) as f32 * (ch + 8.0) + 4.0;
    }
    let (px, py) = (left, top);
    let mut pw = fig.width as f32 - left - right;
    let mut ph = fig.height as f32 - top - bottom;
    if pw < 20.0 || ph < 20.0 {
        return Err(PlotError::TooSmall {
            width: fig.width,
            height: fig.height,
            plot_w: pw as i64,
            plot_h: ph as i64,
        });
    }
    if fig.equal_aspect {
        let aspect = ((xhi - xlo) / (yhi - ylo)) as f32;
        if pw / ph > aspect {
            pw = ph * aspect;
        } else {
            ph = pw / aspect;
        }
    }
    let px = px.round();
    let py = py.round();
    let pw = pw.round();
    let ph = ph.round();
    // With equal aspect the figure is cropped to the plot area plus its margins.
    let (scene_w, scene_h) = if fig.equal_aspect {
        (
            ((px + pw + right).ceil() as u32).min(fig.width),
            ((py + ph + bottom).ceil() as u32).min(fig.height),
        )
    } else {
        (fig.width, fig.height)
    };
    let sx = |x: f64| (px as f64 + (x - xlo) / (xhi - xlo) * pw as f64) as f32;
    let sy = |y: f64| (py as f64 + ph as f64 - (y - ylo) / (yhi - ylo) * ph as f64) as f32;

    let mut prims = vec![Prim::Rect {
        x: 0.0,
        y: 0.0,
        w: scene_w as f32,
        h: scene_h as f32,
        fill: Some(Color::WHITE),
        stroke: None,
    }];
    // Grid.
    if fig.grid {
        for &v in &xt {
            let x = sx(v).round() + 0.5;
            prims.push(Prim::Polyline {
                pts: vec![(x, py), (x, py + ph)],
                color: Color::LIGHT_GREY,
                width: 1.0,
                dash: None,
                clip: false,
            });
        }
        for &v in &yt {
            let y = sy(v).round() + 0.5;
            prims.push(Prim::Polyline {
                pts: vec![(px, y), (px + pw, y)],
                color: Color::LIGHT_GREY,
                width: 1.0,
                dash: None,
                clip: false,
            });
        }
    }
    // Field raster.
    if let Some((f, vlo, vhi, _, _)) = &field_info {
        let (w, h) = (pw as u32, ph as u32);
        let mut rgba = vec![0u8; (w * h * 4) as usize];
        let half = 0.5 * f.cell();
        for (p, &v) in f.points.iter().zip(&f.values) {
            if !v.is_finite() || !p[0].is_finite() || !p[1].is_finite() {
                continue;
            }
            let c = f.colormap.color((v - vlo) / (vhi - vlo));
            let x0 = (sx(p[0] - half) - px).floor().max(0.0) as i64;
            let x1 = ((sx(p[0] + half) - px).ceil() as i64)
                .max(x0 + 1)
                .min(w as i64);
            let y0 = (sy(p[1] + half) - py).floor().max(0.0) as i64;
            let y1 = ((sy(p[1] - half) - py).ceil() as i64)
                .max(y0 + 1)
                .min(h as i64);
            for yy in y0..y1 {
                for xx in x0..x1 {
                    let k = ((yy as u32 * w + xx as u32) * 4) as usize;
                    rgba[k..k + 4].copy_from_slice(&[c.r, c.g, c.b, 255]);
                }
            }
        }
        prims.push(Prim::Image {
            x: px as i32,
            y: py as i32,
            w,
            h,
            rgba,
        });
    }
    // Lines.
    let clamp = |v: f32| v.clamp(-1e6, 1e6);
    for l in &fig.lines {
        let mut seg: Vec<(f32, f32)> = Vec::new();
        let mut segs = Vec::new();
        for (&x, &y) in l.x.iter().zip(&l.y) {
            if x.is_finite() && y.is_finite() {
                seg.push((clamp(sx(x)), clamp(sy(y))));
            } else if !seg.is_empty() {
                segs.push(std::mem::take(&mut seg));
            }
        }
        if !seg.is_empty() {
            segs.push(seg);
        }
        for seg in segs {
            prims.push(Prim::Polyline {
                pts: decimate(seg, pw),
                color: l.color,
                width: l.width,
                dash: l.style.dash(l.width),
                clip: true,
            });
        }
    }
    // Axes box, ticks, tick labels.
    prims.push(Prim::Rect {
        x: px + 0.5,
        y: py + 0.5,
        w: pw - 1.0,
        h: ph - 1.0,
        fill: None,
        stroke: Some((Color::BLACK, 1.0)),
    });
    for (v, label) in xt.iter().zip(&xl) {
        let x = sx(*v).round() + 0.5;
        prims.push(Prim::Polyline {
            pts: vec![(x, py + ph), (x, py + ph + tick_len)],
            color: Color::BLACK,
            width: 1.0,
            dash: None,
            clip: false,
        });
        prims.push(Prim::Text {
            x,
            y: py + ph + tick_len + 5.0 + 0.5 * ch,
            text: label.clone(),
            anchor: Anchor::Middle,
            vertical: false,
            color: Color::BLACK,
            scale: s,
        });
    }
    for (v, label) in yt.iter().zip(&yl) {
        let y = sy(*v).round() + 0.5;
        prims.push(Prim::Polyline {
            pts: vec![(px - tick_len, y), (px, y)],
            color: Color::BLACK,
            width: 1.0,
            dash: None,
            clip: false,
        });
        prims.push(Prim::Text {
            x: px - tick_len - 4.0,
            y,
            text: label.clone(),
            anchor: Anchor::End,
            vertical: false,
            color: Color::BLACK,
            scale: s,
        });
    }
    // Axis labels and title.
    if !fig.x_label.is_empty() {
        prims.push(Prim::Text {
            x: px + 0.5 * pw,
            y: py + ph + tick_len + 5.0 + ch + 10.0 + 0.5 * ch,
            text: fig.x_label.clone(),
            anchor: Anchor::Middle,
            vertical: false,
            color: Color::BLACK,
            scale: s,
        });
    }
    if !fig.y_label.is_empty() {
        prims.push(Prim::Text {
            x: 10.0 + 0.5 * ch,
            y: py + 0.5 * ph,
            text: fig.y_label.clone(),
            anchor: Anchor::Middle,
            vertical: true,
            color: Color::BLACK,
            scale: s,
        });
    }
    if !fig.title.is_empty() {
        prims.push(Prim::Text {
            x: px + 0.5 * pw,
            y: title_y,
            text: fig.title.clone(),
            anchor: Anchor::Middle,
            vertical: false,
            color: Color::BLACK,
            scale: s,
        });
    }
    // Legend.
    for (dx, row, l) in &legend {
        let y = legend_top + *row as f32 * (ch + 8.0) + 0.5 * ch;
        let x0 = px + dx;
        prims.push(Prim::Polyline {
            pts: vec![(x0, y), (x0 + sample, y)],
            color: l.color,
            width: l.width.max(2.0),
            dash: l.style.dash(l.width.max(2.0)),
            clip: false,
        });
        prims.push(Prim::Text {
            x: x0 + sample + 6.0,
            y,
            text: l.label.clone().unwrap_or_default(),
            anchor: Anchor::Start,
            vertical: false,
            color: Color::BLACK,
            scale: s,
        });
    }
    // Colour bar.
    if let Some((f, vlo, vhi, ct, cl)) = &field_info {
        let bx = px + pw + 14.0;
        let (bw, bh) = (18u32, ph as u32);
        let mut rgba = vec![0u8; (bw * bh * 4) as usize];
        for yy in 0..bh {
            let sv = 1.0 - yy as f64 / (bh.max(2) - 1) as f64;
            let c = f.colormap.color(sv);
            for xx in 0..bw {
                let k = ((yy * bw + xx) * 4) as usize;
                rgba[k..k + 4].copy_from_slice(&[c.r, c.g, c.b, 255]);
            }
        }
        prims.push(Prim::Image {
            x: bx as i32,
            y: py as i32,
            w: bw,
            h: bh,
            rgba,
        });
        prims.push(Prim::Rect {
            x: bx + 0.5,
            y: py + 0.5,
            w: bw as f32 - 1.0,
            h: ph - 1.0,
            fill: None,
            stroke: Some((Color::BLACK, 1.0)),
        });
        let cy = |v: f64| (py as f64 + ph as f64 - (v - vlo) / (vhi - vlo) * ph as f64) as f32;
        let bxr = bx + bw as f32;
        let mut label_w: f32 = 0.0;
        for (v, label) in ct.iter().zip(cl) {
            let y = cy(*v).round() + 0.5;
            prims.push(Prim::Polyline {
                pts: vec![(bxr, y), (bxr + tick_len, y)],
                color: Color::BLACK,
                width: 1.0,
                dash: None,
                clip: false,
            });
            prims.push(Prim::Text {
                x: bxr + tick_len + 4.0,
                y,
                text: label.clone(),
                anchor: Anchor::Start,
                vertical: false,
                color: Color::BLACK,
                scale: s,
            });
            label_w = label_w.max(tw(label));
        }
        if !f.label.is_empty() {
            prims.push(Prim::Text {
                x: bxr + tick_len + 4.0 + label_w + 10.0 + 0.5 * ch,
                y: py + 0.5 * ph,
                text: f.label.clone(),
                anchor: Anchor::Middle,
                vertical: true,
                color: Color::BLACK,
                scale: s,
            });
        }
    }
    Ok(Scene {
        width: scene_w,
        height: scene_h,
        clip: (px, py, pw, ph),
        prims,
    })
}

/// Writes `<stem>.svg` and `<stem>.png` with `figures` side by side, left to right (one panel
/// per figure, top-aligned on white); returns both paths.
pub fn save_row(figures: &[Figure], stem: &Path) -> Result<(PathBuf, PathBuf), PlotError> {
    let width: u32 = figures.iter().map(|f| f.width).sum();
    let height = figures.iter().map(|f| f.height).max().unwrap_or(0);
    let too_small = || PlotError::TooSmall {
        width,
        height,
        plot_w: i64::from(width),
        plot_h: i64::from(height),
    };
    let mut pm = tiny_skia::Pixmap::new(width.max(1), height.max(1)).ok_or_else(too_small)?;
    pm.fill(tiny_skia::Color::WHITE);
    let mut svg = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" xmlns:xlink=\"http://www.w3.org/1999/xlink\" \
         version=\"1.1\" width=\"{width}\" height=\"{height}\" viewBox=\"0 0 {width} {height}\">\n\
         <rect width=\"{width}\" height=\"{height}\" fill=\"#ffffff\"/>\n"
    );
    let mut x0 = 0u32;
    for (k, f) in figures.iter().enumerate() {
        let panel = f.to_pixmap()?;
        pm.draw_pixmap(
            x0 as i32,
            0,
            panel.as_ref(),
            &tiny_skia::PixmapPaint::default(),
            tiny_skia::Transform::identity(),
            None,
        );
        // Each panel is a nested <svg> at its offset; its clip path gets a unique id.
        let text = f
            .to_svg()?
            .replacen("<svg ", &format!("<svg x=\"{x0}\" y=\"0\" "), 1)
            .replace("\"plot-area\"", &format!("\"plot-area-{k}\""))
            .replace("url(#plot-area)", &format!("url(#plot-area-{k})"));
        svg.push_str(&text);
        svg.push('\n');
        x0 += f.width;
    }
    svg.push_str("</svg>\n");
    let png = pm.encode_png().map_err(|e| PlotError::Png(e.to_string()))?;
    write_svg_png(stem, &svg, &png)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nice_ticks() {
        let (t, step) = ticks(0.0, 1.0, 5);
        assert_eq!(step, 0.2);
        assert_eq!(t.len(), 6);
        let (t, step) = ticks(-83.0, 86.0, 4);
        assert_eq!(step, 50.0);
        assert_eq!(t, vec![-50.0, 0.0, 50.0]);
        assert_eq!(tick_labels(&[10.0, 10.5], 0.5), vec!["10.0", "10.5"]);
        assert_eq!(tick_labels(&[0.25, 0.5], 0.25), vec!["0.25", "0.50"]);
        let (t, step) = ticks(-90.0, 90.0, 6);
        assert_eq!((step, t.len()), (25.0, 7));
        assert_eq!(tick_labels(&[0.0, 2e-5], 1e-5), vec!["0", "2e-5"]);
    }

    #[test]
    fn decimation_keeps_extremes() {
        let pts: Vec<(f32, f32)> = (0..10_000)
            .map(|i| (i as f32 / 100.0, (i as f32 * 0.37).sin()))
            .collect();
        let d = decimate(pts.clone(), 100.0);
        assert!(d.len() <= 400);
        let max_all = pts.iter().map(|p| p.1).fold(f32::MIN, f32::max);
        let max_d = d.iter().map(|p| p.1).fold(f32::MIN, f32::max);
        assert_eq!(max_all, max_d);
        assert_eq!(d[0], pts[0]);
        assert_eq!(d[d.len() - 1], pts[pts.len() - 1]);
    }

    #[test]
    fn mismatched_lengths_and_tiny_figure_are_errors() {
        let mut f = Figure::new(400, 300);
        f.add_line(Line::new(vec![0.0], vec![]));
        assert!(matches!(f.to_svg(), Err(PlotError::Length { .. })));
        let mut f = Figure::new(60, 40);
        f.title = "t".into();
        assert!(matches!(f.to_png(), Err(PlotError::TooSmall { .. })));
    }

    fn pixel(pm: &tiny_skia::Pixmap, x: u32, y: u32) -> (u8, u8, u8) {
        let p = pm.pixel(x, y).unwrap().demultiply();
        (p.red(), p.green(), p.blue())
    }

    #[test]
    fn line_figure_svg_well_formed_and_png_size() {
        let mut f = Figure::new(640, 400);
        f.title = "u_y(A) <test> & more".into();
        f.x_label = "t [s]".into();
        f.y_label = "u_y [mm]".into();
        let x: Vec<f64> = (0..500).map(|i| i as f64 * 0.01).collect();
        let y: Vec<f64> = x.iter().map(|t| (6.0 * t).sin()).collect();
        f.add_line(Line::new(x.clone(), y).label("sine"));
        f.add_line(
            Line::horizontal(0.0, 0.0, 5.0)
                .label("zero")
                .color(Color::BLACK)
                .style(LineStyle::Dashed),
        );
        let svg = f.to_svg().unwrap();
        crate::test_util::assert_well_formed_svg(&svg);
        assert!(svg.contains("&lt;test&gt; &amp; more"));
        let png = f.to_png().unwrap();
        let pm = tiny_skia::Pixmap::decode_png(&png).unwrap();
        assert_eq!((pm.width(), pm.height()), (640, 400));
        // Corners are background white; some pixels carry the line's blue.
        assert_eq!(pixel(&pm, 0, 0), (255, 255, 255));
        let blue = (0..pm.width())
            .flat_map(|x| (0..pm.height()).map(move |y| (x, y)))
            .filter(|&(x, y)| pixel(&pm, x, y) == (31, 119, 180))
            .count();
        assert!(blue > 500, "blue pixels {blue}");
    }

    #[test]
    fn scalar_field_colours_cells_and_crops_equal_aspect() {
        // A 2 m × 0.5 m strip, value = x: left cells get the low end of viridis, right cells
        // the high end.
        let mut pts = Vec::new();
        let mut vals = Vec::new();
        for i in 0..40 {
            for j in 0..10 {
                let (x, y) = (0.025 + 0.05 * i as f64, 0.025 + 0.05 * j as f64);
                pts.push([x, y]);
                vals.push(x);
            }
        }
        let mut f = Figure::new(1000, 800);
        f.equal_aspect = true;
        f.grid = false;
        let field = f.add_scatter_field(pts, vals, Colormap::Viridis);
        field.cell_size = Some(0.05);
        field.range = Some((0.0, 2.0));
        field.label = "x [m]".into();
        let scene = layout(&f).unwrap();
        let (px, py, pw, ph) = scene.clip;
        // Equal scale: 2 m × 0.5 m → 4:1 plot area; the image is cropped below it.
        assert!((pw / ph - 4.0).abs() < 0.02, "{pw}×{ph}");
        assert!(scene.height < 800);
        let pm = f.to_pixmap().unwrap();
        assert_eq!((pm.width(), pm.height()), (scene.width, scene.height));
        let (yc, xl, xr) = (
            (py + 0.5 * ph) as u32,
            (px + 3.0) as u32,
            (px + pw - 3.0) as u32,
        );
        let lo = Colormap::Viridis.color(0.025 / 2.0);
        let hi = Colormap::Viridis.color(1.975 / 2.0);
        assert_eq!(pixel(&pm, xl, yc), (lo.r, lo.g, lo.b));
        assert_eq!(pixel(&pm, xr, yc), (hi.r, hi.g, hi.b));
        let svg = f.to_svg().unwrap();
        crate::test_util::assert_well_formed_svg(&svg);
        assert!(svg.contains("data:image/png;base64,"));
        // The embedded raster decodes to the plot-area size.
        let b64 = svg
            .split("base64,")
            .nth(1)
            .unwrap()
            .split('"')
            .next()
            .unwrap();
        let png = decode_base64(b64);
        let img = tiny_skia::Pixmap::decode_png(&png).unwrap();
        assert_eq!((img.width(), img.height()), (pw as u32, ph as u32));
    }

    fn decode_base64(s: &str) -> Vec<u8> {
        let val = |c: u8| -> u32 {
            match c {
                b'A'..=b'Z' => (c - b'A') as u32,
                b'a'..=b'z' => (c - b'a' + 26) as u32,
                b'0'..=b'9' => (c - b'0' + 52) as u32,
                b'+' => 62,
                b'/' => 63,
                _ => 0,
            }
        };
        let mut out = Vec::new();
        for chunk in s.as_bytes().chunks(4) {
            let n = chunk.iter().fold(0u32, |n, &c| n << 6 | val(c));
            let pad = chunk.iter().filter(|&&c| c == b'=').count();
            let bytes = [(n >> 16) as u8, (n >> 8) as u8, n as u8];
            out.extend_from_slice(&bytes[..3 - pad]);
        }
        out
    }
}

//! Validation of a parsed case: ranges, geometry, and the tables a scene needs.
//!
//! Every error names the file (`Case::origin`), the dotted key, the value and the allowed
//! range. The TOML parser already rejected unknown keys, missing keys and wrong types.

use crate::error::CaseError;
use crate::format::{fmt_num, fmt_point, fmt_value};
use crate::schema::{Case, Channel, Cylinder, Fluid, Plate, PlateModel, Run, Solid};

/// Smallest number of fluid particle spacings that must fit through the plate thickness.
pub const MIN_PLATE_SPACINGS: f64 = 2.0;

/// Smallest number of fluid particle spacings across the channel height.
pub const MIN_CHANNEL_SPACINGS: f64 = 4.0;

/// Fluid particle spacings of clearance required between a body and a channel wall (or the
/// outlet), when the scene has a fluid.
pub const WALL_CLEARANCE_SPACINGS: f64 = 2.0;

/// Range of `fluid.h_over_dx`.
pub const H_OVER_DX_RANGE: (f64, f64) = (1.0, 2.5);

/// Relative slack for comparisons of ratios that are exact in decimal (0.02 / 0.01 = 2).
const RATIO_SLACK: f64 = 1e-9;

/// Builds the errors of one case.
struct Check<'a> {
    origin: &'a str,
}

impl Check<'_> {
    fn invalid(
        &self,
        key: &str,
        value: impl Into<String>,
        allowed: impl Into<String>,
    ) -> CaseError {
        CaseError::Invalid {
            origin: self.origin.to_string(),
            key: key.to_string(),
            value: value.into(),
            allowed: allowed.into(),
        }
    }

    fn missing(&self, key: &str, reason: impl Into<String>) -> CaseError {
        CaseError::Missing {
            origin: self.origin.to_string(),
            key: key.to_string(),
            reason: reason.into(),
        }
    }

    fn inconsistent(&self, key: &str, problem: impl Into<String>) -> CaseError {
        CaseError::Inconsistent {
            origin: self.origin.to_string(),
            key: key.to_string(),
            problem: problem.into(),
        }
    }

    /// finite and > 0.
    fn positive(&self, key: &str, v: f64, what: &str) -> Result<(), CaseError> {
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(self.invalid(key, fmt_value(v), format!("must be > 0 ({what})")))
        }
    }

    /// finite and ≥ 0.
    fn non_negative(&self, key: &str, v: f64, what: &str) -> Result<(), CaseError> {
        if v.is_finite() && v >= 0.0 {
            Ok(())
        } else {
            Err(self.invalid(key, fmt_value(v), format!("must be >= 0 ({what})")))
        }
    }

    /// finite.
    fn finite(&self, key: &str, v: f64, what: &str) -> Result<(), CaseError> {
        if v.is_finite() {
            Ok(())
        } else {
            Err(self.invalid(
                key,
                fmt_value(v),
                format!("must be a finite number ({what})"),
            ))
        }
    }

    /// v ∈ [lo, hi].
    fn closed(&self, key: &str, v: f64, lo: f64, hi: f64, what: &str) -> Result<(), CaseError> {
        if v >= lo && v <= hi {
            Ok(())
        } else {
            Err(self.invalid(
                key,
                fmt_value(v),
                format!("must be in [{}, {}] ({what})", fmt_num(lo), fmt_num(hi)),
            ))
        }
    }

    /// v ∈ (lo, hi).
    fn open(&self, key: &str, v: f64, lo: f64, hi: f64, what: &str) -> Result<(), CaseError> {
        if v > lo && v < hi {
            Ok(())
        } else {
            Err(self.invalid(
                key,
                fmt_value(v),
                format!("must be in ({}, {}) ({what})", fmt_num(lo), fmt_num(hi)),
            ))
        }
    }

    /// v ∈ (lo, hi].
    fn left_open(&self, key: &str, v: f64, lo: f64, hi: f64, what: &str) -> Result<(), CaseError> {
        if v > lo && v <= hi {
            Ok(())
        } else {
            Err(self.invalid(
                key,
                fmt_value(v),
                format!("must be in ({}, {}] ({what})", fmt_num(lo), fmt_num(hi)),
            ))
        }
    }

    /// n ≥ min.
    fn at_least(&self, key: &str, n: usize, min: usize, what: &str) -> Result<(), CaseError> {
        if n >= min {
            Ok(())
        } else {
            Err(self.invalid(key, n.to_string(), format!("must be >= {min} ({what})")))
        }
    }

    fn identifier(&self, key: &str, s: &str, what: &str) -> Result<(), CaseError> {
        let ok = !s.is_empty()
            && s.chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-' || c == '.');
        if ok {
            Ok(())
        } else {
            Err(self.invalid(
                key,
                format!("{s:?}"),
                format!(
                    "must be a non-empty identifier of letters, digits, '_', '-', '.' ({what})"
                ),
            ))
        }
    }
}

impl Case {
    /// `origin`, or `<case>` when it is empty (a case built in code).
    pub fn origin_label(&self) -> &str {
        if self.origin.is_empty() {
            "<case>"
        } else {
            &self.origin
        }
    }

    /// Checks every range, the geometry and the tables the scene needs; the first problem
    /// found is returned. [`Case::from_path`], [`Case::from_toml_str`] and
    /// [`Case::apply_override`] call it.
    pub fn validate(&self) -> Result<(), CaseError> {
        let c = Check {
            origin: self.origin_label(),
        };
        c.identifier("name", &self.name, "case name, used in run directory names")?;
        check_channel(&c, &self.channel)?;
        if let Some(fluid) = &self.fluid {
            check_fluid(&c, fluid, &self.channel)?;
        }
        // Fluid needs room between bodies and walls; a solid-only scene only needs the bodies
        // strictly inside the channel.
        let clearance = self
            .fluid
            .as_ref()
            .map_or(0.0, |f| WALL_CLEARANCE_SPACINGS * f.dx);
        if let Some(cylinder) = &self.cylinder {
            check_cylinder(&c, cylinder, &self.channel, clearance)?;
        }
        if let Some(plate) = &self.plate {
            let Some(cylinder) = &self.cylinder else {
                return Err(c.missing(
                    "[cylinder]",
                    "[plate] is clamped to a cylinder; add [cylinder] or remove [plate]",
                ));
            };
            check_plate(&c, plate, cylinder, &self.channel, clearance)?;
            if let Some(fluid) = &self.fluid {
                check_plate_resolution(&c, plate, fluid)?;
            }
        }
        if let Some(solid) = &self.solid {
            check_solid(&c, solid)?;
        }
        check_run(&c, &self.run, &self.channel)?;
        if let Some(coupling) = &self.coupling {
            let end = self.run.end_time;
            if !(coupling.window.is_finite() && coupling.window > 0.0 && coupling.window <= end) {
                return Err(c.invalid(
                    "coupling.window",
                    fmt_value(coupling.window),
                    format!(
                        "must be > 0 and <= run.end_time = {} s (coupling window, s)",
                        fmt_num(end)
                    ),
                ));
            }
            c.open(
                "coupling.rel_tol",
                coupling.rel_tol,
                0.0,
                1.0,
                "relative tolerance of the interface residual",
            )?;
            c.non_negative(
                "coupling.abs_tol",
                coupling.abs_tol,
                "absolute tolerance of the interface residual, m",
            )?;
            c.at_least(
                "coupling.max_iterations",
                coupling.max_iterations,
                1,
                "sub-iteration cap per window",
            )?;
            c.left_open(
                "coupling.omega",
                coupling.omega,
                0.0,
                1.0,
                "relaxation factor, constant or Aitken's initial",
            )?;
            c.non_negative(
                "coupling.staggering_limit",
                coupling.staggering_limit,
                "explicit scheme: limit of the median staggering residual, 0 = off",
            )?;
        }
        check_scene(&c, self)
    }
}

fn check_channel(c: &Check, ch: &Channel) -> Result<(), CaseError> {
    c.positive("channel.length", ch.length, "channel length, m")?;
    c.positive("channel.height", ch.height, "channel height, m")
}

fn check_fluid(c: &Check, f: &Fluid, ch: &Channel) -> Result<(), CaseError> {
    c.positive("fluid.density", f.density, "fluid density, kg/m³")?;
    c.positive("fluid.viscosity", f.viscosity, "kinematic viscosity, m²/s")?;
    c.non_negative(
        "fluid.mean_inflow",
        f.mean_inflow,
        "mean inflow velocity, m/s",
    )?;
    c.non_negative("fluid.ramp_time", f.ramp_time, "inflow ramp time, s")?;
    c.positive("fluid.dx", f.dx, "particle spacing, m")?;
    let dx_max = ch.height / MIN_CHANNEL_SPACINGS;
    if f.dx > dx_max * (1.0 + RATIO_SLACK) {
        return Err(c.invalid(
            "fluid.dx",
            fmt_value(f.dx),
            format!(
                "must be <= channel.height / {} = {} m (particle spacing, m: at least {} spacings across the channel)",
                fmt_num(MIN_CHANNEL_SPACINGS),
                fmt_num(dx_max),
                fmt_num(MIN_CHANNEL_SPACINGS)
            ),
        ));
    }
    let (lo, hi) = H_OVER_DX_RANGE;
    c.closed(
        "fluid.h_over_dx",
        f.h_over_dx,
        lo,
        hi,
        "smoothing length over particle spacing",
    )?;
    if let Some(c0) = f.sound_speed {
        c.positive("fluid.sound_speed", c0, "artificial sound speed, m/s")?;
    }
    c.closed(
        "fluid.density_diffusion",
        f.density_diffusion,
        0.0,
        1.0,
        "delta-SPH density diffusion coefficient",
    )?;
    c.left_open("fluid.cfl", f.cfl, 0.0, 1.0, "acoustic Courant number")?;
    let c0 = f.resolved_sound_speed();
    c.closed(
        "fluid.background_pressure",
        f.background_pressure,
        0.0,
        f.density * c0 * c0,
        "background pressure, Pa (at most density x sound_speed^2)",
    )
}

fn check_cylinder(
    c: &Check,
    cyl: &Cylinder,
    ch: &Channel,
    clearance: f64,
) -> Result<(), CaseError> {
    let [cx, cy] = cyl.centre;
    c.finite("cylinder.centre", cx, "centre x, m")?;
    c.finite("cylinder.centre", cy, "centre y, m")?;
    c.positive("cylinder.radius", cyl.radius, "cylinder radius, m")?;
    let r = cyl.radius;
    let gap = clearance_text(clearance);
    // The disc's bounding box must lie strictly inside the channel, `clearance` from walls.
    let r_max = 0.5 * ch.height - clearance;
    if r >= r_max {
        return Err(c.invalid(
            "cylinder.radius",
            fmt_value(r),
            format!(
                "must be < channel.height/2{} = {} m (the disc must fit in the channel)",
                if clearance > 0.0 { " - 2 dx" } else { "" },
                fmt_num(r_max)
            ),
        ));
    }
    let (x_lo, x_hi) = (clearance + r, ch.length - clearance - r);
    let (y_lo, y_hi) = (clearance + r, ch.height - clearance - r);
    if !(cx > x_lo && cx < x_hi && cy > y_lo && cy < y_hi) {
        return Err(c.invalid(
            "cylinder.centre",
            fmt_point(cyl.centre),
            format!(
                "must have x in ({}, {}) and y in ({}, {}) m: the disc of radius {} m must lie inside the channel [0, {}] x [0, {}]{gap}",
                fmt_num(x_lo),
                fmt_num(x_hi),
                fmt_num(y_lo),
                fmt_num(y_hi),
                fmt_num(r),
                fmt_num(ch.length),
                fmt_num(ch.height),
            ),
        ));
    }
    Ok(())
}

fn clearance_text(clearance: f64) -> String {
    if clearance > 0.0 {
        format!(
            ", at least {} m (2 fluid spacings) from each wall",
            fmt_num(clearance)
        )
    } else {
        ", not touching a wall".to_string()
    }
}

fn check_plate(
    c: &Check,
    p: &Plate,
    cyl: &Cylinder,
    ch: &Channel,
    clearance: f64,
) -> Result<(), CaseError> {
    c.positive("plate.length", p.length, "free plate length, m")?;
    c.positive("plate.thickness", p.thickness, "plate thickness, m")?;
    c.finite(
        "plate.offset",
        p.offset,
        "plate centreline y minus cylinder centre y, m",
    )?;
    let r = cyl.radius;
    let half = 0.5 * p.thickness;
    if half >= r {
        return Err(c.invalid(
            "plate.thickness",
            fmt_value(p.thickness),
            format!(
                "must be < 2 x cylinder.radius = {} m (the plate's root must lie inside its cylinder)",
                fmt_num(2.0 * r)
            ),
        ));
    }
    if p.offset.abs() + half >= r {
        return Err(c.invalid(
            "plate.offset",
            fmt_value(p.offset),
            format!(
                "must satisfy |offset| + thickness/2 < cylinder.radius, i.e. |offset| < {} m (the plate must be attached to its cylinder)",
                fmt_num(r - half)
            ),
        ));
    }
    let g = crate::derived::plate_geometry(p, cyl);
    let x_max = ch.length - clearance;
    if g.tip_x >= x_max {
        return Err(c.invalid(
            "plate.length",
            fmt_value(p.length),
            format!(
                "must be < {} m: the tip at x = {} m must lie inside the channel, x < {} m{}",
                fmt_num(x_max - g.root_x),
                fmt_num(g.tip_x),
                fmt_num(x_max),
                if clearance > 0.0 {
                    " (channel.length - 2 dx)"
                } else {
                    " (channel.length)"
                }
            ),
        ));
    }
    if !(g.bottom_y > clearance && g.top_y < ch.height - clearance) {
        return Err(c.invalid(
            "plate.offset",
            fmt_value(p.offset),
            format!(
                "the plate, y in [{}, {}] m, must lie inside the channel{}",
                fmt_num(g.bottom_y),
                fmt_num(g.top_y),
                clearance_text(clearance)
            ),
        ));
    }
    Ok(())
}

fn check_plate_resolution(c: &Check, p: &Plate, f: &Fluid) -> Result<(), CaseError> {
    let spacings = p.thickness / f.dx;
    if spacings < MIN_PLATE_SPACINGS * (1.0 - RATIO_SLACK) {
        return Err(c.invalid(
            "fluid.dx",
            fmt_value(f.dx),
            format!(
                "must be <= plate.thickness / {} = {} m (particle spacing: the plate, {} m thick, must hold at least {} spacings; it holds {})",
                fmt_num(MIN_PLATE_SPACINGS),
                fmt_num(p.thickness / MIN_PLATE_SPACINGS),
                fmt_num(p.thickness),
                fmt_num(MIN_PLATE_SPACINGS),
                fmt_num(spacings)
            ),
        ));
    }
    Ok(())
}

fn check_solid(c: &Check, s: &Solid) -> Result<(), CaseError> {
    c.positive("solid.density", s.density, "solid density, kg/m³")?;
    match (s.youngs_modulus, s.shear_modulus) {
        (Some(_), Some(_)) => {
            return Err(c.inconsistent(
                "solid.youngs_modulus, solid.shear_modulus",
                "both are given; give exactly one of them (the other follows from poisson_ratio)",
            ));
        }
        (None, None) => {
            return Err(c.missing(
                "solid.youngs_modulus or solid.shear_modulus",
                "give exactly one of them (Pa, > 0)",
            ));
        }
        (Some(e), None) => c.positive("solid.youngs_modulus", e, "Young's modulus E, Pa")?,
        (None, Some(mu)) => c.positive("solid.shear_modulus", mu, "shear modulus mu_s, Pa")?,
    }
    c.open(
        "solid.poisson_ratio",
        s.poisson_ratio,
        -1.0,
        0.5,
        "Poisson ratio; 0.5 would be incompressible",
    )?;
    c.finite("solid.gravity", s.gravity[0], "gravity x, m/s²")?;
    c.finite("solid.gravity", s.gravity[1], "gravity y, m/s²")?;
    c.positive(
        "solid.time_step",
        s.time_step,
        "standalone solid time step, s",
    )?;
    c.closed(
        "solid.rho_inf",
        s.rho_inf,
        0.0,
        1.0,
        "generalized-alpha spectral radius at infinity",
    )?;
    c.at_least(
        "solid.load_steps",
        s.load_steps,
        1,
        "static load increments",
    )?;
    c.at_least("solid.fem.nx", s.fem.nx, 1, "Q2 elements along the plate")?;
    c.at_least("solid.fem.ny", s.fem.ny, 1, "Q2 elements across the plate")?;
    c.positive(
        "solid.fem.newton_rtol",
        s.fem.newton_rtol,
        "relative Newton tolerance",
    )?;
    c.at_least(
        "solid.fem.newton_max_iter",
        s.fem.newton_max_iter,
        1,
        "Newton iteration cap",
    )?;
    c.at_least(
        "solid.sph.particles_across",
        s.sph.particles_across,
        2,
        "SPH-solid particles through the plate thickness",
    )
}

fn check_run(c: &Check, r: &Run, ch: &Channel) -> Result<(), CaseError> {
    c.positive("run.end_time", r.end_time, "simulated time, s")?;
    c.positive(
        "run.output_interval",
        r.output_interval,
        "interval of the VTK snapshots, s",
    )?;
    c.positive(
        "run.probe_interval",
        r.probe_interval,
        "sampling interval of probes.csv, s",
    )?;
    c.non_negative(
        "run.checkpoint_interval",
        r.checkpoint_interval,
        "simulated time between restart checkpoints, s; 0: none",
    )?;
    if let Some(st) = &r.steady {
        if st.quantities.is_empty() {
            return Err(c.invalid(
                "run.steady.quantities",
                "[]",
                "must name at least one of \"drag\", \"lift\", \"ux_A\", \"uy_A\"",
            ));
        }
        for (i, q) in st.quantities.iter().enumerate() {
            if st.quantities[..i].contains(q) {
                return Err(c.inconsistent(
                    "run.steady.quantities",
                    format!("{:?} is listed twice", q.column()),
                ));
            }
        }
        if !(st.rel_tol > 0.0 && st.rel_tol < 1.0) {
            return Err(c.invalid(
                "run.steady.rel_tol",
                fmt_value(st.rel_tol),
                "must be in (0, 1) (relative spread of the span means)",
            ));
        }
        c.positive("run.steady.span", st.span, "averaging span, s")?;
        c.non_negative("run.steady.after", st.after, "start of the test, s")?;
    }
    for (i, probe) in r.probes.iter().enumerate() {
        c.identifier(
            &format!("run.probes[{i}].name"),
            &probe.name,
            "probe name, a column prefix in probes.csv",
        )?;
        if r.probes[..i].iter().any(|q| q.name == probe.name) {
            return Err(c.inconsistent(
                &format!("run.probes[{i}].name"),
                format!(
                    "probe name {:?} is used twice; names must be unique",
                    probe.name
                ),
            ));
        }
        let [x, y] = probe.at;
        if !(x >= 0.0 && x <= ch.length && y >= 0.0 && y <= ch.height) {
            return Err(c.invalid(
                &format!("run.probes[{i}].at"),
                fmt_point(probe.at),
                format!(
                    "must lie in the channel, x in [0, {}] and y in [0, {}] m",
                    fmt_num(ch.length),
                    fmt_num(ch.height)
                ),
            ));
        }
    }
    Ok(())
}

/// The tables each participant needs.
fn check_scene(c: &Check, case: &Case) -> Result<(), CaseError> {
    let elastic_plate = case
        .plate
        .as_ref()
        .is_some_and(|p| p.model == PlateModel::Elastic);
    if elastic_plate && case.solid.is_none() {
        return Err(c.missing(
            "[solid]",
            "an elastic plate (plate.model = \"elastic\") needs its material in [solid]; or set plate.model = \"rigid\"",
        ));
    }
    if elastic_plate && case.fluid.is_some() && case.coupling.is_none() {
        return Err(c.missing(
            "[coupling]",
            "an FSI scene (fluid + elastic plate) needs [coupling] with at least `window` (s)",
        ));
    }
    if !elastic_plate && case.fluid.is_none() {
        return Err(c.missing(
            "[fluid]",
            "the scene has no fluid and no elastic plate, so there is nothing to simulate; add [fluid], or an elastic [plate] with [solid]",
        ));
    }
    Ok(())
}

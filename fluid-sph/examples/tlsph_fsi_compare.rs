//! Two coupled runs of one case, one with the SPH plate and one with the FEM plate, compared
//! over the time both have: u_x(A), u_y(A), drag and lift over the last full period of each
//! run cut at the common end time (fsi-reference's `last_full_period`: mean = (max + min)/2,
//! amplitude = (max − min)/2, frequency = 1/period), the SPH run relative to the FEM run and
//! both relative to Featflow; and one plot of u_y(A) over the SPH run's last three periods with
//! both series and the Featflow series, the FEM and Featflow series shifted in time so that
//! their last upward crossings fall on the SPH run's. Used for `fluid-sph/docs/tlsph.md`.
//!
//! ```text
//! cargo run --release -p fluid-sph --example tlsph_fsi_compare -- \
//!     /work/val/tlsph/fsi2-dx01-sph /work/val/fsi2-dx01-a fsi2 fluid-sph/docs/tlsph_fsi2_uy
//! ```
//! (arguments: SPH run directory, FEM run directory, case, plot path without extension)

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use fsi_reference::plot::{Color, Figure, Line, LineStyle};
use fsi_reference::{
    Measured, PeriodOptions, PeriodStats, Probes, Quantity, ReferenceTable, TimeSeries,
    featflow_series, last_full_period,
};

fn probes(dir: &Path) -> Result<Probes> {
    let path = dir.join("probes.csv");
    let text =
        std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    Probes::parse(&text).with_context(|| format!("parsing {}", path.display()))
}

fn series(p: &Probes, column: &str, t_end: f64, dir: &Path) -> Result<TimeSeries> {
    let s = p
        .series(column)
        .with_context(|| format!("{}: no column {column}", dir.display()))?;
    Ok(s.window(f64::NEG_INFINITY, t_end))
}

fn fmt(p: &PeriodStats, scale: f64) -> String {
    format!(
        "{:+.4} ± {:.4} [{:.4} Hz] (period {:.3}–{:.3} s)",
        p.mean * scale,
        p.amplitude * scale,
        p.frequency_hz,
        p.t_start,
        p.t_end
    )
}

fn rel(a: f64, b: f64) -> String {
    format!("{:+.2} %", 100.0 * (a / b - 1.0))
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().collect();
    if args.len() < 4 {
        bail!("usage: tlsph_fsi_compare SPH_RUN FEM_RUN CASE [PLOT_STEM]");
    }
    let (sph_dir, fem_dir, case) = (PathBuf::from(&args[1]), PathBuf::from(&args[2]), &args[3]);
    let (ps, pf) = (probes(&sph_dir)?, probes(&fem_dir)?);
    let last = |p: &Probes| p.t.last().copied().unwrap_or(0.0);
    let t_end = last(&ps).min(last(&pf));
    println!(
        "{case}: SPH run to t = {:.3} s, FEM run to t = {:.3} s, compared up to t = {t_end:.3} s",
        last(&ps),
        last(&pf)
    );
    let table = ReferenceTable::embedded()?;
    let opts = PeriodOptions::default();
    println!(
        "| quantity | SPH plate | FEM plate | SPH − FEM: mean / amplitude / frequency | Featflow | SPH vs Featflow (ampl. / freq.) | FEM vs Featflow (ampl. / freq.) |"
    );
    println!("|---|---|---|---|---|---|---|");
    for (q, column, scale, unit) in [
        (Quantity::UxA, "ux_A", 1e3, "mm"),
        (Quantity::UyA, "uy_A", 1e3, "mm"),
        (Quantity::Drag, "drag", 1.0, "N/m"),
        (Quantity::Lift, "lift", 1.0, "N/m"),
    ] {
        let s = last_full_period(&series(&ps, column, t_end, &sph_dir)?, &opts)
            .with_context(|| format!("SPH run, {column}"))?;
        let f = last_full_period(&series(&pf, column, t_end, &fem_dir)?, &opts)
            .with_context(|| format!("FEM run, {column}"))?;
        let reference = table.finest(case, q);
        let periodic = reference.and_then(|r| match r.measured() {
            Measured::Periodic {
                mean,
                amplitude,
                frequency_hz,
            } => Some((mean, amplitude, frequency_hz)),
            Measured::Steady(_) => None,
        });
        let (ff, sff, fff) = match periodic {
            Some((mean, amplitude, freq)) => (
                format!(
                    "{:+.4} ± {:.4} [{freq:.4} Hz]",
                    mean * scale,
                    amplitude * scale
                ),
                format!(
                    "{} / {}",
                    rel(s.amplitude, amplitude),
                    rel(s.frequency_hz, freq)
                ),
                format!(
                    "{} / {}",
                    rel(f.amplitude, amplitude),
                    rel(f.frequency_hz, freq)
                ),
            ),
            None => ("–".into(), "–".into(), "–".into()),
        };
        println!(
            "| {column} [{unit}] | {} | {} | {:+.4} {unit} / {} / {} | {ff} | {sff} | {fff} |",
            fmt(&s, scale),
            fmt(&f, scale),
            (s.mean - f.mean) * scale,
            rel(s.amplitude, f.amplitude),
            rel(s.frequency_hz, f.frequency_hz),
        );
    }

    if let Some(stem) = args.get(4) {
        let uy_s = series(&ps, "uy_A", t_end, &sph_dir)?;
        let uy_f = series(&pf, "uy_A", t_end, &fem_dir)?;
        let p = last_full_period(&uy_s, &opts)?;
        let k = p.cycles.len().saturating_sub(3);
        let t0 = p.cycles.get(k).map_or(p.t_start, |c| c.t_start);
        let t1 = t_end;
        let mut fig = Figure::new(1000, 420);
        fig.title = format!(
            "{}: u_y(A), SPH plate and FEM plate (same fluid, Δx = 0.01 m)",
            case.to_uppercase()
        );
        fig.x_label = "t [s]".into();
        fig.y_label = "u_y(A) [mm]".into();
        fig.x_range = Some((t0, t1));
        fig.add_line(
            Line::new(
                uy_s.window(t0, t1).t.clone(),
                uy_s.window(t0, t1).scaled(1e3).y,
            )
            .label("SPH plate (TLSPH, 5 across)")
            .color(Color::BLUE)
            .width(2.0),
        );
        // The FEM series aligned on the SPH run's last upward crossing, like Featflow's.
        let shift_fem = p.t_end - last_full_period(&uy_f, &opts)?.t_end;
        let fem_shown = uy_f.shifted(shift_fem).window(t0, t1).scaled(1e3);
        fig.add_line(
            Line::new(fem_shown.t, fem_shown.y)
                .label(format!(
                    "FEM plate (Q2 60 × 2, t shifted {shift_fem:+.3} s)"
                ))
                .color(Color::RED)
                .width(2.0),
        );
        if let Ok(ff) = featflow_series(case) {
            let ffp = last_full_period(&ff, &opts)?;
            let shifted = ff.shifted(p.t_end - ffp.t_end).window(t0, t1).scaled(1e3);
            fig.add_line(
                Line::new(shifted.t, shifted.y)
                    .label(format!(
                        "Featflow (t shifted {:+.3} s)",
                        p.t_end - ffp.t_end
                    ))
                    .color(Color::BLACK)
                    .width(1.5)
                    .style(LineStyle::Dashed),
            );
        }
        let (svg, png) = fig
            .save(Path::new(stem))
            .with_context(|| format!("writing the plot {stem}"))?;
        println!("plot: {} and {}", svg.display(), png.display());
    }
    Ok(())
}

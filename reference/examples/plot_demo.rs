//! Writes a synthetic FSI2 run directory with its report, and a scalar-field figure, into the
//! directory given as the first argument (default `target/plot-demo`):
//!
//! ```text
//! cargo run -p fsi-reference --example plot_demo -- /tmp/plot-demo
//! ```
//!
//! The synthetic run is u_y = 1.25 mm + 80 mm sin(2π·1.95 t) with 2 % noise: a stand-in for a
//! real run, to look at the report layout. Nothing here is a result.

use anyhow::{Context, Result};
use fsi_reference::plot::{Colormap, Figure};
use fsi_reference::{ProbeRow, RunDir, RunDirOptions, report};
use std::f64::consts::PI;
use std::path::PathBuf;

fn main() -> Result<()> {
    let out: PathBuf = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "target/plot-demo".into())
        .into();
    let run = out.join("synthetic-fsi2");
    let rd = RunDir::create_with(
        &run,
        RunDirOptions {
            allow_existing: true,
        },
    )?;
    rd.write_case("name = \"fsi2\"\n")?;
    let mut w = rd.probe_writer(&[])?;
    let mut seed = 0x1234_5678_9abc_def0u64;
    let mut noise = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    for k in 0..=7500 {
        let t = k as f64 * 2e-3;
        let ph = 2.0 * PI * 1.95 * t;
        let ramp = if t < 2.0 {
            0.5 * (1.0 - (PI * t / 2.0).cos())
        } else {
            1.0
        };
        let growth = 1.0 - (-t / 2.5).exp();
        w.write(
            &ProbeRow {
                t,
                ux_a: Some(growth * (-0.0145 + 0.0125 * (2.0 * ph).cos())),
                uy_a: Some(growth * (1.25e-3 + 0.080 * ph.sin() + 0.0016 * noise())),
                drag: Some(ramp * (210.0 + 70.0 * growth * (2.0 * ph).sin())),
                lift: Some(ramp * growth * 230.0 * ph.sin()),
            },
            &[],
        )?;
    }
    let outcome = report(&run).context("report")?;
    println!("report: {}", outcome.report.display());

    // A scalar field: vorticity-like pattern on a particle lattice of the channel.
    let dx = 0.01;
    let (mut pts, mut vals) = (Vec::new(), Vec::new());
    for i in 0..250 {
        for j in 0..41 {
            let (x, y) = ((i as f64 + 0.5) * dx, (j as f64 + 0.5) * dx);
            if (x - 0.2).hypot(y - 0.2) < 0.05 {
                continue;
            }
            pts.push([x, y]);
            vals.push(((x - 0.2) * 15.0).sin() * ((y - 0.2) * 20.0).cos() * 40.0 * (-x).exp());
        }
    }
    let mut fig = Figure::new(1200, 360);
    fig.title = "vorticity (synthetic)".into();
    fig.x_label = "x [m]".into();
    fig.y_label = "y [m]".into();
    fig.equal_aspect = true;
    fig.grid = false;
    let field = fig.add_scatter_field(pts, vals, Colormap::CoolWarm);
    field.cell_size = Some(dx);
    field.label = "ω [1/s]".into();
    let (svg, png) = fig.save(&out.join("field"))?;
    println!("field: {} {}", svg.display(), png.display());
    Ok(())
}

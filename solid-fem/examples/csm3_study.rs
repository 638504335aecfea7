//! CSM3 convergence study: u_x and u_y of point A over the last full period (fsi-reference's
//! `last_full_period`, each quantity with its own upward mid-level crossings) against the
//! Featflow reference −14.305 ± 14.305, −63.607 ± 65.160 [×1e-3 m], 1.0995 Hz, for a list of
//! `NXxNY:DT:RHO_INF` runs of 10 s from rest. Also prints the period-to-period spread of u_y
//! over the last four periods and the plain time average of u_y over [0, 10] s.
//!
//! `cargo run --release -p solid-fem --example csm3_study [-- NXxNY:DT:RHO ...]`

use std::time::Instant;

use fsi_reference::{PeriodOptions, TimeSeries, last_full_period};
use solid_fem::{FemParams, GeneralizedAlpha, PlateModel};

const REFERENCE: [f64; 5] = [-14.305e-3, 14.305e-3, -63.607e-3, 65.160e-3, 1.0995];

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut runs = Vec::new();
    for a in std::env::args().skip(1) {
        let parts: Vec<&str> = a.split(':').collect();
        let (x, y) = parts[0].split_once('x').ok_or("NXxNY:DT:RHO")?;
        let dt = parts.get(1).map_or(Ok(0.005), |s| s.parse())?;
        let rho = parts.get(2).map_or(Ok(1.0), |s| s.parse())?;
        runs.push((x.parse::<usize>()?, y.parse::<usize>()?, dt, rho));
    }
    if runs.is_empty() {
        runs = vec![
            (20, 2, 0.005, 1.0),
            (40, 2, 0.005, 1.0),
            (60, 2, 0.005, 1.0),
            (80, 4, 0.005, 1.0),
            (120, 4, 0.005, 1.0),
            (60, 2, 0.02, 1.0),
            (60, 2, 0.01, 1.0),
            (60, 2, 0.0025, 1.0),
            (60, 2, 0.005, 0.9),
            (60, 2, 0.005, 0.8),
        ];
    }
    println!(
        "| mesh | Δt [s] | ρ∞ | u_x mean [mm] | u_x amp [mm] | u_y mean [mm] | u_y amp [mm] | f(u_y) [Hz] | errors x̄/x̂/ȳ/ŷ/f [%] | u_y period / amp spread [%] | ⟨u_y⟩ [0,10] [mm] | Newton/step | wall [s] |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for (nx, ny, dt, rho_inf) in runs {
        let mut params = FemParams::csm3().with_mesh(nx, ny);
        params.time.dt = dt;
        params.time.rho_inf = rho_inf;
        let model = PlateModel::new(&params)?;
        let load = model.body_load().to_vec();
        let mut integrator = GeneralizedAlpha::new(model, params.time, params.newton)?;
        let steps = (10.0 / dt).round() as usize;
        let (mut t, mut ux, mut uy) = (vec![0.0], vec![0.0], vec![0.0]);
        let mut iterations = 0;
        let start = Instant::now();
        for k in 1..=steps {
            iterations += integrator
                .advance_to(k as f64 * dt, &load)?
                .newton_iterations;
            let a = integrator.model().point_a(&integrator.state().u);
            t.push(integrator.state().t);
            ux.push(a[0]);
            uy.push(a[1]);
        }
        let wall = start.elapsed().as_secs_f64();
        let opts = PeriodOptions::default();
        let px = last_full_period(&TimeSeries::new(t.clone(), ux)?, &opts)?;
        let py = last_full_period(&TimeSeries::new(t, uy.clone())?, &opts)?;
        let values = [
            px.mean,
            px.amplitude,
            py.mean,
            py.amplitude,
            py.frequency_hz,
        ];
        let errors: Vec<String> = values
            .iter()
            .zip(REFERENCE)
            .map(|(v, r)| format!("{:+.2}", 100.0 * (v - r) / r))
            .collect();
        // Trapezoidal time average of u_y over [0, 10] s.
        let average = uy.windows(2).map(|w| 0.5 * (w[0] + w[1]) * dt).sum::<f64>() / 10.0;
        println!(
            "| {nx} × {ny} | {dt} | {rho_inf} | {:.3} | {:.3} | {:.3} | {:.3} | {:.4} | {} | {:.2} / {:.2} | {:.3} | {:.2} | {wall:.1} |",
            1e3 * px.mean,
            1e3 * px.amplitude,
            1e3 * py.mean,
            1e3 * py.amplitude,
            py.frequency_hz,
            errors.join(" / "),
            100.0 * py.period_spread.unwrap_or(f64::NAN),
            100.0 * py.amplitude_spread.unwrap_or(f64::NAN),
            1e3 * average,
            iterations as f64 / steps as f64,
        );
    }
    Ok(())
}

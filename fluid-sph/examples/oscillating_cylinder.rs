//! `cargo run --release -p fluid-sph --example oscillating_cylinder -- DX OUT.csv [X0] [F] [PERIODS] [FIELD:=JSON]...`:
//! the added mass and the damping that the SPH fluid gives a body oscillating in it, against the
//! exact linear solution ([`fluid_sph::oscillating_cylinder`]). The inner cylinder of an
//! annulus (a = 0.05 m, the Turek–Hron cylinder's; fixed outer cylinder b = 0.15 m; both walls
//! of dummy particles in concentric rings as the channel's cylinder has them) oscillates along
//! x with amplitude X0 (default 0.005 m) at F Hz (default 2) in FSI2's fluid (ν = 1e-3 m²/s,
//! ρ0 = 1000 kg/m³, c0 = 15 m/s) for PERIODS periods (default 8). The force is fitted over the
//! periods from the third on; the exact values come from
//! `python3 docs/scripts/oscillating_cylinder.py 0.05 0.15 1e-3 F` (k_a = 1.8956,
//! k_d = 0.8254 at 2 Hz). Per period it prints the fit of that period alone, so that the
//! decay of the start-up transient shows.
//!
//! OUT.csv gets one row per window (1 ms): t at the window's middle, X, U, F_x, F_y and the
//! viscous F_x. `FIELD:=JSON` sets any field of [`FluidParams`] by its serde name
//! (`tensile_instability_control:=false`, `background_pressure:=5000`).

use fluid_sph::oscillating_cylinder::{Coefficients, OscillatingCylinder};
use fluid_sph::params::FluidParams;
use std::io::Write;

fn main() {
    if let Err(e) = run() {
        eprintln!("oscillating_cylinder: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: DX OUT.csv [X0] [F] [PERIODS] [FIELD:=JSON]...";
    let (field_sets, plain): (Vec<String>, Vec<String>) =
        args.into_iter().partition(|s| s.contains(":="));
    let dx: f64 = plain.first().ok_or(usage)?.parse()?;
    let out = plain.get(1).ok_or(usage)?;
    let num = |i: usize, default: f64| -> Result<f64, Box<dyn std::error::Error>> {
        Ok(match plain.get(i) {
            Some(s) => s.parse()?,
            None => default,
        })
    };
    let case = OscillatingCylinder {
        amplitude: num(2, 0.005)?,
        frequency: num(3, 2.0)?,
        ..OscillatingCylinder::default()
    };
    let periods = num(4, 8.0)? as usize;
    if periods < 4 {
        return Err("PERIODS must be at least 4 (two are left out of the fit)".into());
    }
    let params = FluidParams {
        dx,
        nu: 1e-3,
        u_ref: 1.5,
        sound_speed: 15.0,
        threads: 1,
        ..FluidParams::default()
    }
    .with_overrides(&field_sets)?;
    let a = case.inner_radius;
    println!(
        "oscillating_cylinder: dx = {dx} m (a/dx = {:.0}), X0 = {} m (KC = pi X0/a = {:.3}), \
         f = {} Hz, nu = {} m^2/s, c0 = {} m/s, Stokes layer {:.5} m",
        a / dx,
        case.amplitude,
        std::f64::consts::PI * case.amplitude / a,
        case.frequency,
        params.nu,
        params.sound_speed,
        (2.0 * params.nu / case.omega()).sqrt()
    );
    let wall = std::time::Instant::now();
    let records = case.run(&params, periods, |p, fit| {
        println!(
            "period {p}: k_a {:.4}, k_d {:.4}, {:.0} s wall",
            fit.total.added_mass,
            fit.total.damping,
            wall.elapsed().as_secs_f64()
        );
    })?;
    let mut file = std::io::BufWriter::new(std::fs::File::create(out)?);
    writeln!(file, "t,x,u,fx,fy,fx_viscous")?;
    for r in &records {
        writeln!(
            file,
            "{:.6},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e}",
            r.t, r.x, r.u, r.force[0], r.force[1], r.force_x_viscous
        )?;
    }
    file.flush()?;
    let per_period = case.windows_per_period()?;
    let fit = case.fit(&records[2 * per_period..], params.rho0);
    println!(
        "periods 2..{} ({} windows):",
        periods - 1,
        records.len() - 2 * per_period
    );
    let line = |name: &str, c: Coefficients| {
        println!(
            "{name}: k_a {:.4}, k_d {:.4} (mean force {:.3e} N/m)",
            c.added_mass, c.damping, c.mean_force
        )
    };
    line("total", fit.total);
    line("pressure part", fit.pressure);
    line("viscous part", fit.viscous);
    Ok(())
}

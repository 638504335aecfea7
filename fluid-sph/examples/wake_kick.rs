//! `cargo run --release -p fluid-sph --example wake_kick -- CASE.toml END_TIME KICK_TIME KICK_SPEED OUT.csv [KEY=VALUE]...`:
//! a fluid-only run that, once at `KICK_TIME`, adds an antisymmetric transverse velocity
//! v_y += A exp(−|x − x_0|²/σ²) (A = `KICK_SPEED` m/s, x_0 one diameter behind the plate tip
//! on the plate's line, σ = D/2) to the fluid particles, then writes `t, drag, lift` (the
//! time-weighted mean over each 0.5 ms interval of the force on the tracked bodies, N/m) to
//! OUT.csv. A diagnostic for whether the wake is unstable (the kick grows into shedding) or
//! damped (it decays). `WAKE_KICK_ANTUONO=1` switches the density diffusion to Antuono's form.

use fluid_sph::{FluidSolver, Scene, from_case};
use std::io::Write;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let a: Vec<String> = std::env::args().skip(1).collect();
    if a.len() < 5 {
        return Err("usage: CASE END_TIME KICK_TIME KICK_SPEED OUT.csv [KEY=VALUE]...".into());
    }
    let case = fsi_cases::Case::load(std::path::Path::new(&a[0]), &a[5..])?;
    let (end, t_kick, amp): (f64, f64, f64) = (a[1].parse()?, a[2].parse()?, a[3].parse()?);
    let geom = from_case::geometry_from_case(&case)?;
    let mut params = from_case::params_from_case(&case)?;
    params.threads = 1;
    // WAKE_KICK_ANTUONO=1: the Antuono et al. (2010) correction of the density diffusion
    if std::env::var("WAKE_KICK_ANTUONO").is_ok_and(|v| v == "1")
        && let fluid_sph::params::DensityDiffusion::MolteniColagrossi { delta } =
            params.density_diffusion
    {
        params.density_diffusion = fluid_sph::params::DensityDiffusion::Antuono { delta };
    }
    let (x0, y0, sigma) = match (geom.cylinder, geom.plate) {
        (Some(c), Some(p)) => (
            c.centre[0] + c.radius + p.length + 2.0 * c.radius,
            c.centre[1] + p.y_offset,
            c.radius,
        ),
        (Some(c), None) => (c.centre[0] + 3.0 * c.radius, c.centre[1], c.radius),
        _ => return Err("the case has no cylinder".into()),
    };
    let mut fluid = FluidSolver::new(Scene::channel(&geom, &params)?, params)?;
    let mut out = std::io::BufWriter::new(std::fs::File::create(&a[4])?);
    writeln!(out, "t,drag,lift")?;
    let interval = 5e-4;
    let (mut acc, mut dur, mut next) = ([0.0; 2], 0.0, interval);
    let mut kicked = false;
    let wall = std::time::Instant::now();
    while fluid.time() < end {
        if !kicked && fluid.time() >= t_kick {
            kicked = true;
            let pos = fluid.state().pos.clone();
            for (v, p) in fluid.velocities_mut().iter_mut().zip(&pos) {
                let r2 = (p[0] - x0).powi(2) + (p[1] - y0).powi(2);
                v[1] += amp * (-r2 / (sigma * sigma)).exp();
            }
        }
        let info = fluid.step()?;
        let f = fluid.tracked_force();
        acc[0] += f[0] * info.dt;
        acc[1] += f[1] * info.dt;
        dur += info.dt;
        if info.t >= next {
            writeln!(out, "{:.6},{:.4},{:.4}", info.t, acc[0] / dur, acc[1] / dur)?;
            (acc, dur) = ([0.0; 2], 0.0);
            while next <= info.t {
                next += interval;
            }
            if fluid.steps() % 2000 < 3 {
                out.flush()?;
                eprintln!(
                    "t = {:.3} s, {} steps, {:.0} s",
                    info.t,
                    fluid.steps(),
                    wall.elapsed().as_secs_f64()
                );
            }
        }
    }
    out.flush()?;
    Ok(())
}

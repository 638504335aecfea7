//! `cargo run --release -p fluid-sph --example taylor_couette -- DX [END_TIME] [inner|outer] [FIELD:=JSON]...`:
//! circular Couette flow between an inner cylinder of radius R1 = 0.05 m (the Turek–Hron
//! cylinder's) and an outer cylinder of radius R2 = 0.1 m, one turning with a surface speed of
//! 1 m/s (`outer`, the default: the inner cylinder is fixed, like the Turek–Hron one; `inner`:
//! the inner one turns), both walls of dummy particles in concentric rings as the channel's
//! cylinder has them. It measures how well the wall model transmits a shear stress through a
//! curved no-slip wall: the torque per unit length on each cylinder against the exact steady
//! value (the steady circular solution, which holds as long as the flow stays circular), with
//! Ω1, Ω2 the angular velocities,
//!
//!   |T| = 4π μ |B|,   u_θ(r) = A r + B / r,
//!   A = (Ω2 R2² − Ω1 R1²) / (R2² − R1²),  B = (Ω1 − Ω2) R1² R2² / (R2² − R1²).
//!
//! ν = 0.01 m²/s (Re = 1 m/s × (R2 − R1)/ν = 5) unless `nu:=…`; ρ0 = 1000 kg/m³, c0 = 10 m/s.
//! The fluid starts from the exact velocity field at uniform density; the turning body is driven
//! (positions fixed, velocities the surface speed along the tangent at each ring particle,
//! accelerations −Ω² r). `FIELD:=JSON` sets any field of
//! [`FluidParams`] by its serde name (`FluidParams::with_overrides`).
//!
//! Prints, per 0.1 s span, the torques on both cylinders (the tangential parts of their
//! boundary particles' forces times the radius, averaged over the span's steps) relative to the
//! exact value, and at the end the mean over the second half of the run and the velocity
//! profile error in bins of Δx. Compare the fixed wall's torque with the exact one. The turning
//! wall's differs from it by 2π μ U R (2.5 × on a turning outer wall, 0.625 × on a turning
//! inner one), because Morris' μ∇²u transmits the traction μ ∂u_θ/∂r through a wall where the
//! shear stress is μ r ∂(u_θ/r)/∂r; compare it with T ± 2π μ U R (fluid-sph/docs/validation.md,
//! "The turning wall's torque is the Laplacian's traction").

use fluid_sph::FluidSolver;
use fluid_sph::coupling::BodyKinematics;
use fluid_sph::params::FluidParams;
use fluid_sph::scene::{AnnulusWall, Scene};

const R1: f64 = 0.05;
const R2: f64 = 0.1;
/// Surface speed of the turning cylinder [m/s].
const U_WALL: f64 = 1.0;

/// (A, B) of u_θ = A r + B/r for the angular velocities (Ω1, Ω2).
fn couette(omega: [f64; 2]) -> (f64, f64) {
    let d = R2 * R2 - R1 * R1;
    (
        (omega[1] * R2 * R2 - omega[0] * R1 * R1) / d,
        (omega[0] - omega[1]) * R1 * R1 * R2 * R2 / d,
    )
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let dx: f64 = args
        .first()
        .ok_or("usage: DX [END_TIME] [FIELD:=JSON]...")?
        .parse()?;
    let plain: Vec<&String> = args[1..].iter().filter(|s| !s.contains(":=")).collect();
    let end: f64 = match plain.first() {
        Some(s) => s.parse()?,
        None => 1.0,
    };
    let turning = plain.get(1).map_or("outer", |s| s.as_str());
    let omega = match turning {
        "outer" => [0.0, U_WALL / R2],
        "inner" => [U_WALL / R1, 0.0],
        other => {
            return Err(format!("`{other}`: the turning cylinder is `inner` or `outer`").into());
        }
    };
    let (coef_a, coef_b) = couette(omega);
    let exact_u_theta = |r: f64| coef_a * r + coef_b / r;
    let u_wall = U_WALL;
    let overrides: Vec<&String> = args.iter().filter(|s| s.contains(":=")).collect();
    let params = FluidParams {
        dx,
        nu: 0.01,
        u_ref: u_wall,
        sound_speed: 10.0 * u_wall,
        threads: 1,
        ..FluidParams::default()
    }
    .with_overrides(&overrides)?;
    eprintln!("{}", serde_json::to_string(&params)?);
    let wall = if turning == "inner" {
        AnnulusWall::Inner
    } else {
        AnnulusWall::Outer
    };
    let mut scene = Scene::annulus(R1, R2, wall, &params)?;
    let c = [
        scene.box_origin[0] + 0.5 * scene.box_extent[0],
        scene.box_origin[1] + 0.5 * scene.box_extent[1],
    ];
    for (p, v) in scene.pos.iter().zip(scene.vel.iter_mut()) {
        let r = (p[0] - c[0]).hypot(p[1] - c[1]);
        let u = exact_u_theta(r);
        *v = [-u * (p[1] - c[1]) / r, u * (p[0] - c[0]) / r];
    }
    let n_fluid = scene.pos.len();
    let mut fluid = FluidSolver::new(scene, params.clone())?;
    let driven = fluid.body_index(turning).ok_or("no turning body")?;
    let spin = if turning == "inner" {
        omega[0]
    } else {
        omega[1]
    };
    let points = fluid.interface_points(driven)?;
    let rel: Vec<[f64; 2]> = points
        .iter()
        .map(|q| [q.x[0] - c[0], q.x[1] - c[1]])
        .collect();
    let kin = BodyKinematics {
        pos: points.iter().map(|q| q.x).collect(),
        // the surface speed along the tangent at each dummy particle: the mirrored no-slip
        // velocity 2 v_k − v_i is the mirror image about the wall surface, so v_k must be the
        // surface velocity (with the rigid-body velocity Ω × r_k of the rings the jump would
        // double the rotation's own velocity differences)
        vel: rel
            .iter()
            .map(|r| {
                let s = U_WALL / r[0].hypot(r[1]);
                [-s * r[1], s * r[0]]
            })
            .collect(),
        acc: rel
            .iter()
            .map(|r| [-spin * spin * r[0], -spin * spin * r[1]])
            .collect(),
    };
    let mu = params.rho0 * params.nu;
    let exact = 4.0 * std::f64::consts::PI * mu * coef_b.abs();
    println!(
        "taylor_couette: dx = {dx} m (R1/dx = {:.0}), {n_fluid} fluid particles, nu = {} m^2/s, \
         exact torque {exact:.5} N m/m",
        R1 / dx,
        params.nu
    );
    fluid.set_body_kinematics(driven, 0.0, kin.clone(), end, kin)?;
    // The shear stress acts on the surface: each body's torque is the tangential part of its
    // boundary particles' forces times its radius (with the particles' own lever arms the
    // non-central viscous pair force would lose the torque of its offset, ≈ (R − depth)/r_i on
    // the inner cylinder). Averaged over every step of each 0.1 s span.
    let tangential = |x: [f64; 2], f: [f64; 2]| {
        let (rx, ry) = (x[0] - c[0], x[1] - c[1]);
        (rx * f[1] - ry * f[0]) / rx.hypot(ry)
    };
    let inner = fluid.body_index("inner").ok_or("no inner body")? as u16;
    let span = 0.1;
    let (mut span_sum, mut span_steps, mut span_end) = ([0.0; 2], 0, span);
    let (mut half_sum, mut half_steps) = ([0.0; 2], 0);
    let wall = std::time::Instant::now();
    while fluid.time() < end - 1e-9 {
        fluid.step()?;
        let st = fluid.state();
        let mut torque = [0.0; 2]; // [inner, outer]
        for ((x, f), b) in st.wall_pos.iter().zip(&st.wall_force).zip(&st.wall_body) {
            if *b == inner {
                torque[0] += R1 * tangential(*x, *f);
            } else {
                torque[1] += R2 * tangential(*x, *f);
            }
        }
        for q in 0..2 {
            span_sum[q] += torque[q].abs();
            if fluid.time() > 0.5 * end {
                half_sum[q] += torque[q].abs();
            }
        }
        span_steps += 1;
        if fluid.time() > 0.5 * end {
            half_steps += 1;
        }
        if fluid.time() >= span_end - 1e-9 || fluid.time() >= end - 1e-9 {
            let m = [
                span_sum[0] / span_steps as f64,
                span_sum[1] / span_steps as f64,
            ];
            println!(
                "t = {:.2} s: torque on the inner cylinder {:.5} ({:+.2} % of exact), on the \
                 outer {:.5} ({:+.2} %), {span_steps} steps, {:.0} s wall",
                fluid.time(),
                m[0],
                100.0 * (m[0] / exact - 1.0),
                m[1],
                100.0 * (m[1] / exact - 1.0),
                wall.elapsed().as_secs_f64()
            );
            (span_sum, span_steps) = ([0.0; 2], 0);
            span_end += span;
        }
    }
    let k = half_steps.max(1) as f64;
    let (mean_in, mean_out) = (half_sum[0] / k, half_sum[1] / k);
    println!(
        "mean over the second half: torque on the inner cylinder {mean_in:.5} N m/m ({:+.3} % of \
         exact), on the outer {mean_out:.5} ({:+.3} %)",
        100.0 * (mean_in / exact - 1.0),
        100.0 * (mean_out / exact - 1.0)
    );
    // velocity profile in radial bins of Δx
    let nb = ((R2 - R1) / dx).round() as usize;
    let mut bins = vec![(0.0, 0usize); nb];
    for (p, v) in fluid.state().pos.iter().zip(&fluid.state().vel) {
        let (x, y) = (p[0] - c[0], p[1] - c[1]);
        let r = x.hypot(y);
        let b = (((r - R1) / dx).floor().max(0.0) as usize).min(nb - 1);
        bins[b].0 += (-v[0] * y + v[1] * x) / r;
        bins[b].1 += 1;
    }
    for (b, (s, n)) in bins.iter().enumerate() {
        let r = R1 + (b as f64 + 0.5) * dx;
        let u = s / (*n).max(1) as f64;
        println!(
            "r - R1 = {:.4} m: u_theta {u:.5} m/s, exact {:.5} ({:+.2} % of the wall speed)",
            r - R1,
            exact_u_theta(r),
            100.0 * (u - exact_u_theta(r)) / u_wall
        );
    }
    Ok(())
}

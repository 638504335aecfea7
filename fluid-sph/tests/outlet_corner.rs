//! Outlet corners: fluid particles beside a channel wall at the outflow buffer must be held off
//! the wall as well as anywhere else (two coupled FSI2 runs and a CFD3 run stopped with a fluid
//! particle on a channel wall within one spacing of the outlet).

use fluid_sph::geometry::{ChannelEnds, ChannelGeometry, ParabolicInflow};
use fluid_sph::params::FluidParams;
use fluid_sph::scene::ParticleKind;
use fluid_sph::{FluidSolver, Scene};

fn channel(length: f64, height: f64, mean: f64, ramp: f64) -> FluidSolver {
    let params = FluidParams {
        dx: 0.01,
        nu: 1e-3,
        u_ref: 1.5 * mean,
        sound_speed: 15.0 * mean,
        cfl_acoustic: 0.6,
        ..FluidParams::default()
    };
    let geom = ChannelGeometry {
        length,
        height,
        cylinder: None,
        plate: None,
        ends: ChannelEnds::Open(ParabolicInflow {
            mean,
            y0: 0.0,
            height,
            ramp_time: ramp,
        }),
    };
    FluidSolver::new(Scene::channel(&geom, &params).unwrap(), params).unwrap()
}

/// Smallest wall distance of a fluid particle with x in `[x0, x1)`, in units of Δx.
fn min_gap(s: &FluidSolver, height: f64, x0: f64, x1: f64) -> f64 {
    let st = s.state();
    let dx = s.params().dx;
    (0..st.pos.len())
        .filter(|&i| st.kind[i] == ParticleKind::Fluid)
        .filter(|&i| st.pos[i][0] >= x0 && st.pos[i][0] < x1)
        .map(|i| st.pos[i][1].min(height - st.pos[i][1]) / dx)
        .fold(f64::INFINITY, f64::min)
}

/// A 0.5 × 0.2 m open channel (Δx = 0.01, Ū = 1 m/s, Re = 200) for 1.5 s: the fluid
/// particles within 3Δx of the outlet (and of the inlet) come no closer than 0.25 Δx to a wall
/// (the interior reaches ~0.31 Δx). Before the outflow extrapolation saw the no-slip walls and
/// the shifting reached the outlet, the outlet corner reached 0.09 Δx.
#[test]
fn outlet_corner_particles_stay_off_the_walls() {
    let (length, height) = (0.5, 0.2);
    let mut s = channel(length, height, 1.0, 0.2);
    let dx = s.params().dx;
    let (mut outlet, mut inlet, mut interior) = (f64::INFINITY, f64::INFINITY, f64::INFINITY);
    while s.time() < 1.5 {
        s.step().unwrap();
        outlet = outlet.min(min_gap(&s, height, length - 3.0 * dx, length));
        inlet = inlet.min(min_gap(&s, height, 0.0, 3.0 * dx));
        interior = interior.min(min_gap(&s, height, 0.1, length - 0.1));
    }
    eprintln!(
        "min wall gap / dx: outlet corner {outlet:.3}, inlet corner {inlet:.3}, interior {interior:.3}"
    );
    assert!(
        outlet > 0.25,
        "outlet-corner gap {outlet:.3} dx (interior {interior:.3} dx)"
    );
    assert!(
        inlet > 0.25,
        "inlet-corner gap {inlet:.3} dx (interior {interior:.3} dx)"
    );
}

/// The outflow buffer's streamwise velocity is extrapolated with the no-slip walls: on a
/// Poiseuille profile the buffer row next to the wall gets the profile's speed there within
/// 10 % (the fluid-only Shepard mean gave +50 %: that row ran away from the fluid and opened a
/// gap in the outlet corner).
#[test]
fn outflow_extrapolation_sees_the_no_slip_wall() {
    let (length, height) = (0.3, 0.2);
    let mut s = channel(length, height, 1.0, 0.0);
    let dx = s.params().dx;
    let u = |y: f64| 1.5 * 4.0 * y * (height - y) / (height * height);
    let pos = s.state().pos.clone();
    for (v, p) in s.velocities_mut().iter_mut().zip(&pos) {
        *v = [u(p[1]), 0.0];
    }
    s.step_dt(1e-7).unwrap();
    let st = s.state();
    let mut worst: f64 = 0.0;
    for i in 0..st.pos.len() {
        let y = st.pos[i][1];
        if st.kind[i] == ParticleKind::Outflow && (y < dx || y > height - dx) {
            let err = st.vel[i][0] / u(y) - 1.0;
            worst = if err.abs() > worst.abs() { err } else { worst };
        }
    }
    eprintln!("first buffer row: worst relative speed error {worst:+.3}");
    assert!(
        worst.abs() < 0.1,
        "first-row outflow speed off by {worst:+.3}"
    );
}

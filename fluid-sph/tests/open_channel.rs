//! Open boundaries: parabolic inflow buffer and free outlet on an empty channel.

use fluid_sph::geometry::{ChannelEnds, ChannelGeometry, ParabolicInflow};
use fluid_sph::params::FluidParams;
use fluid_sph::{FluidSolver, Scene};

/// After the flow has developed, the mass leaving through the outlet over a time window equals
/// the mass entering through the inlet within 2 %, the inlet rate equals the prescribed flux
/// ρ0 Ū H within 1 % (midpoint rule over 10 rows: +0.5 %), and the fluid mass between the
/// interfaces stays within 1 %.
#[test]
fn inflow_outflow_mass_balance() {
    let (length, height, mean) = (0.4, 0.1, 1.0);
    let params = FluidParams {
        dx: 0.01,
        nu: 0.01,
        u_ref: 1.5 * mean,
        sound_speed: 15.0 * mean,
        ..FluidParams::default()
    };
    let inflow = ParabolicInflow {
        mean,
        y0: 0.0,
        height,
        ramp_time: 0.1,
    };
    let geom = ChannelGeometry {
        length,
        height,
        cylinder: None,
        plate: None,
        ends: ChannelEnds::Open(inflow),
    };
    let scene = Scene::channel(&geom, &params).unwrap();
    let mut s = FluidSolver::new(scene, params.clone()).unwrap();
    s.advance_to(0.6).unwrap();
    let (in0, out0, m0) = (
        s.state().mass_through_inlet,
        s.state().mass_through_outlet,
        s.fluid_mass(),
    );
    let t0 = s.time();
    s.advance_to(1.0).unwrap();
    let st = s.state();
    let dm_in = st.mass_through_inlet - in0;
    let dm_out = st.mass_through_outlet - out0;
    let prescribed = params.rho0 * mean * height * (s.time() - t0);
    eprintln!(
        "in {dm_in:.3} out {dm_out:.3} prescribed {prescribed:.3} mass {m0:.3} -> {:.3}, backflow {}",
        s.fluid_mass(),
        st.mass_backflow
    );
    assert!(
        (dm_in / prescribed - 1.0).abs() < 0.01,
        "inlet {dm_in} vs {prescribed}"
    );
    assert!(
        (dm_out / dm_in - 1.0).abs() < 0.02,
        "outlet {dm_out} vs inlet {dm_in}"
    );
    assert!((s.fluid_mass() / m0 - 1.0).abs() < 0.01);
    assert_eq!(st.mass_backflow, 0.0);
}

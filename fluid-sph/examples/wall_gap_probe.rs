//! `cargo run --release -p fluid-sph --example wall_gap_probe -- CASE.toml END_TIME [KEY=VALUE]...`:
//! steps a fluid-only case and prints, every 200 steps and whenever a new minimum occurs, the
//! smallest distance of a fluid particle to the channel walls in three zones (inlet x < 0.1 m,
//! outlet x > L − 0.1 m, elsewhere), with that particle's state. A diagnostic for the
//! outlet-corner escapes (particles pressed onto a wall).

use fluid_sph::scene::ParticleKind;
use fluid_sph::{FluidSolver, Scene, from_case};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let case_path = args.first().ok_or("usage: CASE END_TIME [KEY=VALUE]...")?;
    let end: f64 = args.get(1).ok_or("END_TIME missing")?.parse()?;
    let case = fsi_cases::Case::load(std::path::Path::new(case_path), &args[2..])?;
    let geom = from_case::geometry_from_case(&case)?;
    let mut params = from_case::params_from_case(&case)?;
    params.threads = 1;
    let mut fluid = FluidSolver::new(Scene::channel(&geom, &params)?, params.clone())?;
    let (len, hgt) = (geom.length, geom.height);
    let mut best = [f64::INFINITY; 3];
    let mut dumps = 0;
    while fluid.time() < end {
        let r = fluid.step();
        let st = fluid.state();
        let mut zone_min = [(f64::INFINITY, usize::MAX); 3];
        for i in 0..st.pos.len() {
            if st.kind[i] != ParticleKind::Fluid {
                continue;
            }
            let [x, y] = st.pos[i];
            let d = y.min(hgt - y);
            let z = if x < 0.1 {
                0
            } else if x > len - 0.1 {
                1
            } else {
                2
            };
            if d < zone_min[z].0 {
                zone_min[z] = (d, i);
            }
        }
        let report = st.step % 200 == 0 || r.is_err();
        for (z, &(d, i)) in zone_min.iter().enumerate() {
            if i == usize::MAX {
                continue;
            }
            let new_min = d < best[z] - 0.02 * params.dx;
            if new_min {
                best[z] = d;
            }
            if report || new_min {
                let p = fluid.pressure_of(st.rho[i]);
                println!(
                    "t {:.5} step {} zone {} gap/dx {:.4} x {:.5} y {:.5} v ({:.4}, {:.4}) p {:.1} rho {:.4}",
                    st.t,
                    st.step,
                    ["inlet", "outlet", "interior"][z],
                    d / params.dx,
                    st.pos[i][0],
                    st.pos[i][1],
                    st.vel[i][0],
                    st.vel[i][1],
                    p,
                    st.rho[i]
                );
            }
        }
        let (d, i) = zone_min[1];
        if i != usize::MAX && d < 0.1 * params.dx && dumps < 3 {
            dumps += 1;
            let c = st.pos[i];
            println!(
                "neighbourhood of outlet particle {i} at ({:.5}, {:.5}):",
                c[0], c[1]
            );
            for j in 0..st.pos.len() {
                let q = st.pos[j];
                if (q[0] - c[0]).abs() < 3.0 * params.dx && (q[1] - c[1]).abs() < 3.0 * params.dx {
                    println!(
                        "  {:?} dx/dx {:+.3} dy/dx {:+.3} v ({:+.4}, {:+.4}) p {:+.1} dv/dt? drho {:+.1}",
                        st.kind[j],
                        (q[0] - c[0]) / params.dx,
                        (q[1] - c[1]) / params.dx,
                        st.vel[j][0],
                        st.vel[j][1],
                        fluid.pressure_of(st.rho[j]),
                        st.drho[j]
                    );
                }
            }
        }
        if let Err(e) = r {
            println!("error: {e}");
            break;
        }
    }
    Ok(())
}

//! The TLSPH plate against the FEM plate in the linear regime: CSM1 geometry and material
//! under a 100× smaller gravity (g = 0.02 m/s², tip deflection ≈ 0.7 mm), both solved
//! statically (TLSPH by dynamic relaxation, FEM Q2 140 × 4 by Newton), centreline deflection
//! compared at every FEM node that coincides with a TLSPH particle. A constant
//! `(u_sph − u_fem)/(x − x_root)` far from the root is a rigid extra rotation of the root.
//!
//! ```text
//! cargo run --release -p fluid-sph --example tlsph_vs_fem -- 9 0.1 1.3
//! ```
//! (arguments: particles across, hourglass α, h/Δx)

use anyhow::{Context, Result, anyhow};
use fluid_sph::total_lagrangian::dynamic_relaxation::relax;
use fluid_sph::total_lagrangian::velocity_verlet::{PlateState, VelocityVerlet};
use fluid_sph::total_lagrangian::{SphSolidParams, TlsphPlate};
use solid_fem::model::PlateModel;
use solid_fem::params::{FemParams, MeshParams};
use solid_fem::static_solve::{solve_static, static_workspace};

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let arg = |i: usize, d: f64| args.get(i).and_then(|s| s.parse().ok()).unwrap_or(d);
    let n = arg(1, 9.0) as usize;
    let g = 0.02;
    let mut p = SphSolidParams::csm3();
    p.discretisation.particles_across = n;
    p.hourglass.alpha = arg(2, p.hourglass.alpha);
    p.discretisation.h_over_dx = arg(3, p.discretisation.h_over_dx);
    p.relaxation.tolerance = 1e-5;
    p.material.gravity = [0.0, -g];
    let plate = TlsphPlate::new(&p)?;
    let mut st = PlateState::at_rest(&plate);
    let mut vv = VelocityVerlet::new(&plate);
    relax(
        &plate,
        &mut vv,
        &mut st,
        plate.body_forces(),
        &p.relaxation,
        0.01,
    )?;

    let mut fp = FemParams::csm1();
    fp.solid.gravity = [0.0, -g];
    fp.mesh = MeshParams::new(140, 4);
    let model = PlateModel::new(&fp).map_err(|e| anyhow!("{e}"))?;
    let mut ws = static_workspace(&model).map_err(|e| anyhow!("{e}"))?;
    let fem = solve_static(&model, None, &fp.statics, &fp.newton, &mut ws)
        .map_err(|e| anyhow!("{e}"))
        .context("FEM static solve")?;

    let x0 = plate.reference_positions();
    let root = p.geometry.root_x();
    let mut rows = Vec::new();
    for (k, node) in model.mesh().nodes.iter().enumerate() {
        if (node[1] - p.geometry.centreline_y()).abs() > 1e-12 || node[0] <= root + 1e-9 {
            continue;
        }
        let Some(a) = (0..plate.n_free())
            .find(|&a| (x0[a][0] - node[0]).abs() < 1e-9 && (x0[a][1] - node[1]).abs() < 1e-9)
        else {
            continue;
        };
        let (us, uf) = (st.u[a], [fem.u[2 * k], fem.u[2 * k + 1]]);
        rows.push((
            node[0],
            format!(
                "x = {:.4}: u_y sph {:+.5e} fem {:+.5e} ratio {:.4} | (u_sph − u_fem)/(x − x_root) = {:+.3e} | u_x ratio {:.4}",
                node[0],
                us[1],
                uf[1],
                us[1] / uf[1],
                (us[1] - uf[1]) / (node[0] - root),
                us[0] / uf[0]
            ),
        ));
    }
    rows.sort_by(|a, b| a.0.total_cmp(&b.0));
    println!(
        "TLSPH {n} across (h/dx = {}, alpha = {}) vs FEM Q2 140 x 4, g = {g} m/s^2",
        p.discretisation.h_over_dx, p.hourglass.alpha
    );
    for (x, r) in rows {
        let k = ((x - root) / 0.025).round();
        if ((x - root) - k * 0.025).abs() < 1e-9 || x < root + 0.0101 {
            println!("{r}");
        }
    }
    Ok(())
}

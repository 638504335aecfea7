//! Mesh-convergence study of CSM1 and CSM2 (static): point-A displacement against the
//! Featflow reference for a list of `nx × ny` meshes.
//!
//! `cargo run --release -p solid-fem --example mesh_study [-- NXxNY ...]`

use std::time::Instant;

use solid_fem::{FemParams, PlateModel, solve_static, static_workspace};

const CSM1_REF: [f64; 2] = [-7.187e-3, -66.10e-3];
const CSM2_REF: [f64; 2] = [-0.469e-3, -16.97e-3];

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let meshes: Vec<(usize, usize)> = if args.is_empty() {
        vec![
            (10, 1),
            (20, 1),
            (20, 2),
            (30, 2),
            (40, 1),
            (40, 2),
            (40, 4),
            (60, 2),
            (80, 2),
            (80, 4),
            (120, 4),
            (160, 8),
            (320, 16),
        ]
    } else {
        args.iter()
            .map(|a| {
                let (x, y) = a.split_once('x').ok_or("mesh as NXxNY")?;
                Ok((x.parse()?, y.parse()?))
            })
            .collect::<Result<_, Box<dyn std::error::Error>>>()?
    };
    println!(
        "| nx × ny | dofs | CSM1 u_x [mm] | err | CSM1 u_y [mm] | err | CSM2 u_x [mm] | err | CSM2 u_y [mm] | err | Newton/step | wall [s] |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
    for (nx, ny) in meshes {
        let start = Instant::now();
        let mut row = format!("| {nx} × {ny} |");
        let mut iterations = Vec::new();
        for (params, reference) in [(FemParams::csm1(), CSM1_REF), (FemParams::csm2(), CSM2_REF)] {
            let params = params.with_mesh(nx, ny);
            let model = PlateModel::new(&params)?;
            if reference == CSM1_REF {
                row += &format!(" {} |", model.n_free());
            }
            let mut ws = static_workspace(&model)?;
            let sol = solve_static(&model, None, &params.statics, &params.newton, &mut ws)?;
            let a = model.point_a(&sol.u);
            for d in 0..2 {
                row += &format!(
                    " {:.4} | {:+.2} % |",
                    a[d] * 1e3,
                    100.0 * (a[d] - reference[d]) / reference[d]
                );
            }
            iterations.extend(sol.report.newton_iterations);
        }
        let mean = iterations.iter().sum::<usize>() as f64 / iterations.len() as f64;
        row += &format!(" {mean:.2} | {:.2} |", start.elapsed().as_secs_f64());
        println!("{row}");
    }
    Ok(())
}

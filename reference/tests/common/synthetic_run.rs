//! A synthetic run directory with snapshots for the picture tests (shared by
//! `reference/tests/pictures.rs` and `tests/tests/pictures.rs` through `#[path]`).

#![allow(dead_code)]

use fsi_reference::{ProbeRow, RunDir};
use std::f64::consts::PI;
use std::path::Path;

pub const CASE: &str = "name = \"fsi2\"\n[channel]\nlength = 1.0\nheight = 0.41\n[cylinder]\ncentre = [0.2, 0.2]\nradius = 0.05\n[fluid]\ndx = 0.01\nh_over_dx = 1.3\n";

/// A `.vtp` as fluid-sph writes it (appended raw, UInt64 headers) with `vorticity`.
pub fn write_vtp(path: &Path, points: &[[f64; 2]], vorticity: &[f64]) {
    let blocks: Vec<Vec<u8>> = vec![
        vorticity.iter().flat_map(|v| v.to_le_bytes()).collect(),
        points
            .iter()
            .flat_map(|p| [p[0], p[1], 0.0])
            .flat_map(|v| v.to_le_bytes())
            .collect(),
    ];
    let n = points.len();
    let o1 = 8 + blocks[0].len();
    let mut s = format!(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n<PolyData>\n<Piece NumberOfPoints=\"{n}\">\n<PointData>\n<DataArray type=\"Float64\" Name=\"vorticity\" NumberOfComponents=\"1\" format=\"appended\" offset=\"0\"/>\n</PointData>\n<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"appended\" offset=\"{o1}\"/>\n</Points>\n</Piece>\n</PolyData>\n<AppendedData encoding=\"raw\">\n_"
    )
    .into_bytes();
    for b in &blocks {
        s.extend_from_slice(&(b.len() as u64).to_le_bytes());
        s.extend_from_slice(b);
    }
    s.extend_from_slice(b"\n</AppendedData>\n</VTKFile>\n");
    std::fs::write(path, s).unwrap();
}

/// A one-element Q2 plate `.vtu` (ASCII, VTK type 28) on [0.25, 0.6] × [0.19, 0.21] with
/// σ11 = 10⁶ (y − 0.2) Pa (±10 kPa at the faces).
pub fn write_vtu(path: &Path) {
    let (xa, xb, ya, yb) = (0.25, 0.6, 0.19, 0.21);
    let xm = 0.5 * (xa + xb);
    let nodes = [
        (xa, ya),
        (xb, ya),
        (xb, yb),
        (xa, yb),
        (xm, ya),
        (xb, 0.2),
        (xm, yb),
        (xa, 0.2),
        (xm, 0.2),
    ];
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n<UnstructuredGrid>\n<Piece NumberOfPoints=\"9\" NumberOfCells=\"1\">\n<PointData>\n<DataArray type=\"Float64\" Name=\"sigma_xx\" format=\"ascii\">\n",
    );
    for (_, y) in nodes {
        s.push_str(&format!("{:e}\n", 1e6 * (y - 0.2)));
    }
    s.push_str("</DataArray>\n</PointData>\n<Points>\n<DataArray type=\"Float64\" Name=\"Points\" NumberOfComponents=\"3\" format=\"ascii\">\n");
    for (x, y) in nodes {
        s.push_str(&format!("{x:e} {y:e} 0\n"));
    }
    s.push_str("</DataArray>\n</Points>\n<Cells>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">0 1 2 3 4 5 6 7 8</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">9</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">28</DataArray>\n</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n");
    std::fs::write(path, s).unwrap();
}

/// Particles on a Δx = 0.01 lattice in the channel, outside the cylinder and the plate:
/// ω = +50 1/s for x < 0.5, −50 1/s beyond.
pub fn particles() -> (Vec<[f64; 2]>, Vec<f64>) {
    let mut pts = Vec::new();
    for i in 0..100 {
        for j in 0..41 {
            let (x, y) = (0.005 + 0.01 * i as f64, 0.005 + 0.01 * j as f64);
            let in_cyl = (x - 0.2).hypot(y - 0.2) < 0.05;
            let in_plate = (0.24..=0.6).contains(&x) && (0.19..=0.21).contains(&y);
            if !in_cyl && !in_plate {
                pts.push([x, y]);
            }
        }
    }
    let w = pts
        .iter()
        .map(|p| if p[0] < 0.5 { 50.0 } else { -50.0 })
        .collect();
    (pts, w)
}

/// A periodic FSI2-like run of 2.4 s with snapshots every 0.05 s.
pub fn synthetic_run(dir: &Path) {
    let rd = RunDir::create(dir).unwrap();
    rd.write_case(CASE).unwrap();
    let mut w = rd.probe_writer(&[]).unwrap();
    for k in 1..=2400 {
        let t = k as f64 * 1e-3;
        let ph = 2.0 * PI * 2.0 * t;
        w.write(
            &ProbeRow {
                t,
                ux_a: Some(-0.01 + 0.01 * (2.0 * ph).cos()),
                uy_a: Some(0.08 * ph.sin()),
                drag: Some(200.0 + 70.0 * (2.0 * ph).sin()),
                lift: Some(240.0 * ph.sin()),
            },
            &[],
        )
        .unwrap();
    }
    drop(w);
    let vtk = dir.join("vtk");
    std::fs::create_dir_all(&vtk).unwrap();
    let (pts, vort) = particles();
    let mut fluid = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n",
    );
    let mut plate = fluid.clone();
    for k in 0..=48 {
        let t = k as f64 * 0.05;
        write_vtp(&vtk.join(format!("fluid_{k:06}.vtp")), &pts, &vort);
        write_vtu(&vtk.join(format!("plate_{k:06}.vtu")));
        fluid.push_str(&format!(
            "<DataSet timestep=\"{t:?}\" group=\"\" part=\"0\" file=\"fluid_{k:06}.vtp\"/>\n"
        ));
        plate.push_str(&format!(
            "<DataSet timestep=\"{t:?}\" group=\"\" part=\"0\" file=\"plate_{k:06}.vtu\"/>\n"
        ));
    }
    for (name, text) in [("fluid.pvd", fluid), ("plate.pvd", plate)] {
        std::fs::write(vtk.join(name), text + "</Collection>\n</VTKFile>\n").unwrap();
    }
}

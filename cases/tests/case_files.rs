//! The shipped case files: they load, they are of the right kind, their derived numbers match
//! the benchmark, and they round-trip through `to_toml_string`.

use std::path::PathBuf;

use fsi_cases::{
    Case, CaseKind, PlateModel, TUREK_HRON_CASES, bundled_case_path, bundled_cases_dir, fnv1a64,
};

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * b.abs().max(1.0)
}

fn assert_close(what: &str, got: Option<f64>, want: f64) {
    let got = got.unwrap_or_else(|| panic!("{what} missing"));
    assert!(close(got, want), "{what}: got {got}, want {want}");
}

/// Every `*.toml` under `cases/` (except Cargo.toml) and `cases/examples/`.
fn case_files() -> Vec<PathBuf> {
    let mut files = Vec::new();
    for dir in [
        bundled_cases_dir().to_path_buf(),
        bundled_cases_dir().join("examples"),
    ] {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            let is_case = path.extension().is_some_and(|e| e == "toml")
                && path.file_name().is_some_and(|n| n != "Cargo.toml");
            if is_case {
                files.push(path);
            }
        }
    }
    files.sort();
    files
}

fn load(stem: &str) -> Case {
    Case::from_path(&bundled_case_path(stem)).unwrap()
}

#[test]
fn every_case_file_loads_and_validates() {
    let files = case_files();
    for stem in TUREK_HRON_CASES {
        assert!(
            files.contains(&bundled_case_path(stem)),
            "{stem}.toml missing"
        );
    }
    let examples = files
        .iter()
        .filter(|p| p.parent().unwrap().ends_with("examples"));
    assert!(examples.count() >= 4, "examples missing: {files:?}");
    for path in &files {
        let case = Case::from_path(path).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(case.origin, path.display().to_string());
        assert_eq!(
            case.name,
            path.file_stem().unwrap().to_str().unwrap(),
            "name must match the file name"
        );
        // describe works on every case and names it.
        assert!(case.describe().starts_with(&format!("case {}", case.name)));
    }
}

#[test]
fn kinds_of_the_case_files() {
    for stem in ["csm1", "csm2", "csm3"] {
        assert_eq!(load(stem).kind(), CaseKind::SolidOnly, "{stem}");
    }
    for stem in ["cfd1", "cfd2", "cfd3"] {
        let case = load(stem);
        assert_eq!(case.kind(), CaseKind::FluidOnly, "{stem}");
        assert_eq!(case.plate.as_ref().unwrap().model, PlateModel::Rigid);
        assert!(case.solid.is_none());
    }
    for stem in ["fsi1", "fsi2", "fsi3"] {
        assert_eq!(load(stem).kind(), CaseKind::Fsi, "{stem}");
    }
    for (stem, kind) in [
        ("poiseuille", CaseKind::FluidOnly),
        ("cylinder_only", CaseKind::FluidOnly),
        ("plate_only", CaseKind::SolidOnly),
        ("long_plate", CaseKind::Fsi),
    ] {
        let path = bundled_cases_dir()
            .join("examples")
            .join(format!("{stem}.toml"));
        let case = Case::from_path(&path).unwrap();
        assert_eq!(case.kind(), kind, "{stem}");
    }
}

#[test]
fn turek_hron_parameters_as_tabulated() {
    // (stem, rho_s, mu_s, U_mean) from Turek & Hron 2006 / Featflow.
    for (stem, rho_s, mu_s, u) in [
        ("fsi1", 1000.0, 0.5e6, 0.2),
        ("fsi2", 10000.0, 0.5e6, 1.0),
        ("fsi3", 1000.0, 2.0e6, 2.0),
    ] {
        let case = load(stem);
        let s = case.solid.as_ref().unwrap();
        let f = case.fluid.as_ref().unwrap();
        assert_eq!(
            (s.density, s.shear_modulus, s.poisson_ratio),
            (rho_s, Some(mu_s), 0.4)
        );
        assert_eq!(
            (f.density, f.viscosity, f.mean_inflow, f.ramp_time),
            (1000.0, 1e-3, u, 2.0)
        );
        assert_eq!(s.gravity, [0.0, 0.0]);
    }
    for (stem, mu_s, static_) in [
        ("csm1", 0.5e6, true),
        ("csm2", 2.0e6, true),
        ("csm3", 0.5e6, false),
    ] {
        let case = load(stem);
        let s = case.solid.as_ref().unwrap();
        assert_eq!(
            (s.density, s.shear_modulus, s.poisson_ratio),
            (1000.0, Some(mu_s), 0.4)
        );
        assert_eq!(s.gravity, [0.0, -2.0]);
        assert_eq!(s.analysis == fsi_cases::Analysis::Static, static_, "{stem}");
        assert!(case.fluid.is_none());
    }
    let csm3 = load("csm3");
    assert_eq!(csm3.solid.as_ref().unwrap().time_step, 0.005);
    assert_eq!(csm3.run.end_time, 10.0);
    for (stem, u) in [("cfd1", 0.2), ("cfd2", 1.0), ("cfd3", 2.0)] {
        assert_eq!(load(stem).fluid.unwrap().mean_inflow, u, "{stem}");
    }
    assert_eq!(load("fsi2").run.end_time, 15.0);
    assert_eq!(load("fsi3").run.end_time, 10.0);
    assert_eq!(load("fsi2").coupling.unwrap().window, 1e-3);
    assert_eq!(load("fsi3").coupling.unwrap().window, 5e-4);
}

#[test]
fn derived_numbers_of_fsi3() {
    let case = load("fsi3");
    let d = case.derived();
    assert_close("Re", d.reynolds, 200.0);
    assert_close("rho_s/rho_f", d.density_ratio, 1.0);
    let m = d.elastic.unwrap();
    assert_close("E", Some(m.youngs_modulus), 5.6e6);
    assert_close("lambda", Some(m.lambda), 8.0e6);
    assert_close("mu", Some(m.shear_modulus), 2.0e6);
    assert_close("Ae", d.aeroelastic, 1400.0);
    let a = d.point_a.unwrap();
    assert!(close(a[0], 0.6) && close(a[1], 0.2), "A = {a:?}");
    let b = d.point_b.unwrap();
    assert!(close(b[0], 0.15) && close(b[1], 0.2), "B = {b:?}");
    assert_close("c0", d.sound_speed, 30.0);
    assert_close("h", d.smoothing_length, 0.013);
    assert_close("dt acoustic", d.dt_acoustic, 0.25 * 0.013 / 30.0);
    assert_close("dt viscous", d.dt_viscous, 0.021125);
    assert_close("Mach", d.mach, 0.1);
    assert_close("thickness/dx", d.plate_spacings, 2.0);
    // (2.5 * 0.41 - pi 0.05^2 - 0.35 * 0.02) / 0.01^2 = 10101.46
    assert_eq!(d.fluid_particles, Some(10101));
    assert_eq!(d.solid_dofs, Some(1210));
    assert_eq!(d.coupling_windows, Some(20000));

    let text = case.describe();
    for line in [
        "Re = 200",
        "rho_s/rho_f = 1\n",
        "E = 5.6 MPa",
        "lambda = 8 MPa",
        "mu = 2 MPa",
    ] {
        assert!(text.contains(line), "{line:?} not in:\n{text}");
    }
}

#[test]
fn derived_numbers_of_fsi2() {
    let d = load("fsi2").derived();
    assert_close("Re", d.reynolds, 100.0);
    assert_close("rho_s/rho_f", d.density_ratio, 10.0);
    let m = d.elastic.unwrap();
    assert_close("E", Some(m.youngs_modulus), 1.4e6);
    assert_close("lambda", Some(m.lambda), 2.0e6);
    assert_close("c0", d.sound_speed, 15.0);
    let a = d.point_a.unwrap();
    assert!(close(a[0], 0.6) && close(a[1], 0.2), "A = {a:?}");
    let text = load("fsi2").describe();
    for line in [
        "Re = 100",
        "rho_s/rho_f = 10",
        "E = 1.4 MPa",
        "lambda = 2 MPa",
        "mu = 500 kPa",
    ] {
        assert!(text.contains(line), "{line:?} not in:\n{text}");
    }
}

#[test]
fn derived_numbers_of_other_cases() {
    // CSM: no fluid numbers, point A still there.
    let d = load("csm1").derived();
    assert_eq!(d.reynolds, None);
    assert_eq!(d.fluid_particles, None);
    assert_eq!(d.density_ratio, None);
    assert_close("E", d.elastic.map(|m| m.youngs_modulus), 1.4e6);
    let a = d.point_a.unwrap();
    assert!(close(a[0], 0.6) && close(a[1], 0.2), "A = {a:?}");
    // CFD1 / CFD2: Re 20 and 100, no solid.
    assert_close("Re cfd1", load("cfd1").derived().reynolds, 20.0);
    let d = load("cfd2").derived();
    assert_close("Re cfd2", d.reynolds, 100.0);
    assert_eq!(d.solid_dofs, None);
    assert_eq!(d.density_ratio, None);
    // E given: mu = E / (2 (1 + nu)), lambda = nu E / ((1 + nu)(1 - 2 nu)).
    let plate = Case::from_path(&bundled_cases_dir().join("examples/plate_only.toml")).unwrap();
    let m = plate.derived().elastic.unwrap();
    assert_close("mu", Some(m.shear_modulus), 6.0e6 / 2.6);
    assert_close("lambda", Some(m.lambda), 0.3 * 6.0e6 / (1.3 * 0.4));
    // Off-centre plate: tip x = cx + sqrt(r^2 - offset^2) + length.
    let long = Case::from_path(&bundled_cases_dir().join("examples/long_plate.toml")).unwrap();
    let a = long.point_a().unwrap();
    assert!(
        close(a[0], 0.5 + (0.05f64 * 0.05 - 0.01 * 0.01).sqrt() + 0.6),
        "{a:?}"
    );
    assert!(close(a[1], 0.31), "{a:?}");
    assert_close("given c0", long.derived().sound_speed, 20.0);
    // Empty channel: particles = L H / dx^2.
    let p = Case::from_path(&bundled_cases_dir().join("examples/poiseuille.toml")).unwrap();
    assert_eq!(p.derived().fluid_particles, Some(4000));
    assert_eq!(p.derived().reynolds, None);
}

#[test]
fn inflow_profile_and_ramp() {
    let f = load("fsi2").fluid.unwrap();
    // Peak 1.5 U at mid-height once the ramp is over.
    assert!(close(f.inflow_velocity(0.205, 0.41, 5.0), 1.5));
    assert_eq!(f.inflow_velocity(0.0, 0.41, 5.0), 0.0);
    // Ramp (1 - cos(pi t / 2)) / 2: t = 1 -> 0.5; t = 0.2 -> 1.5 * 0.024472 = 0.036708 at the
    // centre (the value tabulated in the DualSPHysics Turek-Hron example).
    assert!(close(f.ramp(1.0), 0.5));
    assert!((f.inflow_velocity(0.205, 0.41, 0.2) - 0.036708).abs() < 5e-7);
    assert_eq!(f.ramp(0.0), 0.0);
    assert_eq!(f.ramp(2.0), 1.0);
}

#[test]
fn every_case_round_trips_through_toml() {
    for path in case_files() {
        let case = Case::from_path(&path).unwrap();
        let text = case.to_toml_string();
        let back =
            Case::from_toml_str(&text, "round-trip").unwrap_or_else(|e| panic!("{e}\n{text}"));
        assert_eq!(back, case, "{}", path.display());
        assert_eq!(back.to_toml_string(), text, "to_toml_string must be stable");
        assert_eq!(back.hash(), case.hash());
    }
}

#[test]
fn written_case_has_all_defaults_filled_in() {
    let p = Case::from_path(&bundled_cases_dir().join("examples/poiseuille.toml")).unwrap();
    let text = p.to_toml_string();
    for key in [
        "h_over_dx = 1.3",
        "density_diffusion = 0.1",
        "cfl = 0.25",
        "shifting = true",
        "inflow = \"parabolic\"",
        "probe_interval = 0.001",
        "ramp_time = 1.0",
    ] {
        assert!(text.contains(key), "{key:?} not in:\n{text}");
    }
    // The sound speed default depends on the inflow: it is left out unless given.
    assert!(!text.contains("sound_speed"));
    let long = Case::from_path(&bundled_cases_dir().join("examples/long_plate.toml")).unwrap();
    assert!(long.to_toml_string().contains("sound_speed = 20.0"));
}

#[test]
fn hash_identifies_the_case_not_its_formatting() {
    let fsi2 = load("fsi2");
    let mut other = fsi2.clone();
    other.origin = "elsewhere.toml".into();
    assert_eq!(other.hash(), fsi2.hash(), "origin is not part of the case");
    other.apply_override("coupling.window=5e-4").unwrap();
    assert_ne!(other.hash(), fsi2.hash());
    assert_ne!(load("fsi2").hash(), load("fsi3").hash());
    // FNV-1a 64 test vectors (Fowler/Noll/Vo reference code).
    assert_eq!(fnv1a64(b""), 0xcbf2_9ce4_8422_2325);
    assert_eq!(fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c);
    assert_eq!(fnv1a64(b"foobar"), 0x8594_4171_f739_67e8);
}

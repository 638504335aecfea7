//! Every kind of bad input: the message names the file, the key (or line), the value and the
//! allowed range.

mod common;

use common::*;
use fsi_cases::{Case, CaseError};

#[test]
fn the_template_is_valid() {
    let case = Case::from_toml_str(FSI, ORIGIN).unwrap();
    assert_eq!(case.kind(), fsi_cases::CaseKind::Fsi);
}

#[test]
fn message_format_matches_the_documented_example() {
    let text = replace(FSI, "viscosity = 1.0e-3", "viscosity = -0.001");
    let e = Case::from_toml_str(&text, "cases/fsi2.toml").unwrap_err();
    assert_eq!(
        e.to_string(),
        "cases/fsi2.toml: fluid.viscosity = -0.001 is out of range: must be > 0 (kinematic viscosity, m²/s)"
    );
    assert_eq!(e.key(), Some("fluid.viscosity"));
}

// ---- parser-level errors: unknown key, missing key, wrong type (line and column kept) ----

#[test]
fn unknown_key_is_rejected_with_line_and_the_allowed_keys() {
    let text = replace(FSI, "viscosity = 1.0e-3", "viscosty = 1.0e-3");
    assert_parse_error(
        &text,
        &[
            "line 19",
            "unknown field `viscosty`",
            "expected one of",
            "`viscosity`",
        ],
    );
}

#[test]
fn unknown_table_and_nested_unknown_keys_are_rejected() {
    let text = replace(FSI, "[fluid]", "[fluids]");
    assert_parse_error(&text, &["unknown field `fluids`", "line 17"]);
    let text = replace(FSI, "nx = 60", "nz = 60");
    assert_parse_error(&text, &["unknown field `nz`", "`nx`", "line 29"]);
    let text = FSI.to_string() + "\n[[run.probes]]\nname = \"p\"\nat = [1.0, 0.2]\nradius = 1\n";
    assert_parse_error(&text, &["unknown field `radius`", "`name`", "`at`"]);
}

#[test]
fn missing_key_is_rejected_naming_the_key_and_its_table() {
    let text = replace(FSI, "viscosity = 1.0e-3", "");
    assert_parse_error(&text, &["missing field `viscosity`", "line 17", "[fluid]"]);
    let text = replace(FSI, "name = \"test\"", "");
    assert_parse_error(&text, &["missing field `name`"]);
    let text = replace(FSI, "window = 1.0e-3", "");
    assert_parse_error(&text, &["missing field `window`", "[coupling]"]);
}

#[test]
fn wrong_type_is_rejected_with_line_column_and_expected_type() {
    let text = replace(FSI, "dx = 0.01", "dx = \"fine\"");
    assert_parse_error(
        &text,
        &[
            "line 21, column 6",
            "invalid type: string \"fine\"",
            "expected f64",
        ],
    );
    let text = replace(FSI, "model = \"elastic\"", "model = \"soft\"");
    assert_parse_error(
        &text,
        &["line 15", "unknown variant `soft`", "`elastic` or `rigid`"],
    );
    let text = replace(FSI, "centre = [0.2, 0.2]", "centre = [0.2]");
    assert_parse_error(&text, &["line 8"]);
    let text = replace(FSI, "nx = 60", "nx = -1");
    assert_parse_error(&text, &["line 29", "integer `-1`", "expected usize"]);
}

#[test]
fn syntax_error_is_reported_with_its_line() {
    let text = replace(FSI, "dx = 0.01", "dx = = 0.01");
    assert_parse_error(&text, &["line 21"]);
}

#[test]
fn unreadable_file_names_the_path() {
    let path = std::path::Path::new("/nonexistent/dir/case.toml");
    let e = Case::from_path(path).unwrap_err();
    assert!(matches!(e, CaseError::Io { .. }));
    let msg = e.to_string();
    assert!(
        msg.starts_with("/nonexistent/dir/case.toml: cannot read case file"),
        "{msg}"
    );
}

// ---- materials ----

#[test]
fn fluid_density_must_be_positive() {
    let text = replace(FSI, "density = 1000.0", "density = 0.0");
    assert_invalid(
        &text,
        "fluid.density",
        "0",
        "must be > 0 (fluid density, kg/m³)",
    );
}

#[test]
fn solid_density_must_be_positive() {
    let text = replace(FSI, "density = 10000.0", "density = -1.0");
    assert_invalid(
        &text,
        "solid.density",
        "-1",
        "must be > 0 (solid density, kg/m³)",
    );
}

#[test]
fn viscosity_must_be_positive_and_finite() {
    let text = replace(FSI, "viscosity = 1.0e-3", "viscosity = 0");
    assert_invalid(&text, "fluid.viscosity", "0", "must be > 0");
    let text = replace(FSI, "viscosity = 1.0e-3", "viscosity = nan");
    assert_invalid(&text, "fluid.viscosity", "NaN", "must be > 0");
    let text = replace(FSI, "viscosity = 1.0e-3", "viscosity = inf");
    assert_invalid(&text, "fluid.viscosity", "inf", "must be > 0");
}

#[test]
fn poisson_ratio_must_lie_in_the_open_interval() {
    for bad in ["0.5", "-1.0", "0.7"] {
        let text = replace(
            FSI,
            "poisson_ratio = 0.4",
            &format!("poisson_ratio = {bad}"),
        );
        let shown = bad.trim_end_matches(".0");
        assert_invalid(&text, "solid.poisson_ratio", shown, "must be in (-1, 0.5)");
    }
    let text = replace(FSI, "poisson_ratio = 0.4", "poisson_ratio = 0.49");
    assert!(Case::from_toml_str(&text, ORIGIN).is_ok());
}

#[test]
fn youngs_and_shear_modulus_must_be_positive() {
    let text = replace(FSI, "shear_modulus = 0.5e6", "youngs_modulus = 0.0");
    assert_invalid(
        &text,
        "solid.youngs_modulus",
        "0",
        "must be > 0 (Young's modulus E, Pa)",
    );
    let text = replace(FSI, "shear_modulus = 0.5e6", "shear_modulus = -2e6");
    assert_invalid(&text, "solid.shear_modulus", "-2000000", "must be > 0");
}

#[test]
fn exactly_one_of_youngs_and_shear_modulus() {
    let text = replace(
        FSI,
        "shear_modulus = 0.5e6",
        "shear_modulus = 0.5e6\nyoungs_modulus = 1.4e6",
    );
    let msg = error(&text).to_string();
    assert!(msg.starts_with(ORIGIN), "{msg}");
    assert!(
        msg.contains("solid.youngs_modulus, solid.shear_modulus"),
        "{msg}"
    );
    assert!(msg.contains("exactly one"), "{msg}");
    let text = replace(FSI, "shear_modulus = 0.5e6", "");
    let e = error(&text);
    assert!(matches!(e, CaseError::Missing { .. }), "{e}");
    let msg = e.to_string();
    assert!(
        msg.contains("solid.youngs_modulus or solid.shear_modulus"),
        "{msg}"
    );
    assert!(msg.contains("Pa, > 0"), "{msg}");
}

// ---- resolution ----

#[test]
fn dx_too_coarse_for_the_plate_is_rejected() {
    let text = replace(FSI, "dx = 0.01", "dx = 0.011");
    assert_invalid(
        &text,
        "fluid.dx",
        "0.011",
        "must be <= plate.thickness / 2 = 0.01 m",
    );
    let msg = error(&text).to_string();
    assert!(msg.contains("at least 2 spacings"), "{msg}");
    // Exactly two spacings is allowed.
    assert!(Case::from_toml_str(FSI, ORIGIN).is_ok());
    // The same rule holds for a rigid plate (it is a wall the fluid must resolve).
    let text = replace(&text, "model = \"elastic\"", "model = \"rigid\"");
    assert_invalid(&text, "fluid.dx", "0.011", "plate.thickness / 2");
}

#[test]
fn dx_must_be_positive_and_resolve_the_channel() {
    let text = replace(FSI, "dx = 0.01", "dx = 0");
    assert_invalid(&text, "fluid.dx", "0", "must be > 0");
    let text = drop_table(&drop_table(&drop_table(FSI, "plate"), "solid"), "coupling");
    let text = replace(&text, "dx = 0.01", "dx = 0.2");
    assert_invalid(
        &text,
        "fluid.dx",
        "0.2",
        "must be <= channel.height / 4 = 0.1025 m",
    );
}

#[test]
fn h_over_dx_must_be_sensible() {
    let text = FSI.replace("dx = 0.01\n", "dx = 0.01\nh_over_dx = 0.9\n");
    assert_invalid(&text, "fluid.h_over_dx", "0.9", "must be in [1, 2.5]");
    let text = FSI.replace("dx = 0.01\n", "dx = 0.01\nh_over_dx = 3.0\n");
    assert_invalid(&text, "fluid.h_over_dx", "3", "must be in [1, 2.5]");
}

#[test]
fn other_fluid_numerics_are_range_checked() {
    let text = replace(FSI, "mean_inflow = 1.0", "mean_inflow = -1.0");
    assert_invalid(&text, "fluid.mean_inflow", "-1", "must be >= 0");
    let text = FSI.replace("dx = 0.01\n", "dx = 0.01\nsound_speed = 0.0\n");
    assert_invalid(&text, "fluid.sound_speed", "0", "must be > 0");
    let text = FSI.replace("dx = 0.01\n", "dx = 0.01\ncfl = 0.0\n");
    assert_invalid(&text, "fluid.cfl", "0", "must be in (0, 1]");
    let text = FSI.replace("dx = 0.01\n", "dx = 0.01\ndensity_diffusion = 2.0\n");
    assert_invalid(&text, "fluid.density_diffusion", "2", "must be in [0, 1]");
    let text = FSI.replace("dx = 0.01\n", "dx = 0.01\nramp_time = -1.0\n");
    assert_invalid(&text, "fluid.ramp_time", "-1", "must be >= 0");
}

// ---- geometry ----

#[test]
fn cylinder_overlapping_a_wall_is_rejected() {
    // 2 dx = 0.02 m of clearance: y must lie in (0.07, 0.34).
    let text = replace(FSI, "centre = [0.2, 0.2]", "centre = [0.2, 0.35]");
    assert_invalid(
        &text,
        "cylinder.centre",
        "[0.2, 0.35]",
        "must have x in (0.07, 2.43) and y in (0.07, 0.34) m",
    );
    let msg = error(&text).to_string();
    assert!(
        msg.contains("at least 0.02 m (2 fluid spacings) from each wall"),
        "{msg}"
    );
    let text = replace(FSI, "centre = [0.2, 0.2]", "centre = [-0.3, 0.2]");
    assert_invalid(&text, "cylinder.centre", "[-0.3, 0.2]", "x in (0.07, 2.43)");
}

#[test]
fn cylinder_too_large_for_the_channel_is_rejected() {
    let text = replace(FSI, "radius = 0.05", "radius = 0.3");
    assert_invalid(
        &text,
        "cylinder.radius",
        "0.3",
        "must be < channel.height/2 - 2 dx = 0.185 m",
    );
    let text = replace(FSI, "radius = 0.05", "radius = 0.0");
    assert_invalid(&text, "cylinder.radius", "0", "must be > 0");
}

#[test]
fn solid_only_scene_needs_bodies_strictly_inside() {
    let csm = drop_table(&drop_table(FSI, "fluid"), "coupling");
    assert!(Case::from_toml_str(&csm, ORIGIN).is_ok());
    // Touching the lower wall (y − r = 0) is not strictly inside.
    let text = replace(&csm, "centre = [0.2, 0.2]", "centre = [0.2, 0.05]");
    assert_invalid(
        &text,
        "cylinder.centre",
        "[0.2, 0.05]",
        "y in (0.05, 0.36) m",
    );
    assert!(error(&text).to_string().contains("not touching a wall"));
}

#[test]
fn plate_tip_beyond_the_outlet_is_rejected() {
    let text = replace(FSI, "length = 0.35", "length = 2.3");
    // Tip x = 0.25 + 2.3 = 2.55 >= 2.5 - 0.02.
    assert_invalid(&text, "plate.length", "2.3", "must be < 2.23 m");
    let msg = error(&text).to_string();
    assert!(msg.contains("tip at x = 2.55 m"), "{msg}");
    let text = replace(FSI, "length = 0.35", "length = -0.35");
    assert_invalid(&text, "plate.length", "-0.35", "must be > 0");
}

#[test]
fn plate_not_attached_to_its_cylinder_is_rejected() {
    let text = replace(FSI, "offset = 0.0", "offset = 0.045");
    assert_invalid(
        &text,
        "plate.offset",
        "0.045",
        "|offset| + thickness/2 < cylinder.radius, i.e. |offset| < 0.04 m",
    );
    let text = replace(FSI, "offset = 0.0", "offset = -0.04");
    assert_invalid(&text, "plate.offset", "-0.04", "|offset| < 0.04 m");
    let text = replace(FSI, "offset = 0.0", "offset = 0.039");
    assert!(Case::from_toml_str(&text, ORIGIN).is_ok());
    let text = replace(FSI, "thickness = 0.02", "thickness = 0.1");
    assert_invalid(
        &text,
        "plate.thickness",
        "0.1",
        "must be < 2 x cylinder.radius = 0.1 m",
    );
}

#[test]
fn plate_without_cylinder_is_rejected() {
    let text = drop_table(FSI, "cylinder");
    let e = error(&text);
    assert!(matches!(e, CaseError::Missing { .. }), "{e}");
    let msg = e.to_string();
    assert!(
        msg.starts_with("cases/test.toml: missing [cylinder]"),
        "{msg}"
    );
    assert!(msg.contains("clamped to a cylinder"), "{msg}");
}

// ---- scene requirements ----

#[test]
fn fsi_scene_requires_solid_and_coupling() {
    let e = error(&drop_table(FSI, "coupling"));
    let msg = e.to_string();
    assert!(
        msg.starts_with("cases/test.toml: missing [coupling]"),
        "{msg}"
    );
    assert!(msg.contains("window"), "{msg}");
    let e = error(&drop_table(FSI, "solid"));
    let msg = e.to_string();
    assert!(msg.starts_with("cases/test.toml: missing [solid]"), "{msg}");
    assert!(msg.contains("plate.model = \"rigid\""), "{msg}");
}

#[test]
fn a_scene_with_nothing_to_simulate_is_rejected() {
    let text = drop_table(
        &drop_table(&drop_table(&drop_table(FSI, "plate"), "fluid"), "solid"),
        "coupling",
    );
    let msg = error(&text).to_string();
    assert!(msg.starts_with("cases/test.toml: missing [fluid]"), "{msg}");
    assert!(msg.contains("nothing to simulate"), "{msg}");
}

#[test]
fn rigid_plate_ignores_solid_and_coupling() {
    let text = replace(FSI, "model = \"elastic\"", "model = \"rigid\"");
    let case = Case::from_toml_str(&drop_table(&text, "coupling"), ORIGIN).unwrap();
    assert_eq!(case.kind(), fsi_cases::CaseKind::FluidOnly);
}

// ---- run and coupling ----

#[test]
fn end_time_must_be_positive() {
    let text = replace(FSI, "end_time = 15.0", "end_time = 0.0");
    assert_invalid(
        &text,
        "run.end_time",
        "0",
        "must be > 0 (simulated time, s)",
    );
}

#[test]
fn output_interval_must_be_positive() {
    let text = replace(FSI, "output_interval = 0.1", "output_interval = -0.1");
    assert_invalid(&text, "run.output_interval", "-0.1", "must be > 0");
}

#[test]
fn probe_interval_must_be_positive() {
    let text = FSI.to_string() + "probe_interval = 0\n";
    assert_invalid(&text, "run.probe_interval", "0", "must be > 0");
}

#[test]
fn probes_must_lie_in_the_channel_and_have_unique_names() {
    let probe =
        |name: &str, x: f64| format!("\n[[run.probes]]\nname = \"{name}\"\nat = [{x}, 0.2]\n");
    let ok = FSI.to_string() + &probe("wake", 1.0) + &probe("far", 2.0);
    assert_eq!(
        Case::from_toml_str(&ok, ORIGIN).unwrap().run.probes.len(),
        2
    );
    let text = FSI.to_string() + &probe("out", 3.0);
    assert_invalid(
        &text,
        "run.probes[0].at",
        "[3, 0.2]",
        "x in [0, 2.5] and y in [0, 0.41]",
    );
    let text = FSI.to_string() + &probe("p", 1.0) + &probe("p", 2.0);
    let msg = error(&text).to_string();
    assert!(msg.contains("run.probes[1].name"), "{msg}");
    assert!(msg.contains("unique"), "{msg}");
    let text = FSI.to_string() + &probe("a b", 1.0);
    assert_invalid(
        &text,
        "run.probes[0].name",
        "\"a b\"",
        "non-empty identifier",
    );
}

#[test]
fn case_name_must_be_an_identifier() {
    let text = replace(FSI, "name = \"test\"", "name = \"my case\"");
    assert_invalid(&text, "name", "\"my case\"", "non-empty identifier");
}

#[test]
fn coupling_window_must_be_positive_and_within_the_run() {
    let text = replace(FSI, "window = 1.0e-3", "window = 0.0");
    assert_invalid(
        &text,
        "coupling.window",
        "0",
        "must be > 0 and <= run.end_time = 15 s",
    );
    let text = replace(FSI, "window = 1.0e-3", "window = 20.0");
    assert_invalid(&text, "coupling.window", "20", "<= run.end_time = 15 s");
}

#[test]
fn coupling_tolerances_and_relaxation_are_range_checked() {
    let with = |line: &str| FSI.replace("window = 1.0e-3\n", &format!("window = 1.0e-3\n{line}\n"));
    assert_invalid(
        &with("rel_tol = 0.0"),
        "coupling.rel_tol",
        "0",
        "must be in (0, 1)",
    );
    assert_invalid(
        &with("rel_tol = -1e-4"),
        "coupling.rel_tol",
        "-0.0001",
        "(0, 1)",
    );
    assert_invalid(
        &with("abs_tol = -1e-9"),
        "coupling.abs_tol",
        "-1e-9",
        "must be >= 0",
    );
    assert_invalid(
        &with("omega = 0.0"),
        "coupling.omega",
        "0",
        "must be in (0, 1]",
    );
    assert_invalid(
        &with("omega = 1.5"),
        "coupling.omega",
        "1.5",
        "must be in (0, 1]",
    );
    assert!(Case::from_toml_str(&with("omega = 1.0"), ORIGIN).is_ok());
    assert_invalid(
        &with("max_iterations = 0"),
        "coupling.max_iterations",
        "0",
        "must be >= 1",
    );
    assert_invalid(
        &with("staggering_limit = -0.01"),
        "coupling.staggering_limit",
        "-0.01",
        "must be >= 0 (explicit scheme",
    );
    // 0 switches the watch off; the default is not written back, so the case hash of a
    // case that does not set it is what it was before the key existed.
    let off = Case::from_toml_str(&with("staggering_limit = 0"), ORIGIN).unwrap();
    assert_eq!(off.coupling.as_ref().map(|c| c.staggering_limit), Some(0.0));
    assert!(off.to_toml_string().contains("staggering_limit = 0"));
    let default = Case::from_toml_str(FSI, ORIGIN).unwrap();
    assert_eq!(
        default.coupling.as_ref().map(|c| c.staggering_limit),
        Some(3e-2)
    );
    assert!(!default.to_toml_string().contains("staggering_limit"));
}

// ---- solid numerics ----

#[test]
fn fem_mesh_must_have_elements() {
    let text = replace(FSI, "nx = 60", "nx = 0");
    assert_invalid(
        &text,
        "solid.fem.nx",
        "0",
        "must be >= 1 (Q2 elements along the plate)",
    );
    let text = replace(FSI, "ny = 2", "ny = 0");
    assert_invalid(
        &text,
        "solid.fem.ny",
        "0",
        "must be >= 1 (Q2 elements across the plate)",
    );
}

#[test]
fn rho_inf_must_lie_in_the_unit_interval() {
    let with = |v: &str| {
        FSI.replace(
            "poisson_ratio = 0.4\n",
            &format!("poisson_ratio = 0.4\nrho_inf = {v}\n"),
        )
    };
    assert_invalid(&with("1.5"), "solid.rho_inf", "1.5", "must be in [0, 1]");
    assert_invalid(&with("-0.1"), "solid.rho_inf", "-0.1", "must be in [0, 1]");
    assert!(Case::from_toml_str(&with("0.0"), ORIGIN).is_ok());
}

#[test]
fn other_solid_numerics_are_range_checked() {
    let with = |v: &str| {
        FSI.replace(
            "poisson_ratio = 0.4\n",
            &format!("poisson_ratio = 0.4\n{v}\n"),
        )
    };
    assert_invalid(
        &with("time_step = 0.0"),
        "solid.time_step",
        "0",
        "must be > 0",
    );
    assert_invalid(
        &with("load_steps = 0"),
        "solid.load_steps",
        "0",
        "must be >= 1",
    );
    assert_invalid(
        &with("gravity = [0.0, nan]"),
        "solid.gravity",
        "NaN",
        "finite",
    );
    let text = FSI.to_string() + "\n[solid.sph]\nparticles_across = 1\n";
    assert_invalid(&text, "solid.sph.particles_across", "1", "must be >= 2");
    let text = replace(FSI, "ny = 2", "ny = 2\nnewton_max_iter = 0");
    assert_invalid(&text, "solid.fem.newton_max_iter", "0", "must be >= 1");
    let text = replace(FSI, "ny = 2", "ny = 2\nnewton_rtol = 0.0");
    assert_invalid(&text, "solid.fem.newton_rtol", "0", "must be > 0");
}

#[test]
fn channel_must_have_positive_size() {
    let text = replace(FSI, "height = 0.41", "height = 0.0");
    assert_invalid(
        &text,
        "channel.height",
        "0",
        "must be > 0 (channel height, m)",
    );
    let text = replace(FSI, "length = 2.5", "length = -2.5");
    assert_invalid(&text, "channel.length", "-2.5", "must be > 0");
}

// ---- restart and steady stop ([run] checkpoint_interval, [run.steady]) ----

const STEADY: &str = "output_interval = 0.1\n\n[run.steady]\nquantities = [\"drag\", \"uy_A\"]\nrel_tol = 1e-3\nspan = 1.0\nafter = 2.0";

#[test]
fn checkpoint_interval_defaults_to_one_second_and_rejects_negative_values() {
    let case = Case::from_toml_str(FSI, ORIGIN).unwrap();
    assert_eq!(case.run.checkpoint_interval, 1.0);
    assert!(case.run.steady.is_none());
    let text = replace(
        FSI,
        "output_interval = 0.1",
        "output_interval = 0.1\ncheckpoint_interval = -1",
    );
    assert_invalid(&text, "run.checkpoint_interval", "-1", "must be >= 0");
    let text = replace(
        FSI,
        "output_interval = 0.1",
        "output_interval = 0.1\ncheckpoint_interval = 0",
    );
    assert_eq!(
        Case::from_toml_str(&text, ORIGIN)
            .unwrap()
            .run
            .checkpoint_interval,
        0.0
    );
}

#[test]
fn steady_stop_is_read_and_survives_the_resolved_case() {
    let text = replace(FSI, "output_interval = 0.1", STEADY);
    let case = Case::from_toml_str(&text, ORIGIN).unwrap();
    let st = case.run.steady.clone().unwrap();
    assert_eq!(
        st.quantities,
        [
            fsi_cases::SteadyQuantity::Drag,
            fsi_cases::SteadyQuantity::UyA
        ]
    );
    assert_eq!((st.rel_tol, st.span, st.after), (1e-3, 1.0, 2.0));
    let again = Case::from_toml_str(&case.to_toml_string(), ORIGIN).unwrap();
    assert_eq!(again.run.steady, Some(st));
    // The criterion is part of the case (and so of its hash).
    assert_ne!(
        case.hash(),
        Case::from_toml_str(FSI, ORIGIN).unwrap().hash()
    );
}

#[test]
fn steady_stop_rejects_bad_values_naming_the_key() {
    let bad =
        |from: &str, to: &str| replace(&replace(FSI, "output_interval = 0.1", STEADY), from, to);
    assert_invalid(
        &bad("rel_tol = 1e-3", "rel_tol = 1.5"),
        "run.steady.rel_tol",
        "1.5",
        "must be in (0, 1)",
    );
    assert_invalid(
        &bad("span = 1.0", "span = 0"),
        "run.steady.span",
        "0",
        "must be > 0",
    );
    assert_invalid(
        &bad("after = 2.0", "after = -2"),
        "run.steady.after",
        "-2",
        "must be >= 0",
    );
    assert_invalid(
        &bad("quantities = [\"drag\", \"uy_A\"]", "quantities = []"),
        "run.steady.quantities",
        "[]",
        "at least one",
    );
    let e = error(&bad(
        "quantities = [\"drag\", \"uy_A\"]",
        "quantities = [\"drag\", \"drag\"]",
    ));
    assert!(e.to_string().contains("run.steady.quantities"), "{e}");
    assert!(e.to_string().contains("twice"), "{e}");
    assert_parse_error(
        &bad(
            "quantities = [\"drag\", \"uy_A\"]",
            "quantities = [\"pressure\"]",
        ),
        &["unknown variant `pressure`", "drag"],
    );
}

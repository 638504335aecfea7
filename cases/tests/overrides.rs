//! `--set KEY=VALUE` overrides: validated exactly like the file.

mod common;

use common::*;
use fsi_cases::{Case, CaseError, CaseKind, Scheme, SolidModel, bundled_case_path};

fn fsi() -> Case {
    Case::from_toml_str(FSI, ORIGIN).unwrap()
}

/// The error of `assignment` applied to the template; the case must stay unchanged.
fn rejected(assignment: &str) -> String {
    let mut case = fsi();
    let before = case.clone();
    let e = case.apply_override(assignment).unwrap_err();
    assert_eq!(
        case, before,
        "a rejected override must leave the case unchanged"
    );
    let msg = e.to_string();
    assert!(
        msg.starts_with(&format!("--set {assignment}: ")),
        "{msg:?} must start with the override"
    );
    msg
}

#[test]
fn negative_window_is_rejected_naming_the_key_and_range() {
    let msg = rejected("coupling.window=-1");
    assert_eq!(
        msg,
        "--set coupling.window=-1: cases/test.toml: coupling.window = -1 is out of range: \
         must be > 0 and <= run.end_time = 15 s (coupling window, s)"
    );
    let mut case = fsi();
    let e = case.apply_override("coupling.window=-1").unwrap_err();
    assert_eq!(e.key(), Some("coupling.window"));
    assert!(matches!(e, CaseError::Override { .. }));
}

#[test]
fn valid_overrides_are_applied() {
    let mut case = fsi();
    for a in [
        "run.end_time=3",
        "fluid.dx=0.005",
        "solid.model=sph",
        "coupling.scheme=explicit",
        "coupling.window=5e-4",
        "coupling.rel_tol=1e-6",
        "solid.fem.nx=120",
        "solid.gravity=[0, -9.81]",
        "coupling.strict = true",
    ] {
        case.apply_override(a)
            .unwrap_or_else(|e| panic!("{a}: {e}"));
    }
    assert_eq!(case.run.end_time, 3.0);
    let fluid = case.fluid.as_ref().unwrap();
    assert_eq!(fluid.dx, 0.005);
    let solid = case.solid.as_ref().unwrap();
    assert_eq!(solid.model, SolidModel::Sph);
    assert_eq!(solid.fem.nx, 120);
    assert_eq!(solid.gravity, [0.0, -9.81]);
    let coupling = case.coupling.as_ref().unwrap();
    assert_eq!(coupling.scheme, Scheme::Explicit);
    assert_eq!(coupling.window, 5e-4);
    assert_eq!(coupling.rel_tol, 1e-6);
    assert!(coupling.strict);
    assert_eq!(case.origin, ORIGIN);
    // The SPH solid now reports particles instead of dofs.
    let d = case.derived();
    assert_eq!(d.solid_dofs, None);
    // 5 across with the outer rows on the surfaces: Δx = 0.02 / 4 = 0.005, 0.35 / 0.005 + 1 = 71
    // columns, as the TLSPH plate builds it (355 particles in its runs).
    assert_eq!(d.solid_particles, Some(5 * 71));
}

#[test]
fn every_scheme_is_accepted_and_others_are_not() {
    for (s, want) in [
        ("explicit", Scheme::Explicit),
        ("constant", Scheme::Constant),
        ("aitken", Scheme::Aitken),
        ("\"aitken\"", Scheme::Aitken),
        ("iqn-ils", Scheme::IqnIls),
        ("\"iqn-ils\"", Scheme::IqnIls),
    ] {
        let mut case = fsi();
        case.apply_override(&format!("coupling.scheme={s}"))
            .unwrap();
        assert_eq!(case.coupling.as_ref().unwrap().scheme, want);
    }
    let msg = rejected("coupling.scheme=newton");
    assert!(msg.contains("unknown variant `newton`"), "{msg}");
    assert!(
        msg.contains("`explicit`, `constant`, `aitken`, `iqn-ils`"),
        "{msg}"
    );
    assert!(msg.contains("coupling.scheme"), "{msg}");
}

#[test]
fn wrong_type_is_rejected_naming_the_key() {
    let msg = rejected("fluid.dx=abc");
    assert!(
        msg.contains("invalid type: string \"abc\", expected f64"),
        "{msg}"
    );
    assert!(msg.contains("in `fluid.dx`"), "{msg}");
    assert!(msg.contains(ORIGIN), "{msg}");
    let msg = rejected("solid.fem.nx=1.5");
    assert!(msg.contains("solid.fem.nx"), "{msg}");
}

#[test]
fn out_of_range_values_are_rejected_like_in_the_file() {
    let msg = rejected("coupling.rel_tol=0");
    assert!(
        msg.contains("coupling.rel_tol = 0 is out of range: must be in (0, 1)"),
        "{msg}"
    );
    let msg = rejected("run.end_time=-2");
    assert!(
        msg.contains("run.end_time = -2 is out of range: must be > 0"),
        "{msg}"
    );
    // Coarser than half the plate thickness.
    let msg = rejected("fluid.dx=0.02");
    assert!(
        msg.contains("fluid.dx = 0.02 is out of range: must be <= plate.thickness / 2"),
        "{msg}"
    );
    let msg = rejected("solid.model=beam");
    assert!(msg.contains("unknown variant `beam`"), "{msg}");
    assert!(msg.contains("`fem` or `sph`"), "{msg}");
}

#[test]
fn unknown_keys_and_malformed_assignments_are_rejected() {
    let msg = rejected("fluid.vicosity=1e-3");
    assert!(msg.contains("unknown field `vicosity`"), "{msg}");
    let msg = rejected("fluid.dx");
    assert!(msg.contains("expected KEY=VALUE"), "{msg}");
    let msg = rejected("run.end_time.x=1");
    assert!(
        msg.contains("run.end_time is a value, not a table"),
        "{msg}"
    );
    let msg = rejected("fluid..dx=1");
    assert!(msg.contains("not a dotted key"), "{msg}");
    let msg = rejected("fluid.dx=");
    assert!(msg.contains("empty VALUE"), "{msg}");
    let msg = rejected("solid.gravity=[0, ");
    assert!(msg.contains("not valid TOML"), "{msg}");
}

#[test]
fn overrides_can_change_the_scene() {
    // A rigid plate turns FSI into a fluid-only run.
    let mut case = fsi();
    case.apply_override("plate.model=rigid").unwrap();
    assert_eq!(case.kind(), CaseKind::FluidOnly);
    // An elastic plate in a CFD case needs [solid].
    let mut cfd = Case::from_path(&bundled_case_path("cfd3")).unwrap();
    let e = cfd.apply_override("plate.model=elastic").unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("missing [solid]"), "{msg}");
    // Creating a table from scratch goes through the same checks.
    let e = cfd
        .apply_override("solid.model=sph")
        .unwrap_err()
        .to_string();
    assert!(e.contains("missing field `density`"), "{e}");
}

#[test]
fn load_applies_overrides_in_order() {
    let path = bundled_case_path("fsi2");
    let case = Case::load(
        &path,
        &["fluid.dx=0.005".to_string(), "fluid.dx=0.0025".to_string()],
    )
    .unwrap();
    assert_eq!(case.fluid.unwrap().dx, 0.0025);
    let e = Case::load(&path, &["coupling.window=0".to_string()]).unwrap_err();
    let msg = e.to_string();
    assert!(msg.starts_with("--set coupling.window=0: "), "{msg}");
    assert!(
        msg.contains("fsi2.toml: coupling.window = 0 is out of range"),
        "{msg}"
    );
}

#[test]
fn sound_speed_default_follows_an_overridden_inflow() {
    let mut case = fsi();
    assert_eq!(case.derived().sound_speed, Some(15.0));
    case.apply_override("fluid.mean_inflow=2").unwrap();
    assert_eq!(case.derived().sound_speed, Some(30.0));
    case.apply_override("fluid.sound_speed=40").unwrap();
    assert_eq!(case.derived().sound_speed, Some(40.0));
}

#[test]
fn shifting_at_walls_is_full_by_default_and_left_out_of_the_written_case() {
    let mut case = fsi();
    assert_eq!(
        case.fluid.as_ref().unwrap().shifting_at_walls,
        fsi_cases::ShiftingAtWalls::Full
    );
    let before = case.to_toml_string();
    assert!(!before.contains("shifting_at_walls"), "{before}");
    case.apply_override("fluid.shifting_at_walls=tangential")
        .unwrap();
    assert_eq!(
        case.fluid.as_ref().unwrap().shifting_at_walls,
        fsi_cases::ShiftingAtWalls::Tangential
    );
    assert!(
        case.to_toml_string()
            .contains("shifting_at_walls = \"tangential\"")
    );
    let msg = rejected("fluid.shifting_at_walls=normal");
    assert!(msg.contains("unknown variant `normal`"), "{msg}");
    assert!(msg.contains("`full` or `tangential`"), "{msg}");
}

#[test]
fn viscous_form_is_morris_by_default_and_left_out_of_the_written_case() {
    let mut case = fsi();
    assert_eq!(
        case.fluid.as_ref().unwrap().viscous_form,
        fsi_cases::ViscousForm::Morris
    );
    let before = case.to_toml_string();
    assert!(!before.contains("viscous_form"), "{before}");
    case.apply_override("fluid.viscous_form=monaghan_wall_pairs")
        .unwrap();
    assert_eq!(
        case.fluid.as_ref().unwrap().viscous_form,
        fsi_cases::ViscousForm::MonaghanWallPairs
    );
    assert!(
        case.to_toml_string()
            .contains("viscous_form = \"monaghan_wall_pairs\"")
    );
    let msg = rejected("fluid.viscous_form=cleary");
    assert!(msg.contains("unknown variant `cleary`"), "{msg}");
    assert!(msg.contains("monaghan_wall_pairs"), "{msg}");
}

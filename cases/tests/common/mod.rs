//! Shared helpers of the integration tests: a compact FSI case and text surgery on it.
#![allow(dead_code)]

use fsi_cases::{Case, CaseError};

/// The origin used in every message of these tests.
pub const ORIGIN: &str = "cases/test.toml";

/// A compact FSI2-like case, one key per line so that lines can be replaced or dropped.
pub const FSI: &str = r#"name = "test"

[channel]
length = 2.5
height = 0.41

[cylinder]
centre = [0.2, 0.2]
radius = 0.05

[plate]
length = 0.35
thickness = 0.02
offset = 0.0
model = "elastic"

[fluid]
density = 1000.0
viscosity = 1.0e-3
mean_inflow = 1.0
dx = 0.01

[solid]
density = 10000.0
shear_modulus = 0.5e6
poisson_ratio = 0.4

[solid.fem]
nx = 60
ny = 2

[coupling]
window = 1.0e-3

[run]
end_time = 15.0
output_interval = 0.1
"#;

/// `text` with the single line `from` replaced by `to` (panics if `from` is not exactly one
/// whole line, so that a test cannot silently test the unchanged case).
pub fn replace(text: &str, from: &str, to: &str) -> String {
    let hits = text.lines().filter(|l| *l == from).count();
    assert_eq!(hits, 1, "line {from:?} must occur exactly once");
    text.lines()
        .map(|l| if l == from { to } else { l })
        .collect::<Vec<_>>()
        .join("\n")
        + "\n"
}

/// `text` without the table `[name]` and its sub-tables `[name.*]`.
pub fn drop_table(text: &str, name: &str) -> String {
    let mut out = Vec::new();
    let mut skipping = false;
    let mut found = false;
    for line in text.lines() {
        if line.starts_with('[') {
            let header = line.trim_matches(|c| c == '[' || c == ']');
            skipping = header == name || header.starts_with(&format!("{name}."));
            found |= skipping;
        }
        if !skipping {
            out.push(line);
        }
    }
    assert!(found, "table [{name}] not in the text");
    out.join("\n") + "\n"
}

/// The error of parsing `text` (panics if it is valid).
pub fn error(text: &str) -> CaseError {
    match Case::from_toml_str(text, ORIGIN) {
        Ok(case) => panic!("expected an error, got a valid case {:?}", case.name),
        Err(e) => e,
    }
}

/// Asserts that `text` is rejected as `key = value` out of range, that the message starts with
/// the file name and contains the key, the value and `allowed` (the range).
pub fn assert_invalid(text: &str, key: &str, value: &str, allowed: &str) {
    let e = error(text);
    let msg = e.to_string();
    match &e {
        CaseError::Invalid {
            origin,
            key: k,
            value: v,
            allowed: a,
        } => {
            assert_eq!(origin, ORIGIN, "{msg}");
            assert_eq!(k, key, "{msg}");
            assert_eq!(v, value, "{msg}");
            assert!(
                a.contains(allowed),
                "allowed range {allowed:?} not in: {msg}"
            );
        }
        other => panic!("expected CaseError::Invalid for {key}, got {other:?}: {msg}"),
    }
    let head = format!("{ORIGIN}: {key} = {value} is out of range: ");
    assert!(
        msg.starts_with(&head),
        "{msg:?} does not start with {head:?}"
    );
    assert!(msg.contains(allowed), "{msg}");
}

/// Asserts that `text` fails to parse, with a message that starts with the file name and
/// contains every fragment.
pub fn assert_parse_error(text: &str, fragments: &[&str]) {
    let e = error(text);
    let msg = e.to_string();
    assert!(
        matches!(e, CaseError::Parse { .. }),
        "expected a parse error: {msg}"
    );
    assert!(msg.starts_with(&format!("{ORIGIN}: ")), "{msg}");
    for f in fragments {
        assert!(msg.contains(f), "{f:?} not in: {msg}");
    }
}

//! The settings in which two cases differ, key by key (`fsi run --fork-from` lists them in
//! `fork.json`; a resumed or forked run allows only some keys to differ).

use crate::schema::Case;

/// One setting that differs between two cases.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Change {
    /// Dotted key, e.g. `coupling.window`.
    pub key: String,
    /// Value in the parent (`none` when absent).
    pub from: String,
    /// Value in the fork.
    pub to: String,
}

/// Every leaf key whose value differs between `a` and `b` (as their TOML tables), sorted.
pub fn case_changes(a: &Case, b: &Case) -> Vec<Change> {
    let to_json = |c: &Case| serde_json::to_value(c).unwrap_or(serde_json::Value::Null);
    let mut out = Vec::new();
    diff("", &to_json(a), &to_json(b), &mut out);
    out.sort_by(|x, y| x.key.cmp(&y.key));
    out
}

fn diff(prefix: &str, a: &serde_json::Value, b: &serde_json::Value, out: &mut Vec<Change>) {
    use serde_json::Value;
    let key = |k: &str| {
        if prefix.is_empty() {
            k.to_owned()
        } else {
            format!("{prefix}.{k}")
        }
    };
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            let mut keys: Vec<&String> = x.keys().chain(y.keys()).collect();
            keys.sort();
            keys.dedup();
            for k in keys {
                let none = Value::Null;
                diff(
                    &key(k),
                    x.get(k).unwrap_or(&none),
                    y.get(k).unwrap_or(&none),
                    out,
                );
            }
        }
        _ if a == b => {}
        _ => {
            let show = |v: &Value| match v {
                Value::Null => "none".to_owned(),
                v => v.to_string(),
            };
            out.push(Change {
                key: prefix.to_owned(),
                from: show(a),
                to: show(b),
            });
        }
    }
}

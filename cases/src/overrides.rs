//! Command-line overrides `--set KEY=VALUE`.
//!
//! Generic: the case is written to a TOML table (all defaults filled in), VALUE is parsed as a
//! TOML value (a bare word that is not valid TOML, such as `sph`, is taken as a string) and set
//! at the dotted KEY, and the table is deserialized and validated again, so that an override
//! is checked exactly like a value in the file.

use crate::error::CaseError;
use crate::schema::Case;

impl Case {
    /// Applies one `KEY=VALUE` override (the text after `--set`), e.g. `coupling.window=5e-4`,
    /// `solid.model=sph`, `solid.gravity=[0, -2]`. On error the case is unchanged and the
    /// message starts with `--set KEY=VALUE:` and then names the key and its allowed range.
    pub fn apply_override(&mut self, assignment: &str) -> Result<(), CaseError> {
        let bad = |reason: String| CaseError::BadAssignment {
            assignment: assignment.to_string(),
            reason,
        };
        let Some((key, raw)) = assignment.split_once('=') else {
            return Err(bad("expected KEY=VALUE, e.g. coupling.window=5e-4".into()));
        };
        let key = key.trim();
        let path: Vec<&str> = key.split('.').map(str::trim).collect();
        if path.iter().any(|s| s.is_empty()) {
            return Err(bad(format!(
                "key {key:?} is not a dotted key such as fluid.dx"
            )));
        }
        let value = parse_value(raw.trim()).map_err(bad)?;
        let wrap = |error: CaseError| CaseError::Override {
            assignment: assignment.to_string(),
            error: Box::new(error),
        };

        let mut table = toml::Table::try_from(&*self).map_err(|e| {
            wrap(CaseError::Parse {
                origin: self.origin_label().to_string(),
                message: format!("cannot convert the case to TOML: {e}"),
            })
        })?;
        set_dotted(&mut table, &path, value).map_err(bad)?;
        let mut case: Case = toml::Value::Table(table).try_into().map_err(|e| {
            wrap(CaseError::Parse {
                origin: self.origin_label().to_string(),
                message: e.to_string().trim_end().replace('\n', "; "),
            })
        })?;
        case.origin = self.origin.clone();
        case.validate().map_err(wrap)?;
        *self = case;
        Ok(())
    }
}

/// VALUE as TOML (`5e-4`, `true`, `[0, -2]`, `"fem"`); a bare word that is not TOML
/// (`sph`, `aitken`) is a string. Quoted or bracketed text must be valid TOML.
fn parse_value(raw: &str) -> Result<toml::Value, String> {
    if raw.is_empty() {
        return Err("empty VALUE; write KEY=VALUE".into());
    }
    match format!("v = {raw}").parse::<toml::Table>() {
        Ok(mut t) => t.remove("v").ok_or_else(|| "no value".to_string()),
        Err(e) => {
            let structured = raw.starts_with(['"', '\'', '[', '{']);
            if structured {
                Err(format!("VALUE is not valid TOML: {}", e.message()))
            } else {
                Ok(toml::Value::String(raw.to_string()))
            }
        }
    }
}

/// Sets `value` at `path` in `table`, creating missing tables on the way.
fn set_dotted(table: &mut toml::Table, path: &[&str], value: toml::Value) -> Result<(), String> {
    let (last, parents) = path.split_last().ok_or_else(|| "empty key".to_string())?;
    let mut current = table;
    for (i, segment) in parents.iter().enumerate() {
        let entry = current
            .entry(segment.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        current = match entry {
            toml::Value::Table(t) => t,
            _ => {
                return Err(format!(
                    "{} is a value, not a table; it has no key {:?}",
                    path[..=i].join("."),
                    path[i + 1]
                ));
            }
        };
    }
    current.insert(last.to_string(), value);
    Ok(())
}

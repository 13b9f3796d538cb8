//! Overrides (dotted key → TOML value: a sweep's axes, a Monte Carlo run's replay, the
//! command line's `--set`): applied to the scenario document before it is read, so an
//! overridden value meets the same rules as one written in the file.

use std::path::Path;

use super::raw::RawScenario;
use super::ScenarioError;

/// The TOML sections a scenario may leave out, which an override may create.
const OPTIONAL_SECTIONS: [&str; 6] = [
    "plan",
    "plant",
    "initial",
    "sim",
    "disturbance",
    "montecarlo",
];

/// Parses `text` (named `file`) with `overrides` applied: the raw scenario and the text to
/// record with its runs (the overridden document, or `text` as written without overrides).
pub(super) fn apply(
    text: &str,
    file: &Path,
    overrides: &[(String, toml::Value)],
) -> Result<(RawScenario, String), ScenarioError> {
    let mut doc: toml::Table =
        toml::from_str(text).map_err(|e| ScenarioError::from_toml(file, text, &e))?;
    if overrides.is_empty() {
        let raw = toml::from_str(text).map_err(|e| ScenarioError::from_toml(file, text, &e))?;
        return Ok((raw, text.to_string()));
    }
    for (key, value) in overrides {
        set_dotted(&mut doc, key, value.clone()).map_err(|m| ScenarioError::new(file, key, m))?;
    }
    let raw = doc.clone().try_into().map_err(|e: toml::de::Error| {
        ScenarioError::new(file, "override", e.message().to_string())
    })?;
    let text = toml::to_string(&doc).unwrap_or_else(|_| text.to_string());
    Ok((raw, text))
}

/// Sets `key` (dotted, e.g. `controller.arai-tachi.omega`) in a TOML document. The tables on
/// the way must exist; the last key may be new. Under `plant.mismatch` and
/// `montecarlo.mismatch` the tables are created as needed, and a last key `name[i]` sets
/// component `i` of a 3-vector (`plant.mismatch.com_offset_m.link2[0]`; a new vector starts at
/// zero).
pub fn set_dotted(doc: &mut toml::Table, key: &str, value: toml::Value) -> Result<(), String> {
    let parts: Vec<&str> = key.split('.').collect();
    let mismatch =
        parts.len() > 2 && matches!(parts[0], "plant" | "montecarlo") && parts[1] == "mismatch";
    let mut table = doc;
    for (i, part) in parts.iter().enumerate() {
        if i + 1 == parts.len() {
            if part.matches('[').count() > 1 {
                return Err(format!(
                    "'{part}': a vector takes one component index [i] (a mismatch offset is a 3-vector)"
                ));
            }
            if let Some((name, index)) = component(part) {
                let v = table
                    .entry(name.to_string())
                    .or_insert_with(|| toml::Value::Array(vec![toml::Value::Float(0.0); 3]));
                return match v {
                    toml::Value::Array(a) if index < a.len() => {
                        a[index] = value;
                        Ok(())
                    }
                    _ => Err(format!(
                        "'{}' has no component [{index}]",
                        parts[..i]
                            .iter()
                            .chain([&name])
                            .copied()
                            .collect::<Vec<_>>()
                            .join(".")
                    )),
                };
            }
            table.insert(part.to_string(), value);
            return Ok(());
        }
        if !table.contains_key(*part) {
            // Optional sections ([plant], [initial], ...) may be absent: create them.
            if (i == 0 && OPTIONAL_SECTIONS.contains(part)) || (mismatch && i >= 1) {
                table.insert(part.to_string(), toml::Value::Table(toml::Table::new()));
            } else {
                return Err(format!("the scenario has no '{}'", parts[..=i].join(".")));
            }
        }
        table = match table.get_mut(*part) {
            Some(toml::Value::Table(t)) => t,
            _ => return Err(format!("'{}' is not a table", parts[..=i].join("."))),
        };
    }
    Err("empty key".into())
}

/// `name[i]` → `(name, i)`.
fn component(part: &str) -> Option<(&str, usize)> {
    let (name, rest) = part.strip_suffix(']')?.rsplit_once('[')?;
    Some((name, rest.parse().ok()?))
}

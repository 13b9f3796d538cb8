//! `[controller.<name>]`: at least one controller, each table validated by its kind (see
//! [`crate::control::registry`]), in file order.

use std::path::Path;

use indexmap::IndexMap;

use super::check::Check;
use super::ScenarioError;
pub use crate::control::ControllerSpec;

/// The longest controller name, bytes of UTF-8 (it is part of a worst-case replay's name and
/// of report file names).
pub(crate) const MAX_CONTROLLER_NAME_BYTES: usize = 64;

/// Reads the controller tables (a relative path in one resolves against `base`).
pub(super) fn read(
    c: &Check,
    raw: &IndexMap<String, toml::Table>,
    base: &Path,
) -> Result<Vec<(String, ControllerSpec)>, ScenarioError> {
    if raw.is_empty() {
        return Err(c.err(
            "controller",
            "no controller to run: add a [controller.<name>] table",
        ));
    }
    let mut controllers = Vec::new();
    for (name, table) in raw {
        // Names reach the terminal table, the JUnit file and file names (issue 39 item 16).
        let shown = name.escape_debug().to_string();
        if name.is_empty() || name.chars().any(char::is_control) {
            return Err(c.err(
                "controller",
                format!("'{shown}': a controller's name must be a non-empty string without control characters"),
            ));
        }
        if name.len() > MAX_CONTROLLER_NAME_BYTES {
            return Err(c.err(
                "controller",
                format!(
                    "'{}…': a controller's name is at most {} bytes ({} here)",
                    shown.chars().take(40).collect::<String>(),
                    MAX_CONTROLLER_NAME_BYTES,
                    name.len()
                ),
            ));
        }
        let spec = ControllerSpec::parse(name, table, base)
            .map_err(|e| c.err(&format!("controller.{name}.{}", e.key), e.message))?;
        controllers.push((name.clone(), spec));
    }
    Ok(controllers)
}

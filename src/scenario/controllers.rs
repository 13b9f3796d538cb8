//! `[controller.<name>]`: at least one controller, each table validated by its kind (see
//! [`crate::control::registry`]), in file order.

use std::path::Path;

use indexmap::IndexMap;

use super::check::Check;
use super::ScenarioError;
pub use crate::control::ControllerSpec;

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
        let spec = ControllerSpec::parse(name, table, base)
            .map_err(|e| c.err(&format!("controller.{name}.{}", e.key), e.message))?;
        controllers.push((name.clone(), spec));
    }
    Ok(controllers)
}

//! `[plant] urdf`, `[plant.mismatch]` and `[montecarlo.mismatch]`: the plant's own description
//! and the named perturbations of it (their rules are the plant's: `crate::plant::mismatch`).
//! Each value is checked here by its kind's rule; the names are checked against the plant's
//! URDF when the scenario is prepared, where the perturbations are applied.

use std::path::{Path, PathBuf};

use super::check::Check;
use super::raw::{RawMonteCarlo, RawPlant};
use super::ScenarioError;
use crate::plant::{Mismatch, MismatchRanges};

/// Reads `plant.urdf` (relative to `base`; with `check_files`, it must be a file) and
/// `[plant.mismatch]` (each value by its kind's rule).
pub(super) fn read_plant_model(
    c: &Check,
    raw: &RawPlant,
    base: &Path,
    check_files: bool,
) -> Result<(Option<PathBuf>, Mismatch), ScenarioError> {
    let urdf = match &raw.urdf {
        None => None,
        Some(u) if u.is_empty() => return Err(c.err("plant.urdf", "is empty")),
        Some(u) => {
            let p = base.join(u);
            if check_files && !p.is_file() {
                let what = crate::input::not_a_file(&p);
                return Err(c.err(
                    "plant.urdf",
                    format!("'{u}' {what} (resolved to {})", p.display()),
                ));
            }
            Some(p)
        }
    };
    let mismatch = raw.mismatch.clone().unwrap_or_default();
    mismatch
        .check_values()
        .map_err(|e| c.err(&format!("plant.mismatch.{}.{}", e.kind, e.name), e.message))?;
    Ok((urdf, mismatch))
}

/// Reads `[montecarlo.mismatch]`: each range's own rules (both ends valid values of the kind,
/// min ≤ max). What the names must meet is checked against the plant before any run.
pub(super) fn read_ranges(c: &Check, raw: &RawMonteCarlo) -> Result<MismatchRanges, ScenarioError> {
    let ranges = raw.mismatch.clone().unwrap_or_default();
    ranges.check_values().map_err(|e| {
        c.err(
            &format!("montecarlo.mismatch.{}.{}", e.kind, e.name),
            e.message,
        )
    })?;
    Ok(ranges)
}

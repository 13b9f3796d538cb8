//! `[plan]`: the planner's options. The resolution's range is the planner's own
//! ([`RESOLUTIONS`]).

use super::check::Check;
use super::raw::RawPlan;
use super::ScenarioError;
use crate::plan::{PlanOptions, RESOLUTIONS};

/// Reads `[plan]` (absent keys: the planner's defaults).
pub(super) fn read(c: &Check, raw: &RawPlan) -> Result<PlanOptions, ScenarioError> {
    let mut plan = PlanOptions::default();
    if let Some(m) = raw.torque_margin {
        c.finite("plan.torque_margin", m)?;
        if !(m > 0.0 && m <= 1.0) {
            return Err(c.err("plan.torque_margin", format!("{m} must be in (0, 1]")));
        }
        plan.torque_margin = m;
    }
    if let Some(on) = raw.velocity_limits {
        plan.velocity_limits = on;
    }
    if let Some(m) = raw.velocity_margin {
        c.finite("plan.velocity_margin", m)?;
        if !(m > 0.0 && m <= 1.0) {
            return Err(c.err("plan.velocity_margin", format!("{m} must be in (0, 1]")));
        }
        plan.velocity_margin = m;
    }
    if let Some(r) = raw.resolution {
        plan.resolution = Some(c.count("plan.resolution", r.into(), &RESOLUTIONS)?);
    }
    Ok(plan)
}

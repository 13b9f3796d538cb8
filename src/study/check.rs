//! `pathtrack check` on one prepared scenario: its `[expect]` bounds over its own runs, or over
//! its Monte Carlo runs when the bounds are percentiles or a completed fraction. The bounds
//! themselves are [`crate::bench::check`]'s; this runs the study they hold over.

use super::{run_montecarlo, StudyError};
use crate::bench::check::{check_run, evaluate, Outcome};
use crate::bench::Prepared;
use crate::plan::PlanSummary;
use crate::scenario::{percentile_of, Scenario};
use crate::sim::ScenarioResult;

/// Whether a scenario's bounds hold over its Monte Carlo runs: it has a `[montecarlo]` table
/// and a percentile or completed-fraction bound.
pub fn over_montecarlo(scenario: &Scenario) -> bool {
    scenario.montecarlo.is_some()
        && scenario
            .expect
            .iter()
            .any(|e| percentile_of(&e.metric).is_some() || e.metric == "completed_fraction")
}

/// `pathtrack check` on one prepared scenario: runs it (its Monte Carlo, when its bounds
/// hold over runs; `runs` overrides the study's run count) and checks its `[expect]` bounds.
pub fn check_prepared(prep: &Prepared, runs: Option<usize>) -> Result<Vec<Outcome>, StudyError> {
    let s = &prep.scenario;
    if let (Some(mc), true) = (&s.montecarlo, over_montecarlo(s)) {
        let mut dist = mc.clone();
        if let Some(r) = runs {
            dist.runs = r;
        }
        let study = run_montecarlo(prep, &dist, None, &|| ())?;
        let results = study.results(&PlanSummary::of(&prep.plan));
        let refs: Vec<&ScenarioResult> = results.iter().collect();
        return Ok(evaluate(&s.name, &s.expect, &refs));
    }
    Ok(check_run(prep)?)
}

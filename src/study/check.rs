//! `pathtrack check` on one prepared scenario: its `[expect]` bounds over its own runs, or over
//! its Monte Carlo runs when the bounds are percentiles or a completed fraction. The bounds
//! themselves are [`crate::bench::check`]'s; this runs the study they hold over.

use super::{run_montecarlo, Distributions, StudyError, StudyFile};
use crate::bench::check::{evaluate, Outcome};
use crate::bench::Prepared;
use crate::plan::PlanSummary;
use crate::scenario::{percentile_of, Scenario};
use crate::sim::{NullRecorder, Recorder, ScenarioResult};

/// Whether a scenario's bounds hold over its Monte Carlo runs: it has a `[montecarlo]` table
/// and a percentile or completed-fraction bound.
pub fn over_montecarlo(scenario: &Scenario) -> bool {
    scenario.montecarlo.is_some()
        && scenario
            .expect
            .iter()
            .any(|e| percentile_of(&e.metric).is_some() || e.metric == "completed_fraction")
}

/// A scenario's bounds checked, with the runs they were checked against.
#[derive(Debug, Clone)]
pub struct Checked {
    /// One per `[expect]` bound, in the scenario's order.
    pub outcomes: Vec<Outcome>,
    /// The scenario's own runs, or one result per Monte Carlo run.
    pub results: Vec<ScenarioResult>,
    /// The Monte Carlo study's run count and seed, when the bounds hold over one.
    pub montecarlo: Option<(usize, u64)>,
}

/// `pathtrack check` on one prepared scenario: runs it (its Monte Carlo, when its bounds
/// hold over runs; `runs` overrides the study's run count) and checks its `[expect]` bounds.
pub fn check_prepared(prep: &Prepared, runs: Option<usize>) -> Result<Vec<Outcome>, StudyError> {
    Ok(check_recorded(prep, runs, None)?.outcomes)
}

/// [`check_prepared`] with the runs checked, and `recorder` (if any) receiving the scenario's
/// own runs: the runs the bounds are checked against, or, for bounds over a Monte Carlo
/// study, one more run of each controller on the scenario as written (the figures and
/// recordings of a report; the study's runs are not recorded).
pub fn check_recorded(
    prep: &Prepared,
    runs: Option<usize>,
    recorder: Option<&mut dyn Recorder>,
) -> Result<Checked, StudyError> {
    let s = &prep.scenario;
    if let (Some(mc), true) = (&s.montecarlo, over_montecarlo(s)) {
        let mut dist = mc.clone();
        if let Some(r) = runs {
            dist.runs = r;
        }
        let study = run_montecarlo(prep, &dist, None, &|| ())?;
        let checked = check_study(prep, &study, &dist);
        if let Some(r) = recorder {
            prep.run_all(r)?;
        }
        return Ok(checked);
    }
    let result = match recorder {
        Some(r) => prep.run_all(r)?,
        None => prep.run_all(&mut NullRecorder)?,
    };
    Ok(Checked {
        outcomes: evaluate(&s.name, &s.expect, &[&result]),
        results: vec![result],
        montecarlo: None,
    })
}

/// The scenario's `[expect]` bounds over the runs of a Monte Carlo `study` of `prep` drawn
/// from `dist` (`pathtrack montecarlo --junit`): plain metrics in every run, percentiles and
/// the completed fraction over the runs.
pub fn check_study(prep: &Prepared, study: &StudyFile, dist: &Distributions) -> Checked {
    let s = &prep.scenario;
    let results = study.results(&PlanSummary::of(&prep.plan));
    let refs: Vec<&ScenarioResult> = results.iter().collect();
    Checked {
        outcomes: evaluate(&s.name, &s.expect, &refs),
        montecarlo: Some((study.points.len(), dist.seed)),
        results,
    }
}

//! `[expect]` bounds against run metrics: the CI check of tracking-error bounds. A scenario's
//! own runs are checked by [`check_run`]; bounds over Monte Carlo runs by
//! [`crate::study::check_prepared`], which runs the study first.

use serde::Serialize;

use super::Prepared;
use crate::scenario::{percentile_of, Bound, Expectation, ScenarioError};
use crate::sim::{percentile, Metrics, NullRecorder, ScenarioResult, Status};

/// The outcome of one bound.
#[derive(Debug, Clone, Serialize)]
pub struct Outcome {
    pub scenario: String,
    pub controller: String,
    pub metric: String,
    /// The measured value (as text, to cover statuses).
    pub value: String,
    /// The bound (as text).
    pub bound: String,
    pub pass: bool,
}

fn describe(bound: &Bound) -> String {
    match bound {
        Bound::Status(s) => format!("= {}", s.as_str()),
        Bound::Range {
            min: Some(a),
            max: Some(b),
        } => format!("in [{a:?}, {b:?}]"),
        Bound::Range {
            min: Some(a),
            max: None,
        } => format!("≥ {a:?}"),
        Bound::Range {
            min: None,
            max: Some(b),
        } => format!("≤ {b:?}"),
        Bound::Range {
            min: None,
            max: None,
        } => "any".into(),
    }
}

fn within(v: f64, bound: &Bound) -> bool {
    match bound {
        Bound::Range { min, max } => {
            !v.is_nan() && min.is_none_or(|a| v >= a) && max.is_none_or(|b| v <= b)
        }
        Bound::Status(_) => false,
    }
}

/// Checks every expectation against one result (single run per controller), or against
/// many results (a Monte Carlo study): plain metrics must hold in every run, `pNN_` bounds
/// apply to the percentile over the runs, `completed_fraction` to the share completed.
///
/// A metric that is undefined for a run (the completion time or time ratio of a run that did
/// not complete, the settle time of a run that never settled, a figure of a faulted run)
/// fails every bound on it, and a percentile over runs of which one is undefined fails too:
/// the outcome's value says why.
pub fn evaluate(
    scenario: &str,
    expect: &[Expectation],
    results: &[&ScenarioResult],
) -> Vec<Outcome> {
    let mut out = Vec::new();
    for e in expect {
        let runs: Vec<&Metrics> = results
            .iter()
            .flat_map(|r| r.runs.iter())
            .filter(|m| m.controller == e.controller)
            .collect();
        let mut push = |value: String, pass: bool| {
            out.push(Outcome {
                scenario: scenario.to_string(),
                controller: e.controller.clone(),
                metric: e.metric.clone(),
                value,
                bound: describe(&e.bound),
                pass,
            })
        };
        if runs.is_empty() {
            push("no run".into(), false);
            continue;
        }
        match (&e.bound, e.metric.as_str()) {
            (Bound::Status(want), _) => {
                let bad: Vec<&&Metrics> = runs.iter().filter(|m| m.status != *want).collect();
                let value = match bad.first() {
                    None => want.as_str().to_string(),
                    Some(m) if runs.len() == 1 => format!("{} ({})", m.status.as_str(), m.reason),
                    Some(m) => format!(
                        "{} of {} runs not {} (e.g. {})",
                        bad.len(),
                        runs.len(),
                        want.as_str(),
                        m.reason
                    ),
                };
                push(value, bad.is_empty());
            }
            (b, "completed_fraction") => {
                let f = runs
                    .iter()
                    .filter(|m| m.status == Status::Completed)
                    .count() as f64
                    / runs.len() as f64;
                push(format!("{f:.4}"), within(f, b));
            }
            (b, metric) => {
                let (p, name) = match percentile_of(metric) {
                    Some((p, name)) => (Some(p), name),
                    None => (None, metric),
                };
                let mut values = Vec::with_capacity(runs.len());
                let mut undefined = Vec::new();
                for m in &runs {
                    match m.value(name) {
                        Some(Ok(v)) => values.push(v),
                        Some(Err(why)) => undefined.push(why),
                        None => undefined.push(format!("'{name}' is not a metric")),
                    }
                }
                if let Some(why) = undefined.first() {
                    let value = if runs.len() == 1 {
                        why.clone()
                    } else {
                        format!("{} of {} runs {why}", undefined.len(), runs.len())
                    };
                    push(value, false);
                    continue;
                }
                match p {
                    Some(p) => {
                        let v = percentile(&values, p);
                        push(format!("{v:.6e}"), within(v, b));
                    }
                    None => {
                        let worst = values
                            .iter()
                            .copied()
                            .find(|v| !within(*v, b))
                            .unwrap_or_else(|| values.iter().copied().fold(f64::NAN, f64::max));
                        let pass = values.iter().all(|v| within(*v, b));
                        push(format!("{worst:.6e}"), pass);
                    }
                }
            }
        }
    }
    out
}

/// Runs the scenario's controllers once each and checks its `[expect]` bounds against them.
pub fn check_run(prep: &Prepared) -> Result<Vec<Outcome>, ScenarioError> {
    let s = &prep.scenario;
    let result = prep.run_all(&mut NullRecorder)?;
    Ok(evaluate(&s.name, &s.expect, &[&result]))
}

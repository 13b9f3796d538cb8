//! `[expect]` bounds against run metrics: the CI check of tracking-error bounds.

use serde::Serialize;

use crate::bench::ScenarioResult;
use crate::scenario::{percentile_of, Bound, Expectation};
use crate::sim::Metrics;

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
        } => format!("in [{a}, {b}]"),
        Bound::Range {
            min: Some(a),
            max: None,
        } => format!("≥ {a}"),
        Bound::Range {
            min: None,
            max: Some(b),
        } => format!("≤ {b}"),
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

/// Percentile `p` (0–100) of `values` by linear interpolation between order statistics;
/// NaN sorts last.
pub fn percentile(values: &[f64], p: f64) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    let mut v = values.to_vec();
    v.sort_by(|a, b| a.total_cmp(b));
    let rank = p / 100.0 * (v.len() - 1) as f64;
    let (lo, hi) = (rank.floor() as usize, rank.ceil() as usize);
    v[lo] + (v[hi] - v[lo]) * (rank - lo as f64)
}

/// Checks every expectation against one result (single run per controller), or against
/// many results (a Monte Carlo study): plain metrics must hold in every run, `pNN_` bounds
/// apply to the percentile over the runs, `completed_fraction` to the share completed.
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
                    .filter(|m| m.status == crate::sim::Status::Completed)
                    .count() as f64
                    / runs.len() as f64;
                push(format!("{f:.4}"), within(f, b));
            }
            (b, metric) => match percentile_of(metric) {
                Some((p, name)) => {
                    let values: Vec<f64> = runs.iter().filter_map(|m| m.get(name)).collect();
                    let v = percentile(&values, p);
                    push(format!("{v:.6e}"), within(v, b));
                }
                None => {
                    let values: Vec<f64> = runs.iter().filter_map(|m| m.get(metric)).collect();
                    let worst = values
                        .iter()
                        .copied()
                        .find(|v| !within(*v, b))
                        .unwrap_or_else(|| values.iter().copied().fold(f64::NAN, f64::max));
                    let pass = values.iter().all(|v| within(*v, b));
                    push(format!("{worst:.6e}"), pass);
                }
            },
        }
    }
    out
}

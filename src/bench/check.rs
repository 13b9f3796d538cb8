//! `[expect]` bounds against run metrics: the CI check of tracking-error bounds. A scenario's
//! own runs are checked by [`check_run`]; bounds over Monte Carlo runs by
//! [`crate::study::check_prepared`], which runs the study first.

use serde::ser::SerializeStruct;
use serde::{Serialize, Serializer};

use super::Prepared;
use crate::scenario::{percentile_of, Bound, Expectation, ScenarioError};
use crate::sim::{percentile, Metrics, NullRecorder, ScenarioResult, Status};

/// What a bound was checked against: typed, so that reports (JUnit, the HTML report) say why
/// a bound failed from the data, not by parsing display text.
#[derive(Debug, Clone, PartialEq)]
pub enum Measured {
    /// A number: the metric (the worst run's value when the bound holds over several runs), a
    /// percentile over runs, or the completed fraction.
    Number(f64),
    /// A status bound: `bad` of `runs` did not end as wanted; `first` is the status and the
    /// reason of the first of them (`None` when every run did).
    Status {
        want: Status,
        bad: usize,
        runs: usize,
        first: Option<(Status, String)>,
    },
    /// The metric is undefined in `undefined` of `runs` (a run that did not complete, never
    /// settled, faulted, or whose state went non-finite): it fails every bound on it.
    /// `reason` is the first such run's.
    Undefined {
        undefined: usize,
        runs: usize,
        reason: String,
    },
    /// The scenario has no run of the bound's controller.
    NoRun,
}

/// The outcome of one bound.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    pub scenario: String,
    pub controller: String,
    pub metric: String,
    pub measured: Measured,
    pub bound: Bound,
    pub pass: bool,
}

impl Outcome {
    /// The measured value as text (`check`'s table, the JUnit message, the HTML report).
    pub fn value_text(&self) -> String {
        match &self.measured {
            Measured::Number(v) if self.metric == "completed_fraction" => format!("{v:.4}"),
            Measured::Number(v) => format!("{v:.6e}"),
            Measured::Status { want, bad: 0, .. } => want.as_str().to_string(),
            Measured::Status {
                want,
                bad,
                runs,
                first,
            } => {
                let (status, reason) = first
                    .as_ref()
                    .map(|(s, r)| (s.as_str(), r.as_str()))
                    .unwrap_or(("?", ""));
                if *runs == 1 {
                    format!("{status} ({reason})")
                } else {
                    format!("{bad} of {runs} runs not {} (e.g. {reason})", want.as_str())
                }
            }
            Measured::Undefined {
                undefined,
                runs,
                reason,
            } => {
                if *runs == 1 {
                    reason.clone()
                } else {
                    format!("{undefined} of {runs} runs {reason}")
                }
            }
            Measured::NoRun => "no run".into(),
        }
    }

    /// The bound as text.
    pub fn bound_text(&self) -> String {
        describe(&self.bound)
    }

    /// Why the bound failed, in words: by how much a value is beyond it, why the metric is
    /// undefined, which status the runs ended with. Empty for a bound that holds.
    pub fn why(&self) -> String {
        if self.pass {
            return String::new();
        }
        match (&self.measured, &self.bound) {
            (Measured::NoRun, _) => {
                format!(
                    "the scenario has no run of controller '{}'",
                    self.controller
                )
            }
            (Measured::Undefined { .. }, _) => "an undefined metric fails every bound on it".into(),
            (Measured::Status { want, runs, .. }, _) if *runs > 1 => {
                format!("not every run ended {}", want.as_str())
            }
            (Measured::Status { want, .. }, _) => {
                format!("the run did not end {}", want.as_str())
            }
            (Measured::Number(v), Bound::Range { min, max }) => {
                let v = *v;
                if let Some(b) = max.filter(|b| v > *b) {
                    format!(
                        "above the maximum {b:?} by {:.3e}{}",
                        v - b,
                        relative(v - b, b)
                    )
                } else if let Some(a) = min.filter(|a| v < *a) {
                    format!(
                        "below the minimum {a:?} by {:.3e}{}",
                        a - v,
                        relative(a - v, a)
                    )
                } else {
                    "outside the bound".into()
                }
            }
            (Measured::Number(_), Bound::Status(want)) => {
                format!("a number cannot end {}", want.as_str())
            }
        }
    }
}

fn relative(d: f64, b: f64) -> String {
    if b != 0.0 && b.is_finite() {
        format!(" ({:.1} % of it)", 100.0 * d / b.abs())
    } else {
        String::new()
    }
}

/// `check --json`: the outcome's text (`value`, `bound`, as before) and its typed data
/// (`measured`: a number, or `null` with `undefined` saying why; `min`/`max` or `status`).
impl Serialize for Outcome {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut st = s.serialize_struct("Outcome", 11)?;
        st.serialize_field("scenario", &self.scenario)?;
        st.serialize_field("controller", &self.controller)?;
        st.serialize_field("metric", &self.metric)?;
        st.serialize_field("value", &self.value_text())?;
        st.serialize_field("bound", &self.bound_text())?;
        st.serialize_field("pass", &self.pass)?;
        let number = match self.measured {
            Measured::Number(v) => Some(v),
            _ => None,
        };
        st.serialize_field("measured", &number)?;
        let undefined = match &self.measured {
            Measured::Undefined { reason, .. } => Some(reason.as_str()),
            Measured::NoRun => Some("no run"),
            _ => None,
        };
        st.serialize_field("undefined", &undefined)?;
        let (min, max, status) = match &self.bound {
            Bound::Range { min, max } => (*min, *max, None),
            Bound::Status(s) => (None, None, Some(s.as_str())),
        };
        st.serialize_field("min", &min)?;
        st.serialize_field("max", &max)?;
        st.serialize_field("status", &status)?;
        st.end()
    }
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
        let mut push = |measured: Measured, pass: bool| {
            out.push(Outcome {
                scenario: scenario.to_string(),
                controller: e.controller.clone(),
                metric: e.metric.clone(),
                measured,
                bound: e.bound.clone(),
                pass,
            })
        };
        if runs.is_empty() {
            push(Measured::NoRun, false);
            continue;
        }
        match (&e.bound, e.metric.as_str()) {
            (Bound::Status(want), _) => {
                let bad: Vec<&&Metrics> = runs.iter().filter(|m| m.status != *want).collect();
                let measured = Measured::Status {
                    want: *want,
                    bad: bad.len(),
                    runs: runs.len(),
                    first: bad.first().map(|m| (m.status, m.reason.clone())),
                };
                push(measured, bad.is_empty());
            }
            (b, "completed_fraction") => {
                let f = runs
                    .iter()
                    .filter(|m| m.status == Status::Completed)
                    .count() as f64
                    / runs.len() as f64;
                push(Measured::Number(f), within(f, b));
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
                    let measured = Measured::Undefined {
                        undefined: undefined.len(),
                        runs: runs.len(),
                        reason: why.clone(),
                    };
                    push(measured, false);
                    continue;
                }
                match p {
                    Some(p) => {
                        let v = percentile(&values, p);
                        push(Measured::Number(v), within(v, b));
                    }
                    None => {
                        let worst = values
                            .iter()
                            .copied()
                            .find(|v| !within(*v, b))
                            .unwrap_or_else(|| values.iter().copied().fold(f64::NAN, f64::max));
                        let pass = values.iter().all(|v| within(*v, b));
                        push(Measured::Number(worst), pass);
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

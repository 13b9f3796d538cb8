//! `[expect.<controller>]`: the bounds the metrics of a scenario's runs must meet (checked
//! by [`crate::bench::check`]): a number (an upper bound), a `{ min, max }` table, or a status.
//!
//! Read by hand from TOML values rather than by a serde enum: an untagged enum of the three
//! forms would report only that the value matches none of them, where each form has its own
//! message here. The status string itself is deserialised ([`Status`]'s `rename_all`).

use indexmap::IndexMap;
use serde::Deserialize;

use super::check::Check;
use super::ScenarioError;
use crate::sim::{Metrics, SimConfig, Status};

/// A bound one metric of one controller must meet.
#[derive(Debug, Clone, PartialEq)]
pub enum Bound {
    Range { min: Option<f64>, max: Option<f64> },
    Status(Status),
}

/// An `[expect.<controller>]` entry.
#[derive(Debug, Clone, PartialEq)]
pub struct Expectation {
    pub controller: String,
    /// A metric key, or `pNN_<metric>` for a Monte Carlo percentile.
    pub metric: String,
    pub bound: Bound,
}

/// Reads the `[expect]` tables; each names a controller of `controllers`.
pub(super) fn read(
    c: &Check,
    raw: &IndexMap<String, IndexMap<String, toml::Value>>,
    controllers: &IndexMap<String, toml::Table>,
    sim: &SimConfig,
) -> Result<Vec<Expectation>, ScenarioError> {
    let mut expect = Vec::new();
    for (ctrl, bounds) in raw {
        if !controllers.contains_key(ctrl) {
            return Err(c.err(
                &format!("expect.{ctrl}"),
                format!(
                    "names no controller of this scenario ({})",
                    controllers.keys().cloned().collect::<Vec<_>>().join(", ")
                ),
            ));
        }
        for (metric, rb) in bounds {
            let field = format!("expect.{ctrl}.{metric}");
            let bound = bound_of(c, &field, metric, rb)?;
            refuse_unfailing(c, &field, metric, &bound, sim)?;
            expect.push(Expectation {
                controller: ctrl.clone(),
                metric: metric.clone(),
                bound,
            });
        }
    }
    Ok(expect)
}

/// One `[expect]` entry: a number (an upper bound), a table `{ min, max }` (no other keys, not
/// empty), or a status string for `status`.
fn bound_of(c: &Check, field: &str, metric: &str, v: &toml::Value) -> Result<Bound, ScenarioError> {
    let number = |field: &str, v: &toml::Value| -> Result<f64, ScenarioError> {
        match v {
            toml::Value::Float(x) => c.finite(field, *x),
            toml::Value::Integer(i) => Ok(*i as f64),
            other => Err(c.err(field, format!("{other} is not a number"))),
        }
    };
    match v {
        toml::Value::String(s) => {
            if metric != "status" {
                return Err(c.err(field, format!("'{s}': only `status` takes a string")));
            }
            let status: Status =
                Status::deserialize(toml::Value::String(s.clone())).map_err(|_| {
                    c.err(
                        field,
                        format!("'{s}' is not a status (completed, stalled, diverged, fault)"),
                    )
                })?;
            Ok(Bound::Status(status))
        }
        _ if metric == "status" => Err(c.err(
            field,
            format!(
                "{v} is not a status: write \"completed\", \"stalled\", \"diverged\" or \"fault\""
            ),
        )),
        toml::Value::Table(t) => {
            check_metric(c, field, metric)?;
            if t.is_empty() {
                return Err(c.err(field, "an empty bound table: give min, max or both"));
            }
            let mut min = None;
            let mut max = None;
            for (k, x) in t {
                let sub = format!("{field}.{k}");
                match k.as_str() {
                    "min" => min = Some(number(&sub, x)?),
                    "max" => max = Some(number(&sub, x)?),
                    other => {
                        return Err(c.err(
                            &sub,
                            format!("unknown key '{other}' in a bound table (only min and max)"),
                        ))
                    }
                }
            }
            if let (Some(a), Some(b)) = (min, max) {
                if a > b {
                    return Err(c.err(field, format!("min {a} exceeds max {b}")));
                }
            }
            Ok(Bound::Range { min, max })
        }
        toml::Value::Float(_) | toml::Value::Integer(_) => {
            check_metric(c, field, metric)?;
            Ok(Bound::Range {
                min: None,
                max: Some(number(field, v)?),
            })
        }
        other => Err(c.err(
            field,
            format!("{other} is not a bound (a number, {{ min, max }}, or a status)"),
        )),
    }
}

/// A metric key, or `pNN_<metric>` (a Monte Carlo percentile), or `completed_fraction`.
fn check_metric(c: &Check, field: &str, metric: &str) -> Result<(), ScenarioError> {
    let base = percentile_of(metric).map_or(metric, |(_, m)| m);
    if let Some((_, why)) = Metrics::NOT_BOUNDS.iter().find(|(k, _)| *k == base) {
        return Err(c.err(field, format!("'{metric}' {why}")));
    }
    if Metrics::KEYS.contains(&base) || metric == "completed_fraction" {
        Ok(())
    } else {
        Err(c.err(
            field,
            format!(
                "'{metric}' is not a metric ({}, status, completed_fraction, or pNN_<metric>)",
                Metrics::KEYS.join(", ")
            ),
        ))
    }
}

/// `pNN_<metric>` → `(NN, metric)`.
pub fn percentile_of(metric: &str) -> Option<(f64, &str)> {
    let rest = metric.strip_prefix('p')?;
    let (num, name) = rest.split_once('_')?;
    let p: f64 = num.parse().ok()?;
    (0.0..=100.0).contains(&p).then_some((p, name))
}

/// A bound the metric's own definition already meets can never fail: refused. Every metric
/// is ≥ 0 (a `min` at or below 0 is no bound); the fractions are at most 1 and
/// `settled_max_normal_error_m` at most `sim.settle_threshold_m` (a `max` at or above that is
/// no bound). A percentile of a metric has the same range.
fn refuse_unfailing(
    c: &Check,
    field: &str,
    metric: &str,
    bound: &Bound,
    sim: &SimConfig,
) -> Result<(), ScenarioError> {
    let Bound::Range { min, max } = bound else {
        return Ok(());
    };
    let base = percentile_of(metric).map_or(metric, |(_, m)| m);
    if let Some(a) = *min {
        if a <= 0.0 {
            return Err(c.err(
                field,
                format!("'{metric}' ≥ {a:?} can never fail: it is ≥ 0 by its definition (bound status, or a min above 0)"),
            ));
        }
    }
    let ceiling = match base {
        "settled_max_normal_error_m" => Some((
            sim.settle_threshold_m,
            format!(
                "the largest error once it stays at or below sim.settle_threshold_m = {:?} m, so at most that by its definition: bound tail_max_normal_error_m (the error over the run's last sim.tail_s), peak_excess_m or max_normal_error_m instead, or a max below the threshold",
                sim.settle_threshold_m
            ),
        )),
        "saturation_fraction" | "projection_fraction" | "completed_fraction" => {
            Some((1.0, "a fraction, at most 1 by its definition".to_string()))
        }
        _ => None,
    };
    if let (Some(b), Some((top, why))) = (*max, ceiling) {
        if b >= top {
            return Err(c.err(
                field,
                format!("'{metric}' ≤ {b:?} can never fail: it is {why}"),
            ));
        }
    }
    Ok(())
}

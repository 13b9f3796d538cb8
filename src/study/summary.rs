//! Per-controller statistics of a study: counts per status, percentiles of each metric and
//! the worst run. Computed from the points in index order, so the same points always give the
//! same summary (whatever the thread count or the shards they came from).

use serde::{Deserialize, Serialize};

use super::Point;
use crate::sim::{percentile, Metrics, Status};

/// Runs per status.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct StatusCounts {
    pub completed: usize,
    pub stalled: usize,
    pub diverged: usize,
    pub fault: usize,
}

impl StatusCounts {
    fn add(&mut self, s: Status) {
        match s {
            Status::Completed => self.completed += 1,
            Status::Stalled => self.stalled += 1,
            Status::Diverged => self.diverged += 1,
            Status::Fault => self.fault += 1,
        }
    }

    /// All the runs counted.
    pub fn total(&self) -> usize {
        self.completed + self.stalled + self.diverged + self.fault
    }
}

/// Statistics of one metric over the runs where it is finite (a stalled run has no completion
/// time; a faulted one no error). `None` when no run has a finite value.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MetricStats {
    pub metric: String,
    /// Runs with a finite value.
    pub finite: usize,
    pub mean: Option<f64>,
    pub p5: Option<f64>,
    pub p50: Option<f64>,
    pub p95: Option<f64>,
    pub p99: Option<f64>,
    pub max: Option<f64>,
}

impl MetricStats {
    /// Over `values` (non-finite ones are left out); percentiles interpolate between order
    /// statistics ([`crate::sim::percentile`]).
    pub fn of(metric: &str, values: &[f64]) -> Self {
        let v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
        let some = |x: f64| (!v.is_empty()).then_some(x);
        MetricStats {
            metric: metric.to_string(),
            finite: v.len(),
            mean: some(v.iter().sum::<f64>() / v.len().max(1) as f64),
            p5: some(percentile(&v, 5.0)),
            p50: some(percentile(&v, 50.0)),
            p95: some(percentile(&v, 95.0)),
            p99: some(percentile(&v, 99.0)),
            max: some(v.iter().copied().fold(f64::NEG_INFINITY, f64::max)),
        }
    }
}

/// The run with the largest maximum normal error (a run without a finite error, i.e. a fault
/// or a non-finite divergence, counts as larger than any; ties go to the lowest index).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Worst {
    /// Index of the study point.
    pub index: usize,
    pub max_normal_error_m: Option<f64>,
    pub status: Status,
    pub reason: String,
}

/// One controller over all points of a study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ControllerSummary {
    pub controller: String,
    pub kind: String,
    pub runs: usize,
    pub status: StatusCounts,
    /// Share of completed runs (`None` without runs).
    pub completed_fraction: Option<f64>,
    /// One entry per key of [`Metrics::KEYS`], in that order.
    pub metrics: Vec<MetricStats>,
    pub worst: Option<Worst>,
}

impl ControllerSummary {
    /// The statistics of `metric`.
    pub fn stats(&self, metric: &str) -> Option<&MetricStats> {
        self.metrics.iter().find(|m| m.metric == metric)
    }
}

/// The summary of a study, one entry per controller in scenario order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    pub controllers: Vec<ControllerSummary>,
}

impl Summary {
    /// Summarises `points` (in index order) for the controllers named in `controllers`.
    pub fn of(controllers: &[(String, String)], points: &[Point]) -> Summary {
        let controllers = controllers
            .iter()
            .map(|(name, kind)| {
                let runs: Vec<(usize, &Metrics)> = points
                    .iter()
                    .flat_map(|p| p.runs.iter().map(move |m| (p.index, m)))
                    .filter(|(_, m)| &m.controller == name)
                    .collect();
                let mut status = StatusCounts::default();
                let mut worst: Option<(usize, &Metrics)> = None;
                let rank = |m: &Metrics| {
                    let e = m.max_normal_error_m;
                    if e.is_finite() {
                        e
                    } else {
                        f64::INFINITY
                    }
                };
                for &(i, m) in &runs {
                    status.add(m.status);
                    if worst.is_none_or(|(_, w)| rank(m) > rank(w)) {
                        worst = Some((i, m));
                    }
                }
                let metrics = Metrics::KEYS
                    .iter()
                    .map(|k| {
                        let values: Vec<f64> = runs.iter().filter_map(|(_, m)| m.get(k)).collect();
                        MetricStats::of(k, &values)
                    })
                    .collect();
                ControllerSummary {
                    controller: name.clone(),
                    kind: kind.clone(),
                    runs: runs.len(),
                    status,
                    completed_fraction: (!runs.is_empty())
                        .then(|| status.completed as f64 / runs.len() as f64),
                    metrics,
                    worst: worst.map(|(index, m)| Worst {
                        index,
                        max_normal_error_m: m
                            .max_normal_error_m
                            .is_finite()
                            .then_some(m.max_normal_error_m),
                        status: m.status,
                        reason: m.reason.clone(),
                    }),
                }
            })
            .collect();
        Summary { controllers }
    }
}

//! Run status and the metrics of one controller run, measured on the plant side, and the
//! percentile of a metric over many runs.

use serde::{Deserialize, Deserializer, Serialize};

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// λ reached 1 (within `sim.end_tolerance_m` along the path, default 0.1 mm) and the tip
    /// came to rest at the end point (within the same distance) for the settle window.
    Completed,
    /// The arm stopped (or time ran out) before finishing.
    Stalled,
    /// A non-finite or runaway state.
    Diverged,
    /// The controller or the plant failed.
    Fault,
}

impl Status {
    /// The status as the tables and the JSON write it (`completed`, `stalled`, …).
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Completed => "completed",
            Status::Stalled => "stalled",
            Status::Diverged => "diverged",
            Status::Fault => "fault",
        }
    }
}

/// The metrics of one controller run. Every figure comes from the plant: the tip from the
/// engine's link pose, its distance to the desired path by parry3d point projection.
#[derive(Debug, Clone, Serialize, serde::Deserialize, PartialEq)]
pub struct Metrics {
    /// The controller's name in the scenario.
    pub controller: String,
    /// Its kind.
    pub kind: String,
    /// Largest distance of the tip from the desired path, m.
    #[serde(deserialize_with = "null_as_nan")]
    pub max_normal_error_m: f64,
    /// How far that distance ever rose above its value at t = 0, m: 0 for a controller that
    /// only brings the error down (`max_normal_error_m` minus the start's error, at least 0).
    #[serde(deserialize_with = "null_as_nan", default = "nan")]
    pub peak_excess_m: f64,
    /// Root mean square of that distance over the control periods, m.
    #[serde(deserialize_with = "null_as_nan")]
    pub rms_normal_error_m: f64,
    /// Plant-side progress: arc length of the nearest path point over the path length.
    #[serde(deserialize_with = "null_as_nan")]
    pub final_lambda: f64,
    /// When the arm came to rest at the end point (for completed runs), s; undefined
    /// (`null`) for a run that did not complete.
    pub completion_time_s: Option<f64>,
    /// The last time the normal error exceeded `sim.settle_threshold_m` (default 0.1 mm), s:
    /// 0 if it never did; undefined (`null`) if the error was above it when the run ended
    /// (it never settled).
    #[serde(default)]
    pub settle_time_s: Option<f64>,
    /// The largest normal error after `settle_time_s` (≤ the threshold by definition: how
    /// exactly the path is tracked once the error came down), m; undefined if never settled.
    #[serde(default)]
    pub settled_max_normal_error_m: Option<f64>,
    /// The largest normal error over the run's last `sim.tail_s` (default 0.2 s; for a
    /// completed run, the last `tail_s` before the arm came to rest at the end), m: how
    /// exactly the path is tracked at the end of the run.
    #[serde(deserialize_with = "null_as_nan", default = "nan")]
    pub tail_max_normal_error_m: f64,
    /// The normal error when the run ended, m.
    #[serde(deserialize_with = "null_as_nan", default = "nan")]
    pub final_normal_error_m: f64,
    /// The plan's duration, s.
    #[serde(deserialize_with = "null_as_nan")]
    pub plan_duration_s: f64,
    /// Fraction of control periods with a joint's applied torque at its limit.
    #[serde(deserialize_with = "null_as_nan")]
    pub saturation_fraction: f64,
    /// Fraction of control periods where `ẍ_c` was infeasible and projected.
    #[serde(deserialize_with = "null_as_nan")]
    pub projection_fraction: f64,
    /// Largest applied torque beyond its limit, relative to the limit: a sanity figure of the
    /// plant, which clamps every command (so it is 0). Not a bound: see `max_eq17_excess`.
    #[serde(deserialize_with = "null_as_nan")]
    pub max_torque_excess: f64,
    /// Largest amount by which the controller's own torque, before any clamp (its own, the
    /// actuator's), exceeds a limit, relative to the limit. For the proposed method eq. 17
    /// gives a torque within the limits by construction: 0 up to rounding.
    #[serde(deserialize_with = "null_as_nan", default = "nan")]
    pub max_eq17_excess: f64,
    /// Largest commanded torque beyond its limit, relative to the limit: how far the command
    /// and the real (clamped) torque part.
    #[serde(deserialize_with = "null_as_nan")]
    pub max_command_excess: f64,
    /// Distance of the tip from the path's end point when the run ended, m.
    #[serde(deserialize_with = "null_as_nan")]
    pub end_error_m: f64,
    /// How the run ended.
    pub status: Status,
    /// Why it ended so, in words.
    pub reason: String,
    /// Control periods simulated.
    pub periods: usize,
    /// The simulated time, s.
    #[serde(deserialize_with = "null_as_nan")]
    pub sim_time_s: f64,
    /// Largest error of the tool's yaw from the path's `ψ_d` at the tip's nearest path point,
    /// `|ψ − ψ_d|` on the nearest copy, rad (a path with `path.yaw`, n = 4; absent otherwise).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_yaw_error_rad: Option<f64>,
    /// Root mean square of that error over the control periods, rad (absent without a yaw).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rms_yaw_error_rad: Option<f64>,
}

/// JSON writes a NaN (the metrics of a faulted run) as `null`: read it back as NaN, so every
/// run's metrics round-trip through a study file.
fn nan() -> f64 {
    f64::NAN
}

fn null_as_nan<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

impl Metrics {
    /// The metrics of a run before its first period.
    pub fn start(controller: &str, kind: &str, plan_duration: f64) -> Self {
        Metrics {
            controller: controller.to_string(),
            kind: kind.to_string(),
            max_normal_error_m: 0.0,
            peak_excess_m: 0.0,
            rms_normal_error_m: 0.0,
            final_lambda: 0.0,
            completion_time_s: None,
            settle_time_s: None,
            settled_max_normal_error_m: None,
            tail_max_normal_error_m: f64::NAN,
            final_normal_error_m: f64::NAN,
            plan_duration_s: plan_duration,
            saturation_fraction: 0.0,
            projection_fraction: 0.0,
            max_torque_excess: 0.0,
            max_eq17_excess: 0.0,
            max_command_excess: 0.0,
            end_error_m: f64::NAN,
            status: Status::Stalled,
            reason: String::new(),
            periods: 0,
            sim_time_s: 0.0,
            max_yaw_error_rad: None,
            rms_yaw_error_rad: None,
        }
    }

    /// A run that failed before or outside the loop: no figures, status `fault`.
    pub fn fault(controller: &str, kind: &str, plan_duration: f64, reason: String) -> Self {
        Metrics {
            max_normal_error_m: f64::NAN,
            peak_excess_m: f64::NAN,
            rms_normal_error_m: f64::NAN,
            final_lambda: f64::NAN,
            saturation_fraction: f64::NAN,
            projection_fraction: f64::NAN,
            max_torque_excess: f64::NAN,
            max_eq17_excess: f64::NAN,
            max_command_excess: f64::NAN,
            status: Status::Fault,
            reason,
            ..Self::start(controller, kind, plan_duration)
        }
    }

    /// A numeric metric by its key, for bounds: `None` for an unknown key, `Some(Err(why))`
    /// where the metric is undefined for this run (the completion time of a run that did not
    /// complete, the settle time of a run that never settled, any figure of a faulted run).
    pub fn value(&self, key: &str) -> Option<Result<f64, String>> {
        let not_completed = || {
            format!(
                "undefined: the run did not complete ({}: {})",
                self.status.as_str(),
                self.reason
            )
        };
        let not_settled = || {
            if self.final_normal_error_m.is_finite() {
                format!(
                    "undefined: the error never settled (final normal error {:.4} mm)",
                    self.final_normal_error_m * 1e3
                )
            } else {
                format!(
                    "undefined: no finite final error ({}: {})",
                    self.status.as_str(),
                    self.reason
                )
            }
        };
        let v = match key {
            "max_normal_error_m" => self.max_normal_error_m,
            "peak_excess_m" => self.peak_excess_m,
            "rms_normal_error_m" => self.rms_normal_error_m,
            "final_lambda" => self.final_lambda,
            "completion_time_s" => match self.completion_time_s {
                Some(t) => t,
                None => return Some(Err(not_completed())),
            },
            "settle_time_s" => match self.settle_time_s {
                Some(t) => t,
                None => return Some(Err(not_settled())),
            },
            "settled_max_normal_error_m" => match self.settled_max_normal_error_m {
                Some(e) => e,
                None => return Some(Err(not_settled())),
            },
            "tail_max_normal_error_m" => self.tail_max_normal_error_m,
            "final_normal_error_m" => self.final_normal_error_m,
            "plan_duration_s" => self.plan_duration_s,
            "saturation_fraction" => self.saturation_fraction,
            "projection_fraction" => self.projection_fraction,
            "max_torque_excess" => self.max_torque_excess,
            "max_eq17_excess" => self.max_eq17_excess,
            "max_command_excess" => self.max_command_excess,
            "end_error_m" => self.end_error_m,
            "sim_time_s" => self.sim_time_s,
            "time_ratio" => match self.completion_time_s {
                Some(t) => t / self.plan_duration_s,
                None => return Some(Err(not_completed())),
            },
            "max_yaw_error_rad" | "rms_yaw_error_rad" => {
                let v = if key == "max_yaw_error_rad" {
                    self.max_yaw_error_rad
                } else {
                    self.rms_yaw_error_rad
                };
                match v {
                    Some(v) => v,
                    None => {
                        return Some(Err(
                            "undefined: the path has no tool yaw (path.yaw)".to_string()
                        ))
                    }
                }
            }
            _ => return None,
        };
        Some(if v.is_finite() {
            Ok(v)
        } else {
            Err(format!(
                "undefined: not a finite value ({}: {})",
                self.status.as_str(),
                self.reason
            ))
        })
    }

    /// A numeric metric by its key, for tables and statistics: NaN where it is undefined.
    pub fn get(&self, key: &str) -> Option<f64> {
        self.value(key).map(|v| v.unwrap_or(f64::NAN))
    }

    /// The numeric metric keys.
    pub const KEYS: [&'static str; 20] = [
        "max_normal_error_m",
        "peak_excess_m",
        "rms_normal_error_m",
        "final_lambda",
        "completion_time_s",
        "settle_time_s",
        "settled_max_normal_error_m",
        "tail_max_normal_error_m",
        "final_normal_error_m",
        "plan_duration_s",
        "saturation_fraction",
        "projection_fraction",
        "max_torque_excess",
        "max_eq17_excess",
        "max_command_excess",
        "end_error_m",
        "sim_time_s",
        "time_ratio",
        "max_yaw_error_rad",
        "rms_yaw_error_rad",
    ];

    /// Keys that are reported but cannot be bounds, with the reason.
    pub const NOT_BOUNDS: [(&'static str, &'static str); 1] = [(
        "max_torque_excess",
        "is a plant sanity figure (always 0: the plant clamps every command); bound max_eq17_excess (the controller's torque before any clamp) or max_command_excess instead",
    )];
}

/// Percentile `p` (0–100) of `values` by linear interpolation between order statistics;
/// NaN sorts last. The one definition behind the `pNN_<metric>` bounds
/// ([`crate::bench::check`]) and the percentiles of a study summary ([`crate::study::Summary`]).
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

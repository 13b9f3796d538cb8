//! Run status and the metrics of one controller run, measured on the plant side.

use serde::{Deserialize, Deserializer, Serialize};

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// λ reached 1 and the tip came to rest at the end point (within 0.5 mm).
    Completed,
    /// The arm stopped (or time ran out) before finishing.
    Stalled,
    /// A non-finite or runaway state.
    Diverged,
    /// The controller or the plant failed.
    Fault,
}

impl Status {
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
    pub controller: String,
    pub kind: String,
    /// Largest distance of the tip from the desired path, m.
    #[serde(deserialize_with = "null_as_nan")]
    pub max_normal_error_m: f64,
    /// Root mean square of that distance over the control periods, m.
    #[serde(deserialize_with = "null_as_nan")]
    pub rms_normal_error_m: f64,
    /// Plant-side progress: arc length of the nearest path point over the path length.
    #[serde(deserialize_with = "null_as_nan")]
    pub final_lambda: f64,
    /// When the arm came to rest at the end point (for completed runs), s.
    pub completion_time_s: Option<f64>,
    #[serde(deserialize_with = "null_as_nan")]
    pub plan_duration_s: f64,
    /// Fraction of control periods with a joint's applied torque at its limit.
    #[serde(deserialize_with = "null_as_nan")]
    pub saturation_fraction: f64,
    /// Fraction of control periods where `ẍ_c` was infeasible and projected.
    #[serde(deserialize_with = "null_as_nan")]
    pub projection_fraction: f64,
    /// Largest applied torque beyond its limit, relative to the limit (must be 0).
    #[serde(deserialize_with = "null_as_nan")]
    pub max_torque_excess: f64,
    /// Largest commanded torque beyond its limit, relative to the limit: how far the command
    /// and the real (clamped) torque part.
    #[serde(deserialize_with = "null_as_nan")]
    pub max_command_excess: f64,
    /// Distance of the tip from the path's end point when the run ended, m.
    #[serde(deserialize_with = "null_as_nan")]
    pub end_error_m: f64,
    pub status: Status,
    pub reason: String,
    /// Control periods simulated and the simulated time, s.
    pub periods: usize,
    #[serde(deserialize_with = "null_as_nan")]
    pub sim_time_s: f64,
}

/// JSON writes a NaN (the metrics of a faulted run) as `null`: read it back as NaN, so every
/// run's metrics round-trip through a study file.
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
            rms_normal_error_m: 0.0,
            final_lambda: 0.0,
            completion_time_s: None,
            plan_duration_s: plan_duration,
            saturation_fraction: 0.0,
            projection_fraction: 0.0,
            max_torque_excess: 0.0,
            max_command_excess: 0.0,
            end_error_m: f64::NAN,
            status: Status::Stalled,
            reason: String::new(),
            periods: 0,
            sim_time_s: 0.0,
        }
    }

    /// A run that failed before or outside the loop: no figures, status `fault`.
    pub fn fault(controller: &str, kind: &str, plan_duration: f64, reason: String) -> Self {
        Metrics {
            max_normal_error_m: f64::NAN,
            rms_normal_error_m: f64::NAN,
            final_lambda: f64::NAN,
            saturation_fraction: f64::NAN,
            projection_fraction: f64::NAN,
            max_torque_excess: f64::NAN,
            max_command_excess: f64::NAN,
            status: Status::Fault,
            reason,
            ..Self::start(controller, kind, plan_duration)
        }
    }

    /// A numeric metric by its key, for bounds and tables.
    pub fn get(&self, key: &str) -> Option<f64> {
        Some(match key {
            "max_normal_error_m" => self.max_normal_error_m,
            "rms_normal_error_m" => self.rms_normal_error_m,
            "final_lambda" => self.final_lambda,
            "completion_time_s" => self.completion_time_s.unwrap_or(f64::INFINITY),
            "plan_duration_s" => self.plan_duration_s,
            "saturation_fraction" => self.saturation_fraction,
            "projection_fraction" => self.projection_fraction,
            "max_torque_excess" => self.max_torque_excess,
            "max_command_excess" => self.max_command_excess,
            "end_error_m" => self.end_error_m,
            "sim_time_s" => self.sim_time_s,
            "time_ratio" => self.completion_time_s.unwrap_or(f64::INFINITY) / self.plan_duration_s,
            _ => return None,
        })
    }

    /// The numeric metric keys.
    pub const KEYS: [&'static str; 12] = [
        "max_normal_error_m",
        "rms_normal_error_m",
        "final_lambda",
        "completion_time_s",
        "plan_duration_s",
        "saturation_fraction",
        "projection_fraction",
        "max_torque_excess",
        "max_command_excess",
        "end_error_m",
        "sim_time_s",
        "time_ratio",
    ];
}

//! Run status and the metrics of one controller run, measured on the plant side.

use serde::Serialize;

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
    pub max_normal_error_m: f64,
    /// Root mean square of that distance over the control periods, m.
    pub rms_normal_error_m: f64,
    /// Plant-side progress: arc length of the nearest path point over the path length.
    pub final_lambda: f64,
    /// When the arm came to rest at the end point (for completed runs), s.
    pub completion_time_s: Option<f64>,
    pub plan_duration_s: f64,
    /// Fraction of control periods with a joint's applied torque at its limit.
    pub saturation_fraction: f64,
    /// Fraction of control periods where `ẍ_c` was infeasible and projected.
    pub projection_fraction: f64,
    /// Largest applied torque beyond its limit, relative to the limit (must be 0).
    pub max_torque_excess: f64,
    /// Distance of the tip from the path's end point when the run ended, m.
    pub end_error_m: f64,
    pub status: Status,
    pub reason: String,
    /// Control periods simulated and the simulated time, s.
    pub periods: usize,
    pub sim_time_s: f64,
}

impl Metrics {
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
            "end_error_m" => self.end_error_m,
            "sim_time_s" => self.sim_time_s,
            "time_ratio" => self.completion_time_s.unwrap_or(f64::INFINITY) / self.plan_duration_s,
            _ => return None,
        })
    }

    /// The numeric metric keys.
    pub const KEYS: [&'static str; 11] = [
        "max_normal_error_m",
        "rms_normal_error_m",
        "final_lambda",
        "completion_time_s",
        "plan_duration_s",
        "saturation_fraction",
        "projection_fraction",
        "max_torque_excess",
        "end_error_m",
        "sim_time_s",
        "time_ratio",
    ];
}

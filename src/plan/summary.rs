//! The plan as reported with every run: duration, margin, resolution, nodes, replay excess,
//! switching and zero-inertia points.

use serde::Serialize;

use super::{Plan, SingularPoint, SwitchPoint, VelocitySegment};

/// The plan as reported with a run.
#[derive(Debug, Clone, Serialize, serde::Deserialize, PartialEq)]
pub struct PlanSummary {
    /// The plan's duration, s.
    pub duration_s: f64,
    /// The fraction of each limit it was planned with (`plan.torque_margin`).
    pub torque_margin: f64,
    /// Its grid's intervals (uniform, or the adaptive default's result).
    pub resolution: usize,
    /// Its nodes: the grid with the exact nodes the planner inserts (zero-inertia points,
    /// curvature breaks, the crossings of its arcs).
    pub nodes: usize,
    /// The largest torque excess its verification replay found, relative to the limit.
    pub max_torque_excess: f64,
    /// Each switching point: s and its kind.
    pub switching_points: Vec<(f64, String)>,
    /// Each zero-inertia point: s and the joint's name.
    pub singular_points: Vec<(f64, String)>,
    /// Where the profile follows a joint's velocity limit (left out where it never does, so
    /// that a plan the velocity limits do not bind reports as before they existed).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub velocity_segments: Vec<VelocitySegment>,
}

impl PlanSummary {
    /// The summary of `plan`.
    pub fn of(plan: &Plan) -> Self {
        let kind = |k| {
            serde_json::to_value(k)
                .ok()
                .and_then(|v| v.as_str().map(String::from))
                .unwrap_or_default()
        };
        PlanSummary {
            duration_s: plan.duration,
            torque_margin: plan.torque_margin,
            resolution: plan.resolution,
            nodes: plan.s.len(),
            max_torque_excess: plan.max_torque_excess,
            switching_points: plan
                .switching_points
                .iter()
                .map(|p: &SwitchPoint| (p.s, kind(p.kind)))
                .collect(),
            singular_points: plan
                .singular_points
                .iter()
                .map(|p: &SingularPoint| (p.s, p.joint_name.clone()))
                .collect(),
            velocity_segments: plan.velocity_segments.clone(),
        }
    }
}

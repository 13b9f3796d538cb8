//! The plan as reported with every run: duration, margin, resolution, nodes, replay excess,
//! switching and zero-inertia points.

use serde::Serialize;

use super::{Plan, SingularPoint, SwitchPoint};

/// The plan as reported with a run.
#[derive(Debug, Clone, Serialize, serde::Deserialize, PartialEq)]
pub struct PlanSummary {
    pub duration_s: f64,
    pub torque_margin: f64,
    pub resolution: usize,
    pub nodes: usize,
    pub max_torque_excess: f64,
    pub switching_points: Vec<(f64, String)>,
    pub singular_points: Vec<(f64, String)>,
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
        }
    }
}

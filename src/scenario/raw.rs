//! The scenario file as written: serde structs that mirror the TOML, unknown keys rejected.

use indexmap::IndexMap;
use serde::Deserialize;

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawScenario {
    pub name: Option<String>,
    pub description: Option<String>,
    pub robot: RawRobot,
    pub path: RawPath,
    #[serde(default)]
    pub plan: RawPlan,
    #[serde(default)]
    pub plant: RawPlant,
    #[serde(default)]
    pub initial: RawInitial,
    #[serde(default)]
    pub sim: RawSim,
    #[serde(default)]
    pub disturbance: RawDisturbance,
    /// Each controller's table, validated by its kind (see `crate::control::registry`).
    pub controller: IndexMap<String, toml::Table>,
    #[serde(default)]
    pub expect: IndexMap<String, IndexMap<String, toml::Value>>,
    pub montecarlo: Option<RawMonteCarlo>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawRobot {
    pub urdf: String,
    pub tip: Option<String>,
    pub ik_seed: Option<Vec<f64>>,
    /// Joints held at a value (`{ joint4 = 0.0 }`): fixed in the model and the plant.
    pub locked_joints: Option<IndexMap<String, f64>>,
    /// Where `package://NAME/...` mesh files are (`{ NAME = "dir" }`, relative to the scenario).
    pub package_paths: Option<IndexMap<String, String>>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawPath {
    #[serde(rename = "type")]
    pub kind: String,
    pub center: Option<Vec<f64>>,
    pub radius: Option<f64>,
    pub height: Option<f64>,
    pub start_angle: Option<f64>,
    pub direction: Option<String>,
    pub laps: Option<f64>,
    pub start: Option<Vec<f64>>,
    pub end: Option<Vec<f64>>,
    /// Spline points `[[x, y], ...]`, or a CSV file of them (relative to the scenario).
    pub points: Option<Vec<Vec<f64>>>,
    pub points_file: Option<String>,
    pub closed: Option<bool>,
    /// Polyline corner blend radius, m.
    pub blend_radius: Option<f64>,
    /// Ellipse semi-axes `[a, b]` (m) and rotation (rad).
    pub semi_axes: Option<Vec<f64>>,
    pub rotation: Option<f64>,
    /// The height of a planar curve on an arm with a vertical prismatic joint, m.
    pub z: Option<f64>,
    /// The tool yaw: a number (rad), `"tangent"` or, per point, a 4th entry of the points.
    pub yaw: Option<toml::Value>,
    /// Added to the tangent yaw, rad.
    pub yaw_offset: Option<f64>,
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawPlan {
    pub torque_margin: Option<f64>,
    pub resolution: Option<i64>,
    pub velocity_limits: Option<bool>,
    pub velocity_margin: Option<f64>,
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawPlant {
    /// The plant's own URDF (relative to the scenario); the controllers keep `robot.urdf`.
    pub urdf: Option<String>,
    /// `[plant.mismatch]`: named perturbations of the plant's description.
    pub mismatch: Option<crate::plant::Mismatch>,
    pub friction: Option<String>,
    pub friction_scale: Option<f64>,
    pub payload_kg: Option<f64>,
    pub physics_dt: Option<f64>,
    pub substeps: Option<i64>,
    // Drive and sensor effects (src/plant/drive.rs), each off when absent.
    pub delay_periods: Option<f64>,
    pub actuator_bandwidth_hz: Option<f64>,
    pub torque_slew_rate: Option<f64>,
    pub encoder_counts_per_rev: Option<f64>,
    pub encoder_resolution_m: Option<f64>,
    pub velocity_filter_hz: Option<f64>,
    pub hard_stop_fault: Option<bool>,
    pub overspeed_fault: Option<bool>,
    pub events: Option<Vec<RawEvent>>,
}

/// A `[[plant.events]]` entry: a push (`force`, `duration`) or a payload change.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawEvent {
    pub time: f64,
    pub duration: Option<f64>,
    pub force: Option<Vec<f64>>,
    pub payload_kg: Option<f64>,
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawInitial {
    /// Normal offset of the start point, m (a number for n = 2; [r, z] for n = 3).
    pub normal_offset_m: Option<OneOrMany>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
pub enum OneOrMany {
    One(f64),
    Many(Vec<f64>),
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSim {
    pub control_period: Option<f64>,
    pub max_time: Option<f64>,
    pub end_tolerance_m: Option<f64>,
    pub settle_threshold_m: Option<f64>,
    pub tail_s: Option<f64>,
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawDisturbance {
    pub torque_noise_std: Option<f64>,
    pub sensor_noise_q_std: Option<f64>,
    pub sensor_noise_qd_std: Option<f64>,
    pub seed: Option<i64>,
}

/// Distributions of a Monte Carlo study (see `pathtrack montecarlo`).
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawMonteCarlo {
    pub runs: Option<i64>,
    pub seed: Option<i64>,
    /// `[min, max]` uniform ranges.
    pub friction_scale: Option<Vec<f64>>,
    pub payload_kg: Option<Vec<f64>>,
    pub normal_offset_m: Option<Vec<f64>>,
    pub torque_noise_std: Option<Vec<f64>>,
    pub sensor_noise_q_std: Option<Vec<f64>>,
    pub sensor_noise_qd_std: Option<Vec<f64>>,
    // Drive and sensor effects: `[min, max]` (whole numbers for the integer keys).
    pub delay_periods: Option<Vec<f64>>,
    pub actuator_bandwidth_hz: Option<Vec<f64>>,
    pub torque_slew_rate: Option<Vec<f64>>,
    pub encoder_counts_per_rev: Option<Vec<f64>>,
    pub encoder_resolution_m: Option<Vec<f64>>,
    pub velocity_filter_hz: Option<Vec<f64>>,
    /// `[montecarlo.mismatch]`: `[plant.mismatch]` with `[min, max]` for each value.
    pub mismatch: Option<crate::plant::MismatchRanges>,
}

//! The bench's own MCAP messages (JSON) and their JSON schemas. Where a standard shape exists
//! it is used: ROS 2 `sensor_msgs/msg/JointState` for the joint state; the rest are named
//! `pathtrack.<Type>`. Non-finite numbers (NaN where a controller has no such quantity) are
//! written as `null`, which the schemas allow.

use serde::Serialize;
use serde_json::{json, Value};

use super::foxglove_json::Time;
use crate::control::Phase;
use crate::sim::Metrics;

/// ROS 2 `std_msgs/msg/Header`.
#[derive(Debug, Serialize)]
pub struct Header<'a> {
    pub stamp: Time,
    pub frame_id: &'a str,
}

/// ROS 2 `sensor_msgs/msg/JointState`: rad, rad/s, N·m (the applied torque).
#[derive(Debug, Serialize)]
pub struct JointState<'a> {
    pub header: Header<'a>,
    pub name: &'a [String],
    pub position: &'a [f64],
    pub velocity: &'a [f64],
    pub effort: &'a [f64],
}

/// `pathtrack.Torque`: per joint, N·m.
#[derive(Debug, Serialize)]
pub struct Torque<'a> {
    pub timestamp: Time,
    pub name: &'a [String],
    /// What the controller asked for (with torque noise, before clamping).
    pub commanded: &'a [f64],
    /// What the plant applied (clamped to the limits).
    pub applied: &'a [f64],
    /// The symmetric limits `|τ| ≤ limit`.
    pub limit: &'a [f64],
    /// Applied torque at its limit.
    pub saturated: &'a [bool],
}

/// `pathtrack.PathState`: where the tip is relative to the path.
#[derive(Debug, Serialize)]
pub struct PathState<'a> {
    pub timestamp: Time,
    /// Plant side: distance of the tip from the desired path, m.
    pub normal_error_m: f64,
    /// Plant side: arc-length progress along the path, in [0, 1].
    pub lambda: f64,
    /// Controller side: `x − x_d` (n − 1 values).
    pub deviation: &'a [f64],
    /// Controller side: path coordinate s, its rate ṡ, the plan's ṡ_n(s), and λ.
    pub s: f64,
    pub sdot: f64,
    pub sdot_n: f64,
    pub lambda_controller: f64,
}

/// `pathtrack.Internals`: the accelerations of method §4.
#[derive(Debug, Serialize)]
pub struct Internals<'a> {
    pub timestamp: Time,
    /// Wanted and realised normal accelerations `ẍ_c`, `ẍ_a` (n − 1 values).
    pub xdd_c: &'a [f64],
    pub xdd_a: &'a [f64],
    /// Ũ' for n = 2: `[ẍ_min, ẍ_max]`.
    pub u_prime: [f64; 2],
    /// The feasible `[s̈_min, s̈_max]` at `ẍ_a`; the wanted and realised `s̈_c`, `s̈_a`.
    pub sdd_min: f64,
    pub sdd_max: f64,
    pub sdd_c: f64,
    pub sdd_a: f64,
    /// Whether `ẍ_c` was infeasible and projected onto Ũ'.
    pub projected: bool,
    pub phase: Phase,
    /// Reference s of the time-scaling baseline.
    pub s_ref: f64,
    /// The torque the controller returned beyond a limit, relative (measured by the loop,
    /// before any clamp).
    pub eq17_excess: f64,
}

/// `pathtrack.Metrics`: a run's final metrics, its status and why it ended.
#[derive(Debug, Serialize)]
pub struct RunMetrics<'a> {
    pub timestamp: Time,
    #[serde(flatten)]
    pub metrics: &'a Metrics,
    /// Control periods the recording holds (the metrics' `periods` stop where a completed
    /// run came to rest; the settle window after it is recorded too).
    pub recorded_periods: usize,
}

/// `pathtrack.Plan`: the nominal profile in the phase plane.
#[derive(Debug, Serialize)]
pub struct PlanCurves<'a> {
    pub timestamp: Time,
    pub s: &'a [f64],
    /// ṡ_n(s) at the nodes.
    pub sdot_n: &'a [f64],
    /// ṡ_max(s), the maximum velocity curve (null where unbounded).
    pub sdot_max: &'a [f64],
    pub duration_s: f64,
}

fn time() -> Value {
    json!({
        "type": "object",
        "properties": {
            "sec": {"type": "integer", "minimum": 0},
            "nsec": {"type": "integer", "minimum": 0, "maximum": 999_999_999}
        },
        "required": ["sec", "nsec"]
    })
}

fn numbers(description: &str) -> Value {
    json!({"type": "array", "items": {"type": ["number", "null"]}, "description": description})
}

fn number(description: &str) -> Value {
    json!({"type": ["number", "null"], "description": description})
}

fn object(title: &str, description: &str, properties: Value) -> Value {
    let required: Vec<Value> = properties
        .as_object()
        .map(|m| m.keys().map(|k| json!(k)).collect())
        .unwrap_or_default();
    json!({
        "$schema": "http://json-schema.org/draft-07/schema#",
        "title": title,
        "description": description,
        "type": "object",
        "properties": properties,
        "required": required
    })
}

/// Schema name of [`JointState`].
pub const JOINT_STATE: &str = "sensor_msgs/msg/JointState";
/// Schema name of [`Torque`].
pub const TORQUE: &str = "pathtrack.Torque";
/// Schema name of [`PathState`].
pub const PATH_STATE: &str = "pathtrack.PathState";
/// Schema name of [`Internals`].
pub const INTERNALS: &str = "pathtrack.Internals";
/// Schema name of [`RunMetrics`].
pub const METRICS: &str = "pathtrack.Metrics";
/// Schema name of [`PlanCurves`].
pub const PLAN: &str = "pathtrack.Plan";

/// The JSON schema of one of the bench's messages, by schema name.
pub fn schema(name: &str) -> Option<Value> {
    Some(match name {
        JOINT_STATE => object(
            JOINT_STATE,
            "ROS 2 joint state: rad, rad/s, N·m (applied torque)",
            json!({
                "header": {
                    "type": "object",
                    "properties": {"stamp": time(), "frame_id": {"type": "string"}},
                    "required": ["stamp", "frame_id"]
                },
                "name": {"type": "array", "items": {"type": "string"}},
                "position": numbers("rad"),
                "velocity": numbers("rad/s"),
                "effort": numbers("N·m")
            }),
        ),
        TORQUE => object(
            TORQUE,
            "Joint torques, N·m: commanded, applied, limits, saturated",
            json!({
                "timestamp": time(),
                "name": {"type": "array", "items": {"type": "string"}},
                "commanded": numbers("controller output (with torque noise), N·m"),
                "applied": numbers("applied by the plant after clamping, N·m"),
                "limit": numbers("|τ| ≤ limit, N·m"),
                "saturated": {"type": "array", "items": {"type": "boolean"}}
            }),
        ),
        PATH_STATE => object(
            PATH_STATE,
            "Tip relative to the path: plant-side error and progress, controller path coordinates",
            json!({
                "timestamp": time(),
                "normal_error_m": number("plant: distance from the desired path, m"),
                "lambda": number("plant: progress along the path in [0, 1]"),
                "deviation": numbers("controller: x − x_d"),
                "s": number("controller: path coordinate"),
                "sdot": number("controller: ṡ"),
                "sdot_n": number("plan: ṡ_n(s)"),
                "lambda_controller": number("controller: (s − s0)/(sf − s0)")
            }),
        ),
        INTERNALS => object(
            INTERNALS,
            "Accelerations of the method: ẍ_c, ẍ_a, Ũ', [s̈_min, s̈_max], s̈_c, s̈_a",
            json!({
                "timestamp": time(),
                "xdd_c": numbers("wanted normal acceleration ẍ_c"),
                "xdd_a": numbers("realised normal acceleration ẍ_a"),
                "u_prime": numbers("Ũ' = [ẍ_min, ẍ_max] (n = 2)"),
                "sdd_min": number("s̈_min at ẍ_a"),
                "sdd_max": number("s̈_max at ẍ_a"),
                "sdd_c": number("wanted s̈_c"),
                "sdd_a": number("realised s̈_a"),
                "projected": {"type": "boolean"},
                "phase": {"type": "string", "enum": ["tracking", "terminal"]},
                "s_ref": number("reference s (time-scaling baseline)"),
                "eq17_excess": number("the torque the controller returned, before any clamp, beyond a limit, relative (measured by the loop)")
            }),
        ),
        METRICS => object(
            METRICS,
            "Final metrics of a run, its status and why it ended",
            json!({
                "timestamp": time(),
                "controller": {"type": "string"},
                "kind": {"type": "string"},
                "max_normal_error_m": number("m"),
                "peak_excess_m": number("m: how far the normal error rose above its value at t = 0"),
                "rms_normal_error_m": number("m"),
                "final_lambda": number(""),
                "completion_time_s": number("s; null if the run did not complete"),
                "settle_time_s": number("s: last time the normal error exceeded sim.settle_threshold_m; null if it never settled"),
                "settled_max_normal_error_m": number("m: the largest normal error after settling; null if it never settled"),
                "tail_max_normal_error_m": number("m: the largest normal error over the run's last sim.tail_s"),
                "final_normal_error_m": number("m"),
                "plan_duration_s": number("s"),
                "saturation_fraction": number(""),
                "projection_fraction": number(""),
                "max_torque_excess": number("applied beyond the limit, relative (plant sanity figure: 0)"),
                "max_eq17_excess": number("the controller's torque before any clamp beyond a limit, relative"),
                "max_command_excess": number("relative to the limit"),
                "end_error_m": number("m"),
                "status": {"type": "string", "enum": ["completed", "stalled", "diverged", "fault"]},
                "reason": {"type": "string"},
                "periods": {"type": "integer", "minimum": 0},
                "sim_time_s": number("s"),
                "recorded_periods": {"type": "integer", "minimum": 0}
            }),
        ),
        PLAN => object(
            PLAN,
            "The nominal profile: ṡ_n(s) and the maximum velocity curve ṡ_max(s) at the nodes",
            json!({
                "timestamp": time(),
                "s": numbers("nodes"),
                "sdot_n": numbers("ṡ_n(s)"),
                "sdot_max": numbers("ṡ_max(s), null where unbounded"),
                "duration_s": number("s")
            }),
        ),
        _ => return None,
    })
}

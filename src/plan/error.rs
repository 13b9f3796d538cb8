//! Errors of the planner: each names the s where the path fails.

/// Why a path cannot be planned.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    #[error("the path leaves the workspace at s = {s:.6}: the tip cannot reach {point:?} (closest miss {miss:.3e} m)")]
    Workspace { s: f64, point: Vec<f64>, miss: f64 },
    #[error("the path passes through a kinematic singularity at s = {s:.6} (relative det J2 = {det:.3e})")]
    Singularity { s: f64, det: f64 },
    #[error("the path map is singular at s = {s:.6}")]
    PathSingular { s: f64 },
    #[error("joint '{joint}' leaves its limits [{lower}, {upper}] at s = {s:.6} (θ = {value:.6})")]
    JointLimit {
        joint: String,
        s: f64,
        value: f64,
        lower: f64,
        upper: f64,
    },
    #[error("the torque limits cannot hold the path at rest at s = {s:.6}: joint '{joint}' needs {needed:.4} but its limit is {limit:.4}")]
    HoldAtRest {
        s: f64,
        joint: String,
        needed: f64,
        limit: f64,
    },
    #[error("no positive path speed is feasible at s = {s:.6}: {reason}")]
    Infeasible { s: f64, reason: String },
    #[error("invalid plan option {field} = {value}: {reason}")]
    Option {
        field: &'static str,
        value: String,
        reason: String,
    },
    #[error("the path has {path} coordinates but the arm has {dof} joints")]
    Dimension { path: usize, dof: usize },
    #[error("non-finite value at s = {s:.6} ({what})")]
    NonFinite { s: f64, what: String },
    #[error("the plan fails its verification replay: torque {:.3} % beyond a limit at s = {s:.6} (the bound is {:.1} %); the path is too short or too sharp for the resolution", .excess * 100.0, .bound * 100.0)]
    Verification { s: f64, excess: f64, bound: f64 },
    #[error("the plan fails its verification replay: a joint {:.3} % beyond its velocity limit at s = {s:.6} (the bound is {:.1} %)", .excess * 100.0, .bound * 100.0)]
    VelocityVerification { s: f64, excess: f64, bound: f64 },
}

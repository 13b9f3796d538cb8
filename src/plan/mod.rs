//! The offline half of the method (method §3): the time-optimal profile along a path under
//! the joint torque limits, and its verification.

pub(crate) mod constraints;
mod controllable;
mod error;
mod planner;
mod profile;
// Public for `tests/suite/plan.rs` only, which evaluates the planner's own coefficients between the
// plan's nodes (no other API gives them); not part of the documented surface.
#[doc(hidden)]
pub mod sampler;
mod summary;
pub mod verify;

pub use controllable::{ControllableSets, Reserve, Shift};
pub use error::PlanError;
pub use planner::{
    plan, PlanOptions, DEFAULT_RESOLUTION, MAX_ADAPTIVE_INTERVALS, MAX_ADAPTIVE_ROUNDS,
    RESOLUTIONS, TARGET_EXCESS,
};
pub use profile::{
    ActiveBound, Bound, Plan, SingularPoint, SwitchKind, SwitchPoint, VelocitySegment,
};
pub use summary::PlanSummary;

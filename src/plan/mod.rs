//! The offline half of the method (method §3): the time-optimal profile along a path under
//! the joint torque limits, and its verification.

pub mod constraints;
pub mod controllable;
mod error;
mod planner;
mod profile;
pub mod sampler;
mod summary;
pub mod verify;

pub use controllable::{ControllableSets, Reserve, Shift};
pub use error::PlanError;
pub use planner::{plan, PlanOptions, RESOLUTIONS};
pub use profile::{Plan, SingularPoint, SwitchKind, SwitchPoint};
pub use summary::PlanSummary;

//! Deliberately broken variants of the built-in controllers, for the bench's own tests only
//! (`tests/suite/broken_controllers.rs`: every variant must fail a shipped `[expect]` bound).
//! Hidden from the documentation and not part of the API: no scenario key and no command
//! reaches them, and a scenario names only the genuine kinds.
//!
//! Some variants are plain configurations of the genuine controllers (gains at zero,
//! `reserve_accel = 0`, `online_sets = false`) and need no switch; the others are here.

use super::{
    AraiTachi, AraiTachiGains, AraiTachiRobust, Controller, ControllerContext, RobustOptions,
    TimeScaling, TimeScalingGains,
};
use crate::model::ModelError;

pub use super::arai_tachi::Sabotage;
pub use super::arai_tachi_robust::RobustSabotage;
pub use super::time_scaling::TimeScalingSabotage;

/// `arai-tachi` with `sabotage`.
pub fn arai_tachi(
    name: &str,
    ctx: &ControllerContext,
    gains: AraiTachiGains,
    sabotage: Sabotage,
) -> Result<Box<dyn Controller>, ModelError> {
    Ok(Box::new(
        AraiTachi::new(name, ctx, gains)?.sabotaged(sabotage),
    ))
}

/// `arai-tachi-robust` with `sabotage`.
pub fn arai_tachi_robust(
    name: &str,
    ctx: &ControllerContext,
    options: RobustOptions,
    sabotage: RobustSabotage,
) -> Result<Box<dyn Controller>, ModelError> {
    Ok(Box::new(
        AraiTachiRobust::new(name, ctx, options)?.sabotaged(sabotage),
    ))
}

/// `time-scaling` with `sabotage`.
pub fn time_scaling(
    name: &str,
    ctx: &ControllerContext,
    gains: TimeScalingGains,
    sabotage: TimeScalingSabotage,
) -> Result<Box<dyn Controller>, ModelError> {
    Ok(Box::new(
        TimeScaling::new(name, ctx, gains)?.sabotaged(sabotage),
    ))
}

/// `controllable-set` (robustness `margin`) with `sabotage`.
pub fn controllable_set(
    name: &str,
    ctx: &ControllerContext,
    gains: TimeScalingGains,
    margin: f64,
    sabotage: TimeScalingSabotage,
) -> Result<Box<dyn Controller>, ModelError> {
    Ok(Box::new(
        TimeScaling::controllable_set(name, ctx, gains, margin)?.sabotaged(sabotage),
    ))
}

//! `[disturbance]`: the loop's torque and sensor noise and its seed.

use super::check::Check;
use super::raw::RawDisturbance;
use super::ScenarioError;
use crate::sim::Disturbances;

/// Reads `[disturbance]` (absent: no noise, seed 0).
pub(super) fn read(c: &Check, d: &RawDisturbance) -> Result<Disturbances, ScenarioError> {
    Ok(Disturbances {
        torque_noise_std: c.non_negative(
            "disturbance.torque_noise_std",
            d.torque_noise_std.unwrap_or(0.0),
        )?,
        sensor_noise_q_std: c.non_negative(
            "disturbance.sensor_noise_q_std",
            d.sensor_noise_q_std.unwrap_or(0.0),
        )?,
        sensor_noise_qd_std: c.non_negative(
            "disturbance.sensor_noise_qd_std",
            d.sensor_noise_qd_std.unwrap_or(0.0),
        )?,
        seed: c.seed("disturbance.seed", d.seed)?,
    })
}

//! The `[plant]` keys of the drive and its sensors, the hard-stop and overspeed trips and the
//! `[[plant.events]]`, and their `[montecarlo]` ranges: validated here, with the rules of
//! [`DriveOptions::check`] for single values, sweep values and range ends alike.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::raw::{RawMonteCarlo, RawPlant};
use super::{Range, ScenarioError};
use crate::plant::{
    DriveOptions, EventKind, PlantEvent, PlantEvents, PlantOptions, MAX_EVENTS, MAX_PAYLOAD_KG,
};

/// `[montecarlo]` uniform ranges of the drive options (absent: the scenario's value). Integer
/// keys draw whole numbers, each of `min..=max` equally likely.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct DriveRanges {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub delay_periods: Option<Range>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub actuator_bandwidth_hz: Option<Range>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque_slew_rate: Option<Range>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub encoder_counts_per_rev: Option<Range>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub encoder_resolution_m: Option<Range>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity_filter_hz: Option<Range>,
}

impl DriveRanges {
    /// The range of `key` (one of [`crate::plant::DRIVE_KEYS`]).
    pub fn get(&self, key: &str) -> Option<Range> {
        match key {
            "delay_periods" => self.delay_periods,
            "actuator_bandwidth_hz" => self.actuator_bandwidth_hz,
            "torque_slew_rate" => self.torque_slew_rate,
            "encoder_counts_per_rev" => self.encoder_counts_per_rev,
            "encoder_resolution_m" => self.encoder_resolution_m,
            "velocity_filter_hz" => self.velocity_filter_hz,
            _ => None,
        }
    }
}

fn err(file: &Path, field: &str, message: impl Into<String>) -> ScenarioError {
    ScenarioError::new(file, field, message)
}

/// Reads the drive keys, the trips and the events of `[plant]` into `plant`.
pub(super) fn read_plant(
    file: &Path,
    raw: &RawPlant,
    plant: &mut PlantOptions,
) -> Result<(), ScenarioError> {
    let given = [
        ("delay_periods", raw.delay_periods),
        ("actuator_bandwidth_hz", raw.actuator_bandwidth_hz),
        ("torque_slew_rate", raw.torque_slew_rate),
        ("encoder_counts_per_rev", raw.encoder_counts_per_rev),
        ("encoder_resolution_m", raw.encoder_resolution_m),
        ("velocity_filter_hz", raw.velocity_filter_hz),
    ];
    for (key, v) in given {
        if let Some(v) = v {
            plant
                .drive
                .set(key, v)
                .map_err(|m| err(file, &format!("plant.{key}"), m))?;
        }
    }
    plant.hard_stop_fault = raw.hard_stop_fault.unwrap_or(false);
    plant.overspeed_fault = raw.overspeed_fault.unwrap_or(false);
    let Some(events) = &raw.events else {
        return Ok(());
    };
    let mut list = Vec::with_capacity(events.len());
    for (i, e) in events.iter().enumerate() {
        let field = |k: &str| format!("plant.events[{i}].{k}");
        if !(e.time.is_finite() && e.time >= 0.0) {
            return Err(err(
                file,
                &field("time"),
                format!("{} s must be a finite number ≥ 0", e.time),
            ));
        }
        let kind = match (&e.force, e.duration, e.payload_kg) {
            (Some(force), duration, None) => {
                if force.len() != 3 || force.iter().any(|f| !f.is_finite()) {
                    return Err(err(
                        file,
                        &field("force"),
                        format!("{force:?} must be 3 finite numbers (N, world frame)"),
                    ));
                }
                let duration = duration
                    .ok_or_else(|| err(file, &field("duration"), "a push needs a duration (s)"))?;
                if !(duration.is_finite() && duration > 0.0) {
                    return Err(err(
                        file,
                        &field("duration"),
                        format!("{duration} s must be a finite number > 0"),
                    ));
                }
                let push = EventKind::Push {
                    force: [force[0], force[1], force[2]],
                    duration,
                };
                // Event times round to the physics step: a push that starts and ends on the
                // same step would act on none (issue 39 item 15).
                let h = plant.physics_dt;
                let (a, b) = PlantEvents::steps(
                    &PlantEvent {
                        time: e.time,
                        kind: push,
                    },
                    h,
                );
                if a >= b {
                    return Err(err(
                        file,
                        &field("duration"),
                        format!(
                            "{duration} s from {} s acts on no physics step of plant.physics_dt = {h} s (its start and end round to the same step): a push lasts at least about one step",
                            e.time
                        ),
                    ));
                }
                push
            }
            (None, None, Some(kg)) => {
                if !(kg.is_finite() && (0.0..=MAX_PAYLOAD_KG).contains(&kg)) {
                    return Err(err(
                        file,
                        &field("payload_kg"),
                        format!("{kg} kg must be between 0 and {MAX_PAYLOAD_KG}"),
                    ));
                }
                EventKind::Payload { kg }
            }
            (None, Some(_), Some(_)) => {
                return Err(err(
                    file,
                    &field("duration"),
                    "a payload change has no duration",
                ))
            }
            (Some(_), _, Some(_)) => {
                return Err(err(
                    file,
                    &format!("plant.events[{i}]"),
                    "is a push (force, duration) or a payload change (payload_kg), not both",
                ))
            }
            (None, _, None) => {
                return Err(err(
                    file,
                    &format!("plant.events[{i}]"),
                    "needs force and duration (a push) or payload_kg (a payload change)",
                ))
            }
        };
        list.push(PlantEvent { time: e.time, kind });
    }
    plant.events = PlantEvents::new(&list).map_err(|cap| {
        err(
            file,
            "plant.events",
            format!("{} events: at most {cap} (MAX_EVENTS)", list.len()),
        )
    })?;
    debug_assert!(plant.events.len() <= MAX_EVENTS);
    Ok(())
}

/// Reads the `[montecarlo]` ranges of the drive keys: each end must be a valid single value.
pub(super) fn read_ranges(file: &Path, raw: &RawMonteCarlo) -> Result<DriveRanges, ScenarioError> {
    let range = |key: &str, v: &Option<Vec<f64>>| -> Result<Option<Range>, ScenarioError> {
        let field = format!("montecarlo.{key}");
        let Some(v) = v else { return Ok(None) };
        if v.len() != 2 {
            return Err(err(file, &field, format!("{v:?} must have 2 numbers")));
        }
        for (i, x) in v.iter().enumerate() {
            DriveOptions::check(key, *x).map_err(|m| err(file, &format!("{field}[{i}]"), m))?;
        }
        if v[0] > v[1] {
            return Err(err(file, &field, format!("{v:?}: min must not exceed max")));
        }
        Ok(Some([v[0], v[1]]))
    };
    Ok(DriveRanges {
        delay_periods: range("delay_periods", &raw.delay_periods)?,
        actuator_bandwidth_hz: range("actuator_bandwidth_hz", &raw.actuator_bandwidth_hz)?,
        torque_slew_rate: range("torque_slew_rate", &raw.torque_slew_rate)?,
        encoder_counts_per_rev: range("encoder_counts_per_rev", &raw.encoder_counts_per_rev)?,
        encoder_resolution_m: range("encoder_resolution_m", &raw.encoder_resolution_m)?,
        velocity_filter_hz: range("velocity_filter_hz", &raw.velocity_filter_hz)?,
    })
}

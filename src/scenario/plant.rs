//! `[plant]`: friction, payload, the engine's step and substeps; the drive, sensor, trip and
//! event keys are read by `drive_keys`. The substeps' range is the plant's own ([`SUBSTEPS`]);
//! the bound on the substeps of one run is `sim`'s.

use super::check::Check;
use super::raw::RawPlant;
use super::ScenarioError;
use crate::plant::{Friction, PlantOptions, MAX_PAYLOAD_KG, SUBSTEPS};
use crate::sim::SimConfig;

/// Reads `[plant]` for the loop settings `sim` (the engine step divides its control period).
pub(super) fn read(
    c: &Check,
    raw: &RawPlant,
    sim: &SimConfig,
) -> Result<PlantOptions, ScenarioError> {
    let mut plant = PlantOptions {
        control_period: sim.control_period,
        physics_dt: sim.control_period,
        ..Default::default()
    };
    let scale = c.non_negative("plant.friction_scale", raw.friction_scale.unwrap_or(1.0))?;
    // By hand, not a serde enum: serde's error would name the line, not `plant.friction`.
    plant.friction = match raw.friction.as_deref() {
        None | Some("urdf") => Friction::Urdf { scale },
        Some("none") => {
            if raw.friction_scale.is_some() {
                return Err(c.err(
                    "plant.friction_scale",
                    "has no effect with friction = \"none\"",
                ));
            }
            Friction::None
        }
        Some(other) => {
            return Err(c.err(
                "plant.friction",
                format!("'{other}' must be \"urdf\" (scaled by friction_scale) or \"none\""),
            ))
        }
    };
    if let Some(m) = raw.payload_kg {
        plant.payload_kg = c.non_negative("plant.payload_kg", m)?;
        if m > MAX_PAYLOAD_KG {
            return Err(c.err(
                "plant.payload_kg",
                format!("{m} kg must be ≤ {MAX_PAYLOAD_KG}"),
            ));
        }
    }
    if let Some(dt) = raw.physics_dt {
        c.positive("plant.physics_dt", dt)?;
        let k = sim.control_period / dt;
        if dt > sim.control_period || (k - k.round()).abs() > 1e-6 * k {
            return Err(c.err(
                "plant.physics_dt",
                format!(
                    "{dt} s must divide sim.control_period = {} s",
                    sim.control_period
                ),
            ));
        }
        plant.physics_dt = dt;
    }
    if let Some(n) = raw.substeps {
        plant.substeps = c.count("plant.substeps", n.into(), &SUBSTEPS)?;
    }
    super::drive_keys::read_plant(c.file, raw, &mut plant)?;
    Ok(plant)
}

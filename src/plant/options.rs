//! The plant's public options: what a scenario's `[plant]` section sets (the engine step,
//! friction, payload, drive, events, trips), each with its one validation rule.

use super::{DriveOptions, EventKind, PlantError, PlantEvents};
/// Which joint friction the plant applies: the paper's disturbance 1 (method §5), joint
/// friction neither the plan nor the controllers know.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Friction {
    /// None at all.
    None,
    /// The URDF's `<dynamics damping friction>`, multiplied by `scale` (1.0: as written).
    Urdf { scale: f64 },
}

/// The longest control period the plant steps (s): the one owner of the rule, which the
/// scenario's `sim.control_period` checks against.
pub const MAX_CONTROL_PERIOD: f64 = 0.1;
/// The Rapier substeps per step the plant takes (`plant.substeps`).
pub const SUBSTEPS: std::ops::RangeInclusive<usize> = 1..=1000;

/// The heaviest payload at the tip, kg: `plant.payload_kg`, a payload event and a
/// `montecarlo.payload_kg` range alike.
pub const MAX_PAYLOAD_KG: f64 = 100.0;

/// Options of the Rapier plant.
///
/// `#[non_exhaustive]`: outside the crate, start from `PlantOptions::default()` and set the
/// fields you need.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct PlantOptions {
    /// Control period: how long each commanded torque is held, s (default 0.001).
    pub control_period: f64,
    /// Rapier step `IntegrationParameters::dt`, s; must divide the control period
    /// (default 0.001, one step per period).
    pub physics_dt: f64,
    /// Rapier substeps per step (`num_solver_iterations`; each substep is a symplectic Euler
    /// step of `dt / substeps`) (default 8).
    pub substeps: usize,
    /// Joint friction (default: the URDF's).
    pub friction: Friction,
    /// An extra point mass at the tip frame the controllers do not know, kg (default 0).
    pub payload_kg: f64,
    /// Drive and sensor effects, applied by [`super::DrivenPlant`] around this plant
    /// (default: all off).
    pub drive: DriveOptions,
    /// Timed pushes at the tip and payload changes (default: none).
    pub events: PlantEvents,
    /// A joint at (within 1e-5 rad or m of, or past) its URDF position limit, the engine's
    /// hard stop, trips the plant:
    /// the run ends `fault` naming the joint, the stop and the time (default false: the stop
    /// holds the joint and the run goes on).
    pub hard_stop_fault: bool,
    /// A joint faster than its URDF `<limit velocity>` trips the plant (default false).
    pub overspeed_fault: bool,
}

impl Default for PlantOptions {
    fn default() -> Self {
        PlantOptions {
            control_period: 0.001,
            physics_dt: 0.001,
            substeps: 8,
            friction: Friction::Urdf { scale: 1.0 },
            payload_kg: 0.0,
            drive: DriveOptions::default(),
            events: PlantEvents::default(),
            hard_stop_fault: false,
            overspeed_fault: false,
        }
    }
}

impl PlantOptions {
    /// Physics steps per control period.
    pub fn steps_per_period(&self) -> usize {
        (self.control_period / self.physics_dt).round() as usize
    }

    pub(super) fn validate(&self) -> Result<(), PlantError> {
        let bad = |field, value: f64, reason: &str| {
            Err(PlantError::Option {
                field,
                value: value.to_string(),
                reason: reason.into(),
            })
        };
        if !(self.control_period > 0.0 && self.control_period <= MAX_CONTROL_PERIOD) {
            return bad(
                "control_period",
                self.control_period,
                &format!("must be in (0, {MAX_CONTROL_PERIOD}] s"),
            );
        }
        if !(self.physics_dt > 0.0 && self.physics_dt <= self.control_period) {
            return bad(
                "physics_dt",
                self.physics_dt,
                "must be in (0, control_period]",
            );
        }
        let k = self.control_period / self.physics_dt;
        if (k - k.round()).abs() > 1e-6 * k {
            return bad(
                "physics_dt",
                self.physics_dt,
                "must divide the control period into a whole number of steps",
            );
        }
        if !SUBSTEPS.contains(&self.substeps) {
            return bad(
                "substeps",
                self.substeps as f64,
                &format!(
                    "must be between {} and {}",
                    SUBSTEPS.start(),
                    SUBSTEPS.end()
                ),
            );
        }
        if let Friction::Urdf { scale } = self.friction {
            if !(scale >= 0.0 && scale.is_finite()) {
                return bad("friction_scale", scale, "must be a finite number ≥ 0");
            }
        }
        if !(self.payload_kg >= 0.0 && self.payload_kg.is_finite()) {
            return bad("payload_kg", self.payload_kg, "must be a finite number ≥ 0");
        }
        self.drive.validate()?;
        for e in self.events.iter() {
            if !(e.time >= 0.0 && e.time.is_finite()) {
                return bad("events.time", e.time, "must be a finite number ≥ 0");
            }
            match e.kind {
                EventKind::Push { force, duration } => {
                    if !(duration > 0.0 && duration.is_finite()) {
                        return bad("events.duration", duration, "must be a finite number > 0");
                    }
                    if let Some(f) = force.iter().find(|f| !f.is_finite()) {
                        return bad("events.force", *f, "must be finite");
                    }
                }
                EventKind::Payload { kg } => {
                    if !(0.0..=100.0).contains(&kg) {
                        return bad("events.payload_kg", kg, "must be between 0 and 100 kg");
                    }
                }
            }
        }
        Ok(())
    }
}

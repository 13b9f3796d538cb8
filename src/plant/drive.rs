//! A plant as a real drive presents it: [`DrivenPlant`] wraps any [`Plant`] with the drive
//! ([`Actuator`]: delay, effort limit, slew rate, bandwidth) on the way in and the sensors
//! ([`Encoder`]: quantised positions, differenced and filtered velocities) on the way out.
//! With every option at its default it passes commands and states through untouched (the
//! same floating-point operations as the bare plant).
//!
//! The controller sees [`Plant::q`] and [`Plant::qd`] of the wrapper: what the sensors report.
//! The tip position (the metrics) and the link poses stay the engine's exact ones.

use super::{Actuator, Encoder, Plant, PlantError};

/// Options of the drive and its sensors (`[plant]` keys); each is off at its default.
///
/// `#[non_exhaustive]`: outside the crate, start from `DriveOptions::default()` and set the
/// fields you need.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[non_exhaustive]
pub struct DriveOptions {
    /// Command delay, whole control periods (default 0).
    pub delay_periods: usize,
    /// Bandwidth of the first-order lag from the torque command to the joint torque, Hz
    /// (default 0: none, the torque follows the command within the period).
    pub actuator_bandwidth_hz: f64,
    /// Largest rate of change of the torque, N·m/s (N/s for a prismatic joint)
    /// (default 0: unlimited).
    pub torque_slew_rate: f64,
    /// Encoder counts per revolution of the revolute joints (default 0: exact positions).
    pub encoder_counts_per_rev: u64,
    /// Encoder resolution of the prismatic joints, m (default 0: exact positions).
    pub encoder_resolution_m: f64,
    /// Cut-off of the first-order low-pass on the measured velocity, Hz (default 0: none).
    pub velocity_filter_hz: f64,
}

/// The keys of [`DriveOptions`] as scenario `[plant]` keys, with whether each is an integer.
pub const DRIVE_KEYS: [(&str, bool); 6] = [
    ("delay_periods", true),
    ("actuator_bandwidth_hz", false),
    ("torque_slew_rate", false),
    ("encoder_counts_per_rev", true),
    ("encoder_resolution_m", false),
    ("velocity_filter_hz", false),
];

impl DriveOptions {
    /// Whether every effect is off (the wrapper is then a pass-through).
    pub fn is_off(&self) -> bool {
        *self == DriveOptions::default()
    }

    fn actuator_on(&self) -> bool {
        self.delay_periods > 0 || self.actuator_bandwidth_hz > 0.0 || self.torque_slew_rate > 0.0
    }

    fn sensors_on(&self) -> bool {
        self.encoder_counts_per_rev > 0
            || self.encoder_resolution_m > 0.0
            || self.velocity_filter_hz > 0.0
    }

    /// The rule every value of `key` (one of [`DRIVE_KEYS`]) must meet, for a single value, a
    /// sweep value or either end of a Monte Carlo range alike; `Err` says why not.
    pub fn check(key: &str, v: f64) -> Result<(), String> {
        let whole = |lo: f64, hi: f64| {
            if !v.is_finite() || v.fract() != 0.0 || v < lo || v > hi {
                Err(format!("{v} must be a whole number between {lo} and {hi}"))
            } else {
                Ok(())
            }
        };
        let within = |hi: f64, unit: &str| {
            if !v.is_finite() || !(0.0..=hi).contains(&v) {
                Err(format!(
                    "{v} must be a number between 0 and {hi} {unit} (0: off)"
                ))
            } else {
                Ok(())
            }
        };
        match key {
            "delay_periods" => whole(0.0, 1000.0),
            "encoder_counts_per_rev" => {
                whole(0.0, 2f64.powi(40))?;
                if v > 0.0 && v < 4.0 {
                    return Err(format!("{v} must be 0 (exact) or at least 4"));
                }
                Ok(())
            }
            "actuator_bandwidth_hz" => within(1e6, "Hz"),
            "velocity_filter_hz" => within(1e6, "Hz"),
            "torque_slew_rate" => within(1e9, "N·m/s"),
            "encoder_resolution_m" => within(0.1, "m"),
            other => Err(format!("'{other}' is not a drive option")),
        }
    }

    /// Sets `key` (one of [`DRIVE_KEYS`]) to `v` after [`Self::check`].
    pub fn set(&mut self, key: &str, v: f64) -> Result<(), String> {
        Self::check(key, v)?;
        match key {
            "delay_periods" => self.delay_periods = v as usize,
            "actuator_bandwidth_hz" => self.actuator_bandwidth_hz = v,
            "torque_slew_rate" => self.torque_slew_rate = v,
            "encoder_counts_per_rev" => self.encoder_counts_per_rev = v as u64,
            "encoder_resolution_m" => self.encoder_resolution_m = v,
            "velocity_filter_hz" => self.velocity_filter_hz = v,
            _ => unreachable!("checked above"),
        }
        Ok(())
    }

    /// The value of `key` (one of [`DRIVE_KEYS`]).
    pub fn get(&self, key: &str) -> Option<f64> {
        Some(match key {
            "delay_periods" => self.delay_periods as f64,
            "actuator_bandwidth_hz" => self.actuator_bandwidth_hz,
            "torque_slew_rate" => self.torque_slew_rate,
            "encoder_counts_per_rev" => self.encoder_counts_per_rev as f64,
            "encoder_resolution_m" => self.encoder_resolution_m,
            "velocity_filter_hz" => self.velocity_filter_hz,
            _ => return None,
        })
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<(), PlantError> {
        for (key, _) in DRIVE_KEYS {
            let v = self.get(key).unwrap_or(0.0);
            Self::check(key, v).map_err(|reason| PlantError::Option {
                field: key,
                value: v.to_string(),
                reason,
            })?;
        }
        Ok(())
    }
}

/// A plant behind a drive and its sensors.
pub struct DrivenPlant<P: Plant> {
    inner: P,
    actuator: Option<Actuator>,
    encoder: Option<Encoder>,
    cmd: Vec<f64>,
}

impl<P: Plant> DrivenPlant<P> {
    /// Wraps `inner`, stepped at `period` s, whose joints `prismatic` marks as linear.
    pub fn new(
        inner: P,
        options: &DriveOptions,
        period: f64,
        prismatic: &[bool],
    ) -> Result<Self, PlantError> {
        options.validate()?;
        if prismatic.len() != inner.dof() {
            return Err(PlantError::StateSize {
                got: prismatic.len(),
                dof: inner.dof(),
            });
        }
        let actuator = options
            .actuator_on()
            .then(|| Actuator::new(options, inner.effort_limits(), period));
        let encoder = options
            .sensors_on()
            .then(|| Encoder::new(options, prismatic, period));
        Ok(DrivenPlant {
            cmd: vec![0.0; inner.dof()],
            inner,
            actuator,
            encoder,
        })
    }

    /// The plant behind the drive (its exact state).
    pub fn inner(&self) -> &P {
        &self.inner
    }
}

impl<P: Plant> Plant for DrivenPlant<P> {
    fn dof(&self) -> usize {
        self.inner.dof()
    }
    fn joint_names(&self) -> &[String] {
        self.inner.joint_names()
    }
    fn effort_limits(&self) -> &[f64] {
        self.inner.effort_limits()
    }
    fn reset(&mut self, q: &[f64], qd: &[f64]) -> Result<(), PlantError> {
        self.inner.reset(q, qd)?;
        self.cmd.fill(0.0);
        if let Some(a) = &mut self.actuator {
            a.reset();
        }
        if let Some(e) = &mut self.encoder {
            e.reset(self.inner.q(), self.inner.qd());
        }
        Ok(())
    }
    fn step(&mut self, tau: &[f64]) {
        match &mut self.actuator {
            Some(a) => {
                self.cmd.copy_from_slice(tau);
                self.inner.step(a.step(tau));
            }
            None => self.inner.step(tau),
        }
        if let Some(e) = &mut self.encoder {
            e.read(self.inner.q(), self.inner.qd());
        }
    }
    fn time(&self) -> f64 {
        self.inner.time()
    }
    fn q(&self) -> &[f64] {
        match &self.encoder {
            Some(e) => e.q(),
            None => self.inner.q(),
        }
    }
    fn qd(&self) -> &[f64] {
        match &self.encoder {
            Some(e) => e.qd(),
            None => self.inner.qd(),
        }
    }
    fn commanded_torque(&self) -> &[f64] {
        match &self.actuator {
            Some(_) => &self.cmd,
            None => self.inner.commanded_torque(),
        }
    }
    fn applied_torque(&self) -> &[f64] {
        self.inner.applied_torque()
    }
    fn tip_position(&self) -> [f64; 3] {
        self.inner.tip_position()
    }
    fn tip_yaw(&self) -> f64 {
        self.inner.tip_yaw()
    }
    fn link_poses(&self, out: &mut Vec<([f64; 3], [f64; 4])>) {
        self.inner.link_poses(out)
    }
    fn fault(&self) -> Option<&str> {
        self.inner.fault()
    }
}

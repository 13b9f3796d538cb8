//! The physics side of the bench: a [`Plant`] trait and [`RapierPlant`], the SCARA loaded from
//! URDF into a Rapier multibody. Joint friction, payloads and timestep effects live here and
//! only here; controllers never see a plant.
//!
//! [`AnalyticPlant`] integrates the controller-side analytic model with RK4: a reference for
//! testing the engine (and controllers) without any model mismatch.
//!
//! [`DrivenPlant`] puts a drive and its sensors around a plant (delay, bandwidth, slew rate,
//! encoders; see `docs/drive.md`); timed pushes and payload changes ([`PlantEvent`]) and the
//! hard-stop and overspeed trips are the Rapier plant's own.
//!
//! [`Mismatch`] (`[plant.mismatch]`) names perturbations of the plant's own description (masses,
//! inertias, centres of mass, joint origins) applied before the engine's bodies are built, and
//! its sensor and actuator errors ([`JointErrors`]: encoder offsets, torque-constant scales).

mod actuator;
mod analytic_plant;
mod drive;
mod encoder;
mod error;
mod events;
mod fold;
mod mismatch;
// The scales' range, for the documented limits table (`cli::limits`).
pub(crate) use mismatch::SCALE_RANGE;
mod options;
mod rapier_plant;

pub use analytic_plant::AnalyticPlant;
pub use drive::{DriveOptions, DrivenPlant, DRIVE_KEYS};
pub use error::PlantError;
pub use events::{EventKind, PlantEvent, PlantEvents, MAX_EVENTS};
pub use mismatch::{
    JointErrors, Mismatch, MismatchError, MismatchRange, MismatchRanges, MISMATCH_KINDS,
};
pub use options::{Friction, PlantOptions};
pub use rapier_plant::RapierPlant;

// The drive's parts, public only for `tests/suite/no_alloc.rs` (which steps each alone under a
// counting allocator); not part of the documented surface.
#[doc(hidden)]
pub use actuator::Actuator;
#[doc(hidden)]
pub use encoder::Encoder;

// The scenario's validation reads these limits and helpers.
pub(crate) use mismatch::key_name;
pub(crate) use options::{MAX_CONTROL_PERIOD, MAX_PAYLOAD_KG, SUBSTEPS};

/// A simulated arm: joint torques in, joint state and tip position out.
pub trait Plant {
    /// Number of joints.
    fn dof(&self) -> usize;
    /// Joint names, in order.
    fn joint_names(&self) -> &[String];
    /// The effort limits each commanded torque is clamped to, N·m or N.
    fn effort_limits(&self) -> &[f64];
    /// Puts the arm at rest or in motion at joint positions `q` and velocities `qd`, time 0.
    fn reset(&mut self, q: &[f64], qd: &[f64]) -> Result<(), PlantError>;
    /// Applies `tau` (clamped to the effort limits) held constant for one control period
    /// and advances by it.
    fn step(&mut self, tau: &[f64]);
    /// Simulated time since the last reset, s.
    fn time(&self) -> f64;
    /// Joint positions, rad or m.
    fn q(&self) -> &[f64];
    /// Joint velocities, rad/s or m/s.
    fn qd(&self) -> &[f64];
    /// The torque last commanded (before clamping).
    fn commanded_torque(&self) -> &[f64];
    /// The torque last applied (after clamping to the effort limits).
    fn applied_torque(&self) -> &[f64];
    /// Tip frame position in the world, m, from the engine's own link pose.
    fn tip_position(&self) -> [f64; 3];
    /// The tool's yaw in the world (the tip frame's x axis about the vertical,
    /// `atan2(R₁₀, R₀₀)`), rad; NaN where the plant does not report it.
    fn tip_yaw(&self) -> f64 {
        f64::NAN
    }
    /// World poses of the links as `(position, quaternion [x, y, z, w])`, in URDF link order.
    fn link_poses(&self, out: &mut Vec<([f64; 3], [f64; 4])>);
    /// Why the plant tripped, if it did (a joint at its hard stop, an overspeed; see
    /// [`PlantOptions::hard_stop_fault`]): the run then ends `fault` with this reason.
    fn fault(&self) -> Option<&str> {
        None
    }
}

/// Clamps `cmd` to `±limit` into `applied`.
pub(crate) fn clamp_torques(cmd: &[f64], limits: &[f64], applied: &mut [f64]) {
    for ((a, c), l) in applied.iter_mut().zip(cmd).zip(limits) {
        *a = if c.is_finite() { c.clamp(-l, *l) } else { 0.0 };
    }
}

//! Recording of runs: one recorder interface fed by the closed loop, so both formats get the
//! same data.
//!
//! [`FileRecorder`] fans every call out to an [`McapRecorder`] (`<scenario>.mcap`, JSON
//! messages with JSON schemas for Foxglove and MCAP tools) and a [`RerunRecorder`]
//! (`<scenario>.rrd` with a blueprint, or a live viewer). `docs/recordings.md` lists the
//! channels and entities.

mod atomic_file;
mod blueprint;
mod error;
mod file_recorder;
pub mod foxglove_json;
pub mod foxglove_schema;
mod mcap_writer;
pub mod messages;
mod rerun_writer;
mod rrd_sink;
pub mod visuals;

pub use atomic_file::AtomicFile;
pub use error::RecordError;
pub use file_recorder::{FileRecorder, RecordOptions};
pub use mcap_writer::McapRecorder;
pub use rerun_writer::{RerunRecorder, RERUN_VERSION, TIMELINE};

use crate::bench::ScenarioResult;
use crate::control::Internals;
use crate::model::{Chain, UrdfSource};
use crate::path::PathMap;
use crate::plan::Plan;
use crate::sim::{Metrics, PathGeometry};

/// What a recording knows about the scenario before the runs.
pub struct ScenarioInfo<'a> {
    pub name: &'a str,
    /// The scenario's TOML text.
    pub text: &'a str,
    pub urdf: &'a UrdfSource,
    pub chain: &'a Chain,
    pub path: &'a dyn PathMap,
    pub geometry: &'a PathGeometry,
    pub plan: &'a Plan,
}

/// What the loop reports every control period.
pub struct StepRecord<'a> {
    /// Simulated time, s.
    pub t: f64,
    /// Joint state as the controller measured it.
    pub q: &'a [f64],
    pub qd: &'a [f64],
    /// Commanded and applied torque, N·m, and the limits.
    pub tau_cmd: &'a [f64],
    pub tau_applied: &'a [f64],
    pub limits: &'a [f64],
    pub saturated: &'a [bool],
    /// Plant tip position, m.
    pub tip: [f64; 3],
    /// Plant-side distance to the path, m.
    pub normal_error: f64,
    /// Plant-side progress.
    pub lambda: f64,
    pub internals: &'a Internals,
    /// Link poses (position, quaternion xyzw) in URDF link order; empty unless
    /// [`Recorder::wants_steps`].
    pub link_poses: &'a [([f64; 3], [f64; 4])],
}

/// Receives a run as it happens.
pub trait Recorder {
    /// Before the runs of a scenario.
    fn begin_scenario(&mut self, _info: &ScenarioInfo) {}
    /// After the last run, with every run's metrics.
    fn end_scenario(&mut self, _result: &ScenarioResult) {}
    /// A controller run starts.
    fn begin_run(&mut self, controller: &str, kind: &str);
    /// Whether per-step detail (link poses) is wanted.
    fn wants_steps(&self) -> bool {
        false
    }
    /// One control period.
    fn step(&mut self, record: &StepRecord);
    /// The run ended with these metrics.
    fn end_run(&mut self, metrics: &Metrics);
    /// The process was asked to stop (`signal`: SIGINT or SIGTERM) after the runs so far; no
    /// further run follows.
    fn interrupted(&mut self, _signal: &str) {}
}

/// Records nothing.
pub struct NullRecorder;

impl Recorder for NullRecorder {
    fn begin_run(&mut self, _controller: &str, _kind: &str) {}
    fn step(&mut self, _record: &StepRecord) {}
    fn end_run(&mut self, _metrics: &Metrics) {}
}

/// The colour of the `index`-th controller of a scenario (RGBA in [0, 1]), the same in both
/// formats.
pub fn controller_colour(index: usize) -> [f32; 4] {
    const PALETTE: [[f32; 4]; 6] = [
        [0.12, 0.47, 0.71, 1.0], // blue
        [0.84, 0.15, 0.16, 1.0], // red
        [0.17, 0.63, 0.17, 1.0], // green
        [0.58, 0.40, 0.74, 1.0], // purple
        [0.55, 0.34, 0.29, 1.0], // brown
        [0.09, 0.75, 0.81, 1.0], // cyan
    ];
    PALETTE[index % PALETTE.len()]
}

/// Simulated time in integer nanoseconds (negative or non-finite times give 0).
pub(crate) fn nanos(t: f64) -> u64 {
    if t.is_finite() && t > 0.0 {
        (t * 1e9).round() as u64
    } else {
        0
    }
}

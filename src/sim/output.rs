//! The loop's output port: what a run reports as it happens (a [`Recorder`] receives it), and
//! the result of a scenario. The writers (`crate::record`) implement [`Recorder`]; the loop
//! knows nothing of them.

use serde::Serialize;

use super::{Metrics, PathGeometry};
use crate::control::Internals;
use crate::model::{Chain, UrdfSource};
use crate::path::PathMap;
use crate::plan::{Plan, PlanSummary};

/// The result of a scenario: its plan and one set of metrics per controller.
#[derive(Debug, Clone, Serialize, serde::Deserialize, PartialEq)]
pub struct ScenarioResult {
    /// The scenario's name.
    pub scenario: String,
    /// Its plan, summarised.
    pub plan: PlanSummary,
    /// One set of metrics per controller, in the scenario's order.
    pub runs: Vec<Metrics>,
}

/// What a recording knows about the scenario before the runs.
pub struct ScenarioInfo<'a> {
    /// The scenario's name.
    pub name: &'a str,
    /// The scenario's TOML text.
    pub text: &'a str,
    /// The plant's description (its arm is drawn from it).
    pub urdf: &'a UrdfSource,
    /// Whether the plant is not the controllers' model (`plant.urdf`, `[plant.mismatch]`):
    /// the recordings then draw, beside the true tip, the tip the controllers believe (the
    /// forward kinematics of the measured joints in `chain`).
    pub plant_differs: bool,
    /// Where `package://NAME/...` mesh files are: (NAME, directory), for drawing the arm.
    pub package_paths: &'a [(String, std::path::PathBuf)],
    /// The controllers' model of the arm.
    pub chain: &'a Chain,
    /// The path map.
    pub path: &'a dyn PathMap,
    /// The desired path in the world, as the metrics measure against it.
    pub geometry: &'a PathGeometry,
    /// The time-optimal plan.
    pub plan: &'a Plan,
}

/// What the loop reports every control period.
pub struct StepRecord<'a> {
    /// Simulated time, s.
    pub t: f64,
    /// Joint state as the controller measured it.
    pub q: &'a [f64],
    /// Joint velocities as the controller measured them.
    pub qd: &'a [f64],
    /// Commanded and applied torque, N·m, and the limits.
    pub tau_cmd: &'a [f64],
    /// The torque the plant applied (clamped).
    pub tau_applied: &'a [f64],
    /// The effort limits.
    pub limits: &'a [f64],
    /// Whether each joint's applied torque is at its limit.
    pub saturated: &'a [bool],
    /// Plant tip position, m.
    pub tip: [f64; 3],
    /// The plant's tool yaw (its x axis about the vertical), rad, on a path with a yaw
    /// (`path.yaw`, n = 4); NaN otherwise. The recordings draw the tool's x axis from it.
    pub tip_yaw: f64,
    /// Plant-side distance to the path, m.
    pub normal_error: f64,
    /// Plant-side progress.
    pub lambda: f64,
    /// What the controller reported of its own state ([`Internals`]).
    pub internals: &'a Internals,
    /// How far the torque the controller returned this period is beyond a limit, relative
    /// (measured by the loop, before any clamp).
    pub eq17_excess: f64,
    /// Link poses (position, quaternion xyzw) in URDF link order; empty unless
    /// [`Recorder::wants_steps`].
    pub link_poses: &'a [([f64; 3], [f64; 4])],
}

/// Receives a run as it happens: the bench calls it for every scenario, run and control period
/// (the file writers, [`crate::record::FileRecorder`], are recorders; so is a user's own).
///
/// ```
/// use pathtrack::record::{Recorder, StepRecord};
/// use pathtrack::sim::Metrics;
///
/// /// Counts the periods of each run and keeps the largest normal error it was shown.
/// #[derive(Default)]
/// struct Peak { periods: usize, worst: f64 }
///
/// impl Recorder for Peak {
///     fn begin_run(&mut self, _controller: &str, _kind: &str) {}
///     fn step(&mut self, r: &StepRecord) {
///         self.periods += 1;
///         self.worst = self.worst.max(r.normal_error);
///     }
///     fn end_run(&mut self, _metrics: &Metrics) {}
/// }
///
/// let scenario = pathtrack::scenario::Scenario::load("scenarios/paper_nominal.toml")?;
/// let prep = pathtrack::bench::prepare(&scenario)?;
/// let mut peak = Peak::default();
/// let result = prep.run_all(&mut peak)?;
/// assert!(peak.periods > 900); // about a second at 1 ms per controller run
/// // What it saw is what the metrics say: the same steps, the same largest error.
/// let worst = result.runs.iter().map(|m| m.max_normal_error_m).fold(0.0, f64::max);
/// assert_eq!(peak.worst, worst);
/// # Ok::<(), pathtrack::scenario::ScenarioError>(())
/// ```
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

//! The Rerun recording (`.rrd`, or a live viewer with `--spawn`), with a blueprint that opens
//! ready to read. Timeline `sim_time`: simulated time (integer nanoseconds); every run starts
//! at 0, so the controllers overlay.
//!
//! Entities (`<c>` is a controller's name):
//!
//! - `top/desired_path`, `top/<c>/arm`, `top/<c>/arm/discs`, `top/<c>/tip`, `top/<c>/path`:
//!   the top view (world x right, world y up: the 2-D view draws `(x, −y)` because its y axis
//!   points down). The arm is drawn from the URDF visuals every 10 ms of simulated time; the
//!   tip path of each run in its controller's colour (the paper's Fig. 7 and 9). Mesh visuals
//!   are drawn as their outlines seen from above (`top/<c>/arm/meshes`); an arm with nothing
//!   else to draw, or a mesh that could not be loaded, as link lines between the joint origins
//!   (`top/<c>/arm/links`, `top/<c>/arm/joints`). The view is framed on what is drawn.
//! - `top/<c>/believed_tip`: when the plant is not the controllers' model (`plant.urdf`,
//!   `[plant.mismatch]`), the tip the controller believes (the forward kinematics of the
//!   measured joints in its own model) beside the plant's true tip, every 10 ms.
//! - `arm3d/desired_path`, `arm3d/<c>/<link>/mesh<k>`, `arm3d/<c>/links`, `arm3d/<c>/tip`:
//!   when the URDF has mesh visuals that could be loaded, a 3-D view of the arm with the meshes
//!   as `Asset3D` (the file's contents) under a `Transform3D` per link every 10 ms.
//! - `torque/<c>/{applied,commanded,limits}`, `torque/<c>/saturated/<joint>`: joint torques
//!   at every control period, ± limit lines, and a marker on every saturated period (Fig. 8
//!   (b)(c)).
//! - `error/<c>`: the plant-side distance of the tip from the desired path, mm.
//! - `phase/{axes,mvc,plan}`, `phase/<c>/{trace,now}`: the phase plane ṡ against s: the
//!   maximum velocity curve, the plan's ṡ_n(s) and each run (Fig. 4 (a), Fig. 8 (a)). The
//!   plot is scaled to a 1.6 × 1 box; the axes carry the real values.
//! - `accel/<c>/...`: the acceleration space of method §4 (Fig. 5) at the current step:
//!   Ũ' (the feasible interval of ẍ), the feasible `[s̈_min, s̈_max]` at ẍ_a, the wanted
//!   `(ẍ_c, s̈_c)` and the realised `(ẍ_a, s̈_a)`, with an arrow where ẍ_c was projected.
//!   Drawn for controllers that report Ũ' (Arai–Tachi, n = 2).
//! - `xdd/<c>/{u_prime,xdd_c,xdd_a,projected}`: the same over time.
//! - `log/<c>`: how each run ended (status and reason); `summary`: the metrics table;
//!   `scenario`: the scenario file.
//!
//! The per-period series are buffered during a run and sent as columns when it ends (or when
//! the recording is finished), which keeps the cost per control period to a few pushes.
//!
//! The parts: [`stream`] (the recording stream, its file and viewer, the close), [`plot`] (the
//! 2-D plot kit), [`series`] (the per-run series buffers), [`scene`] (what is drawn),
//! [`layout`] (the blueprint's views and the runs table), [`blueprint`] (the blueprint writer)
//! and [`rrd_sink`] (the `.rrd` file sink).

mod blueprint;
mod layout;
mod plot;
mod rrd_sink;
mod scene;
mod series;
mod stream;

use std::path::Path;

use rerun::TextDocument;
use rerun::TextLog;

use super::visuals::LinkVisuals;
use super::{controller_colour, nanos, RecordError, Recorder, ScenarioInfo, StepRecord};
use crate::sim::ScenarioResult;
use crate::sim::{Metrics, Status};
use plot::{colour, grow, PlotBox, NO_BOUNDS};
use scene::FrameBuffers;
use series::Buffers;
use stream::{path, Stream};

/// The timeline of simulated time.
pub const TIMELINE: &str = "sim_time";
/// The arm, the tip and the acceleration picture are drawn every this much simulated time, s.
pub const FRAME_PERIOD: f64 = 0.01;
/// The Rerun version of the SDK (and of the viewer to use).
pub const RERUN_VERSION: &str = "0.36.3";
/// The application id of the recordings.
const APP_ID: &str = "pathtrack";
const RED: [f32; 4] = [0.84, 0.15, 0.16, 1.0];

/// What the scenario gives every run.
struct ScenarioData {
    n: usize,
    joint_names: Vec<String>,
    visuals: LinkVisuals,
    phase: PlotBox,
    /// Scale of s̈ in the acceleration picture (from the plan).
    sdd_scale: f64,
    /// Whether a joint is prismatic (its effort is a force, N).
    prismatic: bool,
    /// Where the top view's legend starts and its line spacing (view units).
    top_legend: [f32; 2],
    top_legend_step: f32,
}

/// A run as the blueprint and the summary need it.
struct RunInfo {
    name: String,
    accel: bool,
    xdd: bool,
    metrics: Option<Metrics>,
}

/// The run being recorded.
struct Run {
    index: usize,
    name: String,
    colour: [f32; 4],
    next_frame_t: f64,
    /// The acceleration picture's box, set at the first step with a finite Ũ'.
    accel: Option<PlotBox>,
    last_t_ns: i64,
}

/// Writes `<scenario>.rrd` (and streams to a viewer with `--spawn`).
pub struct RerunRecorder {
    stream: Stream,
    /// The scenario name (the recording's name).
    name: String,
    scenario: Option<ScenarioData>,
    runs: Vec<RunInfo>,
    run: Option<Run>,
    buf: Buffers,
    frame: FrameBuffers,
    /// Torque limits, N·m, per joint.
    limits: Vec<f64>,
    /// What the top view draws, in view units: [x min, x max, y min, y max].
    top_bounds: [f64; 4],
    /// When the plant is not the controllers' model: their model, to draw the tip they
    /// believe (the forward kinematics of the measured joints), `top/<c>/believed_tip`.
    believed: Option<(crate::model::Chain, crate::model::ModelData)>,
}

impl RerunRecorder {
    /// Creates the recording; with `spawn`, also starts a `rerun` viewer found on PATH and
    /// streams to it.
    pub fn create(file: impl AsRef<Path>, name: &str, spawn: bool) -> Result<Self, RecordError> {
        let stream = Stream::create(file.as_ref().to_path_buf(), name, spawn)?;
        Ok(RerunRecorder {
            stream,
            name: name.to_string(),
            scenario: None,
            runs: Vec::new(),
            run: None,
            buf: Buffers::default(),
            frame: FrameBuffers::default(),
            limits: Vec::new(),
            top_bounds: NO_BOUNDS,
            believed: None,
        })
    }

    /// The file being written.
    pub fn file(&self) -> &Path {
        self.stream.file()
    }

    /// Sends the buffered series of the open run, with their styles, and how it ended.
    fn flush_run(&mut self, metrics: Option<&Metrics>) {
        let Some(run) = self.run.take() else { return };
        let Some(sc) = self.scenario.as_ref() else {
            return;
        };
        let c = run.name.as_str();
        self.buf.send(
            &mut self.stream,
            c,
            run.colour,
            &sc.joint_names,
            &self.limits,
        );
        let col = colour(run.colour);
        if let Some(m) = metrics {
            let level = match m.status {
                Status::Completed => "INFO",
                Status::Stalled => "WARN",
                Status::Diverged | Status::Fault => "ERROR",
            };
            let text = format!(
                "{c} ({}): {} — {} [{} periods, max normal error {:.3} mm]",
                m.kind,
                m.status.as_str(),
                m.reason,
                m.periods,
                m.max_normal_error_m * 1e3
            );
            let t = run.last_t_ns.max(nanos(m.sim_time_s) as i64);
            self.stream.log_at(
                t,
                path(&["log", c]),
                &TextLog::new(text).with_level(level).with_color(col),
            );
        }
        if let Some(info) = self.runs.get_mut(run.index) {
            info.accel = run.accel.is_some();
            info.xdd = self.buf.has_xdd();
            info.metrics = metrics.cloned();
        }
        self.log_summary();
        self.log_legends();
    }

    /// Writes the finished file to `file` instead (an interrupted recording).
    pub fn retarget(&mut self, file: &Path) {
        self.stream.retarget(file);
    }

    /// Sends the buffered data and the blueprint, flushes and closes the file. Called once;
    /// later calls return `Ok`.
    pub fn finish(&mut self) -> Result<(), RecordError> {
        if self.run.is_some() {
            self.flush_run(None);
        }
        let layout = self.layout();
        self.stream.finish(&self.name, &layout)
    }
}

impl Recorder for RerunRecorder {
    fn begin_scenario(&mut self, info: &ScenarioInfo) {
        let n = info.chain.dof();
        let plan = info.plan;
        let (s0, sf) = (
            plan.s.first().copied().unwrap_or(0.0),
            plan.s.last().copied().unwrap_or(1.0),
        );
        let sdot_max_plan = plan.x.iter().map(|x| x.max(0.0).sqrt()).fold(0.0, f64::max);
        let phase = PlotBox {
            x0: s0,
            x1: if sf > s0 { sf } else { s0 + 1.0 },
            y0: 0.0,
            y1: if sdot_max_plan > 0.0 {
                1.3 * sdot_max_plan
            } else {
                1.0
            },
            w: 1.6,
            h: 1.0,
        };
        let sdd_plan = plan
            .u_start
            .iter()
            .chain(&plan.u_end)
            .fold(0.0f64, |a, u| a.max(u.abs()));
        self.limits = info.chain.joints.iter().map(|j| j.effort).collect();
        // The top view spans the desired path and the base; its legend goes to the right.
        let z = info.geometry.start()[2];
        let desired: Vec<[f32; 2]> = info
            .path
            .polyline(720, z)
            .iter()
            .map(|p| [p[0] as f32, -p[1] as f32])
            .collect();
        let (mut lo, mut hi) = ([0.0f32; 2], [0.0f32; 2]);
        for p in &desired {
            for k in 0..2 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        let span = (hi[0] - lo[0]).max(hi[1] - lo[1]).max(1e-3);
        self.top_bounds = NO_BOUNDS;
        for p in &desired {
            grow(&mut self.top_bounds, p[0] as f64, p[1] as f64, 0.0);
        }
        // The base.
        grow(&mut self.top_bounds, 0.0, 0.0, 0.0);
        let visuals = LinkVisuals::load(info.urdf, Some(info.package_paths));
        self.believed = info
            .plant_differs
            .then(|| (info.chain.clone(), crate::model::ModelData::new(info.chain)));
        self.scenario = Some(ScenarioData {
            prismatic: info
                .chain
                .joints
                .iter()
                .any(|j| j.kind == crate::model::JointKind::Prismatic),
            top_legend: [lo[0] + 0.1 * span, hi[1] + 0.2 * span],
            top_legend_step: 0.06 * span,
            n,
            joint_names: info.chain.joints.iter().map(|j| j.name.clone()).collect(),
            visuals,
            phase,
            sdd_scale: if sdd_plan > 0.0 { 1.5 * sdd_plan } else { 1.0 },
        });

        self.stream.log_static(
            path(&["scenario"]),
            &TextDocument::from_markdown(format!(
                "# {}\n\n{}\n\nRobot `{}` ({} joints), URDF `{}`; pathtrack {}.\n\n```toml\n{}\n```\n",
                info.name,
                info.path.describe(),
                info.chain.name,
                n,
                info.urdf.file.display(),
                env!("CARGO_PKG_VERSION"),
                info.text
            )),
        );
        self.draw_scenario(info, desired, z, phase);
    }

    fn begin_run(&mut self, controller: &str, _kind: &str) {
        if self.run.is_some() {
            self.flush_run(None);
        }
        let Some(sc) = self.scenario.as_ref() else {
            return;
        };
        let n = sc.n;
        let index = self.runs.len();
        self.runs.push(RunInfo {
            name: controller.to_string(),
            accel: false,
            xdd: false,
            metrics: None,
        });
        self.buf.clear(n);
        self.log_meshes(controller);
        self.run = Some(Run {
            index,
            name: controller.to_string(),
            colour: controller_colour(index),
            next_frame_t: 0.0,
            accel: None,
            last_t_ns: 0,
        });
    }

    fn wants_steps(&self) -> bool {
        true
    }

    fn step(&mut self, r: &StepRecord) {
        let (Some(run), Some(sc)) = (self.run.as_mut(), self.scenario.as_ref()) else {
            return;
        };
        let n = sc.n.min(r.tau_applied.len());
        let t = nanos(r.t) as i64;
        run.last_t_ns = t;
        self.buf.push(r, n, t, &sc.phase);
        if r.t + 1e-9 < run.next_frame_t {
            return;
        }
        while run.next_frame_t <= r.t + 1e-9 {
            run.next_frame_t += FRAME_PERIOD;
        }
        self.draw_frame(r, t);
    }

    fn end_run(&mut self, metrics: &Metrics) {
        self.flush_run(Some(metrics));
    }

    fn end_scenario(&mut self, _result: &ScenarioResult) {
        if self.run.is_some() {
            self.flush_run(None);
        }
    }

    fn interrupted(&mut self, signal: &str) {
        let text = format!(
            "interrupted by {signal}: the recording holds the runs so far ({}); the last one ended early",
            self.runs.len()
        );
        self.stream
            .log_static(path(&["interrupted"]), &TextDocument::new(text));
    }
}

impl Drop for RerunRecorder {
    /// A safety net: the normal path calls [`RerunRecorder::finish`].
    fn drop(&mut self) {
        if self.stream.is_open() {
            let _ = self.finish();
        }
    }
}

//! The MCAP recording: JSON messages with JSON schemas, timestamps in simulated time.
//!
//! Channels (one set per controller, under its name):
//!
//! | topic                        | schema                        | rate                  |
//! |------------------------------|-------------------------------|-----------------------|
//! | `/<c>/joint_states`          | `sensor_msgs/msg/JointState`  | every control period  |
//! | `/<c>/torque`                | `pathtrack.Torque`            | every control period  |
//! | `/<c>/tip`                   | `foxglove.PoseInFrame`        | every control period  |
//! | `/<c>/believed_tip`          | `foxglove.PoseInFrame`        | every control period, when the plant is not the controllers' model: the forward kinematics of the measured joints in their model |
//! | `/<c>/path`                  | `pathtrack.PathState`         | every control period  |
//! | `/<c>/internals`             | `pathtrack.Internals`         | every control period  |
//! | `/<c>/transforms`            | `foxglove.FrameTransforms`    | every 10 ms           |
//! | `/<c>/scene`                 | `foxglove.SceneUpdate`        | arm at 0, trail pieces 50 ms |
//! | `/<c>/metrics`               | `pathtrack.Metrics`           | once, at the run's end|
//! | `/scene`                     | `foxglove.SceneUpdate`        | the desired path, at 0|
//! | `/plan`                      | `pathtrack.Plan`              | once, at 0            |
//!
//! Metadata records: `scenario` (name, TOML text, bench version, URDF), `plan` (summary),
//! `run <controller>` (status, reason, metrics) and `result` (every run's metrics).
//! Each run restarts simulated time at 0: the controllers overlay on one time axis.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use mcap::records::{MessageHeader, Metadata};
use mcap::{Compression, WriteOptions};
use serde::Serialize;

use super::atomic_file::AtomicFile;
use super::foxglove_json::{
    self as fj, Color, CubePrimitive, CylinderPrimitive, FrameTransform, FrameTransforms,
    LinePrimitive, Pose, PoseInFrame, SceneEntity, SceneUpdate, SpherePrimitive, Time, Vector3,
};
use super::foxglove_schema::foxglove_json_schema;
use super::messages::{self, Header, JointState, PathState, PlanCurves, RunMetrics, Torque};
use super::visuals::{LinkVisuals, Shape};
use super::{controller_colour, nanos, RecordError, Recorder, ScenarioInfo, StepRecord};
use crate::plan::PlanSummary;
use crate::sim::Metrics;
use crate::sim::ScenarioResult;

/// Link transforms are written every this much simulated time, s.
pub const POSE_PERIOD: f64 = 0.01;
/// A new piece of the tip trail (the points since the last piece) is sent every this much
/// simulated time, s.
pub const TRAIL_PERIOD: f64 = 0.05;
/// Target size of a compressed chunk (a crash loses at most the open chunk).
const CHUNK_SIZE: u64 = 256 * 1024;

/// The file and its writer; every write goes through here so that the first error is kept
/// and later writes are skipped.
struct Sink {
    /// The recording's name (errors name it); the bytes go to `atomic.tmp` until finished.
    file: PathBuf,
    atomic: Option<AtomicFile>,
    writer: Option<mcap::Writer<BufWriter<File>>>,
    buf: Vec<u8>,
    error: Option<RecordError>,
}

impl Sink {
    fn ok(&self) -> bool {
        self.writer.is_some() && self.error.is_none()
    }

    fn fail(&mut self, e: RecordError) {
        if self.error.is_none() {
            self.error = Some(e);
        }
    }

    /// One JSON message on `channel` at simulated time `t_ns`.
    fn write(&mut self, channel: u16, sequence: u32, t_ns: u64, msg: &impl Serialize) {
        if !self.ok() {
            return;
        }
        self.buf.clear();
        if let Err(source) = serde_json::to_writer(&mut self.buf, msg) {
            let file = self.file.clone();
            return self.fail(RecordError::Json { file, source });
        }
        let header = MessageHeader {
            channel_id: channel,
            sequence,
            log_time: t_ns,
            publish_time: t_ns,
        };
        let result = match self.writer.as_mut() {
            Some(w) => w.write_to_known_channel(&header, &self.buf),
            None => return,
        };
        if let Err(e) = result {
            let e = RecordError::mcap(&self.file, e);
            self.fail(e);
        }
    }

    fn metadata(&mut self, name: &str, entries: BTreeMap<String, String>) {
        if !self.ok() {
            return;
        }
        let m = Metadata {
            name: name.to_string(),
            metadata: entries,
        };
        if let Some(Err(e)) = self.writer.as_mut().map(|w| w.write_metadata(&m)) {
            let e = RecordError::mcap(&self.file, e);
            self.fail(e);
        }
    }

    fn schema(&mut self, name: &str, data: &[u8]) -> u16 {
        if !self.ok() {
            return 0;
        }
        match self
            .writer
            .as_mut()
            .map(|w| w.add_schema(name, "jsonschema", data))
        {
            Some(Ok(id)) => id,
            Some(Err(e)) => {
                let e = RecordError::mcap(&self.file, e);
                self.fail(e);
                0
            }
            None => 0,
        }
    }

    fn channel(&mut self, schema: u16, topic: &str) -> u16 {
        if !self.ok() {
            return 0;
        }
        match self
            .writer
            .as_mut()
            .map(|w| w.add_channel(schema, topic, "json", &BTreeMap::new()))
        {
            Some(Ok(id)) => id,
            Some(Err(e)) => {
                let e = RecordError::mcap(&self.file, e);
                self.fail(e);
                0
            }
            None => 0,
        }
    }

    /// Closes the open chunk so that everything so far survives a crash.
    fn flush(&mut self) {
        if !self.ok() {
            return;
        }
        if let Some(Err(e)) = self.writer.as_mut().map(|w| w.flush()) {
            let e = RecordError::mcap(&self.file, e);
            self.fail(e);
        }
    }

    /// Writes the summary and footer and closes the file.
    fn finish(&mut self) -> Result<(), RecordError> {
        if let Some(mut w) = self.writer.take() {
            let finished = w.finish().map_err(|e| RecordError::mcap(&self.file, e));
            let flushed = w
                .into_inner()
                .into_inner()
                .map_err(|e| e.into_error())
                .and_then(|mut f| f.flush().and_then(|_| super::atomic_file::sync(&f)))
                .map_err(|source| RecordError::Io {
                    file: self.file.clone(),
                    source,
                });
            if let Err(e) = finished.and(flushed) {
                self.fail(e);
            }
        }
        // Complete: rename into place. Failed: the previous recording of the name stays.
        if let Some(mut atomic) = self.atomic.take() {
            if self.error.is_some() {
                atomic.discard();
            } else if let Err(source) = atomic.commit() {
                let file = self.file.clone();
                self.fail(RecordError::Io { file, source });
            }
        }
        match self.error.take() {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }
}

/// Schema ids.
#[derive(Default, Clone, Copy)]
struct Schemas {
    joint_state: u16,
    torque: u16,
    path: u16,
    internals: u16,
    metrics: u16,
    plan: u16,
    pose: u16,
    transforms: u16,
    scene: u16,
}

/// What the scenario gives every run.
#[derive(Default)]
struct ScenarioData {
    n: usize,
    joint_names: Vec<String>,
    visuals: LinkVisuals,
}

/// The channels and state of the run being recorded.
struct Run {
    name: String,
    colour: [f32; 4],
    joint_states: u16,
    torque: u16,
    tip: u16,
    /// `/<c>/believed_tip` (when the plant is not the controllers' model).
    believed_tip: Option<u16>,
    path: u16,
    internals: u16,
    transforms: u16,
    scene: u16,
    metrics: u16,
    /// Frame ids `<controller>/<link>`, in link order.
    frames: Vec<String>,
    trail_id: String,
    trail: Vec<Vector3>,
    steps: u32,
    poses_written: u32,
    scenes_written: u32,
    next_pose_t: f64,
    next_trail_t: f64,
    last_t_ns: u64,
}

/// Writes `<scenario>.mcap`.
pub struct McapRecorder {
    sink: Sink,
    schemas: Schemas,
    scenario: ScenarioData,
    run: Option<Run>,
    runs: usize,
    /// The scene channel of the desired path.
    world_scene: u16,
    /// When the plant is not the controllers' model: their model, for `/<c>/believed_tip`.
    believed: Option<(crate::model::Chain, crate::model::ModelData)>,
}

impl McapRecorder {
    /// Creates the file (its directory must exist).
    pub fn create(file: impl AsRef<Path>) -> Result<Self, RecordError> {
        let file = file.as_ref().to_path_buf();
        let (f, atomic) =
            AtomicFile::create_regular(&file).map_err(|source| RecordError::Create {
                file: file.clone(),
                source,
            })?;
        let writer = WriteOptions::new()
            .compression(Some(Compression::Zstd))
            .chunk_size(Some(CHUNK_SIZE))
            .library(format!("pathtrack {}", env!("CARGO_PKG_VERSION")))
            .create(BufWriter::new(f))
            .map_err(|e| RecordError::mcap(&file, e))?;
        Ok(McapRecorder {
            sink: Sink {
                file,
                atomic: Some(atomic),
                writer: Some(writer),
                buf: Vec::with_capacity(4096),
                error: None,
            },
            schemas: Schemas::default(),
            scenario: ScenarioData::default(),
            run: None,
            runs: 0,
            world_scene: 0,
            believed: None,
        })
    }

    /// The file being written.
    pub fn file(&self) -> &Path {
        &self.sink.file
    }

    /// Writes the finished file to `file` instead: the name the temporary file is renamed to
    /// when the recording ends (an interrupted recording goes beside the complete one).
    pub fn retarget(&mut self, file: &Path) {
        self.sink.file = file.to_path_buf();
        if let Some(a) = self.sink.atomic.as_mut() {
            a.retarget(file);
        }
    }

    /// Ends the open run (if a run was interrupted), writes the summary and closes the file.
    pub fn finish(&mut self) -> Result<(), RecordError> {
        self.finish_run_interrupted();
        self.sink.finish()
    }

    fn add_schemas(&mut self) {
        let own = |name: &str| {
            messages::schema(name)
                .and_then(|v| serde_json::to_vec(&v).ok())
                .unwrap_or_default()
        };
        let s = &mut self.sink;
        self.schemas.joint_state = s.schema(messages::JOINT_STATE, &own(messages::JOINT_STATE));
        self.schemas.torque = s.schema(messages::TORQUE, &own(messages::TORQUE));
        self.schemas.path = s.schema(messages::PATH_STATE, &own(messages::PATH_STATE));
        self.schemas.internals = s.schema(messages::INTERNALS, &own(messages::INTERNALS));
        self.schemas.metrics = s.schema(messages::METRICS, &own(messages::METRICS));
        self.schemas.plan = s.schema(messages::PLAN, &own(messages::PLAN));
        let mut fox = |r: Result<(String, Vec<u8>), RecordError>| match r {
            Ok((name, data)) => s.schema(&name, &data),
            Err(e) => {
                s.fail(e);
                0
            }
        };
        self.schemas.pose = fox(foxglove_json_schema::<foxglove::messages::PoseInFrame>());
        self.schemas.transforms =
            fox(foxglove_json_schema::<foxglove::messages::FrameTransforms>());
        self.schemas.scene = fox(foxglove_json_schema::<foxglove::messages::SceneUpdate>());
    }

    /// The arm's visuals as scene entities fixed to the link frames of `run`.
    fn write_arm(&mut self, run: &Run) {
        // The link lines (when the URDF has nothing else to draw, or has meshes, which this
        // scene does not carry): per link, a segment to each of its joints' origins.
        let visuals = &self.scenario.visuals;
        let link_points: Vec<Vec<Vector3>> = (0..run.frames.len())
            .map(|link| {
                if !visuals.draw_lines {
                    return Vec::new();
                }
                visuals
                    .lines
                    .iter()
                    .filter(|l| l.parent == link)
                    .flat_map(|l| [Vector3::from([0.0; 3]), Vector3::from(l.end)])
                    .collect()
            })
            .collect();
        let link_lines: Vec<[LinePrimitive; 1]> = link_points
            .iter()
            .map(|points| {
                [LinePrimitive {
                    kind: fj::LINE_LIST,
                    pose: Pose::IDENTITY,
                    thickness: 0.006,
                    scale_invariant: false,
                    points,
                    color: Color::from([0.35, 0.35, 0.4, 1.0]),
                    colors: fj::NONE,
                    indices: fj::NONE,
                }]
            })
            .collect();
        let mut entities_data = Vec::new();
        for (link, frame) in run.frames.iter().enumerate() {
            let mut cubes = Vec::new();
            let mut spheres = Vec::new();
            let mut cylinders = Vec::new();
            for v in self
                .scenario
                .visuals
                .visuals
                .iter()
                .filter(|v| v.link == link)
            {
                let t = v.origin.translation.vector;
                let r = v.origin.rotation;
                let pose = Pose {
                    position: [t.x, t.y, t.z].into(),
                    orientation: [r.i, r.j, r.k, r.w].into(),
                };
                let color = Color::from(v.rgba);
                match v.shape {
                    Shape::Box { size } => cubes.push(CubePrimitive {
                        pose,
                        size: size.into(),
                        color,
                    }),
                    Shape::Sphere { radius } => spheres.push(SpherePrimitive {
                        pose,
                        size: [2.0 * radius; 3].into(),
                        color,
                    }),
                    Shape::Cylinder { radius, length } | Shape::Capsule { radius, length } => {
                        cylinders.push(CylinderPrimitive {
                            pose,
                            size: [2.0 * radius, 2.0 * radius, length].into(),
                            bottom_scale: 1.0,
                            top_scale: 1.0,
                            color,
                        })
                    }
                }
            }
            let lines: &[LinePrimitive] = if link_points[link].is_empty() {
                &[]
            } else {
                &link_lines[link]
            };
            if cubes.is_empty() && spheres.is_empty() && cylinders.is_empty() && lines.is_empty() {
                continue;
            }
            entities_data.push((frame.as_str(), cubes, spheres, cylinders, lines));
        }
        let t0 = Time::from_nanos(0);
        let entities: Vec<SceneEntity> = entities_data
            .iter()
            .map(|(frame, cubes, spheres, cylinders, lines)| SceneEntity {
                frame_locked: true,
                cubes,
                spheres,
                cylinders,
                lines,
                ..SceneEntity::empty(t0, frame, frame)
            })
            .collect();
        self.sink.write(
            run.scene,
            0,
            0,
            &SceneUpdate {
                deletions: fj::NONE,
                entities: &entities,
            },
        );
    }

    /// The trail since the last piece, as a new entity `<c>/tip_trail/<k>` (lifetime 0: it
    /// stays), starting at the last point of the previous piece. Each message holds only the
    /// new points, so the file grows linearly with simulated time.
    fn write_trail(sink: &mut Sink, run: &mut Run, t_ns: u64) {
        if run.trail.len() < 2 {
            return;
        }
        let id = format!("{}/{}", run.trail_id, run.scenes_written);
        let line = [LinePrimitive {
            kind: fj::LINE_STRIP,
            pose: Pose::IDENTITY,
            thickness: 0.003,
            scale_invariant: false,
            points: &run.trail,
            color: Color::from(run.colour),
            colors: fj::NONE,
            indices: fj::NONE,
        }];
        let entity = [SceneEntity {
            lines: &line,
            ..SceneEntity::empty(Time::from_nanos(t_ns), "world", &id)
        }];
        run.scenes_written += 1;
        sink.write(
            run.scene,
            run.scenes_written,
            t_ns,
            &SceneUpdate {
                deletions: fj::NONE,
                entities: &entity,
            },
        );
        let last = run.trail[run.trail.len() - 1];
        run.trail.clear();
        run.trail.push(last);
    }
}

impl Recorder for McapRecorder {
    fn begin_scenario(&mut self, info: &ScenarioInfo) {
        self.add_schemas();
        let n = info.chain.dof();
        self.scenario = ScenarioData {
            n,
            joint_names: info.chain.joints.iter().map(|j| j.name.clone()).collect(),
            visuals: LinkVisuals::from_urdf(info.urdf),
        };
        self.believed = info
            .plant_differs
            .then(|| (info.chain.clone(), crate::model::ModelData::new(info.chain)));
        let mut m = BTreeMap::new();
        m.insert("name".into(), info.name.to_string());
        m.insert("toml".into(), info.text.to_string());
        m.insert("bench_version".into(), env!("CARGO_PKG_VERSION").into());
        m.insert("urdf".into(), info.urdf.file.display().to_string());
        m.insert("robot".into(), info.chain.name.clone());
        m.insert("path".into(), info.path.describe());
        m.insert("joints".into(), self.scenario.joint_names.join(","));
        self.sink.metadata("scenario", m);

        let summary = PlanSummary::of(info.plan);
        let mut m = BTreeMap::new();
        if let Ok(serde_json::Value::Object(fields)) = serde_json::to_value(&summary) {
            for (k, v) in fields {
                let text = match v {
                    serde_json::Value::String(s) => s,
                    other => other.to_string(),
                };
                m.insert(k, text);
            }
        }
        self.sink.metadata("plan", m);

        // The desired path and the plan's phase-plane curves, at t = 0.
        self.world_scene = self.sink.channel(self.schemas.scene, "/scene");
        let z = info.geometry.start()[2];
        let points: Vec<Vector3> = info
            .path
            .polyline(720, z)
            .into_iter()
            .map(Vector3::from)
            .collect();
        let line = [LinePrimitive {
            kind: fj::LINE_STRIP,
            pose: Pose::IDENTITY,
            thickness: 0.002,
            scale_invariant: false,
            points: &points,
            color: Color {
                r: 0.5,
                g: 0.5,
                b: 0.5,
                a: 1.0,
            },
            colors: fj::NONE,
            indices: fj::NONE,
        }];
        let entity = [SceneEntity {
            lines: &line,
            ..SceneEntity::empty(Time::from_nanos(0), "world", "desired_path")
        }];
        self.sink.write(
            self.world_scene,
            0,
            0,
            &SceneUpdate {
                deletions: fj::NONE,
                entities: &entity,
            },
        );
        let plan_channel = self.sink.channel(self.schemas.plan, "/plan");
        let p = info.plan;
        let sdot_n: Vec<f64> = p.x.iter().map(|x| x.max(0.0).sqrt()).collect();
        let sdot_max: Vec<f64> = p.mvc.iter().map(|x| x.max(0.0).sqrt()).collect();
        self.sink.write(
            plan_channel,
            0,
            0,
            &PlanCurves {
                timestamp: Time::from_nanos(0),
                s: &p.s,
                sdot_n: &sdot_n,
                sdot_max: &sdot_max,
                duration_s: p.duration,
            },
        );
    }

    fn begin_run(&mut self, controller: &str, _kind: &str) {
        // A previous run that never reported its end is closed as interrupted.
        self.finish_run_interrupted();
        let s = self.schemas;
        let topic = |leaf: &str| format!("/{controller}/{leaf}");
        let believed_tip = self
            .believed
            .is_some()
            .then(|| self.sink.channel(s.pose, &topic("believed_tip")));
        let mut ch = |schema: u16, leaf: &str| self.sink.channel(schema, &topic(leaf));
        let mut run = Run {
            name: controller.to_string(),
            colour: controller_colour(self.runs),
            joint_states: ch(s.joint_state, "joint_states"),
            torque: ch(s.torque, "torque"),
            tip: ch(s.pose, "tip"),
            believed_tip,
            path: ch(s.path, "path"),
            internals: ch(s.internals, "internals"),
            transforms: ch(s.transforms, "transforms"),
            scene: ch(s.scene, "scene"),
            metrics: ch(s.metrics, "metrics"),
            frames: self
                .scenario
                .visuals
                .link_names
                .iter()
                .map(|l| format!("{controller}/{l}"))
                .collect(),
            trail_id: format!("{controller}/tip_trail"),
            trail: Vec::with_capacity(1024),
            steps: 0,
            poses_written: 0,
            scenes_written: 0,
            next_pose_t: 0.0,
            next_trail_t: 0.0,
            last_t_ns: 0,
        };
        self.runs += 1;
        self.write_arm(&run);
        run.trail.clear();
        self.run = Some(run);
    }

    fn wants_steps(&self) -> bool {
        true
    }

    fn step(&mut self, r: &StepRecord) {
        let Some(run) = self.run.as_mut() else {
            return;
        };
        if !self.sink.ok() {
            run.steps += 1;
            return;
        }
        let n = self.scenario.n.min(r.q.len());
        let t_ns = nanos(r.t);
        let stamp = Time::from_nanos(t_ns);
        let seq = run.steps;
        let names = &self.scenario.joint_names[..n.min(self.scenario.joint_names.len())];
        self.sink.write(
            run.joint_states,
            seq,
            t_ns,
            &JointState {
                header: Header {
                    stamp,
                    frame_id: "",
                },
                name: names,
                position: r.q,
                velocity: r.qd,
                effort: r.tau_applied,
            },
        );
        self.sink.write(
            run.torque,
            seq,
            t_ns,
            &Torque {
                timestamp: stamp,
                name: names,
                commanded: r.tau_cmd,
                applied: r.tau_applied,
                limit: r.limits,
                saturated: r.saturated,
            },
        );
        self.sink.write(
            run.tip,
            seq,
            t_ns,
            &PoseInFrame {
                timestamp: stamp,
                frame_id: "world",
                pose: Pose {
                    position: r.tip.into(),
                    // The tool's frame on a path with a yaw: Foxglove draws the pose's x axis
                    // as an arrow, the tool's heading.
                    orientation: if r.tip_yaw.is_finite() {
                        let h = 0.5 * r.tip_yaw;
                        fj::Quaternion {
                            x: 0.0,
                            y: 0.0,
                            z: h.sin(),
                            w: h.cos(),
                        }
                    } else {
                        fj::Quaternion::IDENTITY
                    },
                },
            },
        );
        if let (Some(ch), Some((chain, data))) = (run.believed_tip, self.believed.as_mut()) {
            crate::model::kinematics::forward_kinematics(chain, data, r.q);
            let p = data.tip;
            self.sink.write(
                ch,
                seq,
                t_ns,
                &PoseInFrame {
                    timestamp: stamp,
                    frame_id: "world",
                    pose: Pose {
                        position: [p.x, p.y, p.z].into(),
                        orientation: fj::Quaternion::IDENTITY,
                    },
                },
            );
        }
        let i = r.internals;
        let m = n.saturating_sub(1).min(crate::control::MAX_NORMALS);
        self.sink.write(
            run.path,
            seq,
            t_ns,
            &PathState {
                timestamp: stamp,
                normal_error_m: r.normal_error,
                lambda: r.lambda,
                deviation: &i.normal[..m],
                s: i.s,
                sdot: i.sdot,
                sdot_n: i.sdot_n,
                lambda_controller: i.lambda,
            },
        );
        self.sink.write(
            run.internals,
            seq,
            t_ns,
            &messages::Internals {
                timestamp: stamp,
                xdd_c: &i.xdd_c[..m],
                xdd_a: &i.xdd_a[..m],
                u_prime: i.u_prime,
                sdd_min: i.sdd_min,
                sdd_max: i.sdd_max,
                sdd_c: i.sdd_c,
                sdd_a: i.sdd_a,
                projected: i.projected,
                phase: i.phase,
                s_ref: i.s_ref,
                eq17_excess: r.eq17_excess,
            },
        );
        // Decimated: link transforms and the tip trail.
        if r.t + 1e-9 >= run.next_pose_t && !r.link_poses.is_empty() {
            while run.next_pose_t <= r.t + 1e-9 {
                run.next_pose_t += POSE_PERIOD;
            }
            let transforms: Vec<FrameTransform> = r
                .link_poses
                .iter()
                .zip(&run.frames)
                .map(|((p, q), frame)| FrameTransform {
                    timestamp: stamp,
                    parent_frame_id: "world",
                    child_frame_id: frame,
                    translation: (*p).into(),
                    rotation: (*q).into(),
                })
                .collect();
            self.sink.write(
                run.transforms,
                run.poses_written,
                t_ns,
                &FrameTransforms {
                    transforms: &transforms,
                },
            );
            run.poses_written += 1;
            run.trail.push(r.tip.into());
        }
        if r.t + 1e-9 >= run.next_trail_t {
            while run.next_trail_t <= r.t + 1e-9 {
                run.next_trail_t += TRAIL_PERIOD;
            }
            Self::write_trail(&mut self.sink, run, t_ns);
        }
        run.last_t_ns = t_ns;
        run.steps += 1;
    }

    fn end_run(&mut self, metrics: &Metrics) {
        let Some(mut run) = self.run.take() else {
            return;
        };
        let t_ns = run.last_t_ns.max(nanos(metrics.sim_time_s));
        let t_last = run.last_t_ns;
        Self::write_trail(&mut self.sink, &mut run, t_last);
        self.sink.write(
            run.metrics,
            0,
            t_ns,
            &RunMetrics {
                timestamp: Time::from_nanos(t_ns),
                metrics,
                recorded_periods: run.steps as usize,
            },
        );
        let mut m = BTreeMap::new();
        m.insert("controller".into(), metrics.controller.clone());
        m.insert("kind".into(), metrics.kind.clone());
        m.insert("status".into(), metrics.status.as_str().into());
        m.insert("reason".into(), metrics.reason.clone());
        m.insert("periods".into(), metrics.periods.to_string());
        m.insert("recorded_periods".into(), run.steps.to_string());
        m.insert("sim_time_s".into(), metrics.sim_time_s.to_string());
        if let Ok(json) = serde_json::to_string(metrics) {
            m.insert("metrics".into(), json);
        }
        self.sink.metadata(&format!("run {}", run.name), m);
        self.sink.flush();
    }

    fn interrupted(&mut self, signal: &str) {
        let mut m = BTreeMap::new();
        m.insert("signal".into(), signal.to_string());
        m.insert("runs_recorded".into(), self.runs.to_string());
        m.insert(
            "message".into(),
            format!(
                "interrupted by {signal}: the recording holds the runs so far; the last one ended early"
            ),
        );
        self.sink.metadata("interrupted", m);
    }

    fn end_scenario(&mut self, result: &ScenarioResult) {
        let mut m = BTreeMap::new();
        m.insert("scenario".into(), result.scenario.clone());
        if let Ok(json) = serde_json::to_string(result) {
            m.insert("json".into(), json);
        }
        self.sink.metadata("result", m);
        self.sink.flush();
    }
}

impl McapRecorder {
    /// Records a run that never reported its end (the process is going down) as interrupted.
    fn finish_run_interrupted(&mut self) {
        let Some(run) = self.run.take() else {
            return;
        };
        let mut m = BTreeMap::new();
        m.insert("controller".into(), run.name.clone());
        m.insert("status".into(), "interrupted".into());
        m.insert(
            "reason".into(),
            "the recording ended before the run reported its end".into(),
        );
        m.insert("recorded_periods".into(), run.steps.to_string());
        self.sink.metadata(&format!("run {}", run.name), m);
    }
}

impl Drop for McapRecorder {
    /// A safety net: the normal path calls [`McapRecorder::finish`].
    fn drop(&mut self) {
        if self.sink.writer.is_some() {
            let _ = self.finish();
        }
    }
}

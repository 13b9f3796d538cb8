//! Validated scenarios: every value checked once, at load, with errors naming the field.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use super::raw::{OneOrMany, RawScenario};
use super::ScenarioError;
pub use crate::control::ControllerSpec;
use crate::path::curve::{ArcLength, CubicSpline, Ellipse};
use crate::path::{BlendedPolyline, CubicSpline3, SpaceCurve, TubeMap3};
use crate::path::{Circle, Cylinder, PathMap, Segment, TubeMap};
use crate::plan::{PlanOptions, RESOLUTIONS};
use crate::plant::{Friction, PlantOptions, MAX_CONTROL_PERIOD, SUBSTEPS};
use crate::sim::{Disturbances, SimConfig, Status};
use serde::Deserialize;

/// Where the robot description comes from.
#[derive(Debug, Clone)]
pub enum UrdfInput {
    /// A file (resolved relative to the scenario file).
    File(PathBuf),
    /// Text built into the binary, with a name for messages.
    Builtin {
        name: &'static str,
        text: &'static str,
    },
}

/// A bound one metric of one controller must meet.
#[derive(Debug, Clone, PartialEq)]
pub enum Bound {
    Range { min: Option<f64>, max: Option<f64> },
    Status(Status),
}

/// An `[expect.<controller>]` entry.
#[derive(Debug, Clone, PartialEq)]
pub struct Expectation {
    pub controller: String,
    /// A metric key, or `pNN_<metric>` for a Monte Carlo percentile.
    pub metric: String,
    pub bound: Bound,
}

/// A uniform range `[min, max]` of a Monte Carlo parameter.
pub type Range = [f64; 2];

/// The distributions of a Monte Carlo study: uniform `[min, max]` ranges; an absent range
/// keeps the scenario's value.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct MonteCarloSpec {
    pub runs: usize,
    pub seed: u64,
    /// Scale of the URDF joint friction (1: as written).
    pub friction_scale: Option<Range>,
    /// Point mass at the tip the controllers do not know, kg.
    pub payload_kg: Option<Range>,
    /// Normal offset of the start point from the path (the radial one for a cylinder), m.
    pub normal_offset_m: Option<Range>,
    /// Std of the white noise on each commanded torque, N·m.
    pub torque_noise_std: Option<Range>,
    /// Std of the noise on the measured joint positions (rad) and velocities (rad/s).
    pub sensor_noise_q_std: Option<Range>,
    pub sensor_noise_qd_std: Option<Range>,
    /// Ranges of the drive and sensor options (`delay_periods`, ...).
    /// (Boxed: it is the larger part of the spec.)
    #[serde(flatten, default)]
    pub drive: Box<super::DriveRanges>,
}

/// The path of a scenario.
#[derive(Debug, Clone, PartialEq)]
pub enum PathSpec {
    Circle {
        center: [f64; 2],
        radius: f64,
        start_angle: f64,
        ccw: bool,
        laps: f64,
    },
    Segment {
        start: [f64; 2],
        end: [f64; 2],
    },
    Cylinder {
        center: [f64; 2],
        radius: f64,
        height: f64,
        start_angle: f64,
        ccw: bool,
        laps: f64,
    },
    /// The cubic spline through `points` by chord length (periodic when closed), in tube
    /// coordinates (method §8).
    Spline {
        points: Vec<[f64; 2]>,
        closed: bool,
        laps: f64,
    },
    /// The cubic spline through 3-D points (n = 3), in tube coordinates about its
    /// rotation-minimising frame.
    Spline3 {
        points: Vec<[f64; 3]>,
        closed: bool,
        laps: f64,
    },
    /// Straight segments through `points` with each corner rounded by an arc of
    /// `blend_radius`, in tube coordinates.
    Polyline {
        points: Vec<[f64; 2]>,
        blend_radius: f64,
        closed: bool,
        laps: f64,
    },
    Ellipse {
        center: [f64; 2],
        semi_axes: [f64; 2],
        rotation: f64,
        start_angle: f64,
        ccw: bool,
        laps: f64,
    },
}

impl PathSpec {
    /// The path-coordinate map.
    pub fn build(&self) -> Arc<dyn PathMap> {
        match *self {
            PathSpec::Circle {
                center,
                radius,
                start_angle,
                ccw,
                laps,
            } => Arc::new(Circle::new(center, radius, start_angle, ccw, laps)),
            PathSpec::Segment { start, end } => Arc::new(Segment::new(start, end)),
            PathSpec::Cylinder {
                center,
                radius,
                height,
                start_angle,
                ccw,
                laps,
            } => Arc::new(Cylinder::new(
                center,
                radius,
                height,
                start_angle,
                ccw,
                laps,
            )),
            PathSpec::Spline {
                ref points,
                closed,
                laps,
            } => {
                // The points were checked by the same constructor at load.
                let spline = CubicSpline::new(points, closed)
                    .expect("spline points are validated when the scenario is loaded");
                Arc::new(TubeMap::new(Arc::new(ArcLength::new(spline)), laps))
            }
            PathSpec::Spline3 {
                ref points,
                closed,
                laps,
            } => {
                let curve = CubicSpline3::new(points, closed)
                    .and_then(SpaceCurve::new)
                    .expect("spline points are validated when the scenario is loaded");
                Arc::new(TubeMap3::new(Arc::new(curve), laps))
            }
            PathSpec::Polyline {
                ref points,
                blend_radius,
                closed,
                laps,
            } => {
                let line = BlendedPolyline::new(points, blend_radius, closed)
                    .expect("polyline points are validated when the scenario is loaded");
                Arc::new(TubeMap::new(Arc::new(line), laps))
            }
            PathSpec::Ellipse {
                center,
                semi_axes,
                rotation,
                start_angle,
                ccw,
                laps,
            } => Arc::new(TubeMap::new(
                Arc::new(ArcLength::new(Ellipse::new(
                    center,
                    semi_axes,
                    rotation,
                    start_angle,
                    ccw,
                ))),
                laps,
            )),
        }
    }
    /// Number of path coordinates.
    pub fn dim(&self) -> usize {
        match self {
            PathSpec::Cylinder { .. } | PathSpec::Spline3 { .. } => 3,
            _ => 2,
        }
    }
}

/// A validated scenario.
#[derive(Debug, Clone)]
pub struct Scenario {
    pub name: String,
    pub description: String,
    /// The scenario file (for messages).
    pub file: PathBuf,
    /// The TOML text, recorded with every run.
    pub text: String,
    pub urdf: UrdfInput,
    pub tip: Option<String>,
    pub ik_seed: Option<Vec<f64>>,
    /// `robot.locked_joints`: joints held at a value (rad or m), in file order; checked
    /// against the URDF when the scenario is prepared.
    pub locked_joints: Vec<(String, f64)>,
    /// `robot.package_paths` (resolved against the scenario's directory) and, first, any
    /// `--package-path NAME=DIR` of the command line: where `package://NAME/...` meshes are.
    pub package_paths: Vec<(String, PathBuf)>,
    pub path: PathSpec,
    pub plan: PlanOptions,
    pub plant: PlantOptions,
    /// Normal offset of the start point from the path (length n − 1), m.
    pub normal_offset: Vec<f64>,
    pub sim: SimConfig,
    pub disturbance: Disturbances,
    pub controllers: Vec<(String, ControllerSpec)>,
    pub expect: Vec<Expectation>,
    pub montecarlo: Option<MonteCarloSpec>,
}

/// Most runs of a Monte Carlo study (`montecarlo.runs`): the one owner of the rule.
pub const MAX_MONTECARLO_RUNS: usize = 1_000_000;

/// Most control periods one run may take (`sim.max_time / sim.control_period`): 2 million,
/// e.g. 600 s at 0.3 ms. Bounds the work and the recording of a run.
pub const MAX_CONTROL_PERIODS: u64 = 2_000_000;
/// Most physics substeps one run may take (`sim.max_time / plant.physics_dt ×
/// plant.substeps`): 50 million, e.g. 600 s at 0.1 ms with 8 substeps is 48 million.
pub const MAX_PHYSICS_SUBSTEPS: u64 = 50_000_000;

/// The shortest segment path, m (twice the end tolerance of a run).
pub const MIN_SEGMENT_M: f64 = 1e-3;

struct Check<'a> {
    file: &'a Path,
}

impl Check<'_> {
    fn err(&self, field: &str, message: impl Into<String>) -> ScenarioError {
        ScenarioError::new(self.file, field, message)
    }
    fn finite(&self, field: &str, v: f64) -> Result<f64, ScenarioError> {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(self.err(field, format!("{v} is not a finite number")))
        }
    }
    fn positive(&self, field: &str, v: f64) -> Result<f64, ScenarioError> {
        self.finite(field, v)?;
        if v > 0.0 {
            Ok(v)
        } else {
            Err(self.err(field, format!("{v} must be > 0")))
        }
    }
    fn non_negative(&self, field: &str, v: f64) -> Result<f64, ScenarioError> {
        self.finite(field, v)?;
        if v >= 0.0 {
            Ok(v)
        } else {
            Err(self.err(field, format!("{v} must be ≥ 0")))
        }
    }
    fn pair(&self, field: &str, v: &[f64]) -> Result<[f64; 2], ScenarioError> {
        if v.len() != 2 {
            return Err(self.err(field, format!("{v:?} must have 2 numbers")));
        }
        for (i, x) in v.iter().enumerate() {
            self.finite(&format!("{field}[{i}]"), *x)?;
        }
        Ok([v[0], v[1]])
    }
    fn range(&self, field: &str, v: &Option<Vec<f64>>) -> Result<Option<Range>, ScenarioError> {
        let Some(v) = v else { return Ok(None) };
        let r = self.pair(field, v)?;
        if r[0] > r[1] {
            return Err(self.err(field, format!("{v:?}: min must not exceed max")));
        }
        Ok(Some(r))
    }
    fn direction(&self, field: &str, v: &Option<String>) -> Result<bool, ScenarioError> {
        match v.as_deref() {
            None | Some("ccw") => Ok(true),
            Some("cw") => Ok(false),
            Some(other) => Err(self.err(field, format!("'{other}' must be \"ccw\" or \"cw\""))),
        }
    }
}

impl Scenario {
    /// Reads and validates a scenario file.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, ScenarioError> {
        let path = path.as_ref();
        let text = crate::input::read_text(path, crate::input::MAX_SCENARIO_BYTES)
            .map_err(|m| ScenarioError::new(path, "file", m))?;
        let base = path.parent().unwrap_or(Path::new("."));
        Self::from_str(&text, path, base, &[])
    }

    /// Parses `text` (named `file`, relative paths resolved against `base`), applying
    /// `overrides` (dotted key → TOML value) to the document first.
    pub fn from_str(
        text: &str,
        file: &Path,
        base: &Path,
        overrides: &[(String, toml::Value)],
    ) -> Result<Self, ScenarioError> {
        let mut doc: toml::Table =
            toml::from_str(text).map_err(|e| ScenarioError::from_toml(file, text, &e))?;
        for (key, value) in overrides {
            set_dotted(&mut doc, key, value.clone())
                .map_err(|m| ScenarioError::new(file, key, m))?;
        }
        let raw: RawScenario = if overrides.is_empty() {
            toml::from_str(text).map_err(|e| ScenarioError::from_toml(file, text, &e))?
        } else {
            doc.clone().try_into().map_err(|e: toml::de::Error| {
                ScenarioError::new(file, "override", e.message().to_string())
            })?
        };
        let text = if overrides.is_empty() {
            text.to_string()
        } else {
            toml::to_string(&doc).unwrap_or_else(|_| text.to_string())
        };
        let mut s = Self::from_raw(raw, file, base, true)?;
        s.text = text;
        Ok(s)
    }

    /// The built-in default: the paper's friction case with the reference arm.
    pub fn builtin_default() -> Self {
        const SCENARIO: &str = include_str!("../../scenarios/paper_friction.toml");
        const URDF: &str = include_str!("../../models/scara.urdf");
        let file = Path::new("<built-in paper_friction.toml>");
        let raw: RawScenario = toml::from_str(SCENARIO).expect("the built-in scenario parses");
        let mut s = Self::from_raw(raw, file, Path::new("."), false)
            .expect("the built-in scenario is valid");
        s.text = SCENARIO.to_string();
        s.urdf = UrdfInput::Builtin {
            name: "<built-in models/scara.urdf>",
            text: URDF,
        };
        s
    }

    fn from_raw(
        raw: RawScenario,
        file: &Path,
        base: &Path,
        check_files: bool,
    ) -> Result<Self, ScenarioError> {
        let c = Check { file };
        let name = raw.name.clone().unwrap_or_else(|| {
            file.file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "scenario".into())
        });
        if name.is_empty() || name.contains(['/', '\\']) || name.chars().any(char::is_control) {
            return Err(c.err(
                "name",
                format!("'{}' must be a non-empty file-name-safe string (no '/', '\\' or control characters)", name.escape_debug()),
            ));
        }

        // [robot]
        if raw.robot.urdf.is_empty() {
            return Err(c.err("robot.urdf", "is empty"));
        }
        let urdf_path = base.join(&raw.robot.urdf);
        if check_files && !urdf_path.is_file() {
            let what = if !urdf_path.exists() {
                "does not exist"
            } else if urdf_path.is_dir() {
                "is a directory, not a file"
            } else {
                "is not a regular file"
            };
            return Err(c.err(
                "robot.urdf",
                format!(
                    "'{}' {what} (resolved to {})",
                    raw.robot.urdf,
                    urdf_path.display()
                ),
            ));
        }
        if let Some(seed) = &raw.robot.ik_seed {
            for (i, v) in seed.iter().enumerate() {
                c.finite(&format!("robot.ik_seed[{i}]"), *v)?;
            }
        }
        let mut locked_joints = Vec::new();
        for (joint, v) in raw.robot.locked_joints.iter().flatten() {
            let field = format!("robot.locked_joints.{joint}");
            locked_joints.push((joint.clone(), c.finite(&field, *v)?));
        }
        let mut package_paths = Vec::new();
        for (pkg, dir) in raw.robot.package_paths.iter().flatten() {
            let field = format!("robot.package_paths.{pkg}");
            check_package_name(&c, &field, pkg)?;
            if dir.is_empty() {
                return Err(c.err(&field, "is empty: give the package's directory"));
            }
            package_paths.push((pkg.clone(), base.join(dir)));
        }

        // [path]
        let p = &raw.path;
        let allowed: &[&str] = match p.kind.as_str() {
            "circle" => &["center", "radius", "start_angle", "direction", "laps"],
            "segment" => &["start", "end"],
            "spline" => &["points", "points_file", "closed", "laps"],
            "polyline" => &["points", "points_file", "closed", "laps", "blend_radius"],
            "ellipse" => &[
                "center",
                "semi_axes",
                "rotation",
                "start_angle",
                "direction",
                "laps",
            ],
            "cylinder" => &[
                "center",
                "radius",
                "height",
                "start_angle",
                "direction",
                "laps",
            ],
            other => {
                return Err(c.err(
                    "path.type",
                    format!(
                        "'{other}' is not a path type (circle, segment, cylinder, spline, polyline, ellipse)"
                    ),
                ))
            }
        };
        let present = [
            ("center", p.center.is_some()),
            ("radius", p.radius.is_some()),
            ("height", p.height.is_some()),
            ("start_angle", p.start_angle.is_some()),
            ("direction", p.direction.is_some()),
            ("laps", p.laps.is_some()),
            ("start", p.start.is_some()),
            ("end", p.end.is_some()),
            ("points", p.points.is_some()),
            ("points_file", p.points_file.is_some()),
            ("closed", p.closed.is_some()),
            ("blend_radius", p.blend_radius.is_some()),
            ("semi_axes", p.semi_axes.is_some()),
            ("rotation", p.rotation.is_some()),
        ];
        for (key, is) in present {
            if is && !allowed.contains(&key) {
                return Err(c.err(
                    &format!("path.{key}"),
                    format!("is not a field of a {} path", p.kind),
                ));
            }
        }
        let need = |key: &str, v: Option<f64>| {
            v.ok_or_else(|| c.err(&format!("path.{key}"), "is required"))
        };
        let path = match p.kind.as_str() {
            "segment" => {
                let start = c.pair(
                    "path.start",
                    p.start
                        .as_deref()
                        .ok_or_else(|| c.err("path.start", "is required"))?,
                )?;
                let end = c.pair(
                    "path.end",
                    p.end
                        .as_deref()
                        .ok_or_else(|| c.err("path.end", "is required"))?,
                )?;
                // Shorter than the end tolerance (0.5 mm), any run would "complete" at once.
                let length = (start[0] - end[0]).hypot(start[1] - end[1]);
                if length < MIN_SEGMENT_M {
                    return Err(c.err(
                        "path.end",
                        format!(
                            "{end:?} is {length:e} m from path.start: a segment must be at least {MIN_SEGMENT_M} m long"
                        ),
                    ));
                }
                PathSpec::Segment { start, end }
            }
            "spline" => {
                let CurvePoints {
                    field,
                    points,
                    dim,
                    closed,
                    laps,
                } = points_spec(&c, p, base)?;
                if dim == 3 {
                    let spline = CubicSpline3::new(&points, closed)
                        .map_err(|e| c.err(field, e.to_string()))?;
                    SpaceCurve::new(spline).map_err(|e| c.err(field, e.to_string()))?;
                    PathSpec::Spline3 {
                        points,
                        closed,
                        laps,
                    }
                } else {
                    let points: Vec<[f64; 2]> = points.iter().map(|p| [p[0], p[1]]).collect();
                    CubicSpline::new(&points, closed).map_err(|e| c.err(field, e.to_string()))?;
                    PathSpec::Spline {
                        points,
                        closed,
                        laps,
                    }
                }
            }
            "polyline" => {
                let CurvePoints {
                    field,
                    points,
                    dim,
                    closed,
                    laps,
                } = points_spec(&c, p, base)?;
                if dim == 3 {
                    return Err(c.err(
                        field,
                        "a polyline is planar (n = 2): give its points as [x, y]",
                    ));
                }
                let points: Vec<[f64; 2]> = points.iter().map(|p| [p[0], p[1]]).collect();
                let r = p
                    .blend_radius
                    .ok_or_else(|| c.err("path.blend_radius", "is required"))?;
                let blend_radius = c.positive("path.blend_radius", r)?;
                BlendedPolyline::new(&points, blend_radius, closed).map_err(|e| {
                    let field = match e {
                        crate::path::curve::CurveError::BlendTooLarge { .. } => "path.blend_radius",
                        _ => field,
                    };
                    c.err(field, e.to_string())
                })?;
                PathSpec::Polyline {
                    points,
                    blend_radius,
                    closed,
                    laps,
                }
            }
            "ellipse" => {
                let (center, start_angle, ccw, laps) = round_path(&c, p)?;
                let semi_axes = c.pair(
                    "path.semi_axes",
                    p.semi_axes
                        .as_deref()
                        .ok_or_else(|| c.err("path.semi_axes", "is required"))?,
                )?;
                for (k, v) in semi_axes.iter().enumerate() {
                    c.positive(&format!("path.semi_axes[{k}]"), *v)?;
                }
                let rotation = c.finite("path.rotation", p.rotation.unwrap_or(0.0))?;
                PathSpec::Ellipse {
                    center,
                    semi_axes,
                    rotation: rotation.rem_euclid(std::f64::consts::TAU),
                    start_angle,
                    ccw,
                    laps,
                }
            }
            kind => {
                let (center, start_angle, ccw, laps) = round_path(&c, p)?;
                let radius = c.positive("path.radius", need("radius", p.radius)?)?;
                if kind == "circle" {
                    PathSpec::Circle {
                        center,
                        radius,
                        start_angle,
                        ccw,
                        laps,
                    }
                } else {
                    let height = c.finite("path.height", need("height", p.height)?)?;
                    PathSpec::Cylinder {
                        center,
                        radius,
                        height,
                        start_angle,
                        ccw,
                        laps,
                    }
                }
            }
        };

        // [plan]
        let mut plan = PlanOptions::default();
        if let Some(m) = raw.plan.torque_margin {
            c.finite("plan.torque_margin", m)?;
            if !(m > 0.0 && m <= 1.0) {
                return Err(c.err("plan.torque_margin", format!("{m} must be in (0, 1]")));
            }
            plan.torque_margin = m;
        }
        if let Some(r) = raw.plan.resolution {
            let (lo, hi) = (*RESOLUTIONS.start(), *RESOLUTIONS.end());
            if !(lo as i64..=hi as i64).contains(&r) {
                return Err(c.err(
                    "plan.resolution",
                    format!("{r} must be between {lo} and {hi}"),
                ));
            }
            plan.resolution = r as usize;
        }

        // [sim]
        let mut sim = SimConfig::default();
        if let Some(t) = raw.sim.control_period {
            c.positive("sim.control_period", t)?;
            if t > MAX_CONTROL_PERIOD {
                return Err(c.err(
                    "sim.control_period",
                    format!("{t} s must be ≤ {MAX_CONTROL_PERIOD} s"),
                ));
            }
            sim.control_period = t;
        }
        if let Some(t) = raw.sim.max_time {
            c.positive("sim.max_time", t)?;
            if t > 600.0 {
                return Err(c.err("sim.max_time", format!("{t} s must be ≤ 600 s")));
            }
            sim.max_time = t;
        }
        if let Some(t) = raw.sim.end_tolerance_m {
            c.positive("sim.end_tolerance_m", t)?;
            if t > 0.01 {
                return Err(c.err("sim.end_tolerance_m", format!("{t} m must be ≤ 0.01 m")));
            }
            sim.end_tolerance_m = t;
        }
        if let Some(t) = raw.sim.settle_threshold_m {
            c.positive("sim.settle_threshold_m", t)?;
            if t > sim.diverge_distance_m {
                return Err(c.err(
                    "sim.settle_threshold_m",
                    format!(
                        "{t} m must be ≤ the divergence distance {} m",
                        sim.diverge_distance_m
                    ),
                ));
            }
            sim.settle_threshold_m = t;
        }

        // [plant]
        let mut plant = PlantOptions {
            control_period: sim.control_period,
            physics_dt: sim.control_period,
            ..Default::default()
        };
        let scale = c.non_negative(
            "plant.friction_scale",
            raw.plant.friction_scale.unwrap_or(1.0),
        )?;
        plant.friction = match raw.plant.friction.as_deref() {
            None | Some("urdf") => Friction::Urdf { scale },
            Some("none") => {
                if raw.plant.friction_scale.is_some() {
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
        if let Some(m) = raw.plant.payload_kg {
            plant.payload_kg = c.non_negative("plant.payload_kg", m)?;
            if m > 100.0 {
                return Err(c.err("plant.payload_kg", format!("{m} kg must be ≤ 100")));
            }
        }
        if let Some(dt) = raw.plant.physics_dt {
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
        if let Some(n) = raw.plant.substeps {
            let (lo, hi) = (*SUBSTEPS.start(), *SUBSTEPS.end());
            if !(lo as i64..=hi as i64).contains(&n) {
                return Err(c.err(
                    "plant.substeps",
                    format!("{n} must be between {lo} and {hi}"),
                ));
            }
            plant.substeps = n as usize;
        }
        super::drive_keys::read_plant(file, &raw.plant, &mut plant)?;

        // Bounded work: the number of control periods and of physics substeps of one run.
        let periods = sim.max_time / sim.control_period;
        if periods > MAX_CONTROL_PERIODS as f64 {
            return Err(c.err(
                "sim.control_period",
                format!(
                    "{:?} s with sim.max_time = {:?} s is {periods:.3e} control periods, more than the limit of {MAX_CONTROL_PERIODS} per run",
                    sim.control_period, sim.max_time
                ),
            ));
        }
        let substeps = sim.max_time / plant.physics_dt * plant.substeps as f64;
        if substeps > MAX_PHYSICS_SUBSTEPS as f64 {
            return Err(c.err(
                "plant.physics_dt",
                format!(
                    "{:?} s with {} substeps and sim.max_time = {:?} s is {substeps:.3e} physics substeps, more than the limit of {MAX_PHYSICS_SUBSTEPS} per run",
                    plant.physics_dt, plant.substeps, sim.max_time
                ),
            ));
        }

        // [initial]
        let n_normal = path.dim() - 1;
        let normal_offset = match &raw.initial.normal_offset_m {
            None => vec![0.0; n_normal],
            Some(OneOrMany::One(v)) if n_normal == 1 => {
                vec![c.finite("initial.normal_offset_m", *v)?]
            }
            Some(OneOrMany::Many(v)) if v.len() == n_normal => {
                for (i, x) in v.iter().enumerate() {
                    c.finite(&format!("initial.normal_offset_m[{i}]"), *x)?;
                }
                v.clone()
            }
            Some(_) => {
                return Err(c.err(
                    "initial.normal_offset_m",
                    format!("needs {n_normal} number(s) for a {} path", p.kind),
                ))
            }
        };
        if let PathSpec::Circle { radius, .. } | PathSpec::Cylinder { radius, .. } = path {
            if radius + normal_offset[0] <= 0.0 {
                return Err(c.err(
                    "initial.normal_offset_m",
                    format!(
                        "{} puts the start at or past the centre of the circle",
                        normal_offset[0]
                    ),
                ));
            }
        }

        // [disturbance]
        let d = &raw.disturbance;
        let disturbance = Disturbances {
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
            seed: match d.seed {
                Some(s) if s < 0 => {
                    return Err(c.err("disturbance.seed", format!("{s} must be ≥ 0")))
                }
                Some(s) => s as u64,
                None => 0,
            },
        };

        // [controller.<name>]
        if raw.controller.is_empty() {
            return Err(c.err(
                "controller",
                "no controller to run: add a [controller.<name>] table",
            ));
        }
        let mut controllers = Vec::new();
        for (name, table) in &raw.controller {
            let spec = ControllerSpec::parse(name, table, base)
                .map_err(|e| c.err(&format!("controller.{name}.{}", e.key), e.message))?;
            controllers.push((name.clone(), spec));
        }

        // [expect.<controller>]
        let mut expect = Vec::new();
        for (ctrl, bounds) in &raw.expect {
            if !raw.controller.contains_key(ctrl) {
                return Err(c.err(
                    &format!("expect.{ctrl}"),
                    format!(
                        "names no controller of this scenario ({})",
                        raw.controller
                            .keys()
                            .cloned()
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                ));
            }
            for (metric, rb) in bounds {
                let field = format!("expect.{ctrl}.{metric}");
                let bound = bound_of(&c, &field, metric, rb)?;
                expect.push(Expectation {
                    controller: ctrl.clone(),
                    metric: metric.clone(),
                    bound,
                });
            }
        }

        // [montecarlo]
        let montecarlo = match &raw.montecarlo {
            None => None,
            Some(mc) => Some(MonteCarloSpec {
                runs: match mc.runs {
                    None => 100,
                    Some(r) if (1..=MAX_MONTECARLO_RUNS as i64).contains(&r) => r as usize,
                    Some(r) => {
                        return Err(c.err(
                            "montecarlo.runs",
                            format!("{r} must be between 1 and {MAX_MONTECARLO_RUNS}"),
                        ))
                    }
                },
                seed: match mc.seed {
                    None => 0,
                    Some(s) if s >= 0 => s as u64,
                    Some(s) => return Err(c.err("montecarlo.seed", format!("{s} must be ≥ 0"))),
                },
                friction_scale: nonneg_range(&c, "montecarlo.friction_scale", &mc.friction_scale)?,
                payload_kg: nonneg_range(&c, "montecarlo.payload_kg", &mc.payload_kg)?,
                normal_offset_m: c.range("montecarlo.normal_offset_m", &mc.normal_offset_m)?,
                torque_noise_std: nonneg_range(
                    &c,
                    "montecarlo.torque_noise_std",
                    &mc.torque_noise_std,
                )?,
                sensor_noise_q_std: nonneg_range(
                    &c,
                    "montecarlo.sensor_noise_q_std",
                    &mc.sensor_noise_q_std,
                )?,
                sensor_noise_qd_std: nonneg_range(
                    &c,
                    "montecarlo.sensor_noise_qd_std",
                    &mc.sensor_noise_qd_std,
                )?,
                drive: Box::new(super::drive_keys::read_ranges(file, mc)?),
            }),
        };

        Ok(Scenario {
            name,
            description: raw.description.unwrap_or_default(),
            file: file.to_path_buf(),
            text: String::new(),
            urdf: UrdfInput::File(urdf_path),
            tip: raw.robot.tip,
            ik_seed: raw.robot.ik_seed,
            locked_joints,
            package_paths,
            path,
            plan,
            plant,
            normal_offset,
            sim,
            disturbance,
            controllers,
            expect,
            montecarlo,
        })
    }
}

/// A ROS package name as `package://NAME/...` uses it: not empty, no `/`, `=` or whitespace.
pub fn valid_package_name(name: &str) -> bool {
    !name.is_empty() && !name.contains(['/', '\\', '=']) && !name.chars().any(char::is_whitespace)
}

fn check_package_name(c: &Check, field: &str, name: &str) -> Result<(), ScenarioError> {
    if valid_package_name(name) {
        Ok(())
    } else {
        Err(c.err(
            field,
            format!(
                "'{}' is not a package name (no '/', '\\', '=' or spaces)",
                name.escape_debug()
            ),
        ))
    }
}

/// One `[expect]` entry: a number (an upper bound), a table `{ min, max }` (no other keys, not
/// empty), or a status string for `status`.
fn bound_of(c: &Check, field: &str, metric: &str, v: &toml::Value) -> Result<Bound, ScenarioError> {
    let number = |field: &str, v: &toml::Value| -> Result<f64, ScenarioError> {
        match v {
            toml::Value::Float(x) => c.finite(field, *x),
            toml::Value::Integer(i) => Ok(*i as f64),
            other => Err(c.err(field, format!("{other} is not a number"))),
        }
    };
    match v {
        toml::Value::String(s) => {
            if metric != "status" {
                return Err(c.err(field, format!("'{s}': only `status` takes a string")));
            }
            let status: Status =
                Status::deserialize(toml::Value::String(s.clone())).map_err(|_| {
                    c.err(
                        field,
                        format!("'{s}' is not a status (completed, stalled, diverged, fault)"),
                    )
                })?;
            Ok(Bound::Status(status))
        }
        _ if metric == "status" => Err(c.err(
            field,
            format!(
                "{v} is not a status: write \"completed\", \"stalled\", \"diverged\" or \"fault\""
            ),
        )),
        toml::Value::Table(t) => {
            check_metric(c, field, metric)?;
            if t.is_empty() {
                return Err(c.err(field, "an empty bound table: give min, max or both"));
            }
            let mut min = None;
            let mut max = None;
            for (k, x) in t {
                let sub = format!("{field}.{k}");
                match k.as_str() {
                    "min" => min = Some(number(&sub, x)?),
                    "max" => max = Some(number(&sub, x)?),
                    other => {
                        return Err(c.err(
                            &sub,
                            format!("unknown key '{other}' in a bound table (only min and max)"),
                        ))
                    }
                }
            }
            if let (Some(a), Some(b)) = (min, max) {
                if a > b {
                    return Err(c.err(field, format!("min {a} exceeds max {b}")));
                }
            }
            Ok(Bound::Range { min, max })
        }
        toml::Value::Float(_) | toml::Value::Integer(_) => {
            check_metric(c, field, metric)?;
            Ok(Bound::Range {
                min: None,
                max: Some(number(field, v)?),
            })
        }
        other => Err(c.err(
            field,
            format!("{other} is not a bound (a number, {{ min, max }}, or a status)"),
        )),
    }
}

/// The keys a circle, a cylinder and an ellipse share: `center`, `start_angle` (reduced
/// modulo 2π: a huge angle is the same point, and the path maps need an angle whose sine and
/// cosine still carry precision), `direction` and `laps` (at most 100).
fn round_path(
    c: &Check,
    p: &super::raw::RawPath,
) -> Result<([f64; 2], f64, bool, f64), ScenarioError> {
    let center = c.pair(
        "path.center",
        p.center
            .as_deref()
            .ok_or_else(|| c.err("path.center", "is required"))?,
    )?;
    let start_angle = c
        .finite("path.start_angle", p.start_angle.unwrap_or(0.0))?
        .rem_euclid(std::f64::consts::TAU);
    let ccw = c.direction("path.direction", &p.direction)?;
    let laps = c.positive("path.laps", p.laps.unwrap_or(1.0))?;
    if laps > 100.0 {
        return Err(c.err("path.laps", format!("{laps} must be ≤ 100")));
    }
    Ok((center, start_angle, ccw, laps))
}

/// Largest points file, bytes.
const MAX_POINTS_FILE: u64 = 16 << 20;

/// The points of a spline or polyline and the field they came from.
struct CurvePoints {
    field: &'static str,
    /// `[x, y, 0]` for planar points.
    points: Vec<[f64; 3]>,
    /// 2 or 3.
    dim: usize,
    closed: bool,
    laps: f64,
}

/// The keys a spline and a polyline share: `points` or `points_file` (one `x,y` per line;
/// blank lines and `#` comments skipped), `closed`, `laps` (closed only).
fn points_spec(
    c: &Check,
    p: &super::raw::RawPath,
    base: &Path,
) -> Result<CurvePoints, ScenarioError> {
    let closed = p.closed.unwrap_or(false);
    let (field, raw): (&str, Vec<Vec<f64>>) = match (&p.points, &p.points_file) {
        (Some(_), Some(_)) => {
            return Err(c.err("path.points_file", "give points or points_file, not both"))
        }
        (None, None) => return Err(c.err("path.points", "is required (or points_file)")),
        (Some(pts), None) => ("path.points", pts.clone()),
        (None, Some(name)) => {
            let csv = base.join(name);
            let size = std::fs::metadata(&csv)
                .map_err(|e| c.err("path.points_file", format!("{}: {e}", csv.display())))?
                .len();
            if size > MAX_POINTS_FILE {
                return Err(c.err(
                    "path.points_file",
                    format!(
                        "{}: {size} bytes is larger than the limit of {MAX_POINTS_FILE}",
                        csv.display()
                    ),
                ));
            }
            let text = std::fs::read_to_string(&csv)
                .map_err(|e| c.err("path.points_file", format!("{}: {e}", csv.display())))?;
            let mut pts = Vec::new();
            for (k, line) in text.lines().enumerate() {
                let line = line.trim();
                if line.is_empty() || line.starts_with('#') {
                    continue;
                }
                let row: Result<Vec<f64>, _> =
                    line.split(',').map(|v| v.trim().parse::<f64>()).collect();
                match row {
                    Ok(r) if r.len() == 2 || r.len() == 3 => pts.push(r),
                    _ => {
                        return Err(c.err(
                            "path.points_file",
                            format!(
                                "{} line {}: '{line}' is not x,y or x,y,z",
                                csv.display(),
                                k + 1
                            ),
                        ))
                    }
                }
            }
            ("path.points_file", pts)
        }
    };
    // Every point [x, y] (a planar curve, n = 2) or every point [x, y, z] (n = 3).
    let dim = raw.first().map_or(2, |v| v.len());
    let mut points = Vec::with_capacity(raw.len());
    for (k, v) in raw.iter().enumerate() {
        match v.as_slice() {
            [x, y] if dim == 2 => points.push([*x, *y, 0.0]),
            [x, y, z] if dim == 3 => points.push([*x, *y, *z]),
            _ => {
                return Err(c.err(
                    field,
                    format!(
                        "point {k} {v:?} is not {}",
                        if dim == 3 {
                            "[x, y, z] like point 0"
                        } else {
                            "[x, y] like point 0 (or give every point as [x, y, z])"
                        }
                    ),
                ))
            }
        }
    }
    let laps = match p.laps {
        Some(_) if !closed => {
            return Err(c.err("path.laps", "only a closed curve has laps"));
        }
        Some(l) => {
            let l = c.positive("path.laps", l)?;
            if l > 100.0 {
                return Err(c.err("path.laps", format!("{l} must be ≤ 100")));
            }
            l
        }
        None => 1.0,
    };
    Ok(CurvePoints {
        field,
        points,
        dim,
        closed,
        laps,
    })
}

fn nonneg_range(
    c: &Check,
    field: &str,
    v: &Option<Vec<f64>>,
) -> Result<Option<Range>, ScenarioError> {
    let r = c.range(field, v)?;
    if let Some(r) = r {
        if r[0] < 0.0 {
            return Err(c.err(field, format!("{r:?} must not go below 0")));
        }
    }
    Ok(r)
}

/// A metric key, or `pNN_<metric>` (a Monte Carlo percentile), or `completed_fraction`.
fn check_metric(c: &Check, field: &str, metric: &str) -> Result<(), ScenarioError> {
    let base = percentile_of(metric).map_or(metric, |(_, m)| m);
    if let Some((_, why)) = crate::sim::Metrics::NOT_BOUNDS
        .iter()
        .find(|(k, _)| *k == base)
    {
        return Err(c.err(field, format!("'{metric}' {why}")));
    }
    if crate::sim::Metrics::KEYS.contains(&base) || metric == "completed_fraction" {
        Ok(())
    } else {
        Err(c.err(
            field,
            format!(
                "'{metric}' is not a metric ({}, status, completed_fraction, or pNN_<metric>)",
                crate::sim::Metrics::KEYS.join(", ")
            ),
        ))
    }
}

/// `pNN_<metric>` → `(NN, metric)`.
pub fn percentile_of(metric: &str) -> Option<(f64, &str)> {
    let rest = metric.strip_prefix('p')?;
    let (num, name) = rest.split_once('_')?;
    let p: f64 = num.parse().ok()?;
    (0.0..=100.0).contains(&p).then_some((p, name))
}

/// Sets `key` (dotted, e.g. `controller.arai-tachi.omega`) in a TOML document. The tables on
/// the way must exist; the last key may be new.
pub fn set_dotted(doc: &mut toml::Table, key: &str, value: toml::Value) -> Result<(), String> {
    let parts: Vec<&str> = key.split('.').collect();
    let mut table = doc;
    for (i, part) in parts.iter().enumerate() {
        if i + 1 == parts.len() {
            table.insert(part.to_string(), value);
            return Ok(());
        }
        if !table.contains_key(*part) {
            // Optional sections ([plant], [initial], ...) may be absent: create them.
            let optional = [
                "plan",
                "plant",
                "initial",
                "sim",
                "disturbance",
                "montecarlo",
            ];
            if i == 0 && optional.contains(part) {
                table.insert(part.to_string(), toml::Value::Table(toml::Table::new()));
            } else {
                return Err(format!("the scenario has no '{}'", parts[..=i].join(".")));
            }
        }
        table = match table.get_mut(*part) {
            Some(toml::Value::Table(t)) => t,
            _ => return Err(format!("'{}' is not a table", parts[..=i].join("."))),
        };
    }
    Err("empty key".into())
}

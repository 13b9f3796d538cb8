//! Validated scenarios: every value checked once, at load, with errors naming the field. Each
//! TOML section is read by its own module, the one owner of its rules; this one reads the file
//! and puts the sections together.

use std::path::{Path, PathBuf};

use super::check::Check;
use super::raw::RawScenario;
use super::{controllers, disturbance, expect, initial, montecarlo, path, plan, plant, robot, sim};
use super::{ControllerSpec, Expectation, MonteCarloSpec, PathSpec, ScenarioError};
use crate::plan::PlanOptions;
use crate::plant::{Mismatch, PlantOptions};
use crate::sim::{Disturbances, SimConfig};

/// Where the robot description comes from.
#[derive(Debug, Clone)]
pub enum UrdfInput {
    /// A file (resolved relative to the scenario file).
    File(PathBuf),
    /// Text built into the binary, with a name for messages.
    Builtin {
        /// The name messages use.
        name: &'static str,
        /// The URDF text.
        text: &'static str,
    },
}

/// A validated scenario: every value of the TOML file checked once, at load
/// ([`Scenario::load`], [`Scenario::from_str`]), with an error naming the file, the field and
/// the value. The keys: `docs/guide/scenario-keys.md` ([`crate::scenario::keys`]).
///
/// ```
/// use std::path::Path;
/// use pathtrack::scenario::Scenario;
///
/// let text = r#"
/// [robot]
/// urdf = "models/scara.urdf"
/// ik_seed = [0.0, 1.5]
/// [path]
/// type = "circle"
/// center = [0.0, 0.4]
/// radius = 0.1
/// [controller.arai-tachi]
/// omega = 60.0
/// ks = 20.0
/// [expect.arai-tachi]
/// max_normal_error_m = 1.0e-3
/// "#;
/// let s = Scenario::from_str(text, Path::new("mine.toml"), Path::new("."), &[])?;
/// assert_eq!(s.name, "mine"); // default: the file name
/// assert_eq!(s.controllers[0].0, "arai-tachi");
/// assert_eq!(s.expect.len(), 1);
///
/// // An unknown key is an error that names it.
/// let typo = text.replace("radius =", "radius_m =");
/// let err = Scenario::from_str(&typo, Path::new("mine.toml"), Path::new("."), &[]).unwrap_err();
/// assert!(err.to_string().contains("radius_m"), "{err}");
/// # Ok::<(), pathtrack::scenario::ScenarioError>(())
/// ```
#[derive(Debug, Clone)]
pub struct Scenario {
    /// The scenario's `name` (default: the file name).
    pub name: String,
    /// Its `description` (empty without one).
    pub description: String,
    /// The scenario file (for messages).
    pub file: PathBuf,
    /// The TOML text, recorded with every run.
    pub text: String,
    /// `robot.urdf`: the controllers' model (and the plant's, without `plant.urdf`).
    pub urdf: UrdfInput,
    /// `robot.tip`: the tip link (`None`: the chain's single leaf).
    pub tip: Option<String>,
    /// `robot.ik_seed`: where inverse kinematics starts (picks the branch).
    pub ik_seed: Option<Vec<f64>>,
    /// `robot.locked_joints`: joints held at a value (rad or m), in file order; checked
    /// against the URDF when the scenario is prepared.
    pub locked_joints: Vec<(String, f64)>,
    /// `robot.package_paths` (resolved against the scenario's directory) and, first, any
    /// `--package-path NAME=DIR` of the command line: where `package://NAME/...` meshes are.
    pub package_paths: Vec<(String, PathBuf)>,
    /// `[path]`: the desired path.
    pub path: PathSpec,
    /// `[plan]`: the planner's options.
    pub plan: PlanOptions,
    /// `[plant]`: friction, payload, physics step, the drive and its sensors, events.
    pub plant: PlantOptions,
    /// `plant.urdf`: the plant's own description (resolved relative to the scenario file);
    /// `None`: the plant is built from `robot.urdf` like the controllers' models.
    pub plant_urdf: Option<PathBuf>,
    /// `[plant.mismatch]`: perturbations of the plant's description (empty: none).
    pub mismatch: Mismatch,
    /// Normal offset of the start point from the path (length n − 1), m.
    pub normal_offset: Vec<f64>,
    /// `[sim]`: the loop's settings.
    pub sim: SimConfig,
    /// `[disturbance]`: torque and sensor noise.
    pub disturbance: Disturbances,
    /// The `[controller.<name>]` tables, in file order: each name and its parsed kind.
    pub controllers: Vec<(String, ControllerSpec)>,
    /// The `[expect.<controller>]` bounds.
    pub expect: Vec<Expectation>,
    /// `[montecarlo]`: the study's draws, if any.
    pub montecarlo: Option<MonteCarloSpec>,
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
        let (raw, text) = super::overrides::apply(text, file, overrides)?;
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

    /// The sections in file order, each read by its module; a later section may depend on an
    /// earlier one (the plant's step on the control period, the start offset on the path).
    fn from_raw(
        raw: RawScenario,
        file: &Path,
        base: &Path,
        check_files: bool,
    ) -> Result<Self, ScenarioError> {
        let c = Check { file };
        let name = name(&c, raw.name.as_deref())?;
        let robot = robot::read(&c, raw.robot, base, check_files)?;
        let path = path::read(&c, &raw.path, base)?;
        let plan = plan::read(&c, &raw.plan)?;
        let sim = sim::read(&c, &raw.sim)?;
        let plant = plant::read(&c, &raw.plant, &sim)?;
        let (plant_urdf, mismatch) =
            super::mismatch_keys::read_plant_model(&c, &raw.plant, base, check_files)?;
        sim::bound_work(&c, &sim, &plant)?;
        let normal_offset = initial::read(&c, &raw.initial, &path, &raw.path.kind)?;
        let disturbance = disturbance::read(&c, &raw.disturbance)?;
        let controllers = controllers::read(&c, &raw.controller, base)?;
        let expect = expect::read(&c, &raw.expect, &raw.controller, &sim)?;
        let montecarlo = montecarlo::read(&c, raw.montecarlo.as_ref())?;
        Ok(Scenario {
            name,
            description: raw.description.unwrap_or_default(),
            file: file.to_path_buf(),
            text: String::new(),
            urdf: UrdfInput::File(robot.urdf),
            tip: robot.tip,
            ik_seed: robot.ik_seed,
            locked_joints: robot.locked_joints,
            package_paths: robot.package_paths,
            path,
            plan,
            plant,
            plant_urdf,
            mismatch,
            normal_offset,
            sim,
            disturbance,
            controllers,
            expect,
            montecarlo,
        })
    }
}

/// `name` (default: the file's stem): a file-name-safe string, as it names recordings.
fn name(c: &Check, name: Option<&str>) -> Result<String, ScenarioError> {
    let name = name.map(str::to_string).unwrap_or_else(|| {
        c.file
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "scenario".into())
    });
    if name.is_empty() || name.contains(['/', '\\']) || name.chars().any(char::is_control) {
        return Err(c.err(
            "name",
            format!("'{}' must be a non-empty file-name-safe string (no '/', '\\' or control characters)", name.escape_debug()),
        ));
    }
    // The longest file a name makes (`.NAME.interrupted.mcap.XXXXXX.tmp`, 30 bytes more) must
    // fit the file systems' 255-byte names: checked here, not at the first write (issue 39
    // item 13).
    if name.len() > MAX_NAME_BYTES {
        let shown: String = name.chars().take(40).collect();
        return Err(c.err(
            "name",
            format!(
                "'{}…' is {} bytes long: at most {MAX_NAME_BYTES} (it names the recording files, and a file name holds 255 bytes)",
                shown.escape_debug(),
                name.len()
            ),
        ));
    }
    Ok(name)
}

/// The longest scenario name, bytes of UTF-8.
pub(crate) const MAX_NAME_BYTES: usize = 200;

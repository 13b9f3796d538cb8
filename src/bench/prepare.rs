//! Running a scenario end to end: URDF → models → path → plan → one closed-loop run per
//! controller, each on a fresh Rapier plant behind its drive and sensors, with the metrics of
//! each.

use std::borrow::Cow;
use std::path::Path;
use std::sync::Arc;

use crate::control::{BuildError, Controller, ControllerContext};
use crate::model::{kinematics, Chain, ModelData, UrdfSource};
use crate::path::PathMap;
use crate::plan::{plan, sampler::Sampler, Plan, PlanError, PlanSummary};
use crate::plant::{
    DrivenPlant, JointErrors, Mismatch, MismatchError, MismatchRanges, PlantOptions, RapierPlant,
};
use crate::scenario::{ControllerSpec, Scenario, ScenarioError, UrdfInput};
use crate::sim::{
    simulate, Disturbances, Metrics, NullRecorder, PathGeometry, Recorder, ScenarioInfo,
    ScenarioResult, SimInput,
};

/// Builds a controller in place of the scenario's own, from its name, its spec and the
/// context every controller gets, or returns `None` to build the scenario's. The bench's own
/// tests use it (through the hidden [`super::testing`]) to substitute deliberately broken
/// controllers and check that the shipped bounds catch them; it is not part of the API.
#[cfg(feature = "sabotage")]
pub type ControllerHook = Arc<
    dyn Fn(
            &str,
            &ControllerSpec,
            &ControllerContext,
        ) -> Option<Result<Box<dyn Controller>, crate::model::ModelError>>
        + Send
        + Sync,
>;

/// Everything a scenario's runs share, prepared once.
pub struct Prepared {
    /// The scenario.
    pub scenario: Scenario,
    /// The controllers' URDF as read (`robot.urdf`).
    pub urdf: UrdfSource,
    /// The plant's own description as read (`plant.urdf`, or `robot.urdf`), before the locked
    /// joints and `[plant.mismatch]`, which each run applies ([`Prepared::plant_description`]).
    pub plant_urdf: UrdfSource,
    /// The controllers' model of the arm (locked joints fixed).
    pub chain: Chain,
    /// The path map.
    pub path: Arc<dyn PathMap>,
    /// The time-optimal plan.
    pub plan: Arc<Plan>,
    /// The desired path in the world, as the metrics measure against it.
    pub geometry: Arc<PathGeometry>,
    /// Height of the task plane for planar paths, m.
    pub z: f64,
    /// Substitutes controllers for the scenario's (see [`ControllerHook`]; test use only,
    /// through [`super::testing::substitute`]); `None` by default.
    #[cfg(feature = "sabotage")]
    pub(crate) substitute: Option<ControllerHook>,
}

/// Loads the URDF, builds the path and plans: every input error comes back naming the
/// scenario field. The [`Prepared`] scenario then runs any controller, as often as wanted, each
/// run on a fresh plant ([`Prepared::run_all`], [`Prepared::run_controller`]).
///
/// ```
/// use pathtrack::bench::prepare;
/// use pathtrack::scenario::Scenario;
///
/// let scenario = Scenario::load("scenarios/paper_nominal.toml")?;
/// let prep = prepare(&scenario)?; // the URDF, the path map and the time-optimal plan
/// assert_eq!(prep.chain.dof(), 2);
/// // The paper's lap, planned with 95 % of each limit: a little over the 0.93 s at 100 %.
/// assert!(prep.plan.duration > 0.93 && prep.plan.duration < 1.0, "{}", prep.plan.duration);
/// # Ok::<(), pathtrack::scenario::ScenarioError>(())
/// ```
pub fn prepare(scenario: &Scenario) -> Result<Prepared, ScenarioError> {
    let held = held_joints(scenario)?;
    let scenario: Cow<Scenario> = if held.is_empty() {
        Cow::Borrowed(scenario)
    } else {
        let mut s = scenario.clone();
        s.locked_joints.extend(held);
        Cow::Owned(s)
    };
    let scenario = scenario.as_ref();
    let file = scenario.file.as_path();
    let (raw_urdf, urdf, chain) = load_model(scenario)?;
    let n = chain.dof();
    // What the height and the yaw need of the arm, before the count of coordinates: a yaw on
    // an arm without a wrist is named as such.
    check_task(scenario, &chain)?;
    if scenario.path.dim() != n {
        if !scenario.locked_joints.is_empty() {
            let locked: Vec<String> = scenario
                .locked_joints
                .iter()
                .map(|(j, v)| format!("{j} = {v}"))
                .collect();
            let free: Vec<&str> = chain.joints.iter().map(|j| j.name.as_str()).collect();
            return Err(ScenarioError::new(
                file,
                "robot.locked_joints",
                format!(
                    "{{ {} }} leaves {n} free joint(s) ({}), but a {} path needs {}",
                    locked.join(", "),
                    free.join(", "),
                    scenario.path.dim(),
                    scenario.path.dim()
                ),
            ));
        }
        return Err(ScenarioError::new(
            file,
            "path.type",
            format!(
                "a path with {} coordinates needs a {}-joint arm; {} has {n}",
                scenario.path.dim(),
                scenario.path.dim(),
                chain.name
            ),
        ));
    }
    // A linear encoder resolution on an arm without a prismatic joint would have no effect.
    let prismatic = chain.joints.iter().any(|j| !j.kind.is_rotary());
    if !prismatic {
        let mc = scenario
            .montecarlo
            .as_ref()
            .and_then(|m| m.drive.encoder_resolution_m);
        let field = if scenario.plant.drive.encoder_resolution_m > 0.0 {
            Some("plant.encoder_resolution_m")
        } else if mc.is_some_and(|[_, hi]| hi > 0.0) {
            Some("montecarlo.encoder_resolution_m")
        } else {
            None
        };
        if let Some(field) = field {
            return Err(ScenarioError::new(
                file,
                field,
                format!(
                    "{} has no prismatic joint: a linear encoder resolution would have no effect (encoder_counts_per_rev quantises the revolute joints)",
                    chain.name
                ),
            ));
        }
    }
    let plant_urdf = plant_source(scenario, raw_urdf, &chain)?;
    // The scenario's own plant must build (its perturbations name what the plant has).
    plant_chain(scenario, &urdf, &plant_urdf, &chain, &scenario.mismatch)?;
    let seed = match &scenario.ik_seed {
        Some(s) if s.len() != n => {
            return Err(ScenarioError::new(
                file,
                "robot.ik_seed",
                format!("{s:?} needs {n} values, one per joint"),
            ))
        }
        Some(s) => s.clone(),
        None => chain
            .joints
            .iter()
            .map(|j| {
                if j.lower.is_finite() {
                    0.5 * (j.lower + j.upper)
                } else {
                    0.0
                }
            })
            .collect(),
    };
    let path = scenario.path.build();
    let plan = plan(&chain, path.as_ref(), &seed, &scenario.plan).map_err(|e| {
        if let Some(e) = yaw_past_the_wrist(scenario, &chain, &e) {
            return e;
        }
        let mut e = plan_error(file, e);
        if let Some(hint) = non_planar(&chain, scenario.path.dim()) {
            e.message = format!("{} ({hint})", e.message);
        }
        e
    })?;
    check_mass_matrix_on_path(file, &chain, &plan)?;
    let mut data = ModelData::new(&chain);
    kinematics::forward_kinematics(&chain, &mut data, &plan.theta[0][..n]);
    let z = data.tip.z;
    let geometry = Arc::new(PathGeometry::new(path.as_ref(), z));
    // Without `sim.max_time`, a run may last a multiple of the plan (a long path of a user's).
    let mut scenario = scenario.clone();
    let sim = &mut scenario.sim;
    if sim.max_time_per_plan > 0.0 {
        let longest = crate::scenario::longest_run(sim, &scenario.plant);
        let wanted = sim.max_time_per_plan * plan.duration;
        sim.max_time = sim.max_time.max(wanted.min(longest));
    }
    let prep = Prepared {
        scenario,
        urdf,
        plant_urdf,
        chain,
        path,
        plan: Arc::new(plan),
        geometry,
        z,
        #[cfg(feature = "sabotage")]
        substitute: None,
    };
    // An encoder offset that starts the plant past a stop: refused before any run.
    if !prep.scenario.mismatch.encoder_offset.is_empty() {
        let q0 = prep.initial_state(&prep.scenario.normal_offset)?;
        prep.check_encoder_start(&prep.scenario.mismatch, &q0)?;
    }
    Ok(prep)
}

/// The movable joints off the chain from the root to `robot.tip` that `robot.locked_joints`
/// does not hold (a tree: two arms on one body), each held at 0 (method: [`UrdfSource::joints_off_chain`]).
/// None without `robot.tip` (the default tip is the single leaf: a tree then needs one named).
fn held_joints(scenario: &Scenario) -> Result<Vec<(String, f64)>, ScenarioError> {
    let Some(tip) = scenario.tip.as_deref() else {
        return Ok(Vec::new());
    };
    let file = scenario.file.as_path();
    let urdf = match &scenario.urdf {
        UrdfInput::File(p) => UrdfSource::load(p),
        UrdfInput::Builtin { name, text } => UrdfSource::from_str(text, name),
    }
    .map_err(|e| ScenarioError::new(file, "robot.urdf", e.to_string()))?;
    let mut held = Vec::new();
    for name in urdf.joints_off_chain(tip, &scenario.locked_joints) {
        let Some(j) = urdf.robot.joints.iter().find(|j| j.name == name) else {
            continue;
        };
        let (lo, hi) = (j.limit.lower, j.limit.upper);
        if j.joint_type != urdf_rs::JointType::Continuous && !(lo..=hi).contains(&0.0) {
            return Err(ScenarioError::new(
                file,
                format!("robot.locked_joints.{name}"),
                format!(
                    "joint '{name}' is off the chain to the tip '{tip}' and is held, at 0 by default, but 0 is outside its limits [{lo}, {hi}]: give it a value in robot.locked_joints"
                ),
            ));
        }
        held.push((name, 0.0));
    }
    Ok(held)
}

/// The controllers' mass matrix must be invertible to working precision at every node of the
/// plan, not only at the zero pose the chain checks ([`Chain::singular_mass`]).
fn check_mass_matrix_on_path(file: &Path, chain: &Chain, plan: &Plan) -> Result<(), ScenarioError> {
    let n = chain.dof();
    let mut data = ModelData::new(chain);
    for (k, th) in plan.theta.iter().enumerate() {
        kinematics::forward_kinematics(chain, &mut data, &th[..n]);
        crate::model::crba::mass_matrix(chain, &mut data);
        if let Some(m) = chain.singular_mass(&data.mass) {
            let j = &chain.joints[m.joint];
            return Err(ScenarioError::new(
                file,
                "robot.urdf",
                format!(
                    "{}: the mass matrix is singular at s = {:.6} ({m}): joint '{}' moves (almost) no inertia there; give link '{}' (and the links it carries) a real <inertial>, or use a description with the identified values",
                    chain.source, plan.s[k], j.name, j.child_link
                ),
            ));
        }
    }
    Ok(())
}

/// The controllers' description as read, with the locked joints, and their chain.
fn load_model(scenario: &Scenario) -> Result<(UrdfSource, UrdfSource, Chain), ScenarioError> {
    let file = scenario.file.as_path();
    let urdf = match &scenario.urdf {
        UrdfInput::File(p) => UrdfSource::load(p),
        UrdfInput::Builtin { name, text } => UrdfSource::from_str(text, name),
    }
    .map_err(|e| ScenarioError::new(file, "robot.urdf", e.to_string()))?;
    // Locked joints become fixed ones, in the URDF both the models and the plant are built
    // from.
    let raw = urdf.clone();
    let urdf = if scenario.locked_joints.is_empty() {
        urdf
    } else {
        urdf.with_locked_joints(&scenario.locked_joints)
            .map_err(|e| {
                ScenarioError::new(file, format!("robot.locked_joints.{}", e.joint), e.message)
            })?
    };
    let chain = Chain::from_urdf(&urdf, scenario.tip.as_deref()).map_err(|e| {
        // The tip's own errors name `robot.tip`; the description's, `robot.urdf`.
        let about_tip =
            matches!(&e, crate::model::ModelError::Invalid { element, .. } if element == "tip");
        let field = if scenario.tip.is_some() && about_tip {
            "robot.tip"
        } else {
            "robot.urdf"
        };
        ScenarioError::new(file, field, e.to_string())
    })?;
    Ok((raw, urdf, chain))
}

/// Each joint's axis in the base frame at the zero pose.
fn base_axes(chain: &Chain) -> Vec<nalgebra::Vector3<f64>> {
    let mut rot = nalgebra::UnitQuaternion::identity();
    chain
        .joints
        .iter()
        .map(|j| {
            rot *= j.origin.rotation;
            rot * j.axis.into_inner()
        })
        .collect()
}

/// What `path.z` and `path.yaw` need of the arm (the SCARA task, n = 3 and 4): a tool yaw
/// needs every revolute joint about the vertical (the yaw is then the integral of the tip's
/// vertical angular velocity) and the last joint a revolute one (the wrist); a height needs a
/// vertical prismatic joint (the quill) whose stroke reaches it.
fn check_task(scenario: &Scenario, chain: &Chain) -> Result<(), ScenarioError> {
    let file = scenario.file.as_path();
    let axes = base_axes(chain);
    let vertical = |a: &nalgebra::Vector3<f64>| a.x.abs() <= 1e-9 && a.y.abs() <= 1e-9;
    if scenario.path.yaw().is_some() {
        let last = chain.joints.last();
        if let Some(j) = last.filter(|j| !j.kind.is_rotary()) {
            return Err(ScenarioError::new(
                file,
                "path.yaw",
                format!(
                    "a tool yaw needs the arm's last joint to turn about the vertical (a wrist): '{}' of {} is prismatic",
                    j.name, chain.name
                ),
            ));
        }
        for (j, a) in chain.joints.iter().zip(&axes) {
            if j.kind.is_rotary() && !vertical(a) {
                return Err(ScenarioError::new(
                    file,
                    "path.yaw",
                    format!(
                        "a tool yaw needs every revolute joint of the arm about the vertical (a SCARA): '{}' of {} turns about [{:.3}, {:.3}, {:.3}]",
                        j.name, chain.name, a.x, a.y, a.z
                    ),
                ));
            }
        }
    }
    if let Some(z) = scenario.path.height() {
        let quill = chain
            .joints
            .iter()
            .zip(&axes)
            .position(|(j, a)| !j.kind.is_rotary() && vertical(a));
        let Some(k) = quill else {
            return Err(ScenarioError::new(
                file,
                "path.z",
                format!(
                    "a height needs a vertical prismatic joint (a quill): {} has none",
                    chain.name
                ),
            ));
        };
        let j = &chain.joints[k];
        let mut data = ModelData::new(chain);
        let mut tip_z = |d: f64| {
            let mut q = vec![0.0; chain.dof()];
            q[k] = d;
            kinematics::place_frames(chain, &mut data, &q);
            data.tip.z
        };
        let (a, b) = (tip_z(j.lower), tip_z(j.upper));
        let (lo, hi) = (a.min(b), a.max(b));
        if !(lo..=hi).contains(&z) {
            return Err(ScenarioError::new(
                file,
                "path.z",
                format!(
                    "{z} m is out of the quill's stroke: joint '{}' ([{}, {}] m) puts the tip between z = {lo:.4} and {hi:.4} m",
                    j.name, j.lower, j.upper
                ),
            ));
        }
    }
    Ok(())
}

/// A planning failure at the wrist's limits on a path with a tool yaw, as an error of
/// `path.yaw` that says where the yaw takes the wrist (a `yaw = "tangent"` on a closed curve
/// turns a full 2π per lap).
fn yaw_past_the_wrist(scenario: &Scenario, chain: &Chain, e: &PlanError) -> Option<ScenarioError> {
    let yaw = scenario.path.yaw()?;
    let PlanError::JointLimit {
        joint,
        s,
        value,
        lower,
        upper,
    } = e
    else {
        return None;
    };
    let wrist = chain.joints.last()?;
    if &wrist.name != joint {
        return None;
    }
    let hint = match yaw {
        crate::scenario::YawSpec::Tangent { .. } => {
            " (a tangent yaw turns with the path: a full 2π on each lap of a closed curve)"
        }
        _ => "",
    };
    Some(ScenarioError::new(
        scenario.file.as_path(),
        "path.yaw",
        format!(
            "needs the wrist '{joint}' at {value:.4} rad at s = {s:.6}, outside its limits [{lower}, {upper}]{hint}"
        ),
    ))
}

/// For a planar path (2 coordinates in the horizontal plane): the first joint that does not
/// move the tip in that plane at the zero pose (a revolute joint not about the vertical, a
/// prismatic one not horizontal), as a hint for a planning failure.
fn non_planar(chain: &Chain, dim: usize) -> Option<String> {
    if dim != 2 {
        return None;
    }
    let z = nalgebra::Vector3::z();
    let mut rot = nalgebra::UnitQuaternion::identity();
    for j in &chain.joints {
        rot *= j.origin.rotation;
        let axis = rot * j.axis.into_inner();
        let bad = match j.kind {
            crate::model::JointKind::Prismatic => axis.dot(&z).abs() > 1e-6,
            _ => axis.cross(&z).norm() > 1e-6,
        };
        if bad {
            return Some(format!(
                "the arm is not planar: joint '{}' has the axis [{:.3}, {:.3}, {:.3}] in the base frame; a planar path needs revolute joints about z and prismatic joints in the x-y plane",
                j.name, axis.x, axis.y, axis.z
            ));
        }
    }
    None
}

fn plan_error(file: &Path, e: PlanError) -> ScenarioError {
    let field = match &e {
        PlanError::Option { field, .. } => format!("plan.{field}"),
        PlanError::Verification { .. } => "path, plan.resolution".into(),
        PlanError::Dimension { .. } => "path.type".into(),
        _ => "path".into(),
    };
    ScenarioError::new(file, field, e.to_string())
}

/// The plant's own description as read: `plant.urdf`, which must be the controllers' chain
/// (the same movable joints by name, type, order and axis, and the tip link), or `robot.urdf`
/// (`model`, as read).
fn plant_source(
    scenario: &Scenario,
    model: UrdfSource,
    chain: &Chain,
) -> Result<UrdfSource, ScenarioError> {
    let Some(p) = &scenario.plant_urdf else {
        return Ok(model);
    };
    let file = scenario.file.as_path();
    let err = |m: String| ScenarioError::new(file, "plant.urdf", m);
    let src = UrdfSource::load(p).map_err(|e| err(e.to_string()))?;
    let locked = if scenario.locked_joints.is_empty() {
        Cow::Borrowed(&src)
    } else {
        Cow::Owned(
            src.with_locked_joints(&scenario.locked_joints)
                .map_err(|e| err(format!("robot.locked_joints.{}: {e}", e.joint)))?,
        )
    };
    let plant = Chain::from_urdf(&locked, Some(&chain.tip.link)).map_err(|e| err(e.to_string()))?;
    same_chain(chain, &plant).map_err(|m| err(format!("{}: {m}", p.display())))?;
    Ok(src)
}

/// The first movable joint (or the tip) in which `plant` is not the chain `model` is.
fn same_chain(model: &Chain, plant: &Chain) -> Result<(), String> {
    let n = model.dof().max(plant.dof());
    for i in 0..n {
        let (a, b) = match (model.joints.get(i), plant.joints.get(i)) {
            (Some(a), Some(b)) => (a, b),
            (Some(a), None) => {
                return Err(format!(
                    "has no movable joint {} ('{}' in the controllers' model)",
                    i + 1,
                    a.name
                ))
            }
            (None, Some(b)) => {
                return Err(format!(
                    "movable joint {} '{}' is not in the controllers' model",
                    i + 1,
                    b.name
                ))
            }
            (None, None) => unreachable!("i < the larger count"),
        };
        if a.name != b.name {
            return Err(format!(
                "movable joint {} is '{}', the controllers' model's is '{}'",
                i + 1,
                b.name,
                a.name
            ));
        }
        if a.kind != b.kind {
            return Err(format!(
                "joint '{}' is {:?}, in the controllers' model {:?}",
                b.name, b.kind, a.kind
            ));
        }
        let (u, v) = (a.axis.into_inner(), b.axis.into_inner());
        if (u - v).norm() > 1e-12 {
            return Err(format!(
                "joint '{}' has the axis [{}, {}, {}], in the controllers' model [{}, {}, {}]",
                b.name, v.x, v.y, v.z, u.x, u.y, u.z
            ));
        }
    }
    Ok(())
}

/// `plant.mismatch.<kind>.<name>` of a perturbation error.
fn mismatch_err(file: &Path, e: MismatchError) -> ScenarioError {
    ScenarioError::new(
        file,
        format!("plant.mismatch.{}.{}", e.kind, e.name),
        e.message,
    )
}

/// The plant's description with `mismatch` applied to its own description (`plant_base`, as
/// read) and then the locked joints, and its sensor and actuator errors; with neither a
/// `plant.urdf` nor a perturbation, the controllers' own (`model`, locked) as it is.
fn plant_description<'a>(
    scenario: &Scenario,
    model: &'a UrdfSource,
    plant_base: &UrdfSource,
    chain: &Chain,
    mismatch: &Mismatch,
) -> Result<(Cow<'a, UrdfSource>, JointErrors), ScenarioError> {
    if scenario.plant_urdf.is_none() && mismatch.is_empty() {
        return Ok((Cow::Borrowed(model), JointErrors::default()));
    }
    let file = scenario.file.as_path();
    let perturbed = mismatch
        .apply(plant_base)
        .map_err(|e| mismatch_err(file, e))?;
    let locked = if scenario.locked_joints.is_empty() {
        perturbed
    } else {
        // The same locks as the plant's description took at prepare time: a perturbation
        // changes no joint type or limit.
        perturbed
            .with_locked_joints(&scenario.locked_joints)
            .map_err(|e| {
                ScenarioError::new(file, format!("robot.locked_joints.{}", e.joint), e.message)
            })?
    };
    let names: Vec<String> = chain.joints.iter().map(|j| j.name.clone()).collect();
    let errors = mismatch
        .joint_errors(&names)
        .map_err(|e| mismatch_err(file, e))?;
    Ok((Cow::Owned(locked), errors))
}

/// The plant's chain for `mismatch` (the analytic chain of its perturbed description: its
/// kinematics and inertias), which also checks that the perturbed arm is one (its mass matrix
/// positive definite).
fn plant_chain(
    scenario: &Scenario,
    model: &UrdfSource,
    plant_base: &UrdfSource,
    chain: &Chain,
    mismatch: &Mismatch,
) -> Result<(Chain, JointErrors), ScenarioError> {
    let (desc, errors) = plant_description(scenario, model, plant_base, chain, mismatch)?;
    let field = if mismatch.is_empty() {
        "plant.urdf"
    } else {
        "plant.mismatch"
    };
    let plant = Chain::from_urdf(&desc, Some(&chain.tip.link)).map_err(|e| {
        // Name the perturbation that breaks the plant (issue 39 item 14: `com_offset_m.link2 =
        // [0, 1e300, 0]` named only `plant.mismatch`): the first entry that breaks it alone.
        let culprit = mismatch
            .values()
            .into_iter()
            .find(|(kind, name, component, v)| {
                let mut one = Mismatch::default();
                one.set(kind, name, *component, *v).is_ok()
                    && plant_description(scenario, model, plant_base, chain, &one)
                        .map_or(true, |(d, _)| {
                            Chain::from_urdf(&d, Some(&chain.tip.link)).is_err()
                        })
            });
        match culprit {
            Some((kind, name, component, v)) => ScenarioError::new(
                &scenario.file,
                format!("{field}.{kind}.{}", crate::plant::key_name(name, component)),
                format!("{v:e} leaves no valid plant: {e}"),
            ),
            None => ScenarioError::new(&scenario.file, field, e.to_string()),
        }
    })?;
    Ok((plant, errors))
}

/// The controllers' model and the plant's chain of a scenario, side by side (without planning):
/// what `pathtrack mismatch` prints.
pub struct PlantAndModel {
    pub model: Chain,
    pub plant: Chain,
    /// The plant's sensor and actuator errors.
    pub errors: JointErrors,
    /// `<dynamics>` (damping, friction) of each movable joint in the two descriptions.
    pub model_dynamics: Vec<(f64, f64)>,
    pub plant_dynamics: Vec<(f64, f64)>,
}

/// Reads a scenario's two descriptions and the perturbations (errors name the field).
pub fn plant_and_model(scenario: &Scenario) -> Result<PlantAndModel, ScenarioError> {
    let (raw, urdf, chain) = load_model(scenario)?;
    let base = plant_source(scenario, raw, &chain)?;
    let (plant, errors) = plant_chain(scenario, &urdf, &base, &chain, &scenario.mismatch)?;
    let (desc, _) = plant_description(scenario, &urdf, &base, &chain, &scenario.mismatch)?;
    let dynamics = |src: &UrdfSource| -> Vec<(f64, f64)> {
        chain
            .joints
            .iter()
            .map(|j| {
                src.robot
                    .joints
                    .iter()
                    .find(|u| u.name == j.name)
                    .and_then(|u| u.dynamics.as_ref())
                    .map_or((0.0, 0.0), |d| (d.damping, d.friction))
            })
            .collect()
    };
    Ok(PlantAndModel {
        model_dynamics: dynamics(&urdf),
        plant_dynamics: dynamics(&desc),
        model: chain,
        plant,
        errors,
    })
}

impl Prepared {
    /// The plant's description for `mismatch` (the scenario's own, or a Monte Carlo run's):
    /// its own description perturbed, then the locked joints; and its sensor and actuator
    /// errors. Errors name `plant.mismatch.<kind>.<name>`.
    pub fn plant_description(
        &self,
        mismatch: &Mismatch,
    ) -> Result<(Cow<'_, UrdfSource>, JointErrors), ScenarioError> {
        plant_description(
            &self.scenario,
            &self.urdf,
            &self.plant_urdf,
            &self.chain,
            mismatch,
        )
    }

    /// The plant's analytic chain for `mismatch` (see [`Prepared::plant_description`]).
    pub fn plant_chain(&self, mismatch: &Mismatch) -> Result<Chain, ScenarioError> {
        plant_chain(
            &self.scenario,
            &self.urdf,
            &self.plant_urdf,
            &self.chain,
            mismatch,
        )
        .map(|(c, _)| c)
    }

    /// Checks, before any run, that every value `[montecarlo.mismatch]` can draw gives a plant:
    /// each range's two ends in place of the scenario's value (its own rule, an interval, was
    /// checked at load). Between two valid ends every value is valid: a scale keeps a positive
    /// definite inertia so (the property is invariant under positive scaling, and the ends
    /// bound the range of f64 it reaches), and an offset changes no inertia; so the ends
    /// decide. Errors name `montecarlo.mismatch.<kind>.<name>` and the value.
    pub fn check_mismatch_ranges(&self, ranges: &MismatchRanges) -> Result<(), ScenarioError> {
        for (kind, name, component, [lo, hi]) in ranges.ranges() {
            for v in [lo, hi] {
                let mut m = self.scenario.mismatch.clone();
                let field = format!(
                    "montecarlo.mismatch.{kind}.{}",
                    crate::plant::key_name(name, component)
                );
                m.set(kind, name, component, v)
                    .map_err(|e| ScenarioError::new(&self.scenario.file, &field, e))?;
                self.plant_chain(&m).map_err(|e| {
                    ScenarioError::new(
                        &self.scenario.file,
                        &field,
                        format!("[{lo}, {hi}] can draw {v}, which a single run refuses: {e}"),
                    )
                })?;
            }
        }
        Ok(())
    }

    /// Joint state at the start: on the path at s0, offset normal to it by `offset`, at rest.
    pub fn initial_state(&self, offset: &[f64]) -> Result<Vec<f64>, ScenarioError> {
        let n = self.chain.dof();
        let (s0, _) = self.path.s_range();
        let mut p = [0.0; crate::model::MAX_DOF];
        for k in 0..n - 1 {
            p[k] = self.path.x_d()[k] + offset.get(k).copied().unwrap_or(0.0);
        }
        p[n - 1] = s0;
        let mut target = [0.0; crate::model::MAX_DOF];
        self.path.point(&p[..n], &mut target[..n]);
        let mut sampler = Sampler::new(&self.chain, self.path.as_ref())
            .map_err(|e| plan_error(&self.scenario.file, e))?;
        let q = sampler
            .inverse_kinematics(&target, &self.plan.theta[0], s0)
            .map_err(|e| {
                ScenarioError::new(
                    &self.scenario.file,
                    "initial.normal_offset_m",
                    format!("the start point is not reachable: {e}"),
                )
            })?;
        Ok(q[..n].to_vec())
    }

    /// What every controller of this scenario is built from (see [`ControllerContext`]).
    pub fn context(&self) -> ControllerContext<'_> {
        ControllerContext {
            model: &self.chain,
            path: self.path.clone(),
            plan: self.plan.clone(),
            control_period: self.scenario.sim.control_period,
        }
    }

    /// Runs any controller (a user's own, not named in the scenario) through the scenario's
    /// closed loop: a fresh Rapier plant with the scenario's plant options, initial offset and
    /// disturbances, the same metrics, and the recorder's run under the controller's name
    /// (call [`Recorder::begin_scenario`] first, or use [`Prepared::run_all`] for the
    /// scenario's own). A panic inside the run becomes a `fault`.
    pub fn run_controller(
        &self,
        controller: Box<dyn Controller>,
        recorder: &mut dyn Recorder,
    ) -> Result<Metrics, ScenarioError> {
        let s = &self.scenario;
        self.run_built(
            controller,
            &s.plant,
            &s.mismatch,
            &s.normal_offset,
            &s.disturbance,
            recorder,
        )
    }

    /// A controller as the scenario specifies it, with its own model, built by its kind (see
    /// [`crate::control::register`]).
    pub fn controller(
        &self,
        name: &str,
        spec: &ControllerSpec,
    ) -> Result<Box<dyn Controller>, ScenarioError> {
        let ctx = self.context();
        let err = |e: crate::model::ModelError| {
            ScenarioError::new(&self.scenario.file, "robot.urdf", e.to_string())
        };
        #[cfg(feature = "sabotage")]
        if let Some(built) = self.substitute.as_ref().and_then(|f| f(name, spec, &ctx)) {
            return built.map_err(err);
        }
        spec.build(name, &ctx).map_err(|e| match e {
            BuildError::Model(e) => err(e),
            BuildError::Config(e) => ScenarioError::new(
                &self.scenario.file,
                format!("controller.{name}.{}", e.key),
                e.message,
            ),
        })
    }

    /// One controller run on a fresh Rapier plant. A panic inside the run becomes a `fault`.
    pub fn run_one(
        &self,
        name: &str,
        spec: &ControllerSpec,
        plant: &PlantOptions,
        offset: &[f64],
        disturbances: &Disturbances,
        recorder: &mut dyn Recorder,
    ) -> Result<Metrics, ScenarioError> {
        self.run_one_mismatched(
            name,
            spec,
            plant,
            &self.scenario.mismatch,
            offset,
            disturbances,
            recorder,
        )
    }

    /// [`Prepared::run_one`] on the plant perturbed by `mismatch` (a Monte Carlo run's draw)
    /// instead of the scenario's `[plant.mismatch]`.
    #[allow(clippy::too_many_arguments)]
    pub fn run_one_mismatched(
        &self,
        name: &str,
        spec: &ControllerSpec,
        plant: &PlantOptions,
        mismatch: &Mismatch,
        offset: &[f64],
        disturbances: &Disturbances,
        recorder: &mut dyn Recorder,
    ) -> Result<Metrics, ScenarioError> {
        let controller = self.controller(name, spec)?;
        self.run_built(controller, plant, mismatch, offset, disturbances, recorder)
    }

    fn run_built(
        &self,
        mut controller: Box<dyn Controller>,
        plant: &PlantOptions,
        mismatch: &Mismatch,
        offset: &[f64],
        disturbances: &Disturbances,
        recorder: &mut dyn Recorder,
    ) -> Result<Metrics, ScenarioError> {
        let q0 = self.initial_state(offset)?;
        let qd0 = vec![0.0; q0.len()];
        let plant_err = |e: crate::plant::PlantError| {
            ScenarioError::new(&self.scenario.file, "plant", e.to_string())
        };
        // The plant's own description (plant.urdf, [plant.mismatch]); the same tip link.
        let (desc, errors) = self.plant_description(mismatch)?;
        self.check_encoder_start(mismatch, &q0)?;
        let tip = match &desc {
            Cow::Borrowed(_) => self.scenario.tip.as_deref(),
            Cow::Owned(_) => Some(self.chain.tip.link.as_str()),
        };
        let engine = RapierPlant::new(&desc, tip, *plant).map_err(plant_err)?;
        let engine = if errors.is_none() {
            engine
        } else {
            engine.with_joint_errors(errors).map_err(plant_err)?
        };
        // The drive and its sensors around the engine (a pass-through with them off).
        let prismatic = engine.prismatic_joints();
        let mut plant = DrivenPlant::new(engine, &plant.drive, plant.control_period, &prismatic)
            .map_err(plant_err)?;
        let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            simulate(
                SimInput {
                    plant: &mut plant,
                    controller: controller.as_mut(),
                    geometry: &self.geometry,
                    plan_duration: self.plan.duration,
                    q0: &q0,
                    qd0: &qd0,
                    config: &self.scenario.sim,
                    disturbances,
                },
                recorder,
            )
        }));
        Ok(outcome.unwrap_or_else(|panic| {
            let what = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown".into());
            let m = Metrics::fault(
                controller.name(),
                controller.kind(),
                self.plan.duration,
                format!("panic inside the run: {what}"),
            );
            recorder.end_run(&m);
            m
        }))
    }

    /// Refuses an encoder offset that starts the plant outside a joint's limits (issue 39
    /// item 7): the sensors read `q + δ`, so the plant starts at `q0 − δ`, which must lie within
    /// the plant's URDF limits, as a locked joint's value must.
    pub(crate) fn check_encoder_start(
        &self,
        mismatch: &Mismatch,
        q0: &[f64],
    ) -> Result<(), ScenarioError> {
        if mismatch.encoder_offset.is_empty() {
            return Ok(());
        }
        let plant = self.plant_chain(mismatch)?;
        let own =
            std::ptr::eq(mismatch, &self.scenario.mismatch) || *mismatch == self.scenario.mismatch;
        for (i, j) in plant.joints.iter().enumerate() {
            let Some(&d) = mismatch.encoder_offset.get(&j.name) else {
                continue;
            };
            let Some(&q) = q0.get(i) else { continue };
            let start = q - d;
            if !(j.lower..=j.upper).contains(&start) {
                let unit = if j.kind.is_rotary() { "rad" } else { "m" };
                return Err(ScenarioError::new(
                    &self.scenario.file,
                    format!(
                        "{}.mismatch.encoder_offset.{}",
                        if own { "plant" } else { "montecarlo" },
                        j.name
                    ),
                    format!(
                        "{d} {unit} starts the plant at {start:.6} {unit} (the sensor reads the start {q:.6} {unit}), outside the joint's URDF limits [{}, {}] {unit}",
                        j.lower, j.upper
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Tells `recorder` the scenario's runs begin ([`Recorder::begin_scenario`] with this
    /// scenario's [`ScenarioInfo`]), as [`Prepared::run_all`] does: for a caller that runs
    /// controllers of its own choosing ([`Prepared::run_one`], [`Prepared::run_controller`])
    /// into one recording, then ends it with [`Recorder::end_scenario`].
    pub fn begin_scenario(&self, recorder: &mut dyn Recorder) -> Result<(), ScenarioError> {
        let s = &self.scenario;
        // The plant's arm is drawn (its own description); the tip the controllers believe is
        // drawn beside it when the plant is not their model.
        let (plant_desc, _) = self.plant_description(&s.mismatch)?;
        recorder.begin_scenario(&ScenarioInfo {
            name: &s.name,
            text: &s.text,
            urdf: &plant_desc,
            plant_differs: s.plant_urdf.is_some() || !s.mismatch.is_empty(),
            package_paths: &s.package_paths,
            chain: &self.chain,
            path: self.path.as_ref(),
            geometry: &self.geometry,
            plan: &self.plan,
        });
        Ok(())
    }

    /// Every controller of the scenario, in order.
    pub fn run_all(&self, recorder: &mut dyn Recorder) -> Result<ScenarioResult, ScenarioError> {
        let s = &self.scenario;
        self.begin_scenario(recorder)?;
        let mut runs = Vec::new();
        for (name, spec) in &s.controllers {
            runs.push(self.run_one(
                name,
                spec,
                &s.plant,
                &s.normal_offset,
                &s.disturbance,
                recorder,
            )?);
            // SIGINT / SIGTERM: no further run; the recording says so.
            if let Some(sig) = crate::interrupt::requested() {
                recorder.interrupted(sig.name());
                break;
            }
        }
        let result = ScenarioResult {
            scenario: s.name.clone(),
            plan: PlanSummary::of(&self.plan),
            runs,
        };
        recorder.end_scenario(&result);
        Ok(result)
    }
}

/// Prepares and runs a scenario without recording: every controller of the scenario, each on a
/// fresh plant, and their metrics.
///
/// ```
/// use pathtrack::bench::run_scenario;
/// use pathtrack::scenario::Scenario;
/// use pathtrack::sim::Status;
///
/// let result = run_scenario(&Scenario::load("scenarios/paper_friction.toml")?)?;
/// let proposed = &result.runs[0]; // in the scenario's order: arai-tachi first
/// assert_eq!(proposed.controller, "arai-tachi");
/// assert_eq!(proposed.status, Status::Completed);
/// assert!(proposed.max_normal_error_m < 1e-3); // on the path despite the friction
/// # Ok::<(), pathtrack::scenario::ScenarioError>(())
/// ```
pub fn run_scenario(scenario: &Scenario) -> Result<ScenarioResult, ScenarioError> {
    prepare(scenario)?.run_all(&mut NullRecorder)
}

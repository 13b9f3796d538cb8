//! Running a scenario end to end: URDF → models → path → plan → one closed-loop run per
//! controller, each on a fresh Rapier plant behind its drive and sensors, with the metrics of
//! each.

use std::path::Path;
use std::sync::Arc;

use crate::control::{BuildError, Controller, ControllerContext};
use crate::model::{kinematics, Chain, ModelData, UrdfSource};
use crate::path::PathMap;
use crate::plan::{plan, sampler::Sampler, Plan, PlanError, PlanSummary};
use crate::plant::{DrivenPlant, PlantOptions, RapierPlant};
use crate::scenario::{ControllerSpec, Scenario, ScenarioError, UrdfInput};
use crate::sim::{
    simulate, Disturbances, Metrics, NullRecorder, PathGeometry, Recorder, ScenarioInfo,
    ScenarioResult, SimInput,
};

/// Builds a controller in place of the scenario's own, from its name, its spec and the
/// context every controller gets, or returns `None` to build the scenario's. The bench's own
/// tests use it (through the hidden [`super::testing`]) to substitute deliberately broken
/// controllers and check that the shipped bounds catch them; it is not part of the API.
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
    pub scenario: Scenario,
    pub urdf: UrdfSource,
    pub chain: Chain,
    pub path: Arc<dyn PathMap>,
    pub plan: Arc<Plan>,
    pub geometry: Arc<PathGeometry>,
    /// Height of the task plane for planar paths, m.
    pub z: f64,
    /// Substitutes controllers for the scenario's (see [`ControllerHook`]; test use only,
    /// through [`super::testing::substitute`]); `None` by default.
    pub(crate) substitute: Option<ControllerHook>,
}

/// Loads the URDF, builds the path and plans: every input error comes back naming the
/// scenario field.
pub fn prepare(scenario: &Scenario) -> Result<Prepared, ScenarioError> {
    let file = scenario.file.as_path();
    let urdf = match &scenario.urdf {
        UrdfInput::File(p) => UrdfSource::load(p),
        UrdfInput::Builtin { name, text } => UrdfSource::from_str(text, name),
    }
    .map_err(|e| ScenarioError::new(file, "robot.urdf", e.to_string()))?;
    // Locked joints become fixed ones, in the URDF both the models and the plant are built
    // from.
    let urdf = if scenario.locked_joints.is_empty() {
        urdf
    } else {
        urdf.with_locked_joints(&scenario.locked_joints)
            .map_err(|e| {
                ScenarioError::new(file, format!("robot.locked_joints.{}", e.joint), e.message)
            })?
    };
    let chain = Chain::from_urdf(&urdf, scenario.tip.as_deref()).map_err(|e| {
        let field = if scenario.tip.is_some() {
            "robot.tip"
        } else {
            "robot.urdf"
        };
        ScenarioError::new(file, field, e.to_string())
    })?;
    let n = chain.dof();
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
        let mut e = plan_error(file, e);
        if let Some(hint) = non_planar(&chain, scenario.path.dim()) {
            e.message = format!("{} ({hint})", e.message);
        }
        e
    })?;
    let mut data = ModelData::new(&chain);
    kinematics::forward_kinematics(&chain, &mut data, &plan.theta[0][..n]);
    let z = data.tip.z;
    let geometry = Arc::new(PathGeometry::new(path.as_ref(), z));
    Ok(Prepared {
        scenario: scenario.clone(),
        urdf,
        chain,
        path,
        plan: Arc::new(plan),
        geometry,
        z,
        substitute: None,
    })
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

impl Prepared {
    /// Joint state at the start: on the path at s0, offset normal to it by `offset`, at rest.
    pub fn initial_state(&self, offset: &[f64]) -> Result<Vec<f64>, ScenarioError> {
        let n = self.chain.dof();
        let (s0, _) = self.path.s_range();
        let mut p = [0.0; 3];
        for k in 0..n - 1 {
            p[k] = self.path.x_d()[k] + offset.get(k).copied().unwrap_or(0.0);
        }
        p[n - 1] = s0;
        let mut target = [0.0; 3];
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
            &s.normal_offset,
            &s.disturbance,
            recorder,
        )
    }

    /// A controller as the scenario specifies it, with its own model, built by its kind (see
    /// [`crate::control::registry`]).
    pub fn controller(
        &self,
        name: &str,
        spec: &ControllerSpec,
    ) -> Result<Box<dyn Controller>, ScenarioError> {
        let ctx = self.context();
        let err = |e: crate::model::ModelError| {
            ScenarioError::new(&self.scenario.file, "robot.urdf", e.to_string())
        };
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
        let controller = self.controller(name, spec)?;
        self.run_built(controller, plant, offset, disturbances, recorder)
    }

    fn run_built(
        &self,
        mut controller: Box<dyn Controller>,
        plant: &PlantOptions,
        offset: &[f64],
        disturbances: &Disturbances,
        recorder: &mut dyn Recorder,
    ) -> Result<Metrics, ScenarioError> {
        let q0 = self.initial_state(offset)?;
        let qd0 = vec![0.0; q0.len()];
        let plant_err = |e: crate::plant::PlantError| {
            ScenarioError::new(&self.scenario.file, "plant", e.to_string())
        };
        let engine = RapierPlant::new(&self.urdf, self.scenario.tip.as_deref(), *plant)
            .map_err(plant_err)?;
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

    /// Every controller of the scenario, in order.
    pub fn run_all(&self, recorder: &mut dyn Recorder) -> Result<ScenarioResult, ScenarioError> {
        let s = &self.scenario;
        recorder.begin_scenario(&ScenarioInfo {
            name: &s.name,
            text: &s.text,
            urdf: &self.urdf,
            package_paths: &s.package_paths,
            chain: &self.chain,
            path: self.path.as_ref(),
            geometry: &self.geometry,
            plan: &self.plan,
        });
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

/// Prepares and runs a scenario without recording.
pub fn run_scenario(scenario: &Scenario) -> Result<ScenarioResult, ScenarioError> {
    prepare(scenario)?.run_all(&mut NullRecorder)
}

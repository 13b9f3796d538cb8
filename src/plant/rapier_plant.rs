//! The physics plant: the URDF in a Rapier multibody (reduced coordinates, fixed root,
//! self-contacts off), with every fixed link folded into the body it is attached to
//! ([`super::fold`]): one engine body per movable joint, as in the analytic model.
//!
//! Where rapier3d-urdf drops part of the URDF, this plant restores it:
//! - `<dynamics damping friction>` becomes the multibody's own per-DoF damping (implicit,
//!   `−d θ̇`) and dry friction (Rapier's `frictionloss`, a velocity constraint bounded by the
//!   friction torque), optionally scaled or switched off; Rapier's default damping of 0.1 on
//!   every new DoF is removed.
//! - `<limit effort>`: every commanded torque is clamped to it here.
//! - The rotation of `<inertial><origin rpy>`: mass properties are set from the URDF with the
//!   inertia tensor rotated into the link frame.
//! - `<limit velocity>` is a limit for controllers, not a physical stop: the plant does not
//!   enforce it (neither does a real joint); with `overspeed_fault` a joint beyond it trips the
//!   drive (the run ends `fault`).
//! - `<limit lower upper>` are the engine's joint limits, hard stops: rapier3d-urdf sets them
//!   on the multibody, whose solver holds a joint that passes one (a velocity constraint with
//!   position correction). With `hard_stop_fault` a joint at its stop ends the run `fault`.
//!
//! Timed events (`events`): a force at the tip frame's origin for a time, or the tip payload
//! changing; see [`super::events`].
//!
//! A joint torque is applied as an equal and opposite body torque on the child and parent
//! links about the joint axis (a force pair at the joint origin for a prismatic joint), which
//! the multibody projects onto exactly that joint. User forces persist across Rapier steps, so
//! they are reset and re-applied before every physics step.

use std::path::Path;

use rapier3d::glamx::EulerRot;
use rapier3d::math::{Matrix, Vector};
use rapier3d::prelude::*;
use rapier3d_urdf::{urdf_rs, UrdfLoaderOptions, UrdfMultibodyOptions, UrdfRobot};

use super::fold::{Folded, Site};
use super::{
    clamp_torques, EventKind, Friction, JointErrors, Plant, PlantError, PlantEvents, PlantOptions,
};
use crate::model::{ModelError, UrdfSource};

/// A joint this close to a position limit is at its stop, rad or m. The engine holds the
/// limit in f32 and corrects a penetration within the step, so a joint that struck its stop
/// can read up to a few µrad inside it at the end of a period.
const STOP_TOLERANCE: f64 = 1e-5;

/// Radius of the sphere that carries the payload's inertia, m.
const PAYLOAD_RADIUS: f64 = 0.01;

/// How a joint moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Motion {
    Rotary,
    Linear,
}

/// One movable joint as the plant drives it.
#[derive(Debug, Clone)]
struct DrivenJoint {
    kind: Motion,
    /// Axis in the child link frame.
    axis: [f64; 3],
    child: RigidBodyHandle,
    parent: RigidBodyHandle,
    /// Indices of the engine bodies of the child and parent links (in `link_bodies`).
    child_link: usize,
    parent_link: usize,
    link_id: usize,
    damping: f64,
    friction: f64,
    /// URDF position limits (the engine's stops; `lower ≥ upper`: none) and speed limit
    /// (≤ 0: none).
    lower: f64,
    upper: f64,
    max_speed: f64,
}

/// The Rapier multibody plant.
pub struct RapierPlant {
    src: UrdfSource,
    layout: Layout,
    options: PlantOptions,
    names: Vec<String>,
    limits: Vec<f64>,
    world: PhysicsWorld,
    joints: Vec<DrivenJoint>,
    multibody: Option<MultibodyIndex>,
    /// Where each URDF link is in the engine ([`Folded`]: fixed links are part of a body).
    sites: Vec<Site>,
    /// Each site's offset in the engine's f32 (converted once per build, for the drawn arm).
    site_poses: Vec<Pose>,
    /// The engine bodies, one per link of the folded robot.
    link_bodies: Vec<RigidBodyHandle>,
    /// Mass properties of each body as the URDF gives them (its folded links included, the
    /// payload not), and its centre of mass in its own frame (the payload included).
    body_mprops: Vec<MassProperties>,
    local_com: Vec<Vector>,
    /// The body carrying the tip link, and the tip frame's pose in it.
    tip: RigidBodyHandle,
    tip_body: usize,
    tip_offset: Pose,
    t: f64,
    q: Vec<f64>,
    qd: Vec<f64>,
    cmd: Vec<f64>,
    applied: Vec<f64>,
    /// Physics steps since the reset (the clock of the events).
    steps: u64,
    /// Why the plant tripped (hard stop, overspeed), once it has.
    fault: Option<String>,
    /// `[plant.mismatch]`'s sensor offsets `δ` (the sensor reads `q + δ`) and torque-constant
    /// scales `k` (the joint gets `k × clamp(τ)`), per driven joint; `None`: none.
    encoder_offset: Option<Vec<f64>>,
    effort_scale: Option<Vec<f64>>,
    /// What the sensors read, `q + δ` (with encoder offsets only).
    q_read: Vec<f64>,
}

fn v3(v: [f64; 3]) -> Vector {
    Vector::new(v[0] as f32, v[1] as f32, v[2] as f32)
}

impl RapierPlant {
    /// Loads a URDF file as a plant.
    pub fn from_file(
        path: impl AsRef<Path>,
        tip: Option<&str>,
        options: PlantOptions,
    ) -> Result<Self, PlantError> {
        Self::new(&UrdfSource::load(path)?, tip, options)
    }

    /// Builds the plant from an already validated URDF (the same parsed file the controllers'
    /// models are built from; nothing else is shared with them).
    pub fn new(
        src: &UrdfSource,
        tip: Option<&str>,
        options: PlantOptions,
    ) -> Result<Self, PlantError> {
        options.validate()?;
        let layout = Layout::read(src, tip)?;
        let n = layout.joints.len();
        let mut plant = RapierPlant {
            src: src.clone(),
            options,
            names: layout
                .joints
                .iter()
                .map(|&j| src.robot.joints[j].name.clone())
                .collect(),
            limits: layout
                .joints
                .iter()
                .map(|&j| src.robot.joints[j].limit.effort)
                .collect(),
            layout: layout.clone(),
            world: PhysicsWorld::new(),
            joints: Vec::new(),
            multibody: None,
            sites: Vec::new(),
            site_poses: Vec::new(),
            link_bodies: Vec::new(),
            body_mprops: Vec::new(),
            local_com: Vec::new(),
            tip: RigidBodyHandle::invalid(),
            tip_body: 0,
            tip_offset: Pose::IDENTITY,
            t: 0.0,
            q: vec![0.0; n],
            qd: vec![0.0; n],
            cmd: vec![0.0; n],
            applied: vec![0.0; n],
            steps: 0,
            fault: None,
            encoder_offset: None,
            effort_scale: None,
            q_read: vec![0.0; n],
        };
        plant.build()?;
        Ok(plant)
    }

    /// The plant with sensor and actuator errors (`[plant.mismatch]`'s `encoder_offset` and
    /// `effort_scale`, per driven joint in chain order): its sensors read `q + δ`, and
    /// [`Plant::reset`] puts the arm where they read the given `q` (at `q − δ`); each joint
    /// gets `k × clamp(τ, ±τ_max)` (the applied torque reported is the clamped command).
    pub fn with_joint_errors(mut self, errors: JointErrors) -> Result<Self, PlantError> {
        let n = self.joints.len();
        for (field, v) in [
            ("encoder_offset", &errors.encoder_offset),
            ("effort_scale", &errors.effort_scale),
        ] {
            if let Some(v) = v {
                if v.len() != n {
                    return Err(PlantError::StateSize {
                        got: v.len(),
                        dof: n,
                    });
                }
                if let Some(x) = v
                    .iter()
                    .find(|x| !x.is_finite() || (field == "effort_scale" && **x <= 0.0))
                {
                    return Err(PlantError::Option {
                        field,
                        value: x.to_string(),
                        reason: "must be finite (and a scale > 0)".into(),
                    });
                }
            }
        }
        self.encoder_offset = errors.encoder_offset;
        self.effort_scale = errors.effort_scale;
        Ok(self)
    }

    /// The options the plant runs with.
    pub fn options(&self) -> &PlantOptions {
        &self.options
    }

    /// (Re)creates the Rapier world with every joint at zero: the folded robot's bodies
    /// ([`Self::insert_bodies`]) with the URDF's mass properties and the payload
    /// ([`Self::set_mass_properties`]), the chain's movable joints as the plant drives them
    /// ([`Self::driven_joints`]), and the multibody's own damping and friction
    /// ([`configure_multibody`]).
    fn build(&mut self) -> Result<(), PlantError> {
        let folded = Folded::new(&self.src.robot);
        let (mut world, link_bodies) = self.insert_bodies(&folded.robot)?;
        let tip_site = &folded.sites[self.layout.tip];
        let tip_offset = if tip_site.own {
            Pose::IDENTITY
        } else {
            pose_f32(&tip_site.offset)
        };
        let (body_mprops, local_com) = self.set_mass_properties(
            &mut world,
            &folded,
            &link_bodies,
            tip_site.body,
            &tip_offset,
        );
        let (joints, multibody) = self.driven_joints(&world, &folded, &link_bodies)?;
        configure_multibody(&mut world, multibody, &joints);
        self.tip = link_bodies[tip_site.body];
        self.tip_body = tip_site.body;
        self.tip_offset = tip_offset;
        self.world = world;
        self.joints = joints;
        self.multibody = Some(multibody);
        self.link_bodies = link_bodies;
        self.body_mprops = body_mprops;
        self.local_com = local_com;
        self.site_poses = folded.sites.iter().map(|s| pose_f32(&s.offset)).collect();
        self.sites = folded.sites;
        Ok(())
    }

    /// A new world (gravity, the step and its substeps) with the folded robot inserted as one
    /// multibody, and the engine body of each of its links.
    fn insert_bodies(
        &self,
        robot: &urdf_rs::Robot,
    ) -> Result<(PhysicsWorld, Vec<RigidBodyHandle>), PlantError> {
        let loader = UrdfLoaderOptions {
            create_colliders_from_collision_shapes: false,
            create_colliders_from_visual_shapes: false,
            apply_imported_mass_props: false,
            make_roots_fixed: true,
            squeeze_empty_fixed_links: false,
            rigid_body_blueprint: RigidBodyBuilder::dynamic().can_sleep(false),
            ..Default::default()
        };
        let dir = self.src.file.parent().unwrap_or(Path::new("."));
        let urdf = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            UrdfRobot::from_robot(robot, loader, dir)
        }))
        .map_err(|_| PlantError::Engine {
            file: self.src.file.clone(),
            message: "rapier3d-urdf failed on this robot".into(),
        })?;
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::new(0.0, 0.0, -9.81);
        world.integration_parameters.dt = self.options.physics_dt as f32;
        world.integration_parameters.num_solver_iterations = self.options.substeps;
        let handles = urdf.insert_using_multibody_joints(
            &mut world.bodies,
            &mut world.colliders,
            &mut world.multibody_joints,
            UrdfMultibodyOptions::DISABLE_SELF_CONTACTS,
        );
        let link_bodies: Vec<RigidBodyHandle> = handles.links.iter().map(|l| l.body).collect();
        if link_bodies.len() != robot.links.len() {
            return Err(PlantError::Engine {
                file: self.src.file.clone(),
                message: format!(
                    "the engine made {} bodies for {} links",
                    link_bodies.len(),
                    robot.links.len()
                ),
            });
        }
        Ok((world, link_bodies))
    }

    /// Mass properties from the URDF, with the inertial frame's rotation; a folded link's are
    /// moved into its body's frame and added (a massless one adds nothing). Each body gets its
    /// own, the tip's body with the payload at `tip_offset`. Returns the bodies' URDF mass
    /// properties (without the payload) and their centres of mass (with it).
    fn set_mass_properties(
        &self,
        world: &mut PhysicsWorld,
        folded: &Folded,
        link_bodies: &[RigidBodyHandle],
        tip_body: usize,
        tip_offset: &Pose,
    ) -> (Vec<MassProperties>, Vec<Vector>) {
        let robot = &folded.robot;
        let mut body_mprops: Vec<MassProperties> = robot
            .links
            .iter()
            .map(|l| mass_properties(&l.inertial))
            .collect();
        for (link, site) in self.src.robot.links.iter().zip(&folded.sites) {
            // (A massless link is skipped: parry's sum would still move the centre of mass
            // through its rounding, and the body must stay bit for bit the URDF's.)
            if !site.own && link.inertial.mass.value > 0.0 {
                body_mprops[site.body] +=
                    mass_properties(&link.inertial).transform_by(&pose_f32(&site.offset));
            }
        }
        let mut local_com = Vec::with_capacity(robot.links.len());
        for (i, m) in body_mprops.iter().enumerate() {
            let mprops = if i == tip_body {
                with_payload(*m, tip_offset, self.options.payload_kg)
            } else {
                *m
            };
            local_com.push(mprops.local_com);
            if let Some(rb) = world.bodies.get_mut(link_bodies[i]) {
                rb.set_additional_mass_properties(mprops, false);
            }
        }
        (body_mprops, local_com)
    }

    /// The chain's movable joints mapped to multibody links, with their friction (the
    /// options' scale of the URDF's `<dynamics>`), axes, stops and speed limits; and the
    /// multibody they are in.
    fn driven_joints(
        &self,
        world: &PhysicsWorld,
        folded: &Folded,
        link_bodies: &[RigidBodyHandle],
    ) -> Result<(Vec<DrivenJoint>, MultibodyIndex), PlantError> {
        let mut joints = Vec::new();
        let mut multibody = None;
        for &ji in &self.layout.joints {
            let uj = &self.src.robot.joints[ji];
            let body_of = |name: &str| {
                self.src
                    .link_index(name)
                    .map_or(0, |i| folded.sites[i].body)
            };
            let child_link = body_of(&uj.child.link);
            let parent_link = body_of(&uj.parent.link);
            let child = link_bodies[child_link];
            let parent = link_bodies[parent_link];
            let link = world
                .multibody_joints
                .rigid_body_link(child)
                .copied()
                .ok_or_else(|| PlantError::Engine {
                    file: self.src.file.clone(),
                    message: format!("joint '{}' is not in the multibody", uj.name),
                })?;
            multibody = Some(link.multibody);
            let dynamics = uj.dynamics.clone().unwrap_or_default();
            let (damping, friction) = match self.options.friction {
                Friction::None => (0.0, 0.0),
                Friction::Urdf { scale } => (dynamics.damping * scale, dynamics.friction * scale),
            };
            let a = uj.axis.xyz.0;
            let norm = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
            let stops = matches!(
                uj.joint_type,
                urdf_rs::JointType::Revolute | urdf_rs::JointType::Prismatic
            );
            joints.push(DrivenJoint {
                kind: if uj.joint_type == urdf_rs::JointType::Prismatic {
                    Motion::Linear
                } else {
                    Motion::Rotary
                },
                axis: [a[0] / norm, a[1] / norm, a[2] / norm],
                child,
                parent,
                child_link,
                parent_link,
                link_id: link.id,
                damping,
                friction,
                lower: if stops { uj.limit.lower } else { 0.0 },
                upper: if stops { uj.limit.upper } else { 0.0 },
                max_speed: uj.limit.velocity,
            });
        }
        let multibody = multibody.expect("the chain has a movable joint");
        Ok((joints, multibody))
    }

    fn mb(&self) -> &Multibody {
        self.multibody
            .and_then(|i| self.world.multibody_joints.get_multibody(i))
            .expect("the plant has its multibody")
    }

    fn read_state(&mut self) {
        let mb = self
            .multibody
            .and_then(|i| self.world.multibody_joints.get_multibody(i))
            .expect("the plant has its multibody");
        let v = mb.generalized_velocity();
        for (i, dj) in self.joints.iter().enumerate() {
            if let Some(link) = mb.link(dj.link_id) {
                let c = link.joint().coords();
                self.q[i] = match dj.kind {
                    Motion::Linear => c[0] as f64,
                    _ => c[3] as f64,
                };
                self.qd[i] = v[link.assembly_id()] as f64;
            }
        }
        if let Some(offset) = &self.encoder_offset {
            for ((r, q), d) in self.q_read.iter_mut().zip(&self.q).zip(offset) {
                *r = q + d;
            }
        }
    }

    /// World centre of mass of a link body from its current pose. (The engine's own
    /// `world_com` is refreshed only inside a step, so it is stale right after a reset.)
    fn world_com(&self, link: usize) -> Vector {
        let rb = &self.world.bodies[self.link_bodies[link]];
        rb.position().transform_point(self.local_com[link])
    }

    /// Resets and re-applies this period's joint torques as body torque pairs.
    fn apply_torques(&mut self) {
        for h in &self.link_bodies {
            if let Some(rb) = self.world.bodies.get_mut(*h) {
                rb.reset_forces(false);
                rb.reset_torques(false);
            }
        }
        for (j, dj) in self.joints.iter().enumerate() {
            let Some(child) = self.world.bodies.get(dj.child) else {
                continue;
            };
            let axis = *child.rotation() * v3(dj.axis);
            let origin = child.translation();
            let tau = match &self.effort_scale {
                Some(k) => (self.applied[j] * k[j]) as f32,
                None => self.applied[j] as f32,
            };
            match dj.kind {
                Motion::Linear => {
                    // The pair acts at one point (the joint origin) on both bodies: each gets
                    // the force at its centre of mass plus the moment of the offset.
                    let f = axis * tau;
                    for (link, sign) in [(dj.child_link, 1.0f32), (dj.parent_link, -1.0)] {
                        let com = self.world_com(link);
                        if let Some(rb) = self.world.bodies.get_mut(self.link_bodies[link]) {
                            rb.add_force(f * sign, false);
                            rb.add_torque((origin - com).cross(f * sign), false);
                        }
                    }
                }
                Motion::Rotary => {
                    if let Some(rb) = self.world.bodies.get_mut(dj.child) {
                        rb.add_torque(axis * tau, false);
                    }
                    if let Some(rb) = self.world.bodies.get_mut(dj.parent) {
                        rb.add_torque(-axis * tau, false);
                    }
                }
            }
        }
    }

    /// A payload change taking effect at physics step `self.steps` (before its torques).
    fn apply_payload_events(&mut self) {
        let n = self.steps;
        let mut payload = None;
        for e in self.options.events.iter() {
            if let EventKind::Payload { kg } = e.kind {
                if PlantEvents::steps(e, self.options.physics_dt).0 == n {
                    payload = Some(kg);
                }
            }
        }
        if let Some(kg) = payload {
            let tip = self.tip_body;
            let mprops = with_payload(self.body_mprops[tip], &self.tip_offset, kg);
            self.local_com[tip] = mprops.local_com;
            if let Some(rb) = self.world.bodies.get_mut(self.tip) {
                rb.set_additional_mass_properties(mprops, false);
            }
        }
    }

    /// The tip force of the pushes acting during physics step `self.steps` (after
    /// [`Self::apply_torques`] reset the forces).
    fn apply_push_events(&mut self) {
        let n = self.steps;
        let mut force = [0.0f64; 3];
        for e in self.options.events.iter() {
            if let EventKind::Push { force: f, .. } = e.kind {
                let (start, end) = PlantEvents::steps(e, self.options.physics_dt);
                if start <= n && n < end {
                    for k in 0..3 {
                        force[k] += f[k];
                    }
                }
            }
        }
        if force != [0.0; 3] {
            // At the tip frame's origin: the force at the centre of mass plus its moment.
            let f = v3(force);
            let com = self.world_com(self.tip_body);
            let offset = self.tip_offset.translation;
            if let Some(rb) = self.world.bodies.get_mut(self.tip) {
                let origin = rb.position().transform_point(offset);
                rb.add_force(f, false);
                rb.add_torque((origin - com).cross(f), false);
            }
        }
    }

    /// Trips the plant when a joint is at its stop or over its speed limit (once).
    fn check_limits(&mut self) {
        for (i, dj) in self.joints.iter().enumerate() {
            let (q, qd) = (self.q[i], self.qd[i]);
            let unit = if dj.kind == Motion::Linear {
                "m"
            } else {
                "rad"
            };
            let name = &self.names[i];
            let t = self.t;
            if self.options.hard_stop_fault && dj.lower < dj.upper {
                let stop = if q >= dj.upper - STOP_TOLERANCE {
                    Some(("upper", dj.upper))
                } else if q <= dj.lower + STOP_TOLERANCE {
                    Some(("lower", dj.lower))
                } else {
                    None
                };
                if let Some((side, at)) = stop {
                    self.fault = Some(format!(
                        "{name} hit its {side} stop ({at} {unit}) at t = {t:.3} s"
                    ));
                    return;
                }
            }
            if self.options.overspeed_fault && dj.max_speed > 0.0 && qd.abs() > dj.max_speed {
                self.fault = Some(format!(
                    "{name} at {qd:.3} {unit}/s exceeded its <limit velocity> {} {unit}/s at t = {t:.3} s",
                    dj.max_speed
                ));
                return;
            }
        }
    }

    /// Whether joint `i` is prismatic (its encoder resolution is a length).
    pub fn prismatic_joints(&self) -> Vec<bool> {
        self.joints
            .iter()
            .map(|dj| dj.kind == Motion::Linear)
            .collect()
    }

    /// The inverse of the engine's own joint-space mass matrix (its constraint mass, as the
    /// last substep that needed it factored it, or factored now from the current state where
    /// the engine skipped it), for cross-checks against the analytic model.
    pub fn engine_inverse_mass_matrix(&mut self) -> Vec<Vec<f64>> {
        // The released engine factors the constraint mass in every substep: it is current.
        #[cfg(feature = "engine-patches")]
        if let Some(mb) = self
            .multibody
            .and_then(|i| self.world.multibody_joints.get_multibody_mut(i))
        {
            mb.refresh_inv_augmented_mass(&self.world.bodies);
        }
        let mb = self.mb();
        let n = self.joints.len();
        let mut out = vec![vec![0.0; n]; n];
        let lu = mb.inv_augmented_mass();
        let ids: Vec<usize> = self
            .joints
            .iter()
            .map(|d| mb.link(d.link_id).map_or(0, |l| l.assembly_id()))
            .collect();
        for (j, jb) in ids.iter().enumerate() {
            let mut e = nalgebra::DVector::<f32>::zeros(mb.ndofs());
            e[*jb] = 1.0;
            if let Some(col) = lu.solve(&e) {
                for (i, ia) in ids.iter().enumerate() {
                    out[i][j] = col[*ia] as f64;
                }
            }
        }
        out
    }
}

/// The multibody's own per-DoF damping and friction (the driven joints'; zero elsewhere),
/// its bodies placed at the zero configuration.
fn configure_multibody(
    world: &mut PhysicsWorld,
    multibody: MultibodyIndex,
    joints: &[DrivenJoint],
) {
    let mb = world
        .multibody_joints
        .get_multibody_mut(multibody)
        .expect("the multibody was just inserted");
    // A new multibody has a free root until the first forward kinematics.
    mb.forward_kinematics(&world.bodies, true);
    mb.damping_mut().fill(0.0);
    mb.frictions_mut().fill(0.0);
    for dj in joints {
        let id = mb.link(dj.link_id).map(|l| l.assembly_id()).unwrap_or(0);
        mb.damping_mut()[id] = dj.damping as f32;
        mb.frictions_mut()[id] = dj.friction as f32;
    }
    mb.update_rigid_bodies(&mut world.bodies, true);
    // Nothing but the multibody's own joints constrains it (one multibody, no other
    // body, self-contacts off), so the engine factors the constraint mass only in the
    // substeps whose joint constraints or energy guard read it (the same results; a
    // patch of the engine's: the released one factors it in every substep).
    #[cfg(feature = "engine-patches")]
    mb.set_constraint_mass_on_demand(true);
}

/// A body's mass properties with a point payload of `payload_kg` at the tip frame (`tip`, in
/// the body's frame), carried by a sphere of radius [`PAYLOAD_RADIUS`].
fn with_payload(mut mprops: MassProperties, tip: &Pose, payload_kg: f64) -> MassProperties {
    if payload_kg > 0.0 {
        let m = payload_kg;
        let inertia = 0.4 * m * PAYLOAD_RADIUS * PAYLOAD_RADIUS;
        mprops += MassProperties::new(tip.translation, m as f32, Vector::splat(inertia as f32));
    }
    mprops
}

/// An f64 pose in the engine's f32.
fn pose_f32(p: &nalgebra::Isometry3<f64>) -> Pose {
    let t = p.translation.vector;
    let q = p.rotation.quaternion();
    Pose::from_parts(
        Vector::new(t.x as f32, t.y as f32, t.z as f32),
        Rotation::from_xyzw(q.i as f32, q.j as f32, q.k as f32, q.w as f32).normalize(),
    )
}

/// Rapier mass properties of a URDF `<inertial>`: the tensor, given in the `<inertial>` frame,
/// rotated into the link frame (`R I Rᵀ`, with `R = Rz(yaw) Ry(pitch) Rx(roll)`), which
/// rapier3d-urdf does not do.
fn mass_properties(inertial: &urdf_rs::Inertial) -> MassProperties {
    if inertial.mass.value <= 0.0 {
        return MassProperties::default();
    }
    let rpy = inertial.origin.rpy.0;
    let r = Matrix::from_quat(Rotation::from_euler(
        EulerRot::ZYX,
        rpy[2] as f32,
        rpy[1] as f32,
        rpy[0] as f32,
    ));
    let i = &inertial.inertia;
    let tensor = Matrix::from_cols_array(&[
        i.ixx as f32,
        i.ixy as f32,
        i.ixz as f32,
        i.ixy as f32,
        i.iyy as f32,
        i.iyz as f32,
        i.ixz as f32,
        i.iyz as f32,
        i.izz as f32,
    ]);
    let rotated = r * tensor * r.transpose();
    MassProperties::with_inertia_matrix(
        v3(inertial.origin.xyz.0),
        inertial.mass.value as f32,
        rotated,
    )
}

/// The plant's own reading of the URDF's structure: movable joints from root to tip, and
/// the tip link.
#[derive(Debug, Clone)]
struct Layout {
    /// Indices into `robot.joints` of the movable joints, root to tip.
    joints: Vec<usize>,
    /// Index into `robot.links` of the tip link.
    tip: usize,
}

impl Layout {
    fn read(src: &UrdfSource, tip: Option<&str>) -> Result<Self, PlantError> {
        // What the engine cannot simulate (a massless moving body, a mass matrix singular to
        // working precision) is refused as the controllers' model refuses it.
        crate::model::Chain::from_urdf(src, tip).map_err(PlantError::Model)?;
        let robot = &src.robot;
        let err = |element: &str, message: String| {
            PlantError::Model(ModelError::Invalid {
                file: src.file.clone(),
                element: element.into(),
                message,
            })
        };
        let tip = match tip {
            Some(name) => src
                .link_index(name)
                .ok_or_else(|| err("tip", format!("link '{name}' does not exist")))?,
            None => {
                let leaves: Vec<usize> = (0..robot.links.len())
                    .filter(|&i| {
                        !robot
                            .joints
                            .iter()
                            .any(|j| j.parent.link == robot.links[i].name)
                    })
                    .collect();
                match leaves.as_slice() {
                    [one] => *one,
                    _ => {
                        return Err(err(
                            "tip",
                            "the robot has several leaf links: name the tip".into(),
                        ))
                    }
                }
            }
        };
        // Walk from the tip up to the root; movable joints on that path are the driven ones.
        let mut joints = Vec::new();
        let mut link = robot.links[tip].name.as_str();
        while let Some((ji, j)) = robot
            .joints
            .iter()
            .enumerate()
            .find(|(_, j)| j.child.link == link)
        {
            if j.joint_type != urdf_rs::JointType::Fixed {
                joints.push(ji);
            }
            link = j.parent.link.as_str();
        }
        joints.reverse();
        let movable = robot
            .joints
            .iter()
            .filter(|j| j.joint_type != urdf_rs::JointType::Fixed)
            .count();
        if joints.is_empty() || joints.len() != movable {
            return Err(err(
                "<robot>",
                format!(
                    "{} movable joints, {} of them between the root and the tip: not a serial chain",
                    movable,
                    joints.len()
                ),
            ));
        }
        Ok(Layout { joints, tip })
    }
}

impl Plant for RapierPlant {
    fn dof(&self) -> usize {
        self.joints.len()
    }
    fn joint_names(&self) -> &[String] {
        &self.names
    }
    fn effort_limits(&self) -> &[f64] {
        &self.limits
    }
    fn reset(&mut self, q: &[f64], qd: &[f64]) -> Result<(), PlantError> {
        let n = self.dof();
        if q.len() != n || qd.len() != n {
            return Err(PlantError::StateSize {
                got: q.len(),
                dof: n,
            });
        }
        if q.iter().chain(qd).any(|v| !v.is_finite()) {
            return Err(PlantError::NotFinite([q, qd].concat()));
        }
        self.build()?;
        let ids: Vec<usize> = self
            .joints
            .iter()
            .map(|dj| self.mb().link(dj.link_id).map_or(0, |l| l.assembly_id()))
            .collect();
        let mb = self
            .multibody
            .and_then(|i| self.world.multibody_joints.get_multibody_mut(i))
            .expect("the plant has its multibody");
        let mut disp = vec![0.0f32; mb.ndofs()];
        for (i, id) in ids.iter().enumerate() {
            disp[*id] = match &self.encoder_offset {
                // Where the sensors read q.
                Some(offset) => (q[i] - offset[i]) as f32,
                None => q[i] as f32,
            };
        }
        mb.apply_displacements(&disp);
        {
            let mut v = mb.generalized_velocity_mut();
            for (i, id) in ids.iter().enumerate() {
                v[*id] = qd[i] as f32;
            }
        }
        mb.forward_kinematics(&self.world.bodies, false);
        mb.update_rigid_bodies(&mut self.world.bodies, true);
        self.t = 0.0;
        self.steps = 0;
        self.fault = None;
        self.cmd.fill(0.0);
        self.applied.fill(0.0);
        self.read_state();
        Ok(())
    }
    fn step(&mut self, tau: &[f64]) {
        self.cmd.copy_from_slice(tau);
        clamp_torques(tau, &self.limits, &mut self.applied);
        let events = !self.options.events.is_empty();
        for _ in 0..self.options.steps_per_period() {
            if events {
                self.apply_payload_events();
            }
            self.apply_torques();
            if events {
                self.apply_push_events();
            }
            self.world.step();
            self.steps += 1;
        }
        self.t += self.options.control_period;
        self.read_state();
        if (self.options.hard_stop_fault || self.options.overspeed_fault) && self.fault.is_none() {
            self.check_limits();
        }
    }
    fn time(&self) -> f64 {
        self.t
    }
    fn q(&self) -> &[f64] {
        match self.encoder_offset {
            Some(_) => &self.q_read,
            None => &self.q,
        }
    }
    fn qd(&self) -> &[f64] {
        &self.qd
    }
    fn commanded_torque(&self) -> &[f64] {
        &self.cmd
    }
    fn applied_torque(&self) -> &[f64] {
        &self.applied
    }
    fn tip_position(&self) -> [f64; 3] {
        self.world
            .bodies
            .get(self.tip)
            .map(|rb| {
                let p = rb.position().transform_point(self.tip_offset.translation);
                [p.x as f64, p.y as f64, p.z as f64]
            })
            .unwrap_or([f64::NAN; 3])
    }
    fn tip_yaw(&self) -> f64 {
        self.world
            .bodies
            .get(self.tip)
            .map(|rb| {
                let r = rb.position().rotation * self.tip_offset.rotation;
                let x = r * crate::plant::rapier_plant::v3([1.0, 0.0, 0.0]);
                (x.y as f64).atan2(x.x as f64)
            })
            .unwrap_or(f64::NAN)
    }
    fn fault(&self) -> Option<&str> {
        self.fault.as_deref()
    }
    fn link_poses(&self, out: &mut Vec<([f64; 3], [f64; 4])>) {
        out.clear();
        for (site, offset) in self.sites.iter().zip(&self.site_poses) {
            if let Some(rb) = self.world.bodies.get(self.link_bodies[site.body]) {
                let pose = if site.own {
                    *rb.position()
                } else {
                    rb.position() * offset
                };
                let (p, r) = (pose.translation, pose.rotation);
                out.push((
                    [p.x as f64, p.y as f64, p.z as f64],
                    [r.x as f64, r.y as f64, r.z as f64, r.w as f64],
                ));
            }
        }
    }
}

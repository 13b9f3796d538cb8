//! The controller's model of the arm: a validated serial chain built from a URDF.
//!
//! Fixed joints are merged: each movable joint carries one rigid *body* (its child link plus
//! every link attached to it by fixed joints, their inertias lumped). The chain is immutable;
//! evaluation buffers live in [`ModelData`](super::ModelData).
//!
//! The chain reads masses, inertias, axes and limits from the URDF, and never `<dynamics>`:
//! the controller does not know the arm's friction.

use std::collections::HashMap;
use std::path::Path;

use nalgebra::{Isometry3, Matrix3, Translation3, Unit, UnitQuaternion, Vector3};

use super::{ModelError, UrdfSource};

/// Gravity in the world frame, m/s² (world −z).
pub const GRAVITY: Vector3<f64> = Vector3::new(0.0, 0.0, -9.81);

/// The type of a movable joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum JointKind {
    /// Rotation about the axis with position limits.
    Revolute,
    /// Rotation about the axis without position limits.
    Continuous,
    /// Translation along the axis.
    Prismatic,
}

impl JointKind {
    /// Whether the joint rotates (revolute or continuous).
    pub fn is_rotary(self) -> bool {
        !matches!(self, JointKind::Prismatic)
    }
}

/// One movable joint of the chain.
#[derive(Debug, Clone)]
pub struct Joint {
    /// The URDF joint name.
    pub name: String,
    /// Revolute, continuous or prismatic.
    pub kind: JointKind,
    /// Pose of the joint frame in the frame of the previous body (the base for joint 0), at
    /// zero joint position. Fixed joints between the two are composed in.
    pub origin: Isometry3<f64>,
    /// Unit axis in the joint frame.
    pub axis: Unit<Vector3<f64>>,
    /// Torque (N·m) or force (N) limit, symmetric: `|τ| ≤ effort`.
    pub effort: f64,
    /// Lower position limit (rad or m); −∞ for a continuous joint.
    pub lower: f64,
    /// Upper position limit (rad or m); +∞ for a continuous joint.
    pub upper: f64,
    /// The URDF's `<limit velocity>` (rad/s or m/s), `|θ̇| ≤ velocity`; 0: none. The planner
    /// honours it (`plan.velocity_limits`), the plant trips on it with `overspeed_fault`.
    pub velocity: f64,
    /// The URDF child link of the joint (the body's own frame).
    pub child_link: String,
}

/// The relative smallest eigenvalue of a mass matrix (to its largest) below which the arm counts
/// as moving no inertia in some direction: its inverse would amplify rounding by more than 10¹²
/// (the controllers invert it every period, the plant's engine in f32).
pub const SINGULAR_MASS: f64 = 1e-12;

/// A mass matrix singular to working precision: its smallest and largest eigenvalues and the
/// joint with the least inertia on its diagonal.
#[derive(Debug, Clone, Copy)]
pub struct SingularMass {
    /// The smallest eigenvalue.
    pub min: f64,
    /// The largest eigenvalue.
    pub max: f64,
    /// The joint whose diagonal entry is the smallest (the one that moves least inertia).
    pub joint: usize,
}

impl std::fmt::Display for SingularMass {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "its smallest eigenvalue {:.3e} is {:.1e} of its largest",
            self.min,
            self.min / self.max
        )
    }
}

/// The rigid body moved by one joint: mass properties in the body (child link) frame.
#[derive(Debug, Clone)]
pub struct Body {
    /// kg
    pub mass: f64,
    /// Centre of mass in the body frame, m.
    pub com: Vector3<f64>,
    /// Rotational inertia about the centre of mass, body-frame axes, kg·m².
    pub inertia: Matrix3<f64>,
    /// Names of the URDF links lumped into this body.
    pub links: Vec<String>,
}

/// Where the tip frame sits.
#[derive(Debug, Clone)]
pub struct Tip {
    /// The URDF link that is the tip frame.
    pub link: String,
    /// Index of the body carrying the tip; `None` if it is on the fixed base.
    pub body: Option<usize>,
    /// Pose of the tip frame in that body's frame (or in the base frame).
    pub offset: Isometry3<f64>,
}

/// A validated serial kinematic chain with its inertias and limits.
#[derive(Debug, Clone)]
pub struct Chain {
    /// The URDF robot name.
    pub name: String,
    /// The name of the URDF file the chain came from (its last component, without the
    /// folder), for messages: not a path to the file. The controller-side model carries no
    /// path to the URDF (whose `<dynamics>` are the plant's).
    pub source: String,
    /// The root link (fixed to the world at the origin).
    pub root_link: String,
    /// Movable joints from base to tip; `joints[i]` moves `bodies[i]`.
    pub joints: Vec<Joint>,
    /// The rigid body each joint moves (its child link and the links fixed to it).
    pub bodies: Vec<Body>,
    /// Where the tip frame is.
    pub tip: Tip,
}

/// The rotation of a URDF `rpy` triple: `Rz(yaw)·Ry(pitch)·Rx(roll)`.
pub fn rpy_rotation(rpy: [f64; 3]) -> UnitQuaternion<f64> {
    UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2])
}

/// The pose of a URDF `<origin>`.
pub fn urdf_pose(p: &urdf_rs::Pose) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::from(Vector3::from(p.xyz.0)),
        rpy_rotation(p.rpy.0),
    )
}

/// The inertia tensor of a URDF `<inertia>`, in its `<inertial>` frame.
pub fn urdf_inertia(i: &urdf_rs::Inertia) -> Matrix3<f64> {
    Matrix3::new(
        i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
    )
}

/// `S(r) = (r·r)E − r rᵀ`: the parallel-axis term of a unit point mass at offset `r`.
pub fn parallel_axis(r: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::identity() * r.norm_squared() - r * r.transpose()
}

/// Mass properties being summed: mass, first moment and inertia about the frame origin.
#[derive(Debug, Clone, Copy)]
struct Lump {
    mass: f64,
    first: Vector3<f64>,
    inertia_origin: Matrix3<f64>,
}

impl Lump {
    fn zero() -> Self {
        Lump {
            mass: 0.0,
            first: Vector3::zeros(),
            inertia_origin: Matrix3::zeros(),
        }
    }
    /// Adds a link whose `<inertial>` frame sits at `pose` in this frame.
    fn add(&mut self, pose: &Isometry3<f64>, inertial: &urdf_rs::Inertial) {
        let m = inertial.mass.value;
        if m == 0.0 {
            return;
        }
        let frame = pose * urdf_pose(&inertial.origin);
        let c = frame.translation.vector;
        let r = frame.rotation.to_rotation_matrix();
        let i_c = r.matrix() * urdf_inertia(&inertial.inertia) * r.matrix().transpose();
        self.mass += m;
        self.first += m * c;
        self.inertia_origin += i_c + m * parallel_axis(&c);
    }
    fn into_body(self, links: Vec<String>) -> Body {
        let com = if self.mass > 0.0 {
            self.first / self.mass
        } else {
            Vector3::zeros()
        };
        Body {
            mass: self.mass,
            com,
            inertia: self.inertia_origin - self.mass * parallel_axis(&com),
            links,
        }
    }
}

impl Chain {
    /// Reads, validates and converts a URDF file. `tip` names the tip link; by default it is
    /// the single leaf link.
    pub fn from_file(path: impl AsRef<Path>, tip: Option<&str>) -> Result<Self, ModelError> {
        Self::from_urdf(&UrdfSource::load(path)?, tip)
    }

    /// Converts a validated URDF into the chain.
    pub fn from_urdf(src: &UrdfSource, tip: Option<&str>) -> Result<Self, ModelError> {
        use urdf_rs::JointType as T;
        let robot = &src.robot;
        let file = src.file.as_path();
        let link_of: HashMap<&str, &urdf_rs::Link> =
            robot.links.iter().map(|l| (l.name.as_str(), l)).collect();
        let mut child_joints: HashMap<&str, Vec<&urdf_rs::Joint>> = HashMap::new();
        for j in &robot.joints {
            child_joints
                .entry(j.parent.link.as_str())
                .or_default()
                .push(j);
        }
        let root = robot.links[src.root].name.clone();

        // Walk the tree from the root. Each link gets (body index, pose in that body's frame);
        // body `None` is the fixed base.
        let mut placed: HashMap<String, (Option<usize>, Isometry3<f64>)> = HashMap::new();
        let mut joints: Vec<Joint> = Vec::new();
        let mut lumps: Vec<(Lump, Vec<String>)> = Vec::new();
        let mut base_has_child_body = false;
        let mut stack = vec![(root.clone(), None::<usize>, Isometry3::identity())];
        while let Some((link, body, pose)) = stack.pop() {
            if let Some(b) = body {
                lumps[b].0.add(&pose, &link_of[link.as_str()].inertial);
                lumps[b].1.push(link.clone());
            }
            placed.insert(link.clone(), (body, pose));
            for j in child_joints.get(link.as_str()).into_iter().flatten() {
                let origin = pose * urdf_pose(&j.origin);
                let kind = match j.joint_type {
                    T::Fixed => {
                        stack.push((j.child.link.clone(), body, origin));
                        continue;
                    }
                    T::Revolute => JointKind::Revolute,
                    T::Continuous => JointKind::Continuous,
                    T::Prismatic => JointKind::Prismatic,
                    _ => unreachable!("joint types are validated in UrdfSource"),
                };
                // A serial chain: every body (and the base) has at most one movable child.
                let parent_body_ok = match body {
                    None => !std::mem::replace(&mut base_has_child_body, true),
                    Some(b) => b + 1 == lumps.len(),
                };
                if !parent_body_ok {
                    return Err(ModelError::invalid(
                        file,
                        format!("joint '{}'", j.name),
                        format!(
                            "branches the chain: the body of link '{}' already carries another movable joint (only serial chains are supported)",
                            j.parent.link
                        ),
                    ));
                }
                let (lower, upper) = match kind {
                    JointKind::Continuous => (f64::NEG_INFINITY, f64::INFINITY),
                    _ => (j.limit.lower, j.limit.upper),
                };
                joints.push(Joint {
                    name: j.name.clone(),
                    kind,
                    origin,
                    axis: Unit::new_normalize(Vector3::from(j.axis.xyz.0)),
                    effort: j.limit.effort,
                    lower,
                    upper,
                    velocity: j.limit.velocity,
                    child_link: j.child.link.clone(),
                });
                lumps.push((Lump::zero(), Vec::new()));
                stack.push((
                    j.child.link.clone(),
                    Some(lumps.len() - 1),
                    Isometry3::identity(),
                ));
            }
        }
        if joints.is_empty() {
            return Err(ModelError::invalid(file, "<robot>", "has no movable joint"));
        }
        let bodies: Vec<Body> = lumps
            .into_iter()
            .map(|(lump, links)| lump.into_body(links))
            .collect();
        // Every moving body needs mass (and, with it, the inertia checked per link): the
        // plant cannot simulate a massless moving body, and the model's mass matrix would be
        // singular or nearly so (a vendor package often has no <inertial> at all).
        for (j, b) in joints.iter().zip(&bodies) {
            if b.mass <= 0.0 {
                let fixed = if b.links.len() > 1 {
                    format!(
                        ", nor on the links fixed to it ({})",
                        b.links[1..].join(", ")
                    )
                } else {
                    String::new()
                };
                return Err(ModelError::invalid(
                    file,
                    format!("link '{}'", j.child_link),
                    format!(
                        "moves with joint '{}' but has no mass or inertia (no <inertial>{fixed}): neither the controllers' model nor the plant can move a massless body; give the link an <inertial> (its mass, centre of mass and inertia, from CAD or identified) in a copy of the description, as robot.urdf, and as plant.urdf where the plant should have the identified values",
                        j.name
                    ),
                ));
            }
        }

        let tip_link = match tip {
            Some(t) => {
                if !placed.contains_key(t) {
                    return Err(ModelError::invalid(
                        file,
                        "tip",
                        format!("link '{t}' does not exist"),
                    ));
                }
                t.to_string()
            }
            None => {
                let leaves: Vec<&str> = robot
                    .links
                    .iter()
                    .map(|l| l.name.as_str())
                    .filter(|n| !child_joints.contains_key(n))
                    .collect();
                match leaves.as_slice() {
                    [one] => one.to_string(),
                    many => {
                        return Err(ModelError::invalid(
                            file,
                            "tip",
                            format!(
                                "the chain has {} leaf links ({}): name the tip link",
                                many.len(),
                                many.join(", ")
                            ),
                        ))
                    }
                }
            }
        };
        let (tip_body, tip_offset) = placed[&tip_link];
        let chain = Chain {
            name: robot.name.clone(),
            source: file.file_name().map_or_else(
                || file.display().to_string(),
                |f| f.to_string_lossy().into_owned(),
            ),
            root_link: root,
            joints,
            bodies,
            tip: Tip {
                link: tip_link,
                body: tip_body,
                offset: tip_offset,
            },
        };
        chain.check_mass_matrix(file)?;
        Ok(chain)
    }

    /// Number of movable joints (degrees of freedom).
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// Whether the mass matrix `mass` (of this chain, at some pose) is singular to working
    /// precision ([`SINGULAR_MASS`]), and if so where.
    pub fn singular_mass(&self, mass: &nalgebra::DMatrix<f64>) -> Option<SingularMass> {
        let n = self.dof();
        let eig = mass.clone().symmetric_eigenvalues();
        let (min, max) = (eig.min(), eig.max());
        if min > SINGULAR_MASS * max {
            return None;
        }
        let joint = (0..n)
            .min_by(|a, b| mass[(*a, *a)].total_cmp(&mass[(*b, *b)]))
            .unwrap_or(0);
        Some(SingularMass { min, max, joint })
    }

    /// Effort limits, `|τ_i| ≤ effort_i`.
    pub fn effort_limits(&self) -> Vec<f64> {
        self.joints.iter().map(|j| j.effort).collect()
    }

    /// The mass matrix must be positive definite at the zero pose, to working precision (its
    /// smallest eigenvalue above [`SINGULAR_MASS`] of its largest; for a chain of bodies with
    /// mass and inertia it then is everywhere, up to its conditioning): a massless end body on
    /// a revolute joint through its own axis would not be, nor a body of 1e-20 kg.
    fn check_mass_matrix(&self, file: &Path) -> Result<(), ModelError> {
        let n = self.dof();
        let mut data = super::ModelData::new(self);
        let q = vec![0.0; n];
        data.update(self, &q, &q);
        if let Some(m) = self.singular_mass(&data.mass) {
            return Err(ModelError::invalid(
                file,
                format!("joint '{}'", self.joints[m.joint].name),
                format!("the mass matrix is singular at the zero pose ({m}): the joint moves (almost) no inertia; give link '{}' (and the links it carries) a real <inertial>, or use a description with the identified values", self.joints[m.joint].child_link),
            ));
        }
        Ok(())
    }
}

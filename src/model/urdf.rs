//! Reading a URDF file once, with its structure checked, for both sides of the bench.
//!
//! One parsed [`urdf_rs::Robot`] (urdf-rs 0.9, the version rapier3d-urdf uses) feeds the
//! controller's analytic [`Chain`](super::Chain) and the Rapier plant. urdf-rs checks no
//! structure and rapier3d-urdf panics on some bad files, so [`UrdfSource::from_str`] validates
//! names, parents, roots, cycles and every number before anything else sees the robot.

use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};

use super::ModelError;

/// A parsed, structurally validated URDF and the file it came from.
#[derive(Debug, Clone)]
pub struct UrdfSource {
    /// Where the description came from (used in every error message).
    pub file: PathBuf,
    /// The parsed robot.
    pub robot: urdf_rs::Robot,
    /// Index of the root link in `robot.links`.
    pub root: usize,
}

impl UrdfSource {
    /// Reads and validates a URDF file.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, ModelError> {
        let path = path.as_ref();
        let text =
            crate::input::read_text(path, crate::input::MAX_URDF_BYTES).map_err(|message| {
                ModelError::Read {
                    file: path.to_path_buf(),
                    message,
                }
            })?;
        Self::from_str(&text, path)
    }

    /// Parses and validates URDF text; `file` names it in errors.
    pub fn from_str(text: &str, file: impl AsRef<Path>) -> Result<Self, ModelError> {
        let file = file.as_ref();
        // The XML parser recurses per element: refuse deep nesting before it sees the text.
        check_depth(text, file)?;
        // urdf-rs (through serde-xml-rs) can panic on some inputs; a panic here must still
        // become an error that names the file.
        let parsed = std::panic::catch_unwind(|| urdf_rs::read_from_string(text));
        let mut robot = match parsed {
            Ok(Ok(robot)) => robot,
            Ok(Err(e)) => {
                return Err(ModelError::Parse {
                    file: file.to_path_buf(),
                    message: one_line(&e.to_string()),
                })
            }
            Err(_) => {
                return Err(ModelError::Parse {
                    file: file.to_path_buf(),
                    message: "the XML parser failed on this file".into(),
                })
            }
        };
        declare_world(&mut robot);
        let root = validate_structure(&robot, file)?;
        validate_numbers(&robot, file)?;
        Ok(Self {
            file: file.to_path_buf(),
            robot,
            root,
        })
    }

    /// The link index of each name.
    pub fn link_index(&self, name: &str) -> Option<usize> {
        self.robot.links.iter().position(|l| l.name == name)
    }
}

/// The name Gazebo and Drake files give the world as a joint's parent without declaring it as
/// a link.
pub const WORLD_LINK: &str = "world";

/// A joint whose parent is the undeclared link [`WORLD_LINK`] is fixed (or moves) relative to
/// the world: the link is declared, massless, so that it becomes the root.
fn declare_world(robot: &mut urdf_rs::Robot) {
    let undeclared = !robot.links.iter().any(|l| l.name == WORLD_LINK);
    if undeclared && robot.joints.iter().any(|j| j.parent.link == WORLD_LINK) {
        robot.links.insert(
            0,
            urdf_rs::Link {
                name: WORLD_LINK.to_string(),
                inertial: urdf_rs::Inertial::default(),
                visual: Vec::new(),
                collision: Vec::new(),
            },
        );
    }
}

/// The deepest element nesting a URDF may have (a real robot description needs about 5).
pub const MAX_XML_DEPTH: usize = 64;

/// Refuses XML nested deeper than [`MAX_XML_DEPTH`] elements, with a scan that does not
/// recurse (comments, CDATA, processing instructions and declarations are skipped; quoted
/// attribute values may hold `>`).
fn check_depth(text: &str, file: &Path) -> Result<(), ModelError> {
    let b = text.as_bytes();
    let find = |from: usize, pat: &[u8]| {
        b[from.min(b.len())..]
            .windows(pat.len())
            .position(|w| w == pat)
            .map(|p| from + p + pat.len())
    };
    let (mut i, mut depth, mut line) = (0usize, 0usize, 1usize);
    while i < b.len() {
        match b[i] {
            b'\n' => {
                line += 1;
                i += 1;
            }
            b'<' => {
                let rest = &b[i + 1..];
                let end = if rest.starts_with(b"!--") {
                    find(i + 4, b"-->")
                } else if rest.starts_with(b"![CDATA[") {
                    find(i + 9, b"]]>")
                } else if rest.starts_with(b"?") || rest.starts_with(b"!") {
                    find(i + 1, b">")
                } else {
                    // A start, end or empty-element tag: to its '>' outside quotes.
                    let mut j = i + 1;
                    let mut quote = None;
                    while j < b.len() {
                        match (quote, b[j]) {
                            (None, b'"' | b'\'') => quote = Some(b[j]),
                            (Some(q), c) if c == q => quote = None,
                            (None, b'>') => break,
                            _ => {}
                        }
                        j += 1;
                    }
                    if rest.starts_with(b"/") {
                        depth = depth.saturating_sub(1);
                    } else if j < b.len() && b[j - 1] != b'/' {
                        depth += 1;
                        if depth > MAX_XML_DEPTH {
                            return Err(ModelError::Parse {
                                file: file.to_path_buf(),
                                message: format!(
                                    "elements nested deeper than the limit of {MAX_XML_DEPTH} (line {line})"
                                ),
                            });
                        }
                    }
                    Some(j + 1)
                };
                let end = end.unwrap_or(b.len()).max(i + 1);
                line += b[i..end.min(b.len())]
                    .iter()
                    .filter(|c| **c == b'\n')
                    .count();
                i = end;
            }
            _ => i += 1,
        }
    }
    Ok(())
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// Names unique, every joint between existing links, each link the child of at most one
/// joint, exactly one root, everything reachable from it (no cycles). Returns the root.
fn validate_structure(robot: &urdf_rs::Robot, file: &Path) -> Result<usize, ModelError> {
    if robot.links.is_empty() {
        return Err(ModelError::invalid(file, "<robot>", "has no <link>"));
    }
    let mut links: HashMap<&str, usize> = HashMap::new();
    for (i, l) in robot.links.iter().enumerate() {
        if l.name.is_empty() {
            return Err(ModelError::invalid(
                file,
                format!("link #{}", i + 1),
                "has an empty name",
            ));
        }
        if links.insert(l.name.as_str(), i).is_some() {
            return Err(ModelError::invalid(
                file,
                format!("link '{}'", l.name),
                "duplicate link name",
            ));
        }
    }
    let mut joint_names = HashSet::new();
    let mut parent_of: HashMap<&str, &str> = HashMap::new();
    for j in &robot.joints {
        if !joint_names.insert(j.name.as_str()) {
            return Err(ModelError::invalid(
                file,
                format!("joint '{}'", j.name),
                "duplicate joint name",
            ));
        }
        for (role, link) in [("parent", &j.parent.link), ("child", &j.child.link)] {
            if !links.contains_key(link.as_str()) {
                return Err(ModelError::invalid(
                    file,
                    format!("joint '{}' <{role} link>", j.name),
                    format!("names link '{link}', which does not exist"),
                ));
            }
        }
        if j.parent.link == j.child.link {
            return Err(ModelError::invalid(
                file,
                format!("joint '{}'", j.name),
                format!("connects link '{}' to itself", j.parent.link),
            ));
        }
        if let Some(other) = parent_of.insert(j.child.link.as_str(), j.name.as_str()) {
            return Err(ModelError::invalid(
                file,
                format!("link '{}'", j.child.link),
                format!(
                    "is the child of two joints ('{other}' and '{}'): not a tree",
                    j.name
                ),
            ));
        }
    }
    let roots: Vec<&str> = robot
        .links
        .iter()
        .map(|l| l.name.as_str())
        .filter(|n| !parent_of.contains_key(n))
        .collect();
    let root = match roots.as_slice() {
        [] => {
            return Err(ModelError::invalid(
                file,
                "<robot>",
                "has no root link (every link is a child): the joints form a cycle",
            ))
        }
        [one] => *one,
        many => {
            return Err(ModelError::invalid(
                file,
                "<robot>",
                format!("has more than one root link: {}", many.join(", ")),
            ))
        }
    };
    // Reachability from the root: with one parent per link and a single root, any link not
    // reached lies on a cycle.
    let mut children: HashMap<&str, Vec<&str>> = HashMap::new();
    for j in &robot.joints {
        children
            .entry(j.parent.link.as_str())
            .or_default()
            .push(j.child.link.as_str());
    }
    let mut seen = HashSet::from([root]);
    let mut stack = vec![root];
    while let Some(l) = stack.pop() {
        for &c in children.get(l).into_iter().flatten() {
            if seen.insert(c) {
                stack.push(c);
            }
        }
    }
    if let Some(l) = robot.links.iter().find(|l| !seen.contains(l.name.as_str())) {
        return Err(ModelError::invalid(
            file,
            format!("link '{}'", l.name),
            "is not reachable from the root: the joints form a cycle",
        ));
    }
    Ok(links[root])
}

/// The masses (kg) and inertia components (kg·m², in magnitude) a description may have: the
/// plant's engine computes in f32 (normal numbers from 1.2e-38 to 3.4e38), and squares lengths
/// and speeds against them, so the bench keeps eight orders of magnitude inside that range.
pub const ENGINE_RANGE: (f64, f64) = (1e-30, 1e30);

/// The relative rounding a description's principal moments may break the triangle inequality
/// `I1 + I2 ≥ I3` by (a flat plate has `I1 + I2 = I3` exactly, and CAD exports print about six
/// digits).
const TRIANGLE_TOLERANCE: f64 = 1e-5;

fn check_finite(file: &Path, element: &str, values: &[f64]) -> Result<(), ModelError> {
    if let Some(v) = values.iter().find(|v| !v.is_finite()) {
        return Err(ModelError::invalid(
            file,
            element,
            format!("value {v} is not a finite number"),
        ));
    }
    Ok(())
}

/// Every number finite; axes non-zero; masses and inertias physical; movable joints with a
/// positive effort limit and ordered position limits.
fn validate_numbers(robot: &urdf_rs::Robot, file: &Path) -> Result<(), ModelError> {
    use urdf_rs::JointType as T;
    for l in &robot.links {
        let ine = &l.inertial;
        let el = |what: &str| format!("link '{}' <inertial> {what}", l.name);
        check_finite(file, &el("<origin xyz>"), &ine.origin.xyz.0)?;
        check_finite(file, &el("<origin rpy>"), &ine.origin.rpy.0)?;
        check_finite(file, &el("<mass value>"), &[ine.mass.value])?;
        let i = &ine.inertia;
        let iv = [i.ixx, i.ixy, i.ixz, i.iyy, i.iyz, i.izz];
        check_finite(file, &el("<inertia>"), &iv)?;
        let m = ine.mass.value;
        let all_zero = iv.iter().all(|v| *v == 0.0);
        if m < 0.0 || (m == 0.0 && !all_zero) {
            return Err(ModelError::invalid(
                file,
                el("<mass value>"),
                format!("mass {m} kg must be positive"),
            ));
        }
        let (lo, hi) = ENGINE_RANGE;
        if m > 0.0 && !(lo..=hi).contains(&m) {
            return Err(ModelError::invalid(
                file,
                el("<mass value>"),
                format!(
                    "mass {m:e} kg is outside what the plant's f32 engine can hold ({lo:e} to {hi:e} kg)"
                ),
            ));
        }
        if let Some(v) = iv
            .iter()
            .find(|v| **v != 0.0 && !(lo..=hi).contains(&v.abs()))
        {
            return Err(ModelError::invalid(
                file,
                el("<inertia>"),
                format!(
                    "inertia component {v:e} kg·m² is outside what the plant's f32 engine can hold ({lo:e} to {hi:e} in magnitude)"
                ),
            ));
        }
        if m > 0.0 {
            let mat = nalgebra::Matrix3::new(
                i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
            );
            let eig = mat.symmetric_eigenvalues();
            let min = eig.min();
            let mut p = [eig[0], eig[1], eig[2]];
            p.sort_by(f64::total_cmp);
            if min > 0.0 && p[0] + p[1] < p[2] * (1.0 - TRIANGLE_TOLERANCE) {
                return Err(ModelError::invalid(
                    file,
                    el("<inertia>"),
                    format!(
                        "inertia tensor [ixx={} ixy={} ixz={} iyy={} iyz={} izz={}] is no rigid body's: its principal moments {:e}, {:e}, {:e} break the triangle inequality ({:e} + {:e} < {:e}; every body has I1 + I2 ≥ I3)",
                        i.ixx, i.ixy, i.ixz, i.iyy, i.iyz, i.izz, p[0], p[1], p[2], p[0], p[1], p[2]
                    ),
                ));
            }
            if min <= 0.0 {
                return Err(ModelError::invalid(
                    file,
                    el("<inertia>"),
                    format!(
                        "inertia tensor [ixx={} ixy={} ixz={} iyy={} iyz={} izz={}] is not positive definite (smallest eigenvalue {min:e})",
                        i.ixx, i.ixy, i.ixz, i.iyy, i.iyz, i.izz
                    ),
                ));
            }
        }
    }
    for j in &robot.joints {
        let el = |what: &str| format!("joint '{}' {what}", j.name);
        check_finite(file, &el("<origin xyz>"), &j.origin.xyz.0)?;
        check_finite(file, &el("<origin rpy>"), &j.origin.rpy.0)?;
        match j.joint_type {
            T::Fixed => continue,
            T::Revolute | T::Continuous | T::Prismatic => {}
            ref other => {
                return Err(ModelError::invalid(
                    file,
                    el("type"),
                    format!(
                        "joint type '{}' is not supported (revolute, continuous, prismatic and fixed are)",
                        format!("{other:?}").to_lowercase()
                    ),
                ))
            }
        }
        if j.mimic.is_some() {
            return Err(ModelError::invalid(
                file,
                el("<mimic>"),
                "mimic joints are not supported (neither the model nor the plant would couple them)",
            ));
        }
        check_finite(file, &el("<axis xyz>"), &j.axis.xyz.0)?;
        let a = nalgebra::Vector3::from(j.axis.xyz.0);
        if a.norm() < 1e-9 {
            return Err(ModelError::invalid(
                file,
                el("<axis xyz>"),
                format!("axis {:?} is zero", j.axis.xyz.0),
            ));
        }
        if let Some(d) = &j.dynamics {
            for (what, v) in [("damping", d.damping), ("friction", d.friction)] {
                let element = el(&format!("<dynamics {what}>"));
                check_finite(file, &element, &[v])?;
                if v < 0.0 {
                    return Err(ModelError::invalid(
                        file,
                        element,
                        format!("{what} {v} must be ≥ 0 (a negative one would add energy)"),
                    ));
                }
            }
        }
        let lim = &j.limit;
        check_finite(file, &el("<limit effort>"), &[lim.effort])?;
        if lim.effort <= 0.0 {
            return Err(ModelError::invalid(
                file,
                el("<limit effort>"),
                format!(
                    "effort limit {} must be positive (a movable joint needs a torque limit)",
                    lim.effort
                ),
            ));
        }
        // NaN would switch the overspeed trip off without a word.
        check_finite(file, &el("<limit velocity>"), &[lim.velocity])?;
        if lim.velocity < 0.0 {
            return Err(ModelError::invalid(
                file,
                el("<limit velocity>"),
                format!("velocity limit {} must not be negative", lim.velocity),
            ));
        }
        if matches!(j.joint_type, T::Revolute | T::Prismatic) {
            check_finite(file, &el("<limit lower/upper>"), &[lim.lower, lim.upper])?;
            if lim.lower >= lim.upper {
                return Err(ModelError::invalid(
                    file,
                    el("<limit lower/upper>"),
                    format!(
                        "lower {} must be below upper {} (a {} joint without a range is locked)",
                        lim.lower,
                        lim.upper,
                        format!("{:?}", j.joint_type).to_lowercase()
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// Why a `locked_joints` entry cannot be applied: the joint it names and what is wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("joint '{joint}': {message}")]
pub struct LockError {
    pub joint: String,
    pub message: String,
}

impl UrdfSource {
    /// The movable joints off the chain from the root to the link `tip`, in file order, other
    /// than those in `locked`: in a tree (two arms on one body, say) the joints a path on the
    /// tip's arm does not use, which the bench holds (at 0) in the model and the plant alike,
    /// as it holds locked joints. Empty where `tip` is not a link (the chain reports that).
    pub fn joints_off_chain(&self, tip: &str, locked: &[(String, f64)]) -> Vec<String> {
        let parent: HashMap<&str, &urdf_rs::Joint> = self
            .robot
            .joints
            .iter()
            .map(|j| (j.child.link.as_str(), j))
            .collect();
        if !self.robot.links.iter().any(|l| l.name == tip) {
            return Vec::new();
        }
        let mut on_chain = HashSet::new();
        let mut link = tip;
        // The structure is a tree (validated): the walk up ends at the root.
        while let Some(j) = parent.get(link) {
            on_chain.insert(j.name.as_str());
            link = j.parent.link.as_str();
        }
        self.robot
            .joints
            .iter()
            .filter(|j| j.joint_type != urdf_rs::JointType::Fixed)
            .filter(|j| !on_chain.contains(j.name.as_str()))
            .filter(|j| !locked.iter().any(|(name, _)| name == &j.name))
            .map(|j| j.name.clone())
            .collect()
    }

    /// The same robot with each named joint held at its value: the joint becomes `fixed`, its
    /// `<origin>` composed with the joint's own motion at the value (a rotation about the axis
    /// for a revolute or continuous joint, a translation along it for a prismatic one). The
    /// controllers' model merges the child's inertia into the parent body like any fixed
    /// sub-link, and the plant gets a fixed multibody joint at that configuration, so both sides
    /// see exactly the same arm. A value of exactly 0 leaves the origin as written.
    ///
    /// Errors name the joint: unknown, not movable, a value that is not finite or outside the
    /// URDF's `<limit lower upper>`.
    pub fn with_locked_joints(&self, locks: &[(String, f64)]) -> Result<Self, LockError> {
        use urdf_rs::JointType as T;
        let mut out = self.clone();
        for (name, value) in locks {
            let err = |message: String| LockError {
                joint: name.clone(),
                message,
            };
            let Some(j) = out.robot.joints.iter_mut().find(|j| &j.name == name) else {
                let movable: Vec<&str> = self
                    .robot
                    .joints
                    .iter()
                    .filter(|j| j.joint_type != T::Fixed)
                    .map(|j| j.name.as_str())
                    .collect();
                return Err(err(format!(
                    "{} has no joint of this name (its movable joints: {})",
                    self.file.display(),
                    movable.join(", ")
                )));
            };
            let v = *value;
            if !v.is_finite() {
                return Err(err(format!("{v} is not a finite number")));
            }
            let kind = j.joint_type.clone();
            match kind {
                T::Fixed => {
                    return Err(err(format!(
                        "is a fixed joint in {}: only a revolute, continuous or prismatic joint can be locked",
                        self.file.display()
                    )))
                }
                T::Revolute | T::Prismatic => {
                    let (lo, hi) = (j.limit.lower, j.limit.upper);
                    if !(lo..=hi).contains(&v) {
                        let unit = if kind == T::Prismatic { "m" } else { "rad" };
                        return Err(err(format!(
                            "{v} {unit} is outside its URDF limits [{lo}, {hi}] {unit}"
                        )));
                    }
                }
                T::Continuous => {}
                _ => unreachable!("joint types are validated in UrdfSource"),
            }
            if v != 0.0 {
                let axis = nalgebra::Unit::new_normalize(nalgebra::Vector3::from(j.axis.xyz.0));
                let motion = if kind == T::Prismatic {
                    nalgebra::Isometry3::translation(axis.x * v, axis.y * v, axis.z * v)
                } else {
                    nalgebra::Isometry3::from_parts(
                        nalgebra::Translation3::identity(),
                        nalgebra::UnitQuaternion::from_axis_angle(&axis, v),
                    )
                };
                let pose = super::chain::urdf_pose(&j.origin) * motion;
                let t = pose.translation.vector;
                let (roll, pitch, yaw) = pose.rotation.euler_angles();
                j.origin.xyz = urdf_rs::Vec3([t.x, t.y, t.z]);
                if kind != T::Prismatic {
                    j.origin.rpy = urdf_rs::Vec3([roll, pitch, yaw]);
                }
            }
            j.joint_type = T::Fixed;
        }
        Ok(out)
    }
}

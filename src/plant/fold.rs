//! The engine's bodies: every link attached to its parent by a `fixed` joint is folded into
//! the link it is rigidly attached to, so that the multibody has one body per movable joint
//! (plus the root), as the analytic model has (`model::chain`).
//!
//! A rigid assembly moves as one body, so folding changes no physics. It changes the cost: the
//! multibody's per-substep work (forward kinematics, the mass matrix and its Coriolis terms,
//! the accelerations) is per link, and a fixed link costs as much as a driven one. The
//! reference arm's massless `tip` frame was a quarter of that work.
//!
//! The folded links' masses are added to their body's by the plant (parry's
//! `MassProperties` sum, which returns the body's own properties unchanged when the folded link
//! is massless), and each URDF link's pose is its body's pose times its fixed offset.

use nalgebra::Isometry3;
use rapier3d_urdf::urdf_rs;

use crate::model::chain::urdf_pose;

/// Where a URDF link is in the engine.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Site {
    /// Index of the engine body (a link of [`Folded::robot`]) the link is part of.
    pub body: usize,
    /// The link frame in the body frame (identity for the body's own link).
    pub offset: Isometry3<f64>,
    /// Whether `offset` is the identity (the link is its body's own link).
    pub own: bool,
}

/// The robot as the engine gets it, and where each original link went.
#[derive(Debug, Clone)]
pub(super) struct Folded {
    /// The robot without its fixed joints and the links they attach: every movable joint whose
    /// parent link was folded hangs from that link's body, its `<origin>` composed with the
    /// fixed offset (left as written otherwise).
    pub robot: urdf_rs::Robot,
    /// One per link of the original robot, in its order.
    pub sites: Vec<Site>,
}

impl Folded {
    /// Folds `robot` (a validated tree: one parent joint per non-root link, no cycle).
    pub fn new(robot: &urdf_rs::Robot) -> Self {
        let n = robot.links.len();
        let index = |name: &str| robot.links.iter().position(|l| l.name == name);
        // The joint each link hangs from.
        let mut parent_joint: Vec<Option<usize>> = vec![None; n];
        for (ji, j) in robot.joints.iter().enumerate() {
            if let Some(c) = index(&j.child.link) {
                parent_joint[c] = Some(ji);
            }
        }
        let mut sites: Vec<Option<(usize, Isometry3<f64>, bool)>> = vec![None; n];
        for start in 0..n {
            // Walk up the fixed joints to the link that is a body, then back down.
            let mut path = Vec::new();
            let mut link = start;
            while sites[link].is_none() {
                match parent_joint[link] {
                    Some(ji) if robot.joints[ji].joint_type == urdf_rs::JointType::Fixed => {
                        path.push((link, ji));
                        match index(&robot.joints[ji].parent.link) {
                            Some(p) => link = p,
                            None => break,
                        }
                    }
                    _ => {
                        sites[link] = Some((link, Isometry3::identity(), true));
                    }
                }
            }
            while let Some((l, ji)) = path.pop() {
                let p = index(&robot.joints[ji].parent.link).unwrap_or(l);
                let (body, offset) = match sites[p] {
                    Some((b, o, _)) => (b, o * urdf_pose(&robot.joints[ji].origin)),
                    None => (l, Isometry3::identity()),
                };
                sites[l] = Some((body, offset, body == l));
            }
        }
        let sites: Vec<(usize, Isometry3<f64>, bool)> = sites
            .into_iter()
            .enumerate()
            .map(|(i, s)| s.unwrap_or((i, Isometry3::identity(), true)))
            .collect();
        // Engine link indices: the bodies, in the original order.
        let mut new_index = vec![usize::MAX; n];
        let mut links = Vec::new();
        for (i, link) in robot.links.iter().enumerate() {
            if sites[i].0 == i {
                new_index[i] = links.len();
                links.push(link.clone());
            }
        }
        let mut joints = Vec::new();
        for j in &robot.joints {
            if j.joint_type == urdf_rs::JointType::Fixed {
                continue;
            }
            let mut j = j.clone();
            if let Some(p) = index(&j.parent.link) {
                let (body, offset, own) = &sites[p];
                if !own {
                    let pose = offset * urdf_pose(&j.origin);
                    let t = pose.translation.vector;
                    let (roll, pitch, yaw) = pose.rotation.euler_angles();
                    j.origin.xyz = urdf_rs::Vec3([t.x, t.y, t.z]);
                    j.origin.rpy = urdf_rs::Vec3([roll, pitch, yaw]);
                    j.parent.link = robot.links[*body].name.clone();
                }
            }
            joints.push(j);
        }
        Folded {
            robot: urdf_rs::Robot {
                name: robot.name.clone(),
                links,
                joints,
                materials: robot.materials.clone(),
            },
            sites: sites
                .into_iter()
                .map(|(body, offset, own)| Site {
                    body: new_index[body],
                    offset,
                    own,
                })
                .collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::UrdfSource;

    fn folded(file: &str) -> (UrdfSource, Folded) {
        let src = UrdfSource::load(format!("{}/{file}", env!("CARGO_MANIFEST_DIR"))).unwrap();
        let f = Folded::new(&src.robot);
        (src, f)
    }

    #[test]
    fn the_reference_arm_loses_only_its_tip_frame() {
        let (src, f) = folded("models/scara.urdf");
        let names: Vec<&str> = f.robot.links.iter().map(|l| l.name.as_str()).collect();
        assert_eq!(names, ["base_link", "link1", "link2"]);
        assert_eq!(f.robot.joints.len(), 2);
        // The movable joints are as written.
        for j in &f.robot.joints {
            let orig = src.robot.joints.iter().find(|o| o.name == j.name).unwrap();
            assert_eq!(j.origin.xyz.0, orig.origin.xyz.0);
            assert_eq!(j.origin.rpy.0, orig.origin.rpy.0);
            assert_eq!(j.parent.link, orig.parent.link);
        }
        let tip = src.link_index("tip").unwrap();
        assert_eq!(f.sites[tip].body, 2);
        assert!(!f.sites[tip].own);
        let t = f.sites[tip].offset.translation.vector;
        assert_eq!([t.x, t.y, t.z], [0.3, 0.0, 0.0]);
    }

    /// `scenarios/scara4_locked.toml`'s arm: 10 links, 2 movable joints left, 3 engine bodies.
    #[test]
    fn the_locked_cad_arm_is_three_bodies() {
        let (src, _) = folded("models/scara4.urdf");
        let locked = src
            .with_locked_joints(&[("joint3".into(), 0.05), ("joint4".into(), 0.5)])
            .unwrap();
        let f = Folded::new(&locked.robot);
        assert_eq!(locked.robot.links.len(), 10);
        let names: Vec<&str> = f.robot.links.iter().map(|l| l.name.as_str()).collect();
        assert_eq!(names.len(), 3, "{names:?}");
        let tool0 = locked.link_index("tool0").unwrap();
        assert_eq!(f.sites[tool0].body, 2);
    }

    /// Every link's pose at zero, through its body and offset, is the URDF's (chains of fixed
    /// joints with rotations, movable joints re-hung from folded links).
    #[test]
    fn every_link_keeps_its_pose() {
        for file in [
            "models/scara.urdf",
            "models/scara4.urdf",
            "models/scara_rrp.urdf",
        ] {
            let (src, f) = folded(file);
            let world = |robot: &urdf_rs::Robot, name: &str| -> Isometry3<f64> {
                let mut pose = Isometry3::identity();
                let mut link = name.to_string();
                while let Some(j) = robot.joints.iter().find(|j| j.child.link == link) {
                    pose = urdf_pose(&j.origin) * pose;
                    link = j.parent.link.clone();
                }
                pose
            };
            for (i, link) in src.robot.links.iter().enumerate() {
                let s = &f.sites[i];
                let body = &f.robot.links[s.body].name;
                let via = world(&f.robot, body) * s.offset;
                let want = world(&src.robot, &link.name);
                let d = (via.translation.vector - want.translation.vector).norm()
                    + via.rotation.angle_to(&want.rotation);
                assert!(d < 1e-12, "{file} {}: {d:e}", link.name);
            }
            // No fixed joint is left, every movable one is.
            let movable = src
                .robot
                .joints
                .iter()
                .filter(|j| j.joint_type != urdf_rs::JointType::Fixed)
                .count();
            assert_eq!(f.robot.joints.len(), movable, "{file}");
            assert_eq!(f.robot.links.len(), movable + 1, "{file}");
        }
    }
}

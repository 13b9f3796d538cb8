//! The arm's URDF visual geometry, for drawing: boxes, cylinders, capsules and spheres with
//! their origins (in the link frame) and colours. Meshes are not drawn.
//!
//! [`LinkVisuals::top_view`] projects the shapes onto the world xy plane for a view looking
//! down −z: a shape whose footprint is long becomes a thick segment (a capsule outline), a
//! round one a disc.

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};
use rapier3d_urdf::urdf_rs;

use crate::model::chain::urdf_pose;
use crate::model::UrdfSource;

/// A drawable shape in its visual frame (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    /// Full edge lengths.
    Box {
        size: [f64; 3],
    },
    /// Axis along the local z.
    Cylinder {
        radius: f64,
        length: f64,
    },
    Capsule {
        radius: f64,
        length: f64,
    },
    Sphere {
        radius: f64,
    },
}

/// One `<visual>` of a link.
#[derive(Debug, Clone)]
pub struct Visual {
    /// Index into `robot.links`.
    pub link: usize,
    /// Pose of the shape in the link frame.
    pub origin: Isometry3<f64>,
    pub shape: Shape,
    /// RGBA in [0, 1].
    pub rgba: [f32; 4],
}

/// A shape seen from above, in world xy (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TopShape {
    /// A thick segment from `a` to `b`, half-width `radius`.
    Bar {
        a: [f64; 2],
        b: [f64; 2],
        radius: f64,
    },
    /// A disc.
    Disc { center: [f64; 2], radius: f64 },
}

/// Default colour of a visual without a material.
const GREY: [f32; 4] = [0.6, 0.6, 0.65, 1.0];

/// Every drawable visual of a robot, in link order.
#[derive(Debug, Clone, Default)]
pub struct LinkVisuals {
    pub visuals: Vec<Visual>,
    /// Link names, in `robot.links` order.
    pub link_names: Vec<String>,
}

impl LinkVisuals {
    pub fn from_urdf(urdf: &UrdfSource) -> Self {
        let robot = &urdf.robot;
        let mut visuals = Vec::new();
        for (i, link) in robot.links.iter().enumerate() {
            for v in &link.visual {
                let shape = match &v.geometry {
                    urdf_rs::Geometry::Box { size } => Shape::Box { size: size.0 },
                    urdf_rs::Geometry::Cylinder { radius, length } => Shape::Cylinder {
                        radius: *radius,
                        length: *length,
                    },
                    urdf_rs::Geometry::Capsule { radius, length } => Shape::Capsule {
                        radius: *radius,
                        length: *length,
                    },
                    urdf_rs::Geometry::Sphere { radius } => Shape::Sphere { radius: *radius },
                    urdf_rs::Geometry::Mesh { .. } => continue,
                };
                visuals.push(Visual {
                    link: i,
                    origin: urdf_pose(&v.origin),
                    shape,
                    rgba: colour(robot, v.material.as_ref()),
                });
            }
        }
        LinkVisuals {
            visuals,
            link_names: robot.links.iter().map(|l| l.name.clone()).collect(),
        }
    }

    /// The visuals seen from above with the links at `poses` (world position, quaternion
    /// xyzw, in link order); `out` is cleared first. Visuals of links without a pose are
    /// skipped.
    pub fn top_view(&self, poses: &[([f64; 3], [f64; 4])], out: &mut Vec<(TopShape, [f32; 4])>) {
        out.clear();
        for v in &self.visuals {
            let Some(&(p, q)) = poses.get(v.link) else {
                continue;
            };
            let link = Isometry3::from_parts(
                Translation3::new(p[0], p[1], p[2]),
                UnitQuaternion::from_quaternion(Quaternion::new(q[3], q[0], q[1], q[2])),
            );
            let pose = link * v.origin;
            out.push((top_shape(&pose, v.shape), v.rgba));
        }
    }
}

/// The footprint of `shape` at `pose`, projected on world xy.
fn top_shape(pose: &Isometry3<f64>, shape: Shape) -> TopShape {
    let c = pose.translation.vector;
    let center = [c.x, c.y];
    let axis = |v: Vector3<f64>| {
        let w = pose.rotation * v;
        [w.x, w.y]
    };
    let len = |a: [f64; 2]| (a[0] * a[0] + a[1] * a[1]).sqrt();
    let bar = |half: [f64; 2], radius: f64| TopShape::Bar {
        a: [center[0] - half[0], center[1] - half[1]],
        b: [center[0] + half[0], center[1] + half[1]],
        radius,
    };
    match shape {
        Shape::Sphere { radius } => TopShape::Disc { center, radius },
        Shape::Cylinder { radius, length } | Shape::Capsule { radius, length } => {
            let half = axis(Vector3::z() * (0.5 * length));
            if len(half) <= 0.5 * radius {
                TopShape::Disc { center, radius }
            } else {
                bar(half, radius)
            }
        }
        Shape::Box { size } => {
            // The longest projected edge is the bar; the next one its width.
            let mut edges = [
                axis(Vector3::x() * (0.5 * size[0])),
                axis(Vector3::y() * (0.5 * size[1])),
                axis(Vector3::z() * (0.5 * size[2])),
            ];
            edges.sort_by(|a, b| len(*b).total_cmp(&len(*a)));
            let (long, wide) = (edges[0], len(edges[1]));
            if len(long) <= wide * 1.05 {
                TopShape::Disc {
                    center,
                    radius: len(long).max(wide),
                }
            } else {
                // The bar's round ends add `wide` at each end: shorten it to keep the length.
                let l = len(long);
                let k = ((l - wide) / l).max(0.0);
                bar([long[0] * k, long[1] * k], wide)
            }
        }
    }
}

fn colour(robot: &urdf_rs::Robot, material: Option<&urdf_rs::Material>) -> [f32; 4] {
    let Some(m) = material else {
        return GREY;
    };
    let rgba = m.color.as_ref().map(|c| c.rgba.0).or_else(|| {
        robot
            .materials
            .iter()
            .find(|g| g.name == m.name)
            .and_then(|g| g.color.as_ref().map(|c| c.rgba.0))
    });
    match rgba {
        Some(c) => [c[0] as f32, c[1] as f32, c[2] as f32, c[3] as f32],
        None => GREY,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_box_along_x_is_a_bar_along_its_length() {
        let pose = Isometry3::translation(0.15, 0.0, 0.0);
        let s = top_shape(
            &pose,
            Shape::Box {
                size: [0.3, 0.04, 0.02],
            },
        );
        let TopShape::Bar { a, b, radius } = s else {
            panic!("{s:?}")
        };
        assert!((radius - 0.02).abs() < 1e-12);
        // Ends at 0.02 and 0.28 so that the round caps reach 0 and 0.3.
        assert!(
            (a[0] - 0.02).abs() < 1e-12 && (b[0] - 0.28).abs() < 1e-12,
            "{a:?} {b:?}"
        );
    }

    #[test]
    fn a_vertical_cylinder_is_a_disc() {
        let s = top_shape(
            &Isometry3::identity(),
            Shape::Cylinder {
                radius: 0.04,
                length: 0.06,
            },
        );
        assert_eq!(
            s,
            TopShape::Disc {
                center: [0.0, 0.0],
                radius: 0.04
            }
        );
    }

    #[test]
    fn a_rotated_link_pose_rotates_the_footprint() {
        // Link rotated 90° about z: a box along the link x lies along world y.
        let q = UnitQuaternion::from_euler_angles(0.0, 0.0, std::f64::consts::FRAC_PI_2);
        let poses = [([0.0, 0.0, 0.0], [q.i, q.j, q.k, q.w])];
        let visuals = LinkVisuals {
            visuals: vec![Visual {
                link: 0,
                origin: Isometry3::translation(0.15, 0.0, 0.0),
                shape: Shape::Box {
                    size: [0.3, 0.04, 0.02],
                },
                rgba: GREY,
            }],
            link_names: vec!["l".into()],
        };
        let mut out = Vec::new();
        visuals.top_view(&poses, &mut out);
        let TopShape::Bar { a, b, .. } = out[0].0 else {
            panic!()
        };
        assert!(a[0].abs() < 1e-12 && b[0].abs() < 1e-12);
        assert!((a[1] - 0.02).abs() < 1e-12 && (b[1] - 0.28).abs() < 1e-12);
    }
}

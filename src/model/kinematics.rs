//! Forward kinematics and the tip Jacobian.

use nalgebra::{Translation3, UnitQuaternion, Vector3};

use super::{Chain, JointKind, ModelData};

/// Places every body for joint positions `q` (rad or m): fills `pose`, `axis`, `origin`,
/// `com`, `inertia` (world frame) and the tip pose ([`place_frames`], then [`place_masses`]).
///
/// `pose_i = pose_{i−1} · origin_i · motion_i(q_i)`, with the motion a rotation about or a
/// translation along the joint axis.
pub fn forward_kinematics(chain: &Chain, data: &mut ModelData, q: &[f64]) {
    place_frames(chain, data, q);
    place_masses(chain, data);
}

/// The kinematic half of [`forward_kinematics`]: `pose`, `axis`, `origin` and the tip pose at
/// `q`, not `com` and `inertia` (what inverse kinematics and `J2` need). The same bits as
/// [`forward_kinematics`] gives them.
pub fn place_frames(chain: &Chain, data: &mut ModelData, q: &[f64]) {
    place_bodies(chain, data, q);
    data.tip_pose = match chain.tip.body {
        Some(b) => data.pose[b] * chain.tip.offset,
        None => chain.tip.offset,
    };
    data.tip = data.tip_pose.translation.vector;
    if data.has_yaw() {
        data.tip_yaw = yaw_of(&data.tip_pose.rotation);
    }
}

/// The angle of a frame's x axis about the world's vertical, `atan2(R₁₀, R₀₀)`, rad.
pub fn yaw_of(r: &UnitQuaternion<f64>) -> f64 {
    let x = r * Vector3::x();
    x.y.atan2(x.x)
}

/// The bodies' `pose`, `axis`, `origin` of [`place_frames`].
fn place_bodies(chain: &Chain, data: &mut ModelData, q: &[f64]) {
    assert_eq!(q.len(), chain.dof(), "q has the wrong size");
    let mut parent = nalgebra::Isometry3::identity();
    for (i, joint) in chain.joints.iter().enumerate().take(chain.bodies.len()) {
        let frame = parent * joint.origin;
        let pose = match joint.kind {
            JointKind::Prismatic => frame * Translation3::from(joint.axis.into_inner() * q[i]),
            _ => frame * UnitQuaternion::from_axis_angle(&joint.axis, q[i]),
        };
        data.axis[i] = frame.rotation * joint.axis.into_inner();
        data.origin[i] = pose.translation.vector;
        data.pose[i] = pose;
        parent = pose;
    }
}

/// The mass half of [`forward_kinematics`], after [`place_frames`]: each body's centre of
/// mass and rotational inertia in the world frame, from its `pose`.
pub fn place_masses(chain: &Chain, data: &mut ModelData) {
    for (i, body) in chain.bodies.iter().enumerate().take(chain.joints.len()) {
        let pose = &data.pose[i];
        let rot = pose.rotation.to_rotation_matrix();
        data.com[i] = pose
            .transform_point(&nalgebra::Point3::from(body.com))
            .coords;
        data.inertia[i] = rot.matrix() * body.inertia * rot.matrix().transpose();
    }
}

/// The tip position Jacobian `J2` (3 × n) after [`forward_kinematics`]: column j is
/// `a_j × (p_tip − o_j)` for a rotary joint, `a_j` for a prismatic one, and zero for joints
/// beyond the tip's body.
pub fn jacobian(chain: &Chain, data: &mut ModelData) {
    let last = chain.tip.body.map_or(0, |b| b + 1);
    for (j, joint) in chain.joints.iter().enumerate() {
        let col: Vector3<f64> = if j >= last {
            Vector3::zeros()
        } else if joint.kind.is_rotary() {
            data.axis[j].cross(&(data.tip - data.origin[j]))
        } else {
            data.axis[j]
        };
        data.jacobian.fixed_view_mut::<3, 1>(0, j).copy_from(&col);
        if data.has_yaw() {
            // The yaw row: ω_z per joint rate.
            data.jacobian[(3, j)] = if j < last && joint.kind.is_rotary() {
                data.axis[j].z
            } else {
                0.0
            };
        }
    }
}

/// The tip and `J2` only (for inverse kinematics iterations): [`place_frames`] without the
/// tip's orientation (`tip` is set, `tip_pose` is left as it was, and so are `com` and
/// `inertia`), then [`jacobian`].
pub fn tip_and_jacobian(chain: &Chain, data: &mut ModelData, q: &[f64]) {
    place_bodies(chain, data, q);
    // The translation of `pose[b] * offset`, the same bits.
    data.tip = match chain.tip.body {
        Some(b) => {
            let pose = &data.pose[b];
            pose.translation.vector + pose.rotation * chain.tip.offset.translation.vector
        }
        None => chain.tip.offset.translation.vector,
    };
    if data.has_yaw() {
        data.tip_yaw = yaw_of(&match chain.tip.body {
            Some(b) => data.pose[b].rotation * chain.tip.offset.rotation,
            None => chain.tip.offset.rotation,
        });
    }
    jacobian(chain, data);
}

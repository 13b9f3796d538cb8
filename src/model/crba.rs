//! Composite-rigid-body algorithm for the joint-space mass matrix (world frame).
//!
//! Composite body `C_j` = bodies `j..n` (everything joint j moves). A unit acceleration of
//! joint j from rest needs the force/moment (about `o_j`)
//!
//! ```text
//! rotary j:    F = m_C a_j × (c_C − o_j),   N = I_C a_j + (c_C − o_j) × F
//! prismatic j: F = m_C a_j,                 N = (c_C − o_j) × F
//! ```
//!
//! and `M_ij` (i ≤ j) is its projection on joint i: `a_i · (N + (o_j − o_i) × F)` for a rotary
//! joint i, `a_i · F` for a prismatic one.

use nalgebra::Vector3;

use super::chain::parallel_axis;
use super::{Chain, ModelData};

/// The mass matrix `M(θ)` into `data.mass`. Needs
/// [`forward_kinematics`](super::kinematics::forward_kinematics) at the same θ.
pub fn mass_matrix(chain: &Chain, data: &mut ModelData) {
    let n = chain.dof();
    // Composite bodies, tip to base: mass, centre of mass, inertia about that centre.
    for j in (0..n).rev() {
        let m_b = chain.bodies[j].mass;
        let c_b = data.com[j];
        let (m, c, inertia) = if j + 1 < n {
            let (m_c, c_c, i_c) = (
                data.comp_mass[j + 1],
                data.comp_com[j + 1],
                data.comp_inertia[j + 1],
            );
            let m = m_b + m_c;
            let c = if m > 0.0 {
                (m_b * c_b + m_c * c_c) / m
            } else {
                c_b
            };
            let inertia = data.inertia[j]
                + m_b * parallel_axis(&(c_b - c))
                + i_c
                + m_c * parallel_axis(&(c_c - c));
            (m, c, inertia)
        } else {
            (m_b, c_b, data.inertia[j])
        };
        data.comp_mass[j] = m;
        data.comp_com[j] = c;
        data.comp_inertia[j] = inertia;
    }
    for j in 0..n {
        let a_j = data.axis[j];
        let o_j = data.origin[j];
        let r = data.comp_com[j] - o_j;
        let m = data.comp_mass[j];
        let (f, nm): (Vector3<f64>, Vector3<f64>) = if chain.joints[j].kind.is_rotary() {
            let f = m * a_j.cross(&r);
            (f, data.comp_inertia[j] * a_j + r.cross(&f))
        } else {
            let f = m * a_j;
            (f, r.cross(&f))
        };
        for i in 0..=j {
            let v = if chain.joints[i].kind.is_rotary() {
                data.axis[i].dot(&(nm + (o_j - data.origin[i]).cross(&f)))
            } else {
                data.axis[i].dot(&f)
            };
            data.mass[(i, j)] = v;
            data.mass[(j, i)] = v;
        }
    }
}

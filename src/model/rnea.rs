//! Recursive Newton–Euler inverse dynamics (world-frame vectors, serial chain).
//!
//! Forward pass, base to tip, for body i with parent p and `r = o_i − o_p`:
//!
//! ```text
//! rotary:    ω_i = ω_p + a_i q̇_i      α_i = α_p + a_i q̈_i + ω_p × a_i q̇_i
//!            acc_i = acc_p + α_p × r + ω_p × (ω_p × r)
//! prismatic: ω_i = ω_p                α_i = α_p
//!            acc_i = acc_p + α_p × r + ω_p × (ω_p × r) + a_i q̈_i + 2 ω_p × a_i q̇_i
//! ```
//!
//! Gravity enters as a base acceleration `−g`. Backward pass, tip to base, with `d = c_i − o_i`:
//! `F_i = m_i (acc_i + α_i × d + ω_i × (ω_i × d))`, `N_i = I_i α_i + ω_i × I_i ω_i`,
//! `f_i = F_i + f_{i+1}`, `n_i = N_i + d × F_i + n_{i+1} + (o_{i+1} − o_i) × f_{i+1}`,
//! `τ_i = a_i · n_i` (rotary) or `a_i · f_i` (prismatic).

use nalgebra::Vector3;

use super::{Chain, ModelData, GRAVITY};

/// Forward pass for velocities `qd` and accelerations `qdd` (None: zero) with base linear
/// acceleration `base_acc`; fills `omega`, `alpha`, `acc`. Needs [`forward_kinematics`].
///
/// [`forward_kinematics`]: super::kinematics::forward_kinematics
fn forward_pass(
    chain: &Chain,
    data: &mut ModelData,
    qd: &[f64],
    qdd: Option<&[f64]>,
    base_acc: Vector3<f64>,
) {
    let mut w_p = Vector3::zeros();
    let mut al_p = Vector3::zeros();
    let mut acc_p = base_acc;
    let mut o_p = Vector3::zeros();
    for (i, joint) in chain.joints.iter().enumerate() {
        let a = data.axis[i];
        let o = data.origin[i];
        let r = o - o_p;
        let qddi = qdd.map_or(0.0, |v| v[i]);
        let mut acc = acc_p + al_p.cross(&r) + w_p.cross(&w_p.cross(&r));
        let (w, al) = if joint.kind.is_rotary() {
            (w_p + a * qd[i], al_p + a * qddi + w_p.cross(&(a * qd[i])))
        } else {
            acc += a * qddi + 2.0 * w_p.cross(&(a * qd[i]));
            (w_p, al_p)
        };
        data.omega[i] = w;
        data.alpha[i] = al;
        data.acc[i] = acc;
        w_p = w;
        al_p = al;
        acc_p = acc;
        o_p = o;
    }
}

/// Backward pass: joint forces from the accelerations of the forward pass, into `out`.
/// `gravity_acc` is added to every body's linear acceleration (it is a uniform field).
fn backward_pass(chain: &Chain, data: &mut ModelData, gravity_acc: Vector3<f64>, tau: bool) {
    let n = chain.dof();
    let mut f_c = Vector3::zeros();
    let mut n_c = Vector3::zeros();
    let mut o_c = Vector3::zeros();
    for i in (0..n).rev() {
        let body = &chain.bodies[i];
        let d = data.com[i] - data.origin[i];
        let w = data.omega[i];
        let al = data.alpha[i];
        let acc_c = data.acc[i] + gravity_acc + al.cross(&d) + w.cross(&w.cross(&d));
        let f_body = body.mass * acc_c;
        let iw = data.inertia[i] * w;
        let n_body = data.inertia[i] * al + w.cross(&iw);
        let o = data.origin[i];
        let f = f_body + f_c;
        let m = n_body + d.cross(&f_body) + n_c + (o_c - o).cross(&f_c);
        data.force[i] = f;
        data.moment[i] = m;
        let t = if chain.joints[i].kind.is_rotary() {
            data.axis[i].dot(&m)
        } else {
            data.axis[i].dot(&f)
        };
        if tau {
            data.tau[i] = t;
        } else {
            data.bias[i] = t;
        }
        f_c = f;
        n_c = m;
        o_c = o;
    }
}

/// The bias force `b(θ, θ̇)` (Coriolis, centrifugal, gravity) into `data.bias`, and the tip
/// bias acceleration `J̇2 θ̇` into `data.jdot_qdot` (both from one velocity-product pass).
/// Needs [`forward_kinematics`](super::kinematics::forward_kinematics) at the same θ.
pub fn bias(chain: &Chain, data: &mut ModelData, qd: &[f64]) {
    assert_eq!(qd.len(), chain.dof(), "qd has the wrong size");
    forward_pass(chain, data, qd, None, Vector3::zeros());
    // Tip acceleration at q̈ = 0 without gravity: J̇2 θ̇.
    data.jdot_qdot = match chain.tip.body {
        Some(b) => {
            let d = data.tip - data.origin[b];
            let w = data.omega[b];
            data.acc[b] + data.alpha[b].cross(&d) + w.cross(&w.cross(&d))
        }
        None => Vector3::zeros(),
    };
    data.jdot_qdot_yaw = yaw_bias(chain, data);
    data.tip_velocity = tip_velocity(chain, data, qd);
    backward_pass(chain, data, -GRAVITY, false);
}

/// The tip bias acceleration `J̇2 θ̇` alone (the velocity-product pass of [`bias`], without
/// its backward pass), returned (the yaw row, n = 4, into `data.jdot_qdot_yaw`); `data`'s
/// `omega`, `alpha`, `acc` are overwritten. Needs
/// [`forward_kinematics`](super::kinematics::forward_kinematics) at the same θ.
pub fn tip_bias_acceleration(chain: &Chain, data: &mut ModelData, qd: &[f64]) -> Vector3<f64> {
    assert_eq!(qd.len(), chain.dof(), "qd has the wrong size");
    forward_pass(chain, data, qd, None, Vector3::zeros());
    data.jdot_qdot_yaw = yaw_bias(chain, data);
    match chain.tip.body {
        Some(b) => {
            let d = data.tip - data.origin[b];
            let w = data.omega[b];
            data.acc[b] + data.alpha[b].cross(&d) + w.cross(&w.cross(&d))
        }
        None => Vector3::zeros(),
    }
}

/// The yaw row of `J̇2 θ̇` after the velocity-product pass: the tip body's vertical angular
/// acceleration at `θ̈ = 0` (n = 4 only; 0 otherwise).
fn yaw_bias(chain: &Chain, data: &ModelData) -> f64 {
    match chain.tip.body {
        Some(b) if data.has_yaw() => data.alpha[b].z,
        _ => 0.0,
    }
}

fn tip_velocity(chain: &Chain, data: &ModelData, qd: &[f64]) -> Vector3<f64> {
    let mut v = Vector3::zeros();
    for j in 0..chain.dof() {
        v += data.jacobian.fixed_view::<3, 1>(0, j) * qd[j];
    }
    v
}

/// Inverse dynamics `τ = M(θ) θ̈ + b(θ, θ̇)` into `data.tau` (gravity included when
/// `gravity` is true). Needs [`forward_kinematics`](super::kinematics::forward_kinematics).
pub fn inverse_dynamics(
    chain: &Chain,
    data: &mut ModelData,
    qd: &[f64],
    qdd: &[f64],
    gravity: bool,
) {
    assert_eq!(qd.len(), chain.dof(), "qd has the wrong size");
    assert_eq!(qdd.len(), chain.dof(), "qdd has the wrong size");
    forward_pass(chain, data, qd, Some(qdd), Vector3::zeros());
    let g = if gravity { -GRAVITY } else { Vector3::zeros() };
    backward_pass(chain, data, g, true);
}

//! The analytic model against independent computations: the closed-form 2-link equations,
//! Newton–Euler inverse dynamics, finite differences of the kinematics, and the Lagrangian
//! (kinetic and potential energy summed body by body).

use crate::common::{repo, Rng};
use nalgebra::{DMatrix, DVector, Isometry3, Translation3, Unit, UnitQuaternion, Vector3};
use pathtrack::model::rnea;
use pathtrack::model::{kinematics, Chain, ModelData, GRAVITY};
use rapier3d_urdf::urdf_rs;

fn scara() -> Chain {
    Chain::from_file(repo("models/scara.urdf"), None).expect("the reference arm loads")
}

fn general() -> Chain {
    Chain::from_file(repo("tests/fixtures/general_chain.urdf"), None).expect("the test chain loads")
}

/// The textbook planar 2-link arm: masses m, lengths l, centres lc along the links, I about
/// the centres (z), joint axes +z.
struct TwoLink {
    m: [f64; 2],
    l1: f64,
    l2: f64,
    lc: [f64; 2],
    i: [f64; 2],
}

const REF: TwoLink = TwoLink {
    m: [1.0, 1.0],
    l1: 0.3,
    l2: 0.3,
    lc: [0.15, 0.15],
    i: [0.0075, 0.0075],
};

impl TwoLink {
    fn mass(&self, q: &[f64]) -> [[f64; 2]; 2] {
        let c2 = q[1].cos();
        let (m1, m2) = (self.m[0], self.m[1]);
        let m11 = self.i[0]
            + self.i[1]
            + m1 * self.lc[0].powi(2)
            + m2 * (self.l1.powi(2) + self.lc[1].powi(2) + 2.0 * self.l1 * self.lc[1] * c2);
        let m12 = self.i[1] + m2 * (self.lc[1].powi(2) + self.l1 * self.lc[1] * c2);
        let m22 = self.i[1] + m2 * self.lc[1].powi(2);
        [[m11, m12], [m12, m22]]
    }
    fn bias(&self, q: &[f64], qd: &[f64]) -> [f64; 2] {
        let h = self.m[1] * self.l1 * self.lc[1] * q[1].sin();
        [
            -h * (2.0 * qd[0] * qd[1] + qd[1] * qd[1]),
            h * qd[0] * qd[0],
        ]
    }
    fn tip(&self, q: &[f64]) -> [f64; 2] {
        let s = q[0] + q[1];
        [
            self.l1 * q[0].cos() + self.l2 * s.cos(),
            self.l1 * q[0].sin() + self.l2 * s.sin(),
        ]
    }
    fn jacobian(&self, q: &[f64]) -> [[f64; 2]; 2] {
        let s = q[0] + q[1];
        [
            [
                -self.l1 * q[0].sin() - self.l2 * s.sin(),
                -self.l2 * s.sin(),
            ],
            [self.l1 * q[0].cos() + self.l2 * s.cos(), self.l2 * s.cos()],
        ]
    }
}

#[test]
fn reference_arm_matches_the_closed_form_two_link_equations() {
    let chain = scara();
    let mut data = ModelData::new(&chain);
    let mut rng = Rng(1);
    for _ in 0..500 {
        let q = rng.vec(2, -3.0, 3.0);
        let qd = rng.vec(2, -10.0, 10.0);
        data.update(&chain, &q, &qd);
        let m = REF.mass(&q);
        let b = REF.bias(&q, &qd);
        let tip = REF.tip(&q);
        let j = REF.jacobian(&q);
        for r in 0..2 {
            assert!((data.tip[r] - tip[r]).abs() < 1e-12, "tip {r} at {q:?}");
            assert!(
                (data.bias[r] - b[r]).abs() < 1e-12,
                "b {r} at {q:?} {qd:?}: {} vs {}",
                data.bias[r],
                b[r]
            );
            for c in 0..2 {
                assert!(
                    (data.mass[(r, c)] - m[r][c]).abs() < 1e-12,
                    "M {r}{c} at {q:?}"
                );
                assert!(
                    (data.jacobian[(r, c)] - j[r][c]).abs() < 1e-12,
                    "J2 {r}{c} at {q:?}"
                );
            }
        }
        assert!(data.tip[2].abs() < 1e-15 && data.jacobian.row(2).amax() < 1e-15);
    }
}

/// `M θ̈ + b` from CRBA and the bias pass equals one Newton–Euler pass with `θ̈`.
fn check_inverse_dynamics(chain: &Chain, seed: u64) {
    let n = chain.dof();
    let mut data = ModelData::new(chain);
    let mut rng = Rng(seed);
    for _ in 0..300 {
        let q = rng.vec(n, -1.5, 1.5);
        let qd = rng.vec(n, -5.0, 5.0);
        let qdd = rng.vec(n, -20.0, 20.0);
        data.update(chain, &q, &qd);
        let expected = &data.mass * DVector::from_column_slice(&qdd) + &data.bias;
        rnea::inverse_dynamics(chain, &mut data, &qd, &qdd, true);
        let scale = 1.0 + expected.amax();
        assert!(
            (&data.tau - &expected).amax() < 1e-12 * scale,
            "M a + b = {expected} but RNEA = {}",
            data.tau
        );
    }
}

#[test]
fn mass_matrix_and_bias_agree_with_newton_euler() {
    check_inverse_dynamics(&scara(), 2);
    check_inverse_dynamics(&general(), 3);
}

#[test]
fn mass_matrix_is_symmetric_positive_definite() {
    for chain in [scara(), general()] {
        let n = chain.dof();
        let mut data = ModelData::new(&chain);
        let mut rng = Rng(4);
        for _ in 0..300 {
            let q = rng.vec(n, -3.0, 3.0);
            data.update(&chain, &q, &vec![0.0; n]);
            let m = data.mass.clone();
            assert!(
                (&m - m.transpose()).amax() < 1e-15,
                "M not symmetric at {q:?}"
            );
            let eig = m.symmetric_eigenvalues();
            assert!(eig.min() > 0.0, "M not positive definite at {q:?}: {eig}");
        }
    }
}

/// Tip position of a chain at q.
fn tip(chain: &Chain, q: &[f64]) -> Vector3<f64> {
    let mut data = ModelData::new(chain);
    kinematics::forward_kinematics(chain, &mut data, q);
    data.tip
}

#[test]
fn tip_jacobian_matches_finite_differences() {
    for chain in [scara(), general()] {
        let n = chain.dof();
        let mut data = ModelData::new(&chain);
        let mut rng = Rng(5);
        for _ in 0..100 {
            let q = rng.vec(n, -1.5, 1.5);
            data.update(&chain, &q, &vec![0.0; n]);
            let h = 1e-6;
            for j in 0..n {
                let mut qp = q.clone();
                let mut qm = q.clone();
                qp[j] += h;
                qm[j] -= h;
                let fd = (tip(&chain, &qp) - tip(&chain, &qm)) / (2.0 * h);
                let col = data.jacobian.column(j);
                for r in 0..3 {
                    assert!(
                        (fd[r] - col[r]).abs() < 1e-8,
                        "J2[{r},{j}] {} vs FD {}",
                        col[r],
                        fd[r]
                    );
                }
            }
        }
    }
}

#[test]
fn tip_bias_acceleration_matches_finite_differences() {
    // J̇2 θ̇ = d/dt (J2(θ) θ̇) along θ(t) = θ + θ̇ t.
    for chain in [scara(), general()] {
        let n = chain.dof();
        let mut data = ModelData::new(&chain);
        let mut rng = Rng(6);
        for _ in 0..100 {
            let q = rng.vec(n, -1.5, 1.5);
            let qd = rng.vec(n, -3.0, 3.0);
            data.update(&chain, &q, &qd);
            let analytic = data.jdot_qdot;
            let h = 1e-6;
            let vel = |t: f64| {
                let qt: Vec<f64> = q.iter().zip(&qd).map(|(a, b)| a + b * t).collect();
                let mut d = ModelData::new(&chain);
                kinematics::tip_and_jacobian(&chain, &mut d, &qt);
                &d.jacobian * DVector::from_column_slice(&qd)
            };
            let fd = (vel(h) - vel(-h)) / (2.0 * h);
            for r in 0..3 {
                assert!(
                    (fd[r] - analytic[r]).abs() < 1e-6,
                    "J̇θ̇[{r}] {} vs FD {}",
                    analytic[r],
                    fd[r]
                );
            }
        }
    }
}

/// World poses of every URDF link at joint positions `q` (movable joints in file order),
/// walking the URDF itself: independent of the chain's merging of fixed joints.
fn link_poses(robot: &urdf_rs::Robot, q: &[f64]) -> Vec<(String, Isometry3<f64>)> {
    let pose = |p: &urdf_rs::Pose| {
        Isometry3::from_parts(
            Translation3::new(p.xyz[0], p.xyz[1], p.xyz[2]),
            UnitQuaternion::from_euler_angles(p.rpy[0], p.rpy[1], p.rpy[2]),
        )
    };
    let movable: Vec<&str> = robot
        .joints
        .iter()
        .filter(|j| j.joint_type != urdf_rs::JointType::Fixed)
        .map(|j| j.name.as_str())
        .collect();
    let root = robot
        .links
        .iter()
        .find(|l| !robot.joints.iter().any(|j| j.child.link == l.name))
        .unwrap();
    let mut out = vec![(root.name.clone(), Isometry3::identity())];
    let mut i = 0;
    while i < out.len() {
        let (name, t) = out[i].clone();
        for j in robot.joints.iter().filter(|j| j.parent.link == name) {
            let axis =
                Unit::new_normalize(Vector3::new(j.axis.xyz[0], j.axis.xyz[1], j.axis.xyz[2]));
            let k = movable.iter().position(|m| *m == j.name);
            let motion = match (j.joint_type.clone(), k) {
                (urdf_rs::JointType::Prismatic, Some(k)) => Isometry3::from_parts(
                    Translation3::from(axis.into_inner() * q[k]),
                    UnitQuaternion::identity(),
                ),
                (_, Some(k)) => Isometry3::from_parts(
                    Translation3::identity(),
                    UnitQuaternion::from_axis_angle(&axis, q[k]),
                ),
                (_, None) => Isometry3::identity(),
            };
            out.push((j.child.link.clone(), t * pose(&j.origin) * motion));
        }
        i += 1;
    }
    out
}

/// Kinetic and potential energy summed link by link from the URDF's own inertials (with their
/// rotated frames) and link velocities by finite differences of the poses: independent of the
/// chain, the CRBA and the RNEA.
fn energies(robot: &urdf_rs::Robot, q: &[f64], qd: &[f64]) -> (f64, f64) {
    let h = 1e-6;
    let at = |t: f64| {
        let qt: Vec<f64> = q.iter().zip(qd).map(|(a, b)| a + b * t).collect();
        link_poses(robot, &qt)
    };
    let (p, m, z) = (at(h), at(-h), at(0.0));
    let mut kinetic = 0.0;
    let mut potential = 0.0;
    for (k, (name, t0)) in z.iter().enumerate() {
        let link = robot.links.iter().find(|l| &l.name == name).unwrap();
        let mass = link.inertial.mass.value;
        if mass == 0.0 {
            continue;
        }
        let o = &link.inertial.origin;
        let frame = Isometry3::from_parts(
            Translation3::new(o.xyz[0], o.xyz[1], o.xyz[2]),
            UnitQuaternion::from_euler_angles(o.rpy[0], o.rpy[1], o.rpy[2]),
        );
        let com = |t: &Isometry3<f64>| (t * frame).translation.vector;
        let v = (com(&p[k].1) - com(&m[k].1)) / (2.0 * h);
        let rp = p[k].1.rotation.to_rotation_matrix().into_inner();
        let rm = m[k].1.rotation.to_rotation_matrix().into_inner();
        let r0 = t0.rotation.to_rotation_matrix().into_inner();
        let w_hat = (rp - rm) / (2.0 * h) * r0.transpose();
        let w = Vector3::new(w_hat[(2, 1)], w_hat[(0, 2)], w_hat[(1, 0)]);
        let i = &link.inertial.inertia;
        let local = nalgebra::Matrix3::new(
            i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
        );
        let r = (t0 * frame).rotation.to_rotation_matrix().into_inner();
        let inertia = r * local * r.transpose();
        kinetic += 0.5 * mass * v.norm_squared() + 0.5 * w.dot(&(inertia * w));
        potential -= mass * GRAVITY.dot(&com(t0));
    }
    (kinetic, potential)
}

#[test]
fn lagrangian_of_the_test_chain_matches_the_model() {
    // T = ½ θ̇ᵀ M θ̇ and gravity torque g = ∂V/∂θ, with rotated inertial frames, products of
    // inertia, a tilted axis and a rotated prismatic axis.
    let chain = general();
    let robot = pathtrack::model::UrdfSource::load(repo("tests/fixtures/general_chain.urdf"))
        .unwrap()
        .robot;
    let n = chain.dof();
    let mut data = ModelData::new(&chain);
    let mut rng = Rng(7);
    for _ in 0..50 {
        let q = rng.vec(n, -1.2, 1.2);
        let qd = rng.vec(n, -2.0, 2.0);
        data.update(&chain, &q, &qd);
        let qv = DVector::from_column_slice(&qd);
        let t_model = 0.5 * qv.dot(&(&data.mass * &qv));
        let (t_sum, _) = energies(&robot, &q, &qd);
        assert!(
            (t_model - t_sum).abs() < 1e-7 * (1.0 + t_sum),
            "T {t_model} vs {t_sum}"
        );
        // Gravity torque: b at zero velocity.
        data.update(&chain, &q, &vec![0.0; n]);
        for j in 0..n {
            let h = 1e-6;
            let mut qp = q.clone();
            let mut qm = q.clone();
            qp[j] += h;
            qm[j] -= h;
            let dv = (energies(&robot, &qp, &vec![0.0; n]).1
                - energies(&robot, &qm, &vec![0.0; n]).1)
                / (2.0 * h);
            assert!(
                (data.bias[j] - dv).abs() < 1e-6,
                "gravity torque {j}: {} vs ∂V/∂q {dv}",
                data.bias[j]
            );
        }
    }
}

#[test]
fn coriolis_terms_match_the_lagrangian() {
    // b(θ, θ̇) − g(θ) = Ṁ θ̇ − ½ ∂(θ̇ᵀ M θ̇)/∂θ, by finite differences of M.
    let chain = general();
    let n = chain.dof();
    let mut data = ModelData::new(&chain);
    let mut rng = Rng(8);
    let mass_at = |q: &[f64]| -> DMatrix<f64> {
        let mut d = ModelData::new(&chain);
        d.update(&chain, q, &vec![0.0; n]);
        d.mass
    };
    for _ in 0..50 {
        let q = rng.vec(n, -1.2, 1.2);
        let qd = rng.vec(n, -2.0, 2.0);
        let qv = DVector::from_column_slice(&qd);
        data.update(&chain, &q, &vec![0.0; n]);
        let g = data.bias.clone();
        data.update(&chain, &q, &qd);
        let c_model = &data.bias - &g;
        let h = 1e-6;
        let shift = |t: f64| -> Vec<f64> { q.iter().zip(&qd).map(|(a, b)| a + b * t).collect() };
        let mdot = (mass_at(&shift(h)) - mass_at(&shift(-h))) / (2.0 * h);
        let mut c = &mdot * &qv;
        for j in 0..n {
            let mut qp = q.clone();
            let mut qm = q.clone();
            qp[j] += h;
            qm[j] -= h;
            let dm = (mass_at(&qp) - mass_at(&qm)) / (2.0 * h);
            c[j] -= 0.5 * qv.dot(&(&dm * &qv));
        }
        assert!(
            (&c - &c_model).amax() < 1e-6,
            "C θ̇ {c_model} vs Lagrangian {c}"
        );
    }
}

#[test]
fn chain_reads_structure_limits_and_no_dynamics() {
    let chain = scara();
    assert_eq!(chain.dof(), 2);
    assert_eq!(chain.tip.link, "tip");
    assert_eq!(chain.effort_limits(), vec![2.0, 1.0]);
    assert!((chain.bodies[0].mass - 1.0).abs() < 1e-15);
    assert!((chain.bodies[0].com - Vector3::new(0.15, 0.0, 0.0)).norm() < 1e-15);
    // The fixed tip joint is merged: the tip sits 0.3 m beyond joint 2 on body 2.
    assert_eq!(chain.tip.body, Some(1));
    assert!((chain.tip.offset.translation.vector - Vector3::new(0.3, 0.0, 0.0)).norm() < 1e-15);
    let general = general();
    assert_eq!(general.dof(), 3);
    assert_eq!(
        general.bodies[0].links,
        vec!["l1".to_string(), "l1b".to_string()]
    );
    // An intermediate link can be named as the tip.
    let mid = Chain::from_file(repo("tests/fixtures/general_chain.urdf"), Some("l2")).unwrap();
    assert_eq!(mid.tip.body, Some(1));
}

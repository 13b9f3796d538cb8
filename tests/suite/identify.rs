//! The online identification of what the arm carries (`control::PayloadEstimator`, issue 28)
//! against an exact disturbance: a plant that is the controller's own model with a known
//! payload at the tip and known smooth friction, integrated by RK4, driven by exciting torques.

use nalgebra::{DVector, Matrix3, Vector3};
use pathtrack::control::{IdentifyOptions, PayloadEstimator};
use pathtrack::model::{Body, Chain, ModelData};

const DT: f64 = 1e-3;
const SUBSTEPS: usize = 10;
const EPS: f64 = 0.01;

/// The tip body with a point mass `m` at `p` (body frame) added.
fn with_point_mass(b: &Body, m: f64, p: Vector3<f64>) -> Body {
    let mt = b.mass + m;
    let com = (b.com * b.mass + p * m) / mt;
    let shift = |c: Vector3<f64>| Matrix3::identity() * c.norm_squared() - c * c.transpose();
    let inertia = b.inertia + b.mass * shift(b.com - com) + m * shift(p - com);
    Body {
        mass: mt,
        com,
        inertia,
        links: b.links.clone(),
    }
}

struct Rk4 {
    chain: Chain,
    data: ModelData,
    coulomb: Vec<f64>,
    viscous: Vec<f64>,
}

impl Rk4 {
    fn accel(&mut self, q: &[f64], qd: &[f64], tau: &[f64]) -> Vec<f64> {
        self.data.update(&self.chain, q, qd);
        let n = q.len();
        let rhs = DVector::from_fn(n, |i, _| {
            tau[i]
                - self.data.bias[i]
                - self.coulomb[i] * pathtrack::control::friction_sign(qd[i], EPS)
                - self.viscous[i] * qd[i]
        });
        let qdd = self.data.mass.clone().lu().solve(&rhs).unwrap();
        qdd.iter().copied().collect()
    }

    fn step(&mut self, q: &mut [f64], qd: &mut [f64], tau: &[f64]) {
        let n = q.len();
        let h = DT / SUBSTEPS as f64;
        for _ in 0..SUBSTEPS {
            let (q0, v0) = (q.to_vec(), qd.to_vec());
            let k1v = self.accel(&q0, &v0, tau);
            let mid = |a: &[f64], k: &[f64], s: f64| -> Vec<f64> {
                a.iter().zip(k).map(|(x, d)| x + s * d).collect()
            };
            let q2 = mid(&q0, &v0, h / 2.0);
            let v2 = mid(&v0, &k1v, h / 2.0);
            let k2v = self.accel(&q2, &v2, tau);
            let q3 = mid(&q0, &v2, h / 2.0);
            let v3 = mid(&v0, &k2v, h / 2.0);
            let k3v = self.accel(&q3, &v3, tau);
            let q4 = mid(&q0, &v3, h);
            let v4 = mid(&v0, &k3v, h);
            let k4v = self.accel(&q4, &v4, tau);
            for i in 0..n {
                q[i] = q0[i] + h / 6.0 * (v0[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i]);
                qd[i] = v0[i] + h / 6.0 * (k1v[i] + 2.0 * k2v[i] + 2.0 * k3v[i] + k4v[i]);
            }
        }
    }
}

struct Outcome {
    mass: f64,
    first_moment: Vector3<f64>,
    izz: f64,
    coulomb: Vec<f64>,
    viscous: Vec<f64>,
    true_dh: Vector3<f64>,
    true_dizz: f64,
    /// The largest difference between the residual the true change predicts and the observed
    /// one, and the largest observed residual, N·m.
    worst_prediction: f64,
    largest_residual: f64,
    /// The last time the mass estimate was more than 1 % off, s.
    settle: f64,
}

/// Runs `seconds` of exciting torques on the reference arm carrying `payload` kg at its tip,
/// with the given friction, and returns the estimate.
fn identify(payload: f64, coulomb: &[f64], viscous: &[f64], seconds: f64) -> Outcome {
    let model = Chain::from_file("models/scara.urdf", None).unwrap();
    let b = model.tip.body.unwrap();
    let p = model.tip.offset.translation.vector;
    let mut truth = model.clone();
    truth.bodies[b] = with_point_mass(&model.bodies[b], payload, p);
    let n = model.dof();
    let mut plant = Rk4 {
        data: ModelData::new(&truth),
        chain: truth,
        coulomb: coulomb.to_vec(),
        viscous: viscous.to_vec(),
    };
    let mut est = PayloadEstimator::new(&model, IdentifyOptions::default()).unwrap();
    let mut data = ModelData::new(&model);
    let mut q = vec![0.4, 1.2];
    let mut qd = vec![0.0; n];
    let mut tau = vec![0.0; n];
    let steps = (seconds / DT).round() as usize;
    let (mut worst_prediction, mut largest_residual, mut settle) = (0.0f64, 0.0f64, 0.0);
    for k in 0..=steps {
        data.update(&model, &q, &qd);
        est.update(&model, &data, &qd, &tau, DT);
        let t = k as f64 * DT;
        // Two incommensurate tones per joint, within the limits (2 and 1 N·m).
        tau[0] = 0.9 * (2.1 * t).sin() + 0.6 * (5.3 * t + 0.4).sin();
        tau[1] = 0.45 * (3.7 * t + 1.0).sin() + 0.3 * (7.9 * t).sin();
        plant.step(&mut q, &mut qd, &tau);
        // The residual the true change predicts against the one the observer sees.
        let mut e = est.estimate();
        e.mass = payload;
        e.first_moment = p * payload;
        e.inertia_origin = payload * (Matrix3::identity() * p.norm_squared() - p * p.transpose());
        e.coulomb[..n].copy_from_slice(coulomb);
        e.viscous[..n].copy_from_slice(viscous);
        let pr = est.predicted_residual(&e);
        for i in 0..n {
            worst_prediction = worst_prediction.max((pr[i] - est.residual()[i]).abs());
            largest_residual = largest_residual.max(est.residual()[i].abs());
        }
        if (est.estimate().mass - payload).abs() > 0.01 * payload {
            settle = t;
        }
    }
    let e = est.estimate();
    Outcome {
        mass: e.mass,
        first_moment: e.first_moment,
        izz: e.inertia_origin[(2, 2)],
        coulomb: e.coulomb[..n].to_vec(),
        viscous: e.viscous[..n].to_vec(),
        true_dh: p * payload,
        true_dizz: payload * (p.x * p.x + p.y * p.y),
        worst_prediction,
        largest_residual,
        settle,
    }
}

fn report(label: &str, o: &Outcome) {
    eprintln!(
        "{label}: mass {:.5} kg, h {:?} kg·m (true {:?}), Izz {:.6} kg·m² (true {:.6}), \
         Coulomb {:?}, viscous {:?}; within 1 % from t = {:.3} s; residual predicted within \
         {:.2e} N·m of {:.3} N·m",
        o.mass,
        o.first_moment.as_slice(),
        o.true_dh.as_slice(),
        o.izz,
        o.true_dizz,
        o.coulomb,
        o.viscous,
        o.settle,
        o.worst_prediction,
        o.largest_residual
    );
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Measured: mass 0.49994 kg (−0.012 %), h 0.149999 kg·m, Izz 0.044999 kg·m², the mass within
/// 1 % from t = 0.307 s; the true change predicts the observer's residual within 2.5e-3 N·m
/// (of 7.0 N·m).
#[test]
fn a_payload_alone_is_identified_within_a_tenth_of_a_per_cent_in_three_seconds() {
    let o = identify(0.5, &[0.0, 0.0], &[0.0, 0.0], 3.0);
    report("payload alone", &o);
    let dh = (o.first_moment - o.true_dh).xy().norm() / o.true_dh.xy().norm();
    assert!(
        rel(o.mass, 0.5) < 5e-4,
        "mass off by {:.4} %",
        100.0 * rel(o.mass, 0.5)
    );
    assert!(dh < 5e-4, "first moment off by {:.4} %", 100.0 * dh);
    assert!(
        rel(o.izz, o.true_dizz) < 5e-4,
        "inertia off by {:.4} %",
        100.0 * rel(o.izz, o.true_dizz)
    );
    assert!(
        o.coulomb.iter().chain(&o.viscous).all(|f| *f < 1e-4),
        "friction seen where there is none: {:?} {:?}",
        o.coulomb,
        o.viscous
    );
    assert!(
        o.settle < 1.0,
        "the mass within 1 % only from t = {:.3} s",
        o.settle
    );
    assert!(
        o.worst_prediction < 3e-3,
        "the regressor observer predicts the residual within {:.2e} N·m of {:.3}",
        o.worst_prediction,
        o.largest_residual
    );
}

/// Measured: mass 0.50120 kg (+0.24 %), h 0.15012 kg·m, Izz 0.045045 kg·m², Coulomb 0.30008 /
/// 0.09996 N·m, viscous 0.04993 / 0.02002 N·m·s, the mass within 1 % from t = 0.653 s:
/// friction is not taken for the payload.
#[test]
fn payload_and_friction_are_told_apart() {
    let fc = [0.3, 0.1];
    let fv = [0.05, 0.02];
    let o = identify(0.5, &fc, &fv, 3.0);
    report("payload and friction", &o);
    let dh = (o.first_moment - o.true_dh).xy().norm() / o.true_dh.xy().norm();
    assert!(
        rel(o.mass, 0.5) < 5e-3,
        "mass off by {:.3} %",
        100.0 * rel(o.mass, 0.5)
    );
    assert!(dh < 2e-3, "first moment off by {:.3} %", 100.0 * dh);
    assert!(
        rel(o.izz, o.true_dizz) < 2e-3,
        "inertia off by {:.3} %",
        100.0 * rel(o.izz, o.true_dizz)
    );
    for i in 0..2 {
        assert!(
            rel(o.coulomb[i], fc[i]) < 1e-3,
            "joint {} Coulomb {} for {}",
            i + 1,
            o.coulomb[i],
            fc[i]
        );
        assert!(
            rel(o.viscous[i], fv[i]) < 3e-3,
            "joint {} viscous {} for {}",
            i + 1,
            o.viscous[i],
            fv[i]
        );
    }
}

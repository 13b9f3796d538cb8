//! A reference plant: the analytic model integrated with classical RK4, no friction.

use nalgebra::DVector;

use super::{clamp_torques, Plant, PlantError};
use crate::model::{kinematics, Chain, ModelData};

/// RK4 integration of `M(θ) θ̈ + b(θ, θ̇) = τ` with `substeps` steps per control period.
pub struct AnalyticPlant {
    chain: Chain,
    data: ModelData,
    names: Vec<String>,
    limits: Vec<f64>,
    period: f64,
    substeps: usize,
    t: f64,
    q: Vec<f64>,
    qd: Vec<f64>,
    cmd: Vec<f64>,
    applied: Vec<f64>,
    acc: DVector<f64>,
    tip: [f64; 3],
    yaw: f64,
}

impl AnalyticPlant {
    /// The plant of `chain`, integrated by RK4 in `substeps` steps (at least 1) per
    /// `control_period` (s).
    pub fn new(chain: Chain, control_period: f64, substeps: usize) -> Self {
        let n = chain.dof();
        AnalyticPlant {
            data: ModelData::new(&chain),
            names: chain.joints.iter().map(|j| j.name.clone()).collect(),
            limits: chain.effort_limits(),
            chain,
            period: control_period,
            substeps: substeps.max(1),
            t: 0.0,
            q: vec![0.0; n],
            qd: vec![0.0; n],
            cmd: vec![0.0; n],
            applied: vec![0.0; n],
            acc: DVector::zeros(n),
            tip: [0.0; 3],
            yaw: 0.0,
        }
    }

    fn update_tip(&mut self) {
        kinematics::forward_kinematics(&self.chain, &mut self.data, &self.q);
        self.tip = [self.data.tip.x, self.data.tip.y, self.data.tip.z];
        self.yaw = kinematics::yaw_of(&self.data.tip_pose.rotation);
    }

    /// θ̈ = M⁻¹ (τ − b).
    fn accel(&mut self, q: &[f64], qd: &[f64], out: &mut [f64]) {
        self.data.update(&self.chain, q, qd);
        for (i, a) in self.acc.iter_mut().enumerate() {
            *a = self.applied[i] - self.data.bias[i];
        }
        let chol = self
            .data
            .mass
            .clone()
            .cholesky()
            .expect("mass matrix is positive definite");
        chol.solve_mut(&mut self.acc);
        out.copy_from_slice(self.acc.as_slice());
    }
}

impl Plant for AnalyticPlant {
    fn dof(&self) -> usize {
        self.q.len()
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
        self.q.copy_from_slice(q);
        self.qd.copy_from_slice(qd);
        self.t = 0.0;
        self.cmd.fill(0.0);
        self.applied.fill(0.0);
        self.update_tip();
        Ok(())
    }
    fn step(&mut self, tau: &[f64]) {
        self.cmd.copy_from_slice(tau);
        clamp_torques(tau, &self.limits, &mut self.applied);
        let n = self.dof();
        let h = self.period / self.substeps as f64;
        let (mut k1, mut k2, mut k3, mut k4) =
            (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let (mut qt, mut vt) = (vec![0.0; n], vec![0.0; n]);
        for _ in 0..self.substeps {
            let (q0, v0) = (self.q.clone(), self.qd.clone());
            self.accel(&q0, &v0, &mut k1);
            for i in 0..n {
                qt[i] = q0[i] + 0.5 * h * v0[i];
                vt[i] = v0[i] + 0.5 * h * k1[i];
            }
            let v1 = vt.clone();
            self.accel(&qt.clone(), &v1, &mut k2);
            for i in 0..n {
                qt[i] = q0[i] + 0.5 * h * v1[i];
                vt[i] = v0[i] + 0.5 * h * k2[i];
            }
            let v2 = vt.clone();
            self.accel(&qt.clone(), &v2, &mut k3);
            for i in 0..n {
                qt[i] = q0[i] + h * v2[i];
                vt[i] = v0[i] + h * k3[i];
            }
            let v3 = vt.clone();
            self.accel(&qt.clone(), &v3, &mut k4);
            for i in 0..n {
                self.q[i] = q0[i] + h / 6.0 * (v0[i] + 2.0 * v1[i] + 2.0 * v2[i] + v3[i]);
                self.qd[i] = v0[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        self.t += self.period;
        self.update_tip();
    }
    fn time(&self) -> f64 {
        self.t
    }
    fn q(&self) -> &[f64] {
        &self.q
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
        self.tip
    }
    fn tip_yaw(&self) -> f64 {
        self.yaw
    }
    fn link_poses(&self, out: &mut Vec<([f64; 3], [f64; 4])>) {
        out.clear();
    }
}

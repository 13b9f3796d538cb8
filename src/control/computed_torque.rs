//! The paper's conventional baseline (method §4, last paragraph): task-space computed torque
//! on the time-parameterised plan, each joint clipped to its limit.
//!
//! The controller outputs the torque it wants; the clip to each joint's limit is the
//! actuator's, applied by the plant at its boundary (the same effort limits). That way the
//! recordings show what the paper's gain claim is about: the commanded and the real torque
//! part further as the gains rise.

use std::sync::Arc;

use nalgebra::DMatrix;

use super::{ControlError, Controller, ControllerContext, Internals, Phase, MAX_N};
use crate::model::{Chain, ModelData, ModelError};
use crate::path::{PathDynamics, PathMap};
use crate::plan::Plan;

/// Gains: `q̈_c = q̈_d + K_v (q̇_d − q̇) + K_p (q_d − q)`.
///
/// `#[non_exhaustive]`: outside the crate, start from `ComputedTorqueGains::from_omega(omega)` and set the
/// fields you need.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct ComputedTorqueGains {
    pub kp: f64,
    pub kv: f64,
}

impl ComputedTorqueGains {
    /// A double pole at −ω: `K_p = ω²`, `K_v = 2ω`.
    pub fn from_omega(omega: f64) -> Self {
        ComputedTorqueGains {
            kp: omega * omega,
            kv: 2.0 * omega,
        }
    }
}

/// Task-space computed torque, `τ = M J2⁻¹ (q̈_c − J̇2 θ̇) + b` (clipped per joint by the
/// actuator).
pub struct ComputedTorque {
    name: String,
    chain: Chain,
    data: ModelData,
    path: Arc<dyn PathMap>,
    plan: Arc<Plan>,
    dynm: PathDynamics,
    gains: ComputedTorqueGains,
    limits: Vec<f64>,
    n: usize,
    j1: DMatrix<f64>,
    j2_inv: DMatrix<f64>,
    s_prev: f64,
}

impl ComputedTorque {
    /// Builds the baseline from its context ([`ControllerContext`]) with `gains`; `name` is the
    /// scenario's name for it.
    pub fn new(
        name: &str,
        ctx: &ControllerContext,
        gains: ComputedTorqueGains,
    ) -> Result<Self, ModelError> {
        let chain = ctx.chain();
        let n = chain.dof();
        Ok(ComputedTorque {
            name: name.to_string(),
            data: ModelData::new(&chain),
            limits: chain.effort_limits(),
            chain,
            path: ctx.path.clone(),
            plan: ctx.plan.clone(),
            dynm: PathDynamics::new(n),
            gains,
            n,
            j1: DMatrix::zeros(n, n),
            j2_inv: DMatrix::zeros(n, n),
            s_prev: ctx.path.s_range().0,
        })
    }
}

impl Controller for ComputedTorque {
    fn name(&self) -> &str {
        &self.name
    }
    fn kind(&self) -> &'static str {
        "computed-torque"
    }
    fn reset(&mut self) {
        self.s_prev = self.path.s_range().0;
    }
    fn step(
        &mut self,
        t: f64,
        q: &[f64],
        qd: &[f64],
        tau: &mut [f64],
        out: &mut Internals,
    ) -> Result<(), ControlError> {
        let n = self.n;
        self.data.update(&self.chain, q, qd);
        // The desired task motion from the plan's time parameterisation.
        let (s_d, sd_d, sdd_d) = self.plan.at_time(t);
        let mut p = [0.0; MAX_N];
        p[..n - 1].copy_from_slice(self.path.x_d());
        p[n - 1] = s_d;
        let mut pd = [0.0; MAX_N];
        pd[n - 1] = sd_d;
        let mut q_d = [0.0; MAX_N];
        self.path.point(&p[..n], &mut q_d[..n]);
        self.path.jacobian(&p[..n], &mut self.j1);
        let mut bias1 = [0.0; MAX_N];
        self.path.bias(&p[..n], &pd[..n], &mut bias1[..n]);
        // q̈_c − J̇2θ̇ in task space.
        let mut a = [0.0; MAX_N];
        for r in 0..n {
            let qd_d = self.j1[(r, n - 1)] * sd_d;
            let qdd_d = self.j1[(r, n - 1)] * sdd_d + bias1[r];
            let mut v = 0.0;
            for c in 0..n {
                v += self.data.jacobian[(r, c)] * qd[c];
            }
            // The task error; the tool yaw's (n = 4) on its copy nearest 0.
            let mut err = q_d[r] - self.data.task(r);
            if r == 3 {
                err -= std::f64::consts::TAU * (err / std::f64::consts::TAU).round();
            }
            a[r] =
                qdd_d + self.gains.kv * (qd_d - v) + self.gains.kp * err - self.data.task_bias(r);
        }
        for r in 0..n {
            for c in 0..n {
                self.j2_inv[(r, c)] = self.data.jacobian[(r, c)];
            }
        }
        if !crate::path::dynamics::invert_in_place(&mut self.j2_inv) {
            return Err(ControlError::Dynamics(
                crate::path::DynamicsError::KinematicSingularity { det: 0.0 },
            ));
        }
        let mut qdd = [0.0; MAX_N];
        for r in 0..n {
            for c in 0..n {
                qdd[r] += self.j2_inv[(r, c)] * a[c];
            }
        }
        for i in 0..n {
            let mut t = self.data.bias[i];
            for k in 0..n {
                t += self.data.mass[(i, k)] * qdd[k];
            }
            if !t.is_finite() {
                return Err(ControlError::NonFinite);
            }
            tau[i] = t;
        }
        // Its own path-coordinate measurement, for progress and recording.
        let measured = super::measure_on_path(
            &mut self.dynm,
            self.path.as_ref(),
            &self.plan,
            &self.data,
            qd,
            &mut self.s_prev,
            &self.limits,
        )?;
        *out = Internals {
            sdd_c: sdd_d,
            sdd_a: sdd_d,
            phase: if t >= self.plan.duration {
                Phase::Terminal
            } else {
                Phase::Tracking
            },
            s_ref: s_d,
            ..measured
        };
        Ok(())
    }
}

//! The arm along the path: inverse kinematics by continuation and the coefficients
//! `a(s), b(s), c(s)` of method §3, from the shared path-coordinate dynamics.

use nalgebra::{Matrix3, Vector3};

use super::constraints::{Coefficients, MAX_DOF};
use super::PlanError;
use crate::model::{kinematics, rnea, Chain, ModelData};
use crate::path::{DynamicsError, PathDynamics, PathMap};

/// The arm on the path at one s.
#[derive(Debug, Clone, Copy, Default)]
pub struct Sample {
    pub s: f64,
    /// Joint positions `θ(s)`.
    pub theta: [f64; MAX_DOF],
    /// `θ'(s) = ∂θ/∂s`.
    pub dtheta: [f64; MAX_DOF],
    pub coef: Coefficients,
    /// Beyond the method (its §3 leaves the singular points to the reader): at a zero-inertia
    /// point of joint i on the velocity curve, the only path acceleration
    /// that keeps joint i within its limit on both sides:
    /// `u* = −(b_i' x* + c_i') / (a_i' + 2 b_i)` (from d/ds of `a_i u + b_i x + c_i = τ_lim`
    /// at `a_i = 0`).
    pub slope: Option<f64>,
    /// `det J2 / ‖J2‖_F^n` of the task Jacobian: near 0 at a kinematic singularity.
    pub conditioning: f64,
}

/// Evaluates [`Sample`]s of one chain along one path; holds its own buffers.
pub struct Sampler<'a> {
    pub chain: &'a Chain,
    pub path: &'a dyn PathMap,
    data: ModelData,
    dynm: PathDynamics,
    zeros: [f64; MAX_DOF],
    unit_limits: [f64; MAX_DOF],
    n: usize,
}

impl<'a> Sampler<'a> {
    pub fn new(chain: &'a Chain, path: &'a dyn PathMap) -> Result<Self, PlanError> {
        let n = chain.dof();
        if path.dim() != n || n > MAX_DOF {
            return Err(PlanError::Dimension {
                path: path.dim(),
                dof: n,
            });
        }
        Ok(Sampler {
            chain,
            path,
            data: ModelData::new(chain),
            dynm: PathDynamics::new(n),
            zeros: [0.0; MAX_DOF],
            unit_limits: [1.0; MAX_DOF],
            n,
        })
    }

    /// Joint positions putting the tip at task point `target` (first n tip coordinates),
    /// by damped Newton iterations from `seed`.
    pub fn inverse_kinematics(
        &mut self,
        target: &[f64],
        seed: &[f64],
        s: f64,
    ) -> Result<[f64; MAX_DOF], PlanError> {
        let n = self.n;
        let mut q = [0.0; MAX_DOF];
        q[..n].copy_from_slice(&seed[..n]);
        let mut best = f64::INFINITY;
        for _ in 0..200 {
            kinematics::tip_and_jacobian(self.chain, &mut self.data, &q[..n]);
            let mut e = Vector3::zeros();
            for r in 0..n {
                e[r] = target[r] - self.data.tip[r];
            }
            let err = e.norm();
            if !err.is_finite() {
                break;
            }
            best = best.min(err);
            if err < 1e-13 {
                return Ok(q);
            }
            // Damped least squares on the n task rows: Δ = Jᵀ (J Jᵀ + μ² I)⁻¹ e.
            let mut jj = Matrix3::identity();
            let mut jt = Matrix3::zeros();
            for r in 0..n {
                for c in 0..n {
                    jt[(c, r)] = self.data.jacobian[(r, c)];
                }
            }
            let j = jt.transpose();
            let mu2 = (1e-6 * err).powi(2).max(1e-30);
            let jjt = j * jt;
            for r in 0..n {
                for c in 0..n {
                    jj[(r, c)] = jjt[(r, c)] + if r == c { mu2 } else { 0.0 };
                }
            }
            let Some(inv) = jj.try_inverse() else { break };
            let mut d = jt * (inv * e);
            for k in n..3 {
                d[k] = 0.0;
            }
            let norm = d.norm();
            if norm > 0.3 {
                d *= 0.3 / norm;
            }
            for k in 0..n {
                q[k] += d[k];
            }
        }
        if best < 1e-10 {
            return Ok(q);
        }
        Err(PlanError::Workspace {
            s,
            point: target[..n].to_vec(),
            miss: best,
        })
    }

    /// The arm at s on the desired path, solving θ from `seed` (the neighbour's θ).
    pub fn sample(&mut self, s: f64, seed: &[f64]) -> Result<Sample, PlanError> {
        let n = self.n;
        let mut target = [0.0; MAX_DOF];
        self.path.desired_point(s, &mut target[..n]);
        let theta = self.inverse_kinematics(&target, seed, s)?;
        for (i, j) in self.chain.joints.iter().enumerate() {
            if theta[i] < j.lower - 1e-9 || theta[i] > j.upper + 1e-9 {
                return Err(PlanError::JointLimit {
                    joint: j.name.clone(),
                    s,
                    value: theta[i],
                    lower: j.lower,
                    upper: j.upper,
                });
            }
        }
        self.sample_at(s, &theta)
    }

    /// Coefficients at a known on-path configuration θ(s).
    pub fn sample_at(&mut self, s: f64, theta: &[f64; MAX_DOF]) -> Result<Sample, PlanError> {
        let n = self.n;
        let mut p = [0.0; MAX_DOF];
        p[..n - 1].copy_from_slice(self.path.x_d());
        p[n - 1] = s;
        let map = |e: DynamicsError| match e {
            DynamicsError::KinematicSingularity { det } => PlanError::Singularity { s, det },
            _ => PlanError::PathSingular { s },
        };
        // At ṡ = 0: M̃ and the gravity term c = b̃.
        self.data.update(self.chain, &theta[..n], &self.zeros[..n]);
        self.dynm
            .update_at(
                self.path,
                &p[..n],
                &self.data,
                &self.zeros[..n],
                &self.unit_limits[..n],
            )
            .map_err(map)?;
        let mut j2 = nalgebra::DMatrix::<f64>::zeros(n, n);
        for r in 0..n {
            for c in 0..n {
                j2[(r, c)] = self.data.jacobian[(r, c)];
            }
        }
        let mut out = Sample {
            s,
            theta: *theta,
            conditioning: crate::path::dynamics::relative_det(&j2),
            ..Default::default()
        };
        out.coef.n = n;
        for i in 0..n {
            out.coef.a[i] = self.dynm.m_tilde[(i, n - 1)];
            out.coef.c[i] = self.dynm.b_tilde[i];
        }
        self.dynm.h_s(&mut out.dtheta[..n]);
        // At ṡ = 1 (θ̇ = θ'): b = b̃(1) − c. Kinematics and M are unchanged.
        rnea::bias(self.chain, &mut self.data, &out.dtheta[..n]);
        self.dynm
            .update_at(
                self.path,
                &p[..n],
                &self.data,
                &out.dtheta[..n],
                &self.unit_limits[..n],
            )
            .map_err(map)?;
        for i in 0..n {
            out.coef.b[i] = self.dynm.b_tilde[i] - out.coef.c[i];
        }
        let finite = out.coef.a[..n]
            .iter()
            .chain(&out.coef.b[..n])
            .chain(&out.coef.c[..n])
            .all(|v| v.is_finite());
        if !finite {
            return Err(PlanError::NonFinite {
                s,
                what: "path dynamics coefficients".into(),
            });
        }
        Ok(out)
    }

    /// The seed for the next sample at distance `ds`: `θ + θ' ds`.
    pub fn predict(sample: &Sample, ds: f64) -> [f64; MAX_DOF] {
        let mut q = sample.theta;
        for k in 0..MAX_DOF {
            q[k] += sample.dtheta[k] * ds;
        }
        q
    }
}

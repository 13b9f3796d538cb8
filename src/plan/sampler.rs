//! The arm along the path: inverse kinematics by continuation and the coefficients
//! `a(s), b(s), c(s)` of method §3, from the shared path-coordinate dynamics.

use super::constraints::{Coefficients, MAX_DOF};
use super::PlanError;
use crate::model::{ik, Chain, ModelData};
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
            unit_limits: [1.0; MAX_DOF],
            n,
        })
    }

    /// Joint positions putting the tip at task point `target` (first n tip coordinates),
    /// by damped least squares from `seed` ([`crate::model::ik::damped_least_squares`]).
    pub fn inverse_kinematics(
        &mut self,
        target: &[f64],
        seed: &[f64],
        s: f64,
    ) -> Result<[f64; MAX_DOF], PlanError> {
        let n = self.n;
        let mut q = [0.0; MAX_DOF];
        q[..n].copy_from_slice(&seed[..n]);
        match ik::damped_least_squares(self.chain, &mut self.data, &target[..n], &mut q[..n]) {
            Ok(()) => Ok(q),
            Err(m) => Err(PlanError::Workspace {
                s,
                point: target[..n].to_vec(),
                miss: m.miss,
            }),
        }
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
        let map = |e: DynamicsError| match e {
            DynamicsError::KinematicSingularity { det } => PlanError::Singularity { s, det },
            _ => PlanError::PathSingular { s },
        };
        // At ṡ = 0: M̃, the gravity term c = b̃, and θ'.
        let mut dtheta = [0.0; MAX_DOF];
        self.dynm
            .on_path_at_rest(
                self.path,
                self.chain,
                &mut self.data,
                &theta[..n],
                s,
                &self.unit_limits[..n],
                &mut dtheta[..n],
            )
            .map_err(map)?;
        let mut out = Sample {
            s,
            theta: *theta,
            dtheta,
            conditioning: self.dynm.j2_det,
            ..Default::default()
        };
        out.coef.n = n;
        for i in 0..n {
            out.coef.a[i] = self.dynm.m_tilde[(i, n - 1)];
            out.coef.c[i] = self.dynm.b_tilde[i];
        }
        // At ṡ = 1 (θ̇ = θ'): b = b̃(1) − c. Kinematics and M are unchanged.
        self.dynm
            .on_path_at_unit_speed(
                self.path,
                self.chain,
                &mut self.data,
                &dtheta[..n],
                &self.unit_limits[..n],
                None,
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

//! The arm along the path: inverse kinematics by continuation and the coefficients
//! `a(s), b(s), c(s)` of method §3, from the shared path-coordinate dynamics.

use std::collections::HashMap;
use std::hash::BuildHasherDefault;

use fnv::FnvHasher;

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

/// A map keyed by the bits of an `s`, hashed with FNV (the keys are few bytes, and not chosen
/// by an adversary).
pub(crate) type ByS<V> = HashMap<u64, V, BuildHasherDefault<FnvHasher>>;

/// One remembered sample: the IK seed it was solved from, and the sample.
#[derive(Clone, Copy)]
struct Remembered {
    seed: [f64; MAX_DOF],
    sample: Sample,
}

/// Whether two joint vectors are the same bits on their first n entries.
pub(crate) fn same_bits(a: &[f64], b: &[f64], n: usize) -> bool {
    a[..n]
        .iter()
        .zip(&b[..n])
        .all(|(x, y)| x.to_bits() == y.to_bits())
}

/// Evaluates [`Sample`]s of one chain along one path; holds its own buffers.
pub struct Sampler<'a> {
    pub chain: &'a Chain,
    pub path: &'a dyn PathMap,
    data: ModelData,
    dynm: PathDynamics,
    unit_limits: [f64; MAX_DOF],
    n: usize,
    /// The samples taken so far, by s ([`Sampler::remembering`]; `None`: none kept).
    memo: Option<ByS<Remembered>>,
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
            memo: None,
        })
    }

    /// A sampler that remembers every sample it takes, by s, for the adaptive planner's
    /// rounds: a sample asked for again at the same s from the same seed is the one it took
    /// (no inverse kinematics), and one whose inverse kinematics lands on the same `θ` bits from
    /// another seed keeps its coefficients (no dynamics). [`sample`](Self::sample) is a pure
    /// function of `(s, seed)` and [`sample_at`](Self::sample_at) of `(s, θ)`, so its answers
    /// are bit for bit those of a sampler that remembers nothing.
    pub(crate) fn remembering(chain: &'a Chain, path: &'a dyn PathMap) -> Result<Self, PlanError> {
        let mut s = Self::new(chain, path)?;
        s.memo = Some(ByS::default());
        Ok(s)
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
        let known = self
            .memo
            .as_ref()
            .and_then(|m| m.get(&s.to_bits()))
            .copied();
        if let Some(k) = known.filter(|k| same_bits(&k.seed, seed, n)) {
            return Ok(k.sample);
        }
        let theta = self.theta_at(s, seed)?;
        let sample = match known.filter(|k| same_bits(&k.sample.theta, &theta, MAX_DOF)) {
            Some(k) => k.sample,
            None => self.sample_at(s, &theta)?,
        };
        if let Some(m) = &mut self.memo {
            let mut remembered = Remembered {
                seed: [0.0; MAX_DOF],
                sample,
            };
            remembered.seed[..n].copy_from_slice(&seed[..n]);
            m.insert(s.to_bits(), remembered);
        }
        Ok(sample)
    }

    /// `θ(s)` on the desired path, solved from `seed`, within the joint limits (the inverse
    /// kinematics of [`sample`](Self::sample) without the dynamics).
    pub(crate) fn theta_at(&mut self, s: f64, seed: &[f64]) -> Result<[f64; MAX_DOF], PlanError> {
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
        Ok(theta)
    }

    /// `θ'(s)` at a known on-path configuration `θ(s)`: the [`Sample::dtheta`] of
    /// [`sample_at`](Self::sample_at), without the coefficients.
    pub(crate) fn dtheta_at(
        &mut self,
        s: f64,
        theta: &[f64; MAX_DOF],
    ) -> Result<[f64; MAX_DOF], PlanError> {
        let n = self.n;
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
            .map_err(|e| dynamics_error(e, s))?;
        Ok(dtheta)
    }

    /// Coefficients at a known on-path configuration θ(s).
    pub fn sample_at(&mut self, s: f64, theta: &[f64; MAX_DOF]) -> Result<Sample, PlanError> {
        let n = self.n;
        let map = |e: DynamicsError| dynamics_error(e, s);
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
        predict(&sample.theta, &sample.dtheta, ds)
    }
}

/// `θ + θ' ds`, the seed [`Sampler::predict`] gives.
pub(crate) fn predict(theta: &[f64; MAX_DOF], dtheta: &[f64; MAX_DOF], ds: f64) -> [f64; MAX_DOF] {
    let mut q = *theta;
    for k in 0..MAX_DOF {
        q[k] += dtheta[k] * ds;
    }
    q
}

fn dynamics_error(e: DynamicsError, s: f64) -> PlanError {
    match e {
        DynamicsError::KinematicSingularity { det } => PlanError::Singularity { s, det },
        _ => PlanError::PathSingular { s },
    }
}

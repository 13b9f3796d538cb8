//! The arm along the path: inverse kinematics by continuation and the coefficients
//! `a(s), b(s), c(s)` of method §3, from the shared path-coordinate dynamics.

use std::collections::HashMap;
use std::hash::BuildHasherDefault;

use fnv::FnvHasher;

use super::constraints::{Coefficients, MAX_DOF};
use super::PlanError;
use nalgebra::{Const, DMatrix, DimMin, SMatrix, SVector};

use crate::model::{ik, kinematics, rnea, Chain, ModelData};
use crate::path::dynamics::{relative_det, SINGULAR_DET};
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
    /// `J1`'s buffer for [`derivatives_at`](Self::derivatives_at).
    j1: DMatrix<f64>,
    /// `J̇1 ṗ` at `ṗ = e_s` beside `j1`.
    j1dot: [f64; MAX_DOF],
    /// The bits of the s on the desired path whose `J1` and `J̇1 e_s` are in `j1`, `j1dot`, if
    /// any ([`theta_on_path`](Self::theta_on_path) leaves them there).
    path_terms: Option<u64>,
    n: usize,
    /// The samples taken so far, by s ([`Sampler::remembering`]; `None`: none kept).
    memo: Option<ByS<Remembered>>,
    /// The `θ` at which `data` holds the frames and `J2`
    /// ([`kinematics::tip_and_jacobian`]'s), if any: left there by the inverse kinematics'
    /// last evaluation or by a step below, so that the next step at that `θ` does not place
    /// them again (the same bits).
    placed: Option<[f64; MAX_DOF]>,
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
            j1: DMatrix::zeros(n, n),
            j1dot: [0.0; MAX_DOF],
            path_terms: None,
            n,
            memo: None,
            placed: None,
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
        self.placed = None;
        match ik::damped_least_squares_placed(self.chain, &mut self.data, &target[..n], &mut q[..n])
        {
            Ok(placed) => {
                if placed {
                    self.placed = Some(q);
                }
                Ok(q)
            }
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
        self.solve_within_limits(&target, seed, s)
    }

    /// [`theta_at`](Self::theta_at), with the path's `J1` and `J̇1 e_s` at s evaluated together
    /// with its point ([`PathMap::on_path`]: the curve's frame once) and kept for
    /// [`derivatives_at`](Self::derivatives_at) at s.
    pub(crate) fn theta_on_path(
        &mut self,
        s: f64,
        seed: &[f64],
    ) -> Result<[f64; MAX_DOF], PlanError> {
        let n = self.n;
        let mut target = [0.0; MAX_DOF];
        self.path
            .on_path(s, &mut target[..n], &mut self.j1, &mut self.j1dot[..n]);
        self.path_terms = Some(s.to_bits());
        self.solve_within_limits(&target, seed, s)
    }

    /// The inverse kinematics of `target` from `seed`, refused outside the joint limits.
    fn solve_within_limits(
        &mut self,
        target: &[f64; MAX_DOF],
        seed: &[f64],
        s: f64,
    ) -> Result<[f64; MAX_DOF], PlanError> {
        let theta = self.inverse_kinematics(target, seed, s)?;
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

    /// `θ'(s)` and `θ''(s)` at a known on-path configuration `θ(s)`, exactly (not by
    /// differences), from the path map's and the arm's analytic derivatives on the smooth piece
    /// that holds s: with `p = (x_d, s)`, `ṗ = e_s`, `θ' = J2⁻¹ J1 e_s` and
    /// `θ'' = J2⁻¹ (J̇1 ṗ − J̇2 θ')` (from `J2 θ̇ = J1 ṗ` differentiated at `p̈ = 0`). No mass
    /// matrix, no coefficients: the verification replay's derivatives.
    pub(crate) fn derivatives_at(
        &mut self,
        s: f64,
        theta: &[f64; MAX_DOF],
    ) -> Result<([f64; MAX_DOF], [f64; MAX_DOF]), PlanError> {
        let n = self.n;
        self.place(theta);
        let (dtheta, ddtheta) = if n <= 3 {
            self.derivatives_in::<3>(s)?
        } else {
            self.derivatives_in::<4>(s)?
        };
        let finite = dtheta[..n]
            .iter()
            .chain(&ddtheta[..n])
            .all(|v| v.is_finite());
        if !finite {
            return Err(PlanError::NonFinite {
                s,
                what: "the replay's derivatives of θ(s)".into(),
            });
        }
        Ok((dtheta, ddtheta))
    }

    /// [`derivatives_at`](Self::derivatives_at)'s solves on D × D matrices (D = 3 for n ≤ 3,
    /// their bits as before the fourth coordinate; 4 for n = 4), the frames at θ in place.
    fn derivatives_in<const D: usize>(
        &mut self,
        s: f64,
    ) -> Result<([f64; MAX_DOF], [f64; MAX_DOF]), PlanError>
    where
        Const<D>: DimMin<Const<D>, Output = Const<D>>,
    {
        let n = self.n;
        // J2 on the n task rows, padded to D × D with the identity.
        let mut j2 = SMatrix::<f64, D, D>::identity();
        for r in 0..n {
            for c in 0..n {
                j2[(r, c)] = self.data.jacobian[(r, c)];
            }
        }
        let norm = j2.view((0, 0), (n, n)).norm();
        let det = if norm > 0.0 {
            j2.determinant() / norm.powi(n as i32)
        } else {
            0.0
        };
        if det.abs() < SINGULAR_DET || !det.is_finite() {
            return Err(PlanError::Singularity { s, det });
        }
        let lu = j2.lu();
        if self.path_terms != Some(s.to_bits()) {
            let mut p = [0.0; MAX_DOF];
            p[..n - 1].copy_from_slice(&self.path.x_d()[..n - 1]);
            p[n - 1] = s;
            self.path.jacobian(&p[..n], &mut self.j1);
            let mut pd = [0.0; MAX_DOF];
            pd[n - 1] = 1.0;
            self.path.bias(&p[..n], &pd[..n], &mut self.j1dot[..n]);
            self.path_terms = Some(s.to_bits());
        }
        if relative_det(&self.j1).abs() < SINGULAR_DET {
            return Err(PlanError::PathSingular { s });
        }
        let mut rhs = SVector::<f64, D>::zeros();
        for r in 0..n {
            rhs[r] = self.j1[(r, n - 1)];
        }
        let d1 = lu.solve(&rhs).ok_or(PlanError::Singularity { s, det })?;
        let mut dtheta = [0.0; MAX_DOF];
        dtheta[..n].copy_from_slice(&d1.as_slice()[..n]);
        let jdot = rnea::tip_bias_acceleration(self.chain, &mut self.data, &dtheta[..n]);
        let mut rhs = SVector::<f64, D>::zeros();
        for r in 0..n {
            rhs[r] = self.j1dot[r]
                - if r < 3 {
                    jdot[r]
                } else {
                    self.data.jdot_qdot_yaw
                };
        }
        let d2 = lu.solve(&rhs).ok_or(PlanError::Singularity { s, det })?;
        let mut ddtheta = [0.0; MAX_DOF];
        ddtheta[..n].copy_from_slice(&d2.as_slice()[..n]);
        Ok((dtheta, ddtheta))
    }

    /// Whether `data` holds the frames and `J2` at `theta`.
    fn is_placed(&self, theta: &[f64; MAX_DOF]) -> bool {
        self.placed
            .as_ref()
            .is_some_and(|p| same_bits(p, theta, self.n))
    }

    /// The frames and `J2` at `theta` in `data` (placed only where they are not there yet).
    fn place(&mut self, theta: &[f64; MAX_DOF]) {
        if !self.is_placed(theta) {
            kinematics::tip_and_jacobian(self.chain, &mut self.data, &theta[..self.n]);
            self.placed = Some(*theta);
        }
    }

    /// Newton–Euler inverse dynamics `τ(θ, θ̇, θ̈)` with gravity at an on-path `theta`: the
    /// forward kinematics there first, its frames skipped where `data` holds them already (the
    /// replay's point just solved); the same bits as forward kinematics and
    /// [`rnea::inverse_dynamics`] on fresh buffers.
    pub(crate) fn torque_at(
        &mut self,
        theta: &[f64; MAX_DOF],
        qd: &[f64],
        qdd: &[f64],
    ) -> [f64; MAX_DOF] {
        let n = self.n;
        if self.is_placed(theta) {
            kinematics::place_masses(self.chain, &mut self.data);
        } else {
            kinematics::forward_kinematics(self.chain, &mut self.data, &theta[..n]);
            // The frames are θ's, but J2 is not.
            self.placed = None;
        }
        rnea::inverse_dynamics(self.chain, &mut self.data, &qd[..n], &qdd[..n], true);
        let mut tau = [0.0; MAX_DOF];
        tau[..n].copy_from_slice(&self.data.tau.as_slice()[..n]);
        tau
    }

    /// Coefficients at a known on-path configuration θ(s).
    pub fn sample_at(&mut self, s: f64, theta: &[f64; MAX_DOF]) -> Result<Sample, PlanError> {
        let n = self.n;
        let map = |e: DynamicsError| dynamics_error(e, s);
        // At ṡ = 0: M̃, the gravity term c = b̃, and θ'.
        let mut dtheta = [0.0; MAX_DOF];
        let at_rest = if self.is_placed(theta) {
            self.dynm.on_path_at_rest_from_frames(
                self.path,
                self.chain,
                &mut self.data,
                s,
                &self.unit_limits[..n],
                &mut dtheta[..n],
            )
        } else {
            self.dynm.on_path_at_rest(
                self.path,
                self.chain,
                &mut self.data,
                &theta[..n],
                s,
                &self.unit_limits[..n],
                &mut dtheta[..n],
            )
        };
        // The frames and J2 are θ's now, either way (placed before anything can fail).
        self.placed = Some(*theta);
        at_rest.map_err(map)?;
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

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use super::*;
    use crate::path::curve::{ArcLength, CubicSpline};
    use crate::path::{BlendedPolyline, Circle, TubeMap};

    /// The largest difference, over points of each path's smooth pieces, between the exact
    /// `θ'`, `θ''` of [`Sampler::derivatives_at`] and central differences of step `d` of the
    /// inverse kinematics' θ(s), relative to the larger of 1 and that derivative's largest
    /// entry; and between its `θ''` and the controllers' ([`PathDynamics`], `−H J̇θ̇`).
    fn mismatch(chain: &Chain, path: &dyn PathMap, d: f64) -> (f64, f64, f64) {
        let mut dynm = PathDynamics::new(chain.dof());
        let mut data = ModelData::new(chain);
        let ones = [1.0; MAX_DOF];
        let mut e3 = 0.0f64;
        let mut sampler = Sampler::new(chain, path).unwrap();
        let (s0, sf) = path.s_range();
        let breaks = path.breaks();
        let n = chain.dof();
        let mut seed = [0.0; MAX_DOF];
        seed[..n].copy_from_slice(&[0.0, 1.5]);
        let (mut e1, mut e2) = (0.0f64, 0.0f64);
        let count = 400;
        for k in 0..=count {
            let s = s0 + (sf - s0) * (0.01 + 0.98 * k as f64 / count as f64);
            let theta = sampler.theta_at(s, &seed).unwrap();
            let (dt, ddt) = sampler.derivatives_at(s, &theta).unwrap();
            let (mut h, mut hh) = ([0.0; MAX_DOF], [0.0; MAX_DOF]);
            dynm.on_path_at_rest(
                path,
                chain,
                &mut data,
                &theta[..n],
                s,
                &ones[..n],
                &mut h[..n],
            )
            .unwrap();
            dynm.on_path_at_unit_speed(
                path,
                chain,
                &mut data,
                &h[..n],
                &ones[..n],
                Some(&mut hh[..n]),
            )
            .unwrap();
            let scale = ddt[..n].iter().fold(1.0f64, |m, v| m.max(v.abs()));
            for i in 0..n {
                e3 = e3.max((hh[i] - ddt[i]).abs() / scale);
            }
            seed = predict(&theta, &dt, (sf - s0) * 0.98 / count as f64);
            if breaks.iter().any(|b| (s - b).abs() < 3.0 * d) {
                continue;
            }
            let plus = sampler.theta_at(s + d, &predict(&theta, &dt, d)).unwrap();
            let minus = sampler.theta_at(s - d, &predict(&theta, &dt, -d)).unwrap();
            let scale1 = dt[..n].iter().fold(1.0f64, |m, v| m.max(v.abs()));
            let scale2 = ddt[..n].iter().fold(1.0f64, |m, v| m.max(v.abs()));
            for i in 0..n {
                let fd1 = (plus[i] - minus[i]) / (2.0 * d);
                let fd2 = (plus[i] - 2.0 * theta[i] + minus[i]) / (d * d);
                e1 = e1.max((fd1 - dt[i]).abs() / scale1);
                e2 = e2.max((fd2 - ddt[i]).abs() / scale2);
            }
        }
        (e1, e2, e3)
    }

    /// The bits of `v`'s first n entries.
    fn bits(v: &[f64], n: usize) -> Vec<u64> {
        v[..n].iter().map(|x| x.to_bits()).collect()
    }

    #[test]
    fn reused_evaluations_give_the_bits_of_fresh_ones() {
        // The sampler skips work whose result it holds: the forward kinematics where its
        // buffers hold them at the same θ (the inverse kinematics' last evaluation), the path
        // dynamics' configuration terms at unit speed (kept from at rest), the curve's frame
        // shared by the replay point's target, J1 and bias. Each must give the bits of an
        // evaluation from scratch, which this recomputes with fresh buffers.
        let chain = Chain::from_file(
            format!("{}/models/scara.urdf", env!("CARGO_MANIFEST_DIR")),
            None,
        )
        .unwrap();
        let n = chain.dof();
        let blends = TubeMap::new(
            Arc::new(
                BlendedPolyline::new(
                    &[[0.15, 0.30], [0.15, 0.45], [-0.15, 0.45], [-0.15, 0.30]],
                    0.03,
                    false,
                )
                .unwrap(),
            ),
            1.0,
        );
        let spline = TubeMap::new(
            Arc::new(ArcLength::new(
                CubicSpline::new(
                    &[
                        [0.12, 0.40],
                        [0.08, 0.49],
                        [0.0, 0.47],
                        [-0.12, 0.41],
                        [0.0, 0.31],
                    ],
                    true,
                )
                .unwrap(),
            )),
            1.0,
        );
        let ones = [1.0; MAX_DOF];
        let paths: [&dyn PathMap; 2] = [&blends, &spline];
        for path in paths {
            let mut warm = Sampler::new(&chain, path).unwrap();
            let (s0, sf) = path.s_range();
            let mut seed = [0.0; MAX_DOF];
            seed[..n].copy_from_slice(&[0.0, 1.5]);
            let count = 300;
            for k in 0..count {
                let s = s0 + (sf - s0) * (k as f64 + 0.5) / count as f64;
                // The replay's point: IK, θ', θ'', τ.
                let theta = warm.theta_on_path(s, &seed).unwrap();
                let (dt, ddt) = warm.derivatives_at(s, &theta).unwrap();
                let (mut qd, mut qdd) = ([0.0; MAX_DOF], [0.0; MAX_DOF]);
                for i in 0..n {
                    qd[i] = dt[i] * 0.7;
                    qdd[i] = dt[i] * -0.3 + ddt[i] * 0.49;
                }
                let tau = warm.torque_at(&theta, &qd[..n], &qdd[..n]);
                let cold_theta = Sampler::new(&chain, path)
                    .unwrap()
                    .theta_at(s, &seed)
                    .unwrap();
                let (cold_dt, cold_ddt) = Sampler::new(&chain, path)
                    .unwrap()
                    .derivatives_at(s, &theta)
                    .unwrap();
                let mut data = ModelData::new(&chain);
                kinematics::forward_kinematics(&chain, &mut data, &theta[..n]);
                rnea::inverse_dynamics(&chain, &mut data, &qd[..n], &qdd[..n], true);
                let at = format!("{} at s {s}", path.describe());
                assert_eq!(bits(&theta, n), bits(&cold_theta, n), "θ, {at}");
                assert_eq!(bits(&dt, n), bits(&cold_dt, n), "θ', {at}");
                assert_eq!(bits(&ddt, n), bits(&cold_ddt, n), "θ'', {at}");
                assert_eq!(bits(&tau, n), bits(data.tau.as_slice(), n), "τ, {at}");
                // The planner's sample: coefficients from the IK's frames, and b from the
                // configuration kept at unit speed, against a full evaluation at θ̇ = θ'.
                let smp = warm.sample(s, &seed).unwrap();
                let mut dynm = PathDynamics::new(n);
                let mut data = ModelData::new(&chain);
                let mut h = [0.0; MAX_DOF];
                dynm.on_path_at_rest(
                    path,
                    &chain,
                    &mut data,
                    &smp.theta[..n],
                    s,
                    &ones[..n],
                    &mut h[..n],
                )
                .unwrap();
                let mut a = [0.0; MAX_DOF];
                let mut c = [0.0; MAX_DOF];
                for i in 0..n {
                    a[i] = dynm.m_tilde[(i, n - 1)];
                    c[i] = dynm.b_tilde[i];
                }
                data.update(&chain, &smp.theta[..n], &h[..n]);
                let mut p = [0.0; MAX_DOF];
                p[n - 1] = s;
                dynm.update_at(path, &p[..n], &data, &h[..n], &ones[..n])
                    .unwrap();
                let mut b = [0.0; MAX_DOF];
                for i in 0..n {
                    b[i] = dynm.b_tilde[i] - c[i];
                }
                assert_eq!(bits(&smp.dtheta, n), bits(&h, n), "sample θ', {at}");
                assert_eq!(bits(&smp.coef.a, n), bits(&a, n), "a, {at}");
                assert_eq!(bits(&smp.coef.b, n), bits(&b, n), "b, {at}");
                assert_eq!(bits(&smp.coef.c, n), bits(&c, n), "c, {at}");
                seed = predict(&theta, &dt, (sf - s0) / count as f64);
            }
        }
    }

    #[test]
    fn exact_derivatives_match_differences_of_theta_on_smooth_pieces() {
        // The replay's θ'' (verify.rs) is the path map's and the arm's analytic derivatives: a
        // wrong formula (a sign, a missing bias term) would be off by O(1) here, the differences'
        // own error is O(d²) + O(ε_IK / d²).
        let chain = Chain::from_file(
            format!("{}/models/scara.urdf", env!("CARGO_MANIFEST_DIR")),
            None,
        )
        .unwrap();
        let circle = Circle::new([0.0, 0.4], 0.1, 0.0, true, 1.0);
        let spline = TubeMap::new(
            Arc::new(ArcLength::new(
                CubicSpline::new(
                    &[
                        [0.2348, 0.0857],
                        [0.4064, 0.1483],
                        [0.3424, 0.1524],
                        [0.1948, 0.1567],
                        [0.1249, 0.2166],
                        [-0.1968, 0.1542],
                    ],
                    false,
                )
                .unwrap(),
            )),
            1.0,
        );
        let blends = |r: f64| {
            TubeMap::new(
                Arc::new(
                    BlendedPolyline::new(
                        &[[0.15, 0.30], [0.15, 0.45], [-0.15, 0.45], [-0.15, 0.30]],
                        r,
                        false,
                    )
                    .unwrap(),
                ),
                1.0,
            )
        };
        let (b5, b30) = (blends(0.005), blends(0.03));
        // Measured (θ', θ''): circle 1.3e-9, 2.5e-7; the hairpin 3.0e-5, 2.8e-5 (4.8e-4,
        // 3.9e-4 at a step of 1e-4: the differences' truncation, falling with d²); 30 mm blends
        // 2.0e-6, 2.0e-6; 5 mm blends 2.7e-6, 4.7e-5.
        let cases: [(&str, &dyn PathMap, f64, f64, f64); 4] = [
            ("circle", &circle, 1e-4, 3e-9, 5e-7),
            ("hairpin spline", &spline, 2.5e-5, 6e-5, 6e-5),
            ("30 mm blends", &b30, 1e-4, 4e-6, 4e-6),
            ("5 mm blends", &b5, 2e-5, 6e-6, 1e-4),
        ];
        let mut failures = Vec::new();
        for (name, path, d, tol1, tol2) in cases {
            let (e1, e2, e3) = mismatch(&chain, path, d);
            println!("{name}: step {d:.1e}: θ' {e1:.2e}, θ'' {e2:.2e}; θ'' against −H J̇θ̇ {e3:.2e}");
            // The two exact forms agree to rounding (measured at most 3.9e-15).
            if e1 > tol1 || e2 > tol2 || e3 > 1e-13 {
                failures.push(format!("{name}: θ' {e1:.2e}, θ'' {e2:.2e}, {e3:.2e}"));
            }
        }
        assert!(failures.is_empty(), "{failures:#?}");
    }
}

//! Plan verification: replay the profile through the analytic inverse dynamics at a finer
//! resolution than the planner's and measure the largest torque excess.

use super::constraints::MAX_DOF;
use super::profile::Plan;
use super::sampler::{predict, same_bits, ByS, Sampler};
use super::PlanError;
use crate::model::{kinematics, rnea, Chain, ModelData};
use crate::path::PathMap;

/// The largest replay torque excess a usable plan may have, relative to the effort limit
/// (0.5 %): above it the plan is refused ([`super::PlanError::Verification`]), since its
/// coefficients no longer describe the torque the path needs (a resolution far too coarse for
/// the path's length or curvature).
pub const MAX_REPLAY_EXCESS: f64 = 5e-3;

/// Result of a replay.
#[derive(Debug, Clone, Copy)]
pub struct Replay {
    /// `max_i max(0, |τ_i| − limit_i) / effort_i` over the replay points.
    pub max_excess: f64,
    /// Where.
    pub at_s: f64,
    /// The smallest, over replay points, of the largest `|τ_i| / limit_i`: how close the plan
    /// keeps one joint to its limit everywhere.
    pub min_peak_ratio: f64,
}

/// Replays `plan` with `factor` sub-samples per interval. At each point the arm is placed on
/// the path by inverse kinematics, `θ̇ = θ' ṡ`, `θ̈ = θ' s̈ + θ'' ṡ²` (θ'' by central differences
/// of θ(s); within three steps of a curvature break one-sided, on the point's own smooth piece,
/// with a step that fits the piece), and `τ = M θ̈ + b` from Newton–Euler inverse dynamics —
/// independent of the `a, b, c` coefficients the planner used.
pub fn replay(
    plan: &Plan,
    chain: &Chain,
    path: &dyn PathMap,
    factor: usize,
) -> Result<Replay, PlanError> {
    Replayer::new(chain, path)?.replay(plan, factor, None)
}

/// The replay's arm at one point: the IK seed it was solved from, `θ`, `θ'` (the seed of the
/// next point), the differences `θ'`, `θ''` of θ(s), and the torque at the last `(x, s̈)` seen.
#[derive(Clone, Copy)]
struct Point {
    seed: [f64; MAX_DOF],
    theta: [f64; MAX_DOF],
    dtheta: [f64; MAX_DOF],
    d1: [f64; MAX_DOF],
    d2: [f64; MAX_DOF],
    x: f64,
    u: f64,
    tau: [f64; MAX_DOF],
    /// Whether `tau` is that of `(x, u)` (false until the point's first torque).
    stated: bool,
}

/// The replay, remembering its points between the adaptive planner's rounds: a point at the
/// same s whose inverse kinematics lands on the same `θ` bits keeps its differences, and one
/// at the same `(x, s̈)` too keeps its torque. Each point is a pure function of its s, its seed
/// and the plan's state there, so [`Replayer::replay`] gives bit for bit what [`replay`] gives.
pub(crate) struct Replayer<'a> {
    sampler: Sampler<'a>,
    data: ModelData,
    breaks: Vec<f64>,
    points: ByS<Point>,
}

impl<'a> Replayer<'a> {
    pub(crate) fn new(chain: &'a Chain, path: &'a dyn PathMap) -> Result<Self, PlanError> {
        Ok(Replayer {
            sampler: Sampler::new(chain, path)?,
            data: ModelData::new(chain),
            breaks: path.breaks(),
            points: ByS::default(),
        })
    }

    /// [`replay`] of `plan`; with `per_interval`, also the largest excess in each of the plan's
    /// intervals (0 on the zero-length ones).
    pub(crate) fn replay(
        &mut self,
        plan: &Plan,
        factor: usize,
        mut per_interval: Option<&mut Vec<f64>>,
    ) -> Result<Replay, PlanError> {
        let chain = self.sampler.chain;
        let n = chain.dof();
        let mut out = Replay {
            max_excess: 0.0,
            at_s: plan.s[0],
            min_peak_ratio: f64::INFINITY,
        };
        if let Some(v) = per_interval.as_deref_mut() {
            v.clear();
            v.resize(plan.s.len() - 1, 0.0);
        }
        let mut seed = plan.theta[0];
        let mut qd = [0.0; MAX_DOF];
        let mut qdd = [0.0; MAX_DOF];
        for k in 0..plan.s.len() - 1 {
            let h = plan.s[k + 1] - plan.s[k];
            if h < 1e-9 * (plan.s[plan.s.len() - 1] - plan.s[0]) {
                // The two nodes either side of a curvature break: s̈ jumps there, no time
                // passes.
                continue;
            }
            let mut worst = 0.0f64;
            for j in 0..factor {
                let s = plan.s[k] + h * (j as f64 + 0.5) / factor as f64;
                // Central differences of θ(s): truncation O(d²), rounding O(ε_IK / d²).
                let d = 2e-4 * (plan.s[plan.s.len() - 1] - plan.s[0]);
                let p = self.point(s, &seed, d)?;
                seed = predict(&p.theta, &p.dtheta, h / factor as f64);
                let (x, u) = plan.state(s);
                let tau =
                    if p.stated && p.x.to_bits() == x.to_bits() && p.u.to_bits() == u.to_bits() {
                        p.tau
                    } else {
                        let sd = x.sqrt();
                        for i in 0..n {
                            qd[i] = p.d1[i] * sd;
                            qdd[i] = p.d1[i] * u + p.d2[i] * x;
                        }
                        kinematics::forward_kinematics(chain, &mut self.data, &p.theta[..n]);
                        rnea::inverse_dynamics(chain, &mut self.data, &qd[..n], &qdd[..n], true);
                        let mut tau = [0.0; MAX_DOF];
                        tau[..n].copy_from_slice(&self.data.tau.as_slice()[..n]);
                        if let Some(e) = self.points.get_mut(&s.to_bits()) {
                            (e.x, e.u, e.tau, e.stated) = (x, u, tau, true);
                        }
                        tau
                    };
                let mut peak = 0.0f64;
                for i in 0..n {
                    let lim = plan.limits[i];
                    let excess = (tau[i].abs() - lim).max(0.0) / chain.joints[i].effort;
                    if excess > out.max_excess {
                        out.max_excess = excess;
                        out.at_s = s;
                    }
                    worst = worst.max(excess);
                    peak = peak.max(tau[i].abs() / lim);
                }
                out.min_peak_ratio = out.min_peak_ratio.min(peak);
            }
            if let Some(v) = per_interval.as_deref_mut() {
                v[k] = worst;
            }
        }
        Ok(out)
    }

    /// The arm at the replay point s solved from `seed`, with its differences of step `d`.
    fn point(&mut self, s: f64, seed: &[f64; MAX_DOF], d: f64) -> Result<Point, PlanError> {
        let n = self.sampler.chain.dof();
        let known = self.points.get(&s.to_bits()).copied();
        if let Some(p) = known.filter(|p| same_bits(&p.seed, seed, n)) {
            return Ok(p);
        }
        let theta = self.sampler.theta_at(s, seed)?;
        if let Some(mut p) = known.filter(|p| same_bits(&p.theta, &theta, MAX_DOF)) {
            p.seed = *seed;
            self.points.insert(s.to_bits(), p);
            return Ok(p);
        }
        let dtheta = self.sampler.dtheta_at(s, &theta)?;
        let mut d1 = [0.0; MAX_DOF];
        let mut d2 = [0.0; MAX_DOF];
        // Within 3d of a curvature break θ'' jumps: differences on s's own smooth piece only,
        // one-sided towards its roomier end, and on a piece shorter than that (a blend of a
        // nearly straight corner: an arc of micrometres between two breaks) with a step that
        // keeps the stencil on it.
        let lo = self
            .breaks
            .iter()
            .copied()
            .filter(|b| *b <= s)
            .fold(f64::NEG_INFINITY, f64::max);
        let hi = self
            .breaks
            .iter()
            .copied()
            .filter(|b| *b > s)
            .fold(f64::INFINITY, f64::min);
        let (room_lo, room_hi) = (s - lo, hi - s);
        if room_lo < 3.0 * d || room_hi < 3.0 * d {
            let side = if room_hi >= room_lo {
                d.min(0.3 * room_hi)
            } else {
                -d.min(0.3 * room_lo)
            };
            let mut th = [theta; 4];
            for (j, t) in th.iter_mut().enumerate().skip(1) {
                let step = side * j as f64;
                *t = self
                    .sampler
                    .theta_at(s + step, &predict(&theta, &dtheta, step))?;
            }
            for i in 0..n {
                // Second-order one-sided differences (step `side`, signed).
                d1[i] = (-3.0 * th[0][i] + 4.0 * th[1][i] - th[2][i]) / (2.0 * side);
                d2[i] =
                    (2.0 * th[0][i] - 5.0 * th[1][i] + 4.0 * th[2][i] - th[3][i]) / (side * side);
            }
        } else {
            let plus = self.sampler.theta_at(s + d, &predict(&theta, &dtheta, d))?;
            let minus = self
                .sampler
                .theta_at(s - d, &predict(&theta, &dtheta, -d))?;
            for i in 0..n {
                d1[i] = (plus[i] - minus[i]) / (2.0 * d);
                d2[i] = (plus[i] - 2.0 * theta[i] + minus[i]) / (d * d);
            }
        }
        let p = Point {
            seed: *seed,
            theta,
            dtheta,
            d1,
            d2,
            x: 0.0,
            u: 0.0,
            tau: [0.0; MAX_DOF],
            stated: false,
        };
        self.points.insert(s.to_bits(), p);
        Ok(p)
    }
}

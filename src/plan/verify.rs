//! Plan verification: replay the profile through the analytic inverse dynamics at a finer
//! resolution than the planner's and measure the largest torque excess.

use super::constraints::MAX_DOF;
use super::profile::Plan;
use super::sampler::{predict, same_bits, ByS, Sampler};
use super::PlanError;
use crate::model::Chain;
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
    /// `max_i max(0, |θ'_i ṡ| − vlimit_i) / v_i` over the replay points (the planning velocity
    /// limits [`Plan::velocity_limits`], relative to each `<limit velocity>` `v_i`).
    pub max_velocity_excess: f64,
    /// Where.
    pub velocity_at_s: f64,
}

/// Replays `plan` with `factor` sub-samples per interval. At each point the arm is placed on
/// the path by inverse kinematics, `θ̇ = θ' ṡ`, `θ̈ = θ' s̈ + θ'' ṡ²` (θ', θ'' exact, from the path
/// map's Jacobian and bias and the arm's Jacobian and `J̇2 θ'` at the point, on its own smooth
/// piece), and `τ = M θ̈ + b` from Newton–Euler inverse dynamics
/// — independent of the `a, b, c` coefficients the planner used and of its grid.
pub fn replay(
    plan: &Plan,
    chain: &Chain,
    path: &dyn PathMap,
    factor: usize,
) -> Result<Replay, PlanError> {
    Replayer::new(chain, path, false)?.replay(plan, factor, None)
}

/// The replay's arm at one point: the IK seed it was solved from, `θ`, `θ'` (the seed of the
/// next point), `θ''`, and the torque at the last `(x, s̈)` seen.
#[derive(Clone, Copy)]
struct Point {
    seed: [f64; MAX_DOF],
    theta: [f64; MAX_DOF],
    dtheta: [f64; MAX_DOF],
    ddtheta: [f64; MAX_DOF],
    x: f64,
    u: f64,
    tau: [f64; MAX_DOF],
    /// Whether `tau` is that of `(x, u)` (false until the point's first torque).
    stated: bool,
}

/// The replay, remembering its points between the adaptive planner's rounds: a point at the
/// same s whose inverse kinematics lands on the same `θ` bits keeps its derivatives, and one
/// at the same `(x, s̈)` too keeps its torque. Each point is a pure function of its s, its seed
/// and the plan's state there, so [`Replayer::replay`] gives bit for bit what [`replay`] gives.
pub(crate) struct Replayer<'a> {
    sampler: Sampler<'a>,
    points: ByS<Point>,
    /// Whether points are kept for a later replay (the adaptive default's rounds).
    remember: bool,
}

impl<'a> Replayer<'a> {
    /// A replayer; with `remember`, one that keeps its points for the next replay.
    pub(crate) fn new(
        chain: &'a Chain,
        path: &'a dyn PathMap,
        remember: bool,
    ) -> Result<Self, PlanError> {
        Ok(Replayer {
            sampler: Sampler::new(chain, path)?,
            points: ByS::default(),
            remember,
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
            max_velocity_excess: 0.0,
            velocity_at_s: plan.s[0],
        };
        if let Some(v) = per_interval.as_deref_mut() {
            v.clear();
            v.resize(plan.s.len() - 1, 0.0);
        }
        let mut seed = plan.theta[0];
        if self.remember {
            self.points.reserve((plan.s.len() - 1) * factor);
        }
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
                // Strictly inside interval k: h is above 1e-9 of the path, far above the
                // rounding of s.
                debug_assert_eq!(plan.interval(s), k);
                let (x, u) = plan.state_in(k, s);
                let (tau, dtheta) = self.torque(s, &mut seed, h / factor as f64, (x, u), n)?;
                let mut peak = 0.0f64;
                let sd = x.sqrt();
                for i in 0..n {
                    let vlim = plan
                        .velocity_limits
                        .get(i)
                        .copied()
                        .unwrap_or(f64::INFINITY);
                    if vlim.is_finite() {
                        let excess =
                            (dtheta[i].abs() * sd - vlim).max(0.0) / chain.joints[i].velocity;
                        if excess > out.max_velocity_excess {
                            out.max_velocity_excess = excess;
                            out.velocity_at_s = s;
                        }
                        worst = worst.max(excess);
                    }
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

    /// The torque at the replay point s, the arm solved from `seed` (replaced by the next
    /// point's, `ds` further), with its exact `θ'`, `θ''`, at the plan's `(x, s̈) = state`
    /// there; remembered by s as [`Replayer`] says (one look-up, one insertion where anything
    /// is new).
    fn torque(
        &mut self,
        s: f64,
        seed: &mut [f64; MAX_DOF],
        ds: f64,
        (x, u): (f64, f64),
        n: usize,
    ) -> Result<([f64; MAX_DOF], [f64; MAX_DOF]), PlanError> {
        let key = s.to_bits();
        let known = self.points.get(&key).copied();
        let (mut p, mut new) = match known.filter(|p| same_bits(&p.seed, seed, n)) {
            Some(p) => (p, false),
            None => {
                let theta = self.sampler.theta_on_path(s, seed)?;
                match known.filter(|p| same_bits(&p.theta, &theta, MAX_DOF)) {
                    Some(mut p) => {
                        p.seed = *seed;
                        (p, true)
                    }
                    None => {
                        // On the smooth piece that holds s (a replay point lies inside an
                        // interval, and every interval on one piece): θ'' there, not across a
                        // curvature break.
                        let (dtheta, ddtheta) = self.sampler.derivatives_at(s, &theta)?;
                        let p = Point {
                            seed: *seed,
                            theta,
                            dtheta,
                            ddtheta,
                            x: 0.0,
                            u: 0.0,
                            tau: [0.0; MAX_DOF],
                            stated: false,
                        };
                        (p, true)
                    }
                }
            }
        };
        *seed = predict(&p.theta, &p.dtheta, ds);
        if !(p.stated && p.x.to_bits() == x.to_bits() && p.u.to_bits() == u.to_bits()) {
            let (mut qd, mut qdd) = ([0.0; MAX_DOF], [0.0; MAX_DOF]);
            let sd = x.sqrt();
            for i in 0..n {
                qd[i] = p.dtheta[i] * sd;
                qdd[i] = p.dtheta[i] * u + p.ddtheta[i] * x;
            }
            p.tau = self.sampler.torque_at(&p.theta, &qd[..n], &qdd[..n]);
            (p.x, p.u, p.stated) = (x, u, true);
            new = true;
        }
        if new && self.remember {
            self.points.insert(key, p);
        }
        Ok((p.tau, p.dtheta))
    }
}

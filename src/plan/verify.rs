//! Plan verification: replay the profile through the analytic inverse dynamics at a finer
//! resolution than the planner's and measure the largest torque excess.

use super::constraints::MAX_DOF;
use super::profile::Plan;
use super::sampler::Sampler;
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
/// of θ(s); one-sided, on the point's own side, within three steps of a curvature break), and `τ = M θ̈ + b` from Newton–Euler inverse dynamics — independent of the
/// `a, b, c` coefficients the planner used.
pub fn replay(
    plan: &Plan,
    chain: &Chain,
    path: &dyn PathMap,
    factor: usize,
) -> Result<Replay, PlanError> {
    let n = chain.dof();
    let mut sampler = Sampler::new(chain, path)?;
    let mut data = ModelData::new(chain);
    let mut out = Replay {
        max_excess: 0.0,
        at_s: plan.s[0],
        min_peak_ratio: f64::INFINITY,
    };
    let mut seed = plan.theta[0];
    let breaks = path.breaks();
    let mut qd = [0.0; MAX_DOF];
    let mut qdd = [0.0; MAX_DOF];
    for k in 0..plan.s.len() - 1 {
        let h = plan.s[k + 1] - plan.s[k];
        if h < 1e-9 * (plan.s[plan.s.len() - 1] - plan.s[0]) {
            // The two nodes either side of a curvature break: s̈ jumps there, no time passes.
            continue;
        }
        for j in 0..factor {
            let s = plan.s[k] + h * (j as f64 + 0.5) / factor as f64;
            // Central differences of θ(s): truncation O(d²), rounding O(ε_IK / d²).
            let d = 2e-4 * (plan.s[plan.s.len() - 1] - plan.s[0]);
            let mid = sampler.sample(s, &seed)?;
            seed = Sampler::predict(&mid, h / factor as f64);
            let (x, u) = plan.state(s);
            let sd = x.sqrt();
            // Within d of a curvature break θ'' jumps: differences on s's own side only.
            let near = breaks.iter().find(|b| (s - **b).abs() < 3.0 * d);
            if let Some(&b) = near {
                let side = if s < b { -d } else { d };
                let mut th = [mid.theta; 4];
                for j in 1..4 {
                    let step = side * j as f64;
                    th[j] = sampler
                        .sample(s + step, &Sampler::predict(&mid, step))?
                        .theta;
                }
                for i in 0..n {
                    // Second-order one-sided differences (step `side`, signed).
                    let d1 = (-3.0 * th[0][i] + 4.0 * th[1][i] - th[2][i]) / (2.0 * side);
                    let d2 =
                        (2.0 * th[0][i] - 5.0 * th[1][i] + 4.0 * th[2][i] - th[3][i]) / (d * d);
                    qd[i] = d1 * sd;
                    qdd[i] = d1 * u + d2 * x;
                }
            } else {
                let plus = sampler.sample(s + d, &Sampler::predict(&mid, d))?;
                let minus = sampler.sample(s - d, &Sampler::predict(&mid, -d))?;
                for i in 0..n {
                    let d1 = (plus.theta[i] - minus.theta[i]) / (2.0 * d);
                    let d2 = (plus.theta[i] - 2.0 * mid.theta[i] + minus.theta[i]) / (d * d);
                    qd[i] = d1 * sd;
                    qdd[i] = d1 * u + d2 * x;
                }
            }
            kinematics::forward_kinematics(chain, &mut data, &mid.theta[..n]);
            rnea::inverse_dynamics(chain, &mut data, &qd[..n], &qdd[..n], true);
            let mut peak = 0.0f64;
            for i in 0..n {
                let tau = data.tau[i];
                let lim = plan.limits[i];
                let excess = (tau.abs() - lim).max(0.0) / chain.joints[i].effort;
                if excess > out.max_excess {
                    out.max_excess = excess;
                    out.at_s = s;
                }
                peak = peak.max(tau.abs() / lim);
            }
            out.min_peak_ratio = out.min_peak_ratio.min(peak);
        }
    }
    Ok(out)
}

//! The online time-scaling baseline the paper cites (Dahl & Nielsen): a reference point moves
//! along the path with squared-velocity feedback on its own `s_r`; its acceleration is clamped
//! to what the torque limits allow after the joint-space tracking terms around `θ(s_r)`.

use std::sync::Arc;

use super::{ControlError, Controller, ControllerContext, Internals, Phase, MAX_N};
use crate::model::{ik, Chain, ModelData, ModelError};
use crate::path::{PathDynamics, PathMap};
use crate::plan::{ControllableSets, Plan};

/// Gains of the time-scaling baseline.
///
/// `#[non_exhaustive]`: outside the crate, start from `TimeScalingGains::from_omega(omega, ks)` and set the
/// fields you need.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct TimeScalingGains {
    /// Joint-space PD around the reference: `K_p (θ_r − θ) + K_v (θ̇_r − θ̇)`.
    pub kp: f64,
    pub kv: f64,
    /// Squared-velocity gain on the reference, 1/rad.
    pub ks: f64,
    /// Bandwidth of the reference's terminal regulation to sf, rad/s.
    pub terminal_omega: f64,
    /// The terminal phase starts where the plan has this much time left, s.
    pub terminal_time: f64,
}

impl TimeScalingGains {
    /// A double pole at −ω.
    pub fn from_omega(omega: f64, ks: f64) -> Self {
        TimeScalingGains {
            kp: omega * omega,
            kv: 2.0 * omega,
            ks,
            terminal_omega: omega,
            terminal_time: 0.03,
        }
    }
}

/// Deliberate faults of `time-scaling` and `controllable-set`, for proving that the bench's
/// bounds catch a broken controller (`tests/suite/broken_controllers.rs`). Test-only:
/// reachable through the hidden [`super::testing`] alone, and compiled only with the test-only
/// `sabotage` feature.
#[cfg(feature = "sabotage")]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum TimeScalingSabotage {
    /// As specified.
    #[default]
    None,
    /// The reference's path acceleration is not scaled to the torque limits: `s̈_r = s̈_c`.
    Unscaled,
    /// `controllable-set` aims ṡ² at this multiple of the next set's upper edge K⁺.
    AimAbove(f64),
}

/// `τ = M (θ' s̈_r + θ'' ṡ_r² + K_v(θ' ṡ_r − θ̇) + K_p(θ(s_r) − θ)) + b = α s̈_r + β`, with
/// `s̈_r` the value nearest `s̈_n(s_r) + K_s (ṡ_n(s_r)² − ṡ_r|ṡ_r|)` that keeps every
/// `|τ_i| ≤ limit_i` (or, where no value does, the one of least violation), returned
/// unclamped (the actuator clamps).
pub struct TimeScaling {
    name: String,
    chain: Chain,
    data: ModelData,
    ref_data: ModelData,
    path: Arc<dyn PathMap>,
    plan: Arc<Plan>,
    dynm: PathDynamics,
    meas: PathDynamics,
    gains: TimeScalingGains,
    limits: Vec<f64>,
    period: f64,
    n: usize,
    theta_r: [f64; MAX_N],
    s_r: f64,
    sd_r: f64,
    s_meas: f64,
    s_terminal: f64,
    terminal: bool,
    /// The `controllable-set` peer: the reference's path acceleration aims at the sets' upper
    /// edge instead of following the ṡ² law (see [`TimeScaling::controllable_set`]).
    sets: Option<Arc<ControllableSets>>,
    kind: &'static str,
    #[cfg(feature = "sabotage")]
    sabotage: TimeScalingSabotage,
}

impl TimeScaling {
    /// Builds the baseline from its context ([`ControllerContext`]) with `gains`; `name` is the
    /// scenario's name for it.
    pub fn new(
        name: &str,
        ctx: &ControllerContext,
        gains: TimeScalingGains,
    ) -> Result<Self, ModelError> {
        let chain = ctx.chain();
        let n = chain.dof();
        let mut theta_r = [0.0; MAX_N];
        theta_r[..n].copy_from_slice(&ctx.plan.theta[0][..n]);
        Ok(TimeScaling {
            name: name.to_string(),
            data: ModelData::new(&chain),
            ref_data: ModelData::new(&chain),
            limits: chain.effort_limits(),
            chain,
            path: ctx.path.clone(),
            plan: ctx.plan.clone(),
            dynm: PathDynamics::new(n),
            meas: PathDynamics::new(n),
            gains,
            period: ctx.control_period,
            n,
            theta_r,
            s_r: ctx.path.s_range().0,
            sd_r: 0.0,
            s_meas: ctx.path.s_range().0,
            s_terminal: ctx.plan.at_time(ctx.plan.duration - gains.terminal_time).0,
            terminal: false,
            sets: None,
            kind: "time-scaling",
            #[cfg(feature = "sabotage")]
            sabotage: TimeScalingSabotage::None,
        })
    }

    /// The controller with a deliberate fault (test use only, through [`super::testing`]).
    #[cfg(feature = "sabotage")]
    pub(crate) fn sabotaged(mut self, sabotage: TimeScalingSabotage) -> Self {
        self.sabotage = sabotage;
        self
    }

    /// The peer baseline `controllable-set` (H. Pham and Q.-C. Pham, "Time-optimal path
    /// tracking via reachability analysis", ICRA 2018): the same joint-space computed-torque
    /// tracking of a reference `s_r` as this controller, but with `s̈_r` aimed at the upper edge
    /// of the next controllable set, `u = (K⁺(s_r + Δ) − ṡ_r²) / (2Δ)` (Δ the plan's grid step
    /// at `s_r`, at least `ṡ_r T`), floored at its lower edge, then clipped to the interval the
    /// torque limits allow after the tracking terms. The sets are computed once, on the plan's
    /// nodes, with every limit shrunk by `margin` (the robustness margin on the constraint
    /// coefficients; the paper leaves its size open). Choices the paper leaves open: the
    /// tracking law is the joint PD of this module (double pole at −ω), and near the end the
    /// reference is regulated to sf as here.
    pub fn controllable_set(
        name: &str,
        ctx: &ControllerContext,
        gains: TimeScalingGains,
        margin: f64,
    ) -> Result<Self, ModelError> {
        let mut c = Self::new(name, ctx, gains)?;
        let n = c.n;
        let sets = ControllableSets::with_velocity_limits(
            &c.chain,
            c.path.as_ref(),
            &ctx.plan.s,
            &ctx.plan.theta[0][..n],
            &c.limits,
            margin,
            &super::set_velocity_limits(&ctx.plan),
        )
        .map_err(|e| {
            ModelError::invalid(
                c.chain.source.as_ref(),
                "controllable sets of the path",
                e.to_string(),
            )
        })?;
        c.sets = Some(Arc::new(sets));
        c.kind = "controllable-set";
        Ok(c)
    }

    /// θ(s) on the desired path by Newton iterations from the previous reference
    /// ([`crate::model::ik::newton`]).
    fn track_reference(&mut self, s: f64) -> Result<(), ControlError> {
        let n = self.n;
        let mut target = [0.0; MAX_N];
        self.path.desired_point(s, &mut target[..n]);
        ik::newton(
            &self.chain,
            &mut self.ref_data,
            &target[..n],
            &mut self.theta_r[..n],
        )
        .map_err(|_| ControlError::Ik { s })
    }
}

impl Controller for TimeScaling {
    fn name(&self) -> &str {
        &self.name
    }
    fn kind(&self) -> &'static str {
        self.kind
    }
    fn reset(&mut self) {
        let n = self.n;
        self.theta_r[..n].copy_from_slice(&self.plan.theta[0][..n]);
        self.s_r = self.path.s_range().0;
        self.sd_r = 0.0;
        self.s_meas = self.s_r;
        self.terminal = false;
    }
    fn step(
        &mut self,
        _t: f64,
        q: &[f64],
        qd: &[f64],
        tau: &mut [f64],
        out: &mut Internals,
    ) -> Result<(), ControlError> {
        let n = self.n;
        let g = self.gains;
        let (s0, sf) = self.path.s_range();
        // The reference configuration and its path derivatives θ', θ'' at s_r.
        self.track_reference(self.s_r)?;
        let mut dth = [0.0; MAX_N];
        let mut ddth = [0.0; MAX_N];
        self.dynm.on_path_at_rest(
            self.path.as_ref(),
            &self.chain,
            &mut self.ref_data,
            &self.theta_r[..n],
            self.s_r,
            &self.limits,
            &mut dth[..n],
        )?;
        self.dynm.on_path_at_unit_speed(
            self.path.as_ref(),
            &self.chain,
            &mut self.ref_data,
            &dth[..n],
            &self.limits,
            Some(&mut ddth[..n]),
        )?;
        // The arm's model at the measured state.
        self.data.update(&self.chain, q, qd);
        let mut alpha = [0.0; MAX_N];
        let mut beta = [0.0; MAX_N];
        let sd_r = self.sd_r;
        let mut v = [0.0; MAX_N];
        for k in 0..n {
            v[k] = ddth[k] * sd_r * sd_r
                + g.kv * (dth[k] * sd_r - qd[k])
                + g.kp * (self.theta_r[k] - q[k]);
        }
        for i in 0..n {
            beta[i] = self.data.bias[i];
            for k in 0..n {
                alpha[i] += self.data.mass[(i, k)] * dth[k];
                beta[i] += self.data.mass[(i, k)] * v[k];
            }
        }
        // The reference's path acceleration, clamped to the torque limits.
        let (x_n, sdd_n) = self.plan.state(self.s_r);
        // The reference stops short under the ṡ² law as ṡ_n → 0: regulate it to sf at the end.
        if self.s_r >= self.s_terminal || super::stalling(self.path.as_ref(), self.s_r, sd_r, x_n) {
            self.terminal = true;
        }
        let sdd_c = if self.terminal {
            let w = g.terminal_omega;
            -2.0 * w * sd_r - w * w * (self.s_r - sf)
        } else if let Some(k) = &self.sets {
            // Aim ṡ² at the upper edge of the next controllable set, floored at its lower edge.
            let delta = k
                .grid_step(self.s_r)
                .max(sd_r.abs() * self.period)
                .max(1e-12);
            let ahead = (self.s_r + delta).min(sf);
            let aim = k.aim(ahead, sd_r * sd_r.abs(), delta);
            #[cfg(feature = "sabotage")]
            let aim = match self.sabotage {
                TimeScalingSabotage::AimAbove(f) => {
                    (f * k.upper_at(ahead) - sd_r * sd_r.abs()) / (2.0 * delta)
                }
                _ => aim,
            };
            aim
        } else {
            sdd_n + g.ks * (x_n - sd_r * sd_r.abs())
        };
        let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
        for i in 0..n {
            if alpha[i].abs() < 1e-12 {
                continue;
            }
            let a = (-self.limits[i] - beta[i]) / alpha[i];
            let b = (self.limits[i] - beta[i]) / alpha[i];
            lo = lo.max(a.min(b));
            hi = hi.min(a.max(b));
        }
        let mut sdd_r = if lo <= hi {
            sdd_c.clamp(lo, hi)
        } else {
            0.5 * (lo + hi)
        };
        #[cfg(feature = "sabotage")]
        if self.sabotage == TimeScalingSabotage::Unscaled {
            sdd_r = sdd_c;
        }
        if !sdd_r.is_finite() {
            sdd_r = sdd_c;
        }
        for i in 0..n {
            let t = alpha[i] * sdd_r + beta[i];
            if !t.is_finite() {
                return Err(ControlError::NonFinite);
            }
            tau[i] = t;
        }
        // Advance the reference (semi-implicit Euler), never past the ends.
        self.sd_r += sdd_r * self.period;
        self.s_r += self.sd_r * self.period;
        if self.s_r >= sf {
            self.s_r = sf;
            self.sd_r = 0.0;
        } else if self.s_r <= s0 && self.sd_r < 0.0 {
            self.s_r = s0;
            self.sd_r = 0.0;
        }

        // Its own measurement of where the arm is, for progress and recording.
        let measured = super::measure_on_path(
            &mut self.meas,
            self.path.as_ref(),
            &self.plan,
            &self.data,
            qd,
            &mut self.s_meas,
            &self.limits,
        )?;
        *out = Internals {
            sdd_min: lo,
            sdd_max: hi,
            sdd_c,
            sdd_a: sdd_r,
            phase: if self.terminal {
                Phase::Terminal
            } else {
                Phase::Tracking
            },
            s_ref: self.s_r,
            ..measured
        };
        Ok(())
    }
}

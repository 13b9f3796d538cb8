//! `arai-tachi-robust` (issues 15, 28 and 38): the Arai–Tachi structure (normal direction first,
//! projection onto Ũ', eq. 17) with additions that a controller may build from what it sees (time,
//! measured q, q̇, its own model, the path, the plan, its own past commands):
//!
//! 1. **Feasibility kept online.** Instead of the ṡ² law on the plan (which rides the maximum
//!    velocity curve at the zero-inertia points when planned at the full limits), s̈ aims ṡ² at
//!    the upper edge of the next *reserved* controllable set (method §8), floored at its lower
//!    edge, then is clipped to the feasible interval at the full limits. The reserved sets
//!    ([`ControllableSets::compute_reserved`]) demand that every node can absorb a normal
//!    correction `ẍ = ±δ` (each normal direction) with some s̈, and keep `ṡ²` at most
//!    `(1 − ε)` of the MVC: the margin falls where s̈ has no lever on a joint (near the MVC
//!    touches and zero-inertia points, and the braking arcs behind them) and nowhere else.
//! 2. **Joint-torque disturbance observed online.** The generalised-momentum observer
//!    (De Luca & Mattone 2005; method §8), `r = K_O (M q̇ − p0 − ∫(τ + ĉ + Cᵀq̇ − g + r) dt)`,
//!    with `Cᵀq̇ = Ṁq̇ − (Cq̇)`, `Ṁ` by differencing M between steps and `Cq̇ + g` the model's
//!    RNEA bias, and `τ` the controller's own clamped command of the previous period. Its
//!    estimate `d̂ = ĉ + r` enters `b̃` (`b̃ − d̂`), so the feasible s̈ interval, the projection
//!    onto Ũ' and eq. 17 use the torque the joints actually have. `ĉ = −F̂ sgn q̇ − D̂ q̇` is an
//!    adapted Coulomb-and-viscous channel (gradient on the residual): it switches with the
//!    joint's direction at once where the observer alone would lag by `1/K_O`.
//! 3. **What the arm carries, identified online** (issue 28, `identify`): the tip body's
//!    inertial parameters and the joints' friction by least squares on the momentum observer's
//!    regressor ([`PayloadEstimator`]). The estimate corrects M and b (so M̃, b̃), gives the
//!    disturbance in b̃ (the identified friction plus the residual it leaves unexplained, in
//!    place of the adapted channel and the observer above), and shifts the online sets'
//!    coefficients. A structured prior and an excitation check keep early estimates from
//!    taking friction for inertia.
//! 4. **Finishing at rest under dry friction** (issue 28, `rest_band_m`): once at rest in the
//!    terminal phase the disturbance channel is off, and near the end point the integrators are
//!    frozen, so that stiction and the observer do not make a stick-slip limit cycle.

use std::sync::Arc;

use super::advance_integrals;
use super::arai_tachi::terminal_brake;
use super::identify::{IdentifyOptions, PayloadEstimator, BODY_PARAMS};
use super::momentum::{friction_sign, MomentumObserver};
use super::projection::Projector;
#[cfg(feature = "sabotage")]
use super::ProjectionFault;
use super::{
    realise, AraiTachiGains, ControlError, Controller, ControllerContext, Internals, PathState,
    Phase, Realised, MAX_N, MAX_NORMALS,
};
use crate::model::{Chain, ModelData, ModelError};
use crate::path::{PathDynamics, PathMap};
use crate::plan::constraints::Coefficients;
use crate::plan::{ControllableSets, Plan, Reserve, Shift};

/// The change of each parameter by which the sets' coefficient columns are differenced, per
/// kilogram of the tip body (kg, kg·m, kg·m²); the coefficients are linear in the parameters,
/// so any size gives the same columns up to rounding.
const COLUMN_STEP: [f64; BODY_PARAMS] = [1.0, 0.1, 0.1, 0.1, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01];

/// The parts of `arai-tachi-robust` and their sizes (scenario keys in parentheses). Start from
/// [`RobustOptions::from_omega`] and set fields (the struct is `#[non_exhaustive]`). A size
/// left at `None` is derived from the arm, the plan, the gains and the control period when the
/// controller is built ([`RobustSizes`], read back with [`AraiTachiRobust::sizes`]): the
/// controller then behaves the same under a change of the arm's time scale (efforts ×k, gains
/// ×√k, control period ×1/√k).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct RobustOptions {
    /// The PID, ṡ² and terminal gains, as `arai-tachi`.
    pub gains: AraiTachiGains,
    /// Aim at the reserved controllable sets (`feasibility`, default true); false: the ṡ² law
    /// on the plan, as the paper.
    pub feasibility: bool,
    /// Normal-acceleration reserve δ of the sets while the model is in doubt, m/s² per normal
    /// direction (`reserve_accel`; default None: `reserve_fraction` of the largest reserve the
    /// arm can hold on this path, [`RobustSizes::largest_reserve`]).
    pub reserve_accel: Option<f64>,
    /// The model reserve as a fraction of the largest the arm can hold on the path
    /// (`reserve_fraction`, in [0, 1), default 0.1): the normal acceleration that 10 % of
    /// the weakest joint's torque gives where it gives least.
    pub reserve_fraction: f64,
    /// Add to the model reserve, at each node, the normal acceleration that holding the
    /// plan's torque for one control period leaves uncorrected (`sampling_reserve`, default
    /// true; [`RobustSizes::sampling_reserve`]).
    pub sampling_reserve: bool,
    /// The model reserve where the model explains what the arm does (`reserve_min`, m/s²,
    /// at most the full one; default None: a tenth of it). With `identify` and `online_sets`,
    /// each sweep of the sets takes `δ = δ_min + (δ_max − δ_min) w`, the doubt `w ∈ [0, 1]`
    /// starting at 1, decaying with `reserve_hold` and raised to `|ẍ_ρ| / reserve_doubt` by the
    /// normal acceleration `ẍ_ρ = (M̃⁻¹ ρ)_x` of the torque `ρ` the estimate leaves unexplained.
    pub reserve_min: Option<f64>,
    /// `|ẍ_ρ|` at which the full reserve returns (`reserve_doubt`, m/s²; default None: a
    /// tenth of the full model reserve).
    pub reserve_doubt: Option<f64>,
    /// The doubt's decay time (`reserve_hold`, s; default None: three time constants of the
    /// normal PID, `3/ω` with `ω = K_v/3`).
    pub reserve_hold: Option<f64>,
    /// Velocity margin ε under the MVC, fraction of ṡ² (`mvc_margin`, default 0.01).
    pub mvc_margin: f64,
    /// Uniform shrink of every limit for the sets (`set_margin`, default 0).
    pub set_margin: f64,
    /// The momentum observer (`observer`, default true) and its gain K_O, 1/s
    /// (`observer_gain`; default None: `2.5 ω`, at most `1/control_period`).
    pub observer: bool,
    pub observer_gain: Option<f64>,
    /// The adapted Coulomb-and-viscous channel (`friction_model`, default true) and its
    /// adaptation gain, 1/s (`friction_gain`; default None: `ω/3`).
    pub friction_model: bool,
    pub friction_gain: Option<f64>,
    /// Recompute the reserved sets online with the adapted friction (`online_sets`, default
    /// true; needs `feasibility` and `friction_model`), `refresh_nodes` nodes per period
    /// (default None: enough that one backward sweep takes at most `reserve_hold`), one sweep
    /// after the other.
    pub online_sets: bool,
    pub refresh_nodes: Option<usize>,
    /// Identify what the arm carries (`identify`, default true): the tip body's inertial
    /// parameters and, with `friction_model`, each joint's Coulomb and viscous friction, online
    /// by least squares on the momentum observer's regressor ([`PayloadEstimator`]). The
    /// estimate corrects the model that `M̃`, `b̃` and, with `online_sets`, the reserved sets
    /// use; it replaces the adapted friction channel. Its priors are sized by the tip body
    /// and the effort limits ([`RobustSizes::identify`]).
    pub identify: bool,
    /// Stiction-aware terminal regulation (`rest_band_m`, m, default 2e-5; 0: off). In the
    /// terminal phase, while the tip is at rest (slower than it crosses the band in one time
    /// constant of the normal PID, `ω · rest_band_m`), the disturbance estimate is held at its
    /// last value: at rest, dry friction holds the arm with whatever torque it is given, which
    /// the observer would read as a disturbance and compensate until the joint breaks away (a
    /// stick-slip limit cycle). Within `rest_band_m` of the end point, along the path and
    /// normal to it, the integrators are frozen. And where a period carries the arm into the
    /// terminal band still moving (the aim's last step ends a little before sf), it first
    /// brakes to rest at sf at the constant deceleration that does so, instead of the terminal
    /// regulator's exponential approach (which took some 7 ms below 1 mm/s).
    pub rest_band_m: f64,
    /// Start the normal integrators where the error needs them (`integral_preset`, default
    /// true): at the first step, and in every period while the normal command is projected
    /// onto Ũ' (torque-limited), `∫e` is set so that the error's transient holds no component
    /// of the PID's slowest real pole: with `s³ + K_v s² + K_p s + K_i = (s + r)(s² + α s + β)`,
    /// `∫e = −(ė + α e)/β`, for the triple pole −ω `−(ė + 2ω e)/ω²` (the critically damped
    /// PD's transient `(e0 + (ω e0 + ė0) t) e^{−ωt}`); false: from 0, and frozen while
    /// projected.
    pub integral_preset: bool,
    /// The sets hold each interval's torque limits at both its ends, not at its first node
    /// alone (`interval_ends`, default true; see [`ControllableSets::compute_reserved`]).
    pub interval_ends: bool,
}

impl RobustOptions {
    /// The defaults with the PID placed at a triple pole −ω.
    pub fn from_omega(omega: f64) -> Self {
        RobustOptions {
            gains: AraiTachiGains::from_omega(omega, 20.0),
            feasibility: true,
            reserve_accel: None,
            reserve_fraction: 0.1,
            sampling_reserve: true,
            reserve_min: None,
            reserve_doubt: None,
            reserve_hold: None,
            mvc_margin: 0.01,
            set_margin: 0.0,
            observer: true,
            observer_gain: None,
            friction_model: true,
            friction_gain: None,
            online_sets: true,
            refresh_nodes: None,
            identify: true,
            rest_band_m: 2e-5,
            integral_preset: true,
            interval_ends: true,
        }
    }
}

/// The sizes `arai-tachi-robust` runs with, as derived when it was built from its options, the
/// arm (its model), the plan, the gains and the control period (see [`RobustOptions`]).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct RobustSizes {
    /// The normal loop's bandwidth `ω = K_v / 3`, rad/s (the triple pole of `omega`).
    pub omega: f64,
    /// The largest normal-acceleration reserve whose torque alone stays within every joint's
    /// limit at every node of the plan, m/s² (`min_k min_i limit_i / Σ_dir |M̃_i,dir|`).
    pub largest_reserve: f64,
    /// The model reserve in doubt, m/s².
    pub reserve_model: f64,
    /// The model reserve where the model explains the arm, m/s².
    pub reserve_min: f64,
    /// The unexplained normal acceleration that brings the full model reserve back, m/s².
    pub reserve_doubt: f64,
    /// The doubt's decay time, s.
    pub reserve_hold: f64,
    /// The largest sampling reserve over the nodes, m/s² (0 with `sampling_reserve` off). At
    /// node k and each normal direction: the largest over the nodes within `reserve_hold` of
    /// its time of `|(M̃_k⁻¹ (τ(t_k − T) − τ(t_k)))_x|`, the normal acceleration that the plan's
    /// torque of one period before leaves at t_k (the zero-order hold of a sampled controller
    /// on a plan that changes within its period).
    pub sampling_reserve: f64,
    /// The observer's gain K_O, 1/s.
    pub observer_gain: f64,
    /// The friction channel's adaptation gain, 1/s.
    pub friction_gain: f64,
    /// Per joint, the width of the friction sign model ([`friction_sign`]), rad/s or m/s:
    /// 0.6 % of the joint's peak speed on the plan.
    pub sign_width: [f64; MAX_N],
    /// The tip speed below which the arm counts as at rest in the terminal phase, m/s.
    pub rest_speed: f64,
    /// Nodes of the online sets recomputed per period.
    pub refresh_nodes: usize,
    /// The identified body change that counts as a model in doubt: added mass, kg, and first
    /// moment, kg·m (4 % of the tip body's mass; that mass times its length scale over 75).
    pub body_doubt: (f64, f64),
    /// The identification's options (its priors sized by the tip body and the limits).
    pub identify: IdentifyOptions,
}

/// 0.6 % of a joint's peak speed on the plan: the width of its friction sign model.
const SIGN_FRACTION: f64 = 0.006;

/// The sets' nodes where a curvature break's crossing shakes the normal loop: from one period
/// before each break ([`PathMap::breaks`]) to where the arm, at the speed of the sets' `K⁺`
/// there, has travelled for four time constants `3/K_v` of the normal PID after it. The
/// path's normal acceleration jumps at a break (`Δκ ṡ²`), and the period in which the arm
/// crosses it applies the torque of one side on both: an error of the normal velocity of up
/// to `Δκ ṡ² T` that the PID then corrects (on a 34 mm blend at 0.8 m/s, 6 mm/s and a command
/// of 1.2 m/s², where the doubt's reserve was 0.05). The model is not in doubt there, the
/// sampled loop is: these nodes keep the full reserve.
fn break_nodes(
    path: &dyn PathMap,
    sets: &ControllableSets,
    gains: &AraiTachiGains,
    period: f64,
) -> Vec<bool> {
    let mut out = vec![false; sets.len()];
    let settle = if gains.kv > 0.0 {
        4.0 * 3.0 / gains.kv
    } else {
        0.0
    };
    for b in path.breaks() {
        let v = sets.upper_at(b).max(0.0).sqrt();
        let (from, to) = (b - v * period, b + v * (settle + period));
        for (k, s) in sets.s.iter().enumerate() {
            if *s >= from && *s <= to {
                out[k] = true;
            }
        }
    }
    out
}

/// A stall: slower than this fraction of the speed the sets allow at s (as of the plan's, see
/// `stalling`).
const STALL_FRACTION: f64 = 0.25;

/// The terminal regulator takes over this fraction of the path before its end.
const END_BAND: f64 = 1e-5;

/// The integral `∫e` that starts the normal PID `ë = −K_v ė − K_p e − K_i ∫e` in the
/// invariant subspace of its two faster poles, from the error `e0`, its rate `ė0` and the
/// gains' factor `(α, β)` ([`preset_factor`]): the transient satisfies `ÿ + α ẏ + β y = 0` for
/// `y = ∫e` when `ė0 + α e0 + β ∫e = 0`. For the triple pole −ω: `∫e = −(ė0 + 2ω e0)/ω²`, and
/// `e(t) = (e0 + (ω e0 + ė0) t) e^{−ωt}`, the critically damped PD's transient, where the
/// integrator started at 0 adds `ω² e0 t²/2 e^{−ωt}` (an integral wound up while the error
/// decays, then unwound).
fn preset((alpha, beta): (f64, f64), e0: f64, ed0: f64) -> f64 {
    -(ed0 + alpha * e0) / beta
}

/// The quadratic factor `(α, β)` of the PID's faster poles, `s³ + K_v s² + K_p s + K_i = (s +
/// r)(s² + α s + β)` with `r` the slowest real pole: the gains' part of [`preset`], found once
/// per controller. None without integral action or a real negative root found.
fn preset_factor(g: &AraiTachiGains) -> Option<(f64, f64)> {
    let (kv, kp, ki) = (g.kv, g.kp, g.ki);
    if ki <= 0.0 || !(kv.is_finite() && kp.is_finite() && ki.is_finite()) {
        return None;
    }
    // The smallest r > 0 with p(−r) = 0: Newton on h(r) = K_i − K_p r + K_v r² − r³ from r = 0,
    // where h > 0 (convex up to K_v/3 > r for a stable PID with real poles). A triple pole
    // (the gains of `omega`) is exactly K_v/3, where Newton would stall at ε^(1/3).
    let h = |r: f64| ki - kp * r + kv * r * r - r * r * r;
    let third = kv / 3.0;
    if h(third).abs() <= 1e-12 * ki && (kp - 3.0 * third * third).abs() <= 1e-12 * kp {
        return Some((2.0 * third, third * third));
    }
    let mut r = 0.0f64;
    for _ in 0..200 {
        let slope = -kp + 2.0 * kv * r - 3.0 * r * r;
        if slope >= 0.0 {
            return None;
        }
        let next = r - h(r) / slope;
        if (next - r).abs() <= 1e-14 * next.abs() {
            r = next;
            break;
        }
        r = next;
    }
    if r.is_nan() || r <= 0.0 || h(r).abs() > 1e-9 * ki {
        return None;
    }
    Some((kv - r, ki / r))
}

/// `m y = rhs` for the leading `n × n` block by Gaussian elimination with partial pivoting
/// (`m` and `rhs` overwritten); a singular block gives non-finite entries.
fn solve_small(m: &mut [[f64; MAX_N]; MAX_N], rhs: &mut [f64; MAX_N], n: usize) -> [f64; MAX_N] {
    for col in 0..n {
        let p = (col..n)
            .max_by(|a, b| m[*a][col].abs().total_cmp(&m[*b][col].abs()))
            .unwrap_or(col);
        m.swap(col, p);
        rhs.swap(col, p);
        for row in col + 1..n {
            let f = m[row][col] / m[col][col];
            for k in col..n {
                m[row][k] -= f * m[col][k];
            }
            rhs[row] -= f * rhs[col];
        }
    }
    let mut y = [0.0; MAX_N];
    for row in (0..n).rev() {
        let mut v = rhs[row];
        for k in row + 1..n {
            v -= m[row][k] * y[k];
        }
        y[row] = v / m[row][row];
    }
    y
}

/// The momentum observer with the adapted Coulomb-and-viscous friction channel ĉ.
#[derive(Debug, Clone, Copy, Default)]
struct Observer {
    momentum: MomentumObserver,
    /// The torque applied over the coming period (the clamped command) and the channel there.
    tau: [f64; MAX_N],
    chan: [f64; MAX_N],
    /// Adapted Coulomb level F̂ and viscous coefficient D̂ per joint.
    coulomb: [f64; MAX_N],
    viscous: [f64; MAX_N],
}

impl Observer {
    /// One period with the model at the measured state in `data`; `dt` the period.
    fn update(
        &mut self,
        n: usize,
        data: &ModelData,
        qd: &[f64],
        dt: f64,
        z: &RobustSizes,
        o: &RobustOptions,
    ) {
        // The torque that acted over the period that ended: the command, and the channel.
        let mut applied = [0.0; MAX_N];
        for i in 0..n {
            applied[i] = self.tau[i] + self.chan[i];
        }
        self.momentum
            .update(n, data, qd, &applied, z.observer_gain, dt);
        let r = *self.momentum.residual();
        // The friction channel: gradient adaptation on the residual, then the channel for the
        // coming period at the measured velocity.
        for i in 0..n {
            let sg = friction_sign(qd[i], z.sign_width[i]);
            if o.friction_model {
                // r ≈ τ_d − ĉ ≈ −(F − F̂) sgn q̇ − (D − D̂) q̇.
                self.coulomb[i] = (self.coulomb[i] - z.friction_gain * dt * r[i] * sg).max(0.0);
                self.viscous[i] = (self.viscous[i] - z.friction_gain * dt * r[i] * qd[i]).max(0.0);
                self.chan[i] = -self.coulomb[i] * sg - self.viscous[i] * qd[i];
            } else {
                self.chan[i] = 0.0;
            }
        }
    }

    /// The disturbance estimate `d̂ = ĉ + r` (torque acting on the joints beyond the model).
    fn estimate(&self, i: usize) -> f64 {
        self.chan[i] + self.momentum.residual()[i]
    }
}

/// What `new` learns of the plan at each of its nodes: `θ'`, `M̃` at rest, the plan's joint
/// torque, and from them the zero-order hold's normal acceleration.
struct NodeTerms {
    dtheta: Vec<[f64; MAX_N]>,
    m_tilde: Vec<[[f64; MAX_N]; MAX_N]>,
    /// Per node and normal direction: `(M̃_k⁻¹ (τ(t_k − T) − τ(t_k)))_x`.
    hold: Vec<[f64; MAX_N]>,
    /// Per joint, the peak speed on the plan.
    peak_speed: [f64; MAX_N],
    /// See [`RobustSizes::largest_reserve`], with the joint (1-based) and s where it is least.
    largest: (f64, usize, f64),
}

impl NodeTerms {
    /// At every node of the plan: `M̃` and `θ'` at rest, `b̃` at unit speed (so the joint
    /// torque `τ = a s̈ + b ṡ² + c` of the plan there), and the hold's acceleration.
    fn measure(ctx: &ControllerContext, chain: &Chain, limits: &[f64]) -> Result<Self, ModelError> {
        let n = chain.dof();
        let plan = &ctx.plan;
        let mut data = ModelData::new(chain);
        let mut dynm = PathDynamics::new(n);
        let len = plan.s.len();
        let mut out = NodeTerms {
            dtheta: Vec::with_capacity(len),
            m_tilde: Vec::with_capacity(len),
            hold: vec![[0.0; MAX_N]; len],
            peak_speed: [0.0; MAX_N],
            largest: (f64::INFINITY, 1, ctx.path.s_range().0),
        };
        // The plan's torque at each node: with the path acceleration of the interval after it
        // (`at_start`) and of the interval before it (`at_end`).
        let mut at_start = vec![[0.0; MAX_N]; len];
        let mut at_end = vec![[0.0; MAX_N]; len];
        let fail = |e: crate::path::DynamicsError| {
            ModelError::invalid(chain.source.as_ref(), "reserve of the path", e.to_string())
        };
        for (k, &s) in plan.s.iter().enumerate() {
            let mut dth = [0.0; MAX_N];
            dynm.on_path_at_rest(
                ctx.path.as_ref(),
                chain,
                &mut data,
                &plan.theta[k][..n],
                s,
                limits,
                &mut dth[..n],
            )
            .map_err(fail)?;
            let mut mt = [[0.0; MAX_N]; MAX_N];
            let mut rest = [0.0; MAX_N];
            for i in 0..n {
                for j in 0..n {
                    mt[i][j] = dynm.m_tilde[(i, j)];
                }
                rest[i] = dynm.b_tilde[i];
                let sum: f64 = (0..n - 1).map(|dir| dynm.m_tilde[(i, dir)].abs()).sum();
                if sum > 0.0 && limits[i] / sum < out.largest.0 {
                    out.largest = (limits[i] / sum, i + 1, s);
                }
                let v = (dth[i] * plan.x[k].max(0.0).sqrt()).abs();
                out.peak_speed[i] = out.peak_speed[i].max(v);
            }
            dynm.on_path_at_unit_speed(
                ctx.path.as_ref(),
                chain,
                &mut data,
                &dth[..n],
                limits,
                None,
            )
            .map_err(fail)?;
            let u_start = plan.u_start.get(k).copied().unwrap_or(0.0);
            let u_end = if k > 0 { plan.u_end[k - 1] } else { u_start };
            for i in 0..n {
                let (a, c) = (mt[i][n - 1], rest[i]);
                let b = dynm.b_tilde[i] - c;
                at_start[k][i] = a * u_start + b * plan.x[k] + c;
                at_end[k][i] = a * u_end + b * plan.x[k] + c;
            }
            out.dtheta.push(dth);
            out.m_tilde.push(mt);
        }
        // The hold: the torque the plan had one period before, against its own now; its
        // normal acceleration grows from 0 at the sample to this at the next, and the normal
        // loop sees its mean, half of it. Not across a curvature break: the period that
        // crosses one is the break's own (see [`break_nodes`]), and its jump of `Δκ ṡ²` no
        // reserve could hold.
        let period = ctx.control_period;
        let breaks = ctx.path.breaks();
        for k in 1..len {
            let t = plan.t[k] - period;
            let j = plan.t.partition_point(|v| *v <= t).clamp(1, len - 1) - 1;
            let w = ((t - plan.t[j]) / (plan.t[j + 1] - plan.t[j]).max(f64::MIN_POSITIVE))
                .clamp(0.0, 1.0);
            let s_held = plan.s[j] + w * (plan.s[j + 1] - plan.s[j]);
            if breaks.iter().any(|b| *b > s_held && *b <= plan.s[k]) {
                continue;
            }
            let mut dtau = [0.0; MAX_N];
            for i in 0..n {
                let before = (1.0 - w) * at_start[j][i] + w * at_end[j + 1][i];
                dtau[i] = before - at_end[k][i];
            }
            let mut m = out.m_tilde[k];
            let accel = solve_small(&mut m, &mut dtau, n);
            for dir in 0..n - 1 {
                out.hold[k][dir] = if accel[dir].is_finite() {
                    0.5 * accel[dir]
                } else {
                    0.0
                };
            }
        }
        Ok(out)
    }

    /// Per node and normal direction, the sampling reserve: the largest `|hold|` over the nodes
    /// within `window` seconds of its time on the plan.
    fn sampling_reserve(&self, plan: &Plan, n: usize, window: f64) -> Vec<[f64; MAX_N]> {
        let len = self.hold.len();
        let mut out = vec![[0.0f64; MAX_N]; len];
        let mut from = 0;
        let mut to = 0;
        for k in 0..len {
            while plan.t[from] < plan.t[k] - window {
                from += 1;
            }
            while to + 1 < len && plan.t[to + 1] <= plan.t[k] + window {
                to += 1;
            }
            for j in from..=to.max(k) {
                for dir in 0..n - 1 {
                    out[k][dir] = out[k][dir].max(self.hold[j][dir].abs());
                }
            }
        }
        out
    }
}

/// The torque offsets of `ẍ = ±δ_dir` in each normal direction at a node (`m_tilde` the node's
/// `M̃`): every corner of the box.
fn reserve_offsets(m_tilde: &[[f64; MAX_N]; MAX_N], n: usize, delta: &[f64]) -> Reserve {
    let mut r = Reserve::default();
    let corners = 1usize << (n - 1);
    for c in 0..corners {
        for i in 0..n {
            let mut t = 0.0;
            for (dir, d) in delta.iter().enumerate().take(n - 1) {
                let sign = if c >> dir & 1 == 1 { 1.0 } else { -1.0 };
                t += m_tilde[i][dir] * sign * d;
            }
            r.offsets[c][i] = t;
        }
    }
    r.count = corners;
    r
}

/// The two parts of a node's reserve: the model's (scaled by the doubt) and the sampling's
/// (always held).
#[derive(Debug, Clone, Copy, Default)]
struct NodeReserve {
    model: Reserve,
    sampling: Reserve,
}

impl NodeReserve {
    /// The offsets with the model's part at `fraction` of its full size.
    fn at(&self, fraction: f64) -> Reserve {
        let mut r = self.sampling;
        r.count = self.model.count.max(self.sampling.count);
        for (o, m) in r.offsets[..r.count]
            .iter_mut()
            .zip(&self.model.offsets[..self.model.count])
        {
            for (v, w) in o.iter_mut().zip(m) {
                *v += fraction * w;
            }
        }
        r
    }
}

impl RobustSizes {
    /// The normal loop's bandwidth `ω = K_v / 3` (the triple pole of `omega`); without a
    /// positive K_v, one over the plan's duration.
    fn omega(opts: &RobustOptions, ctx: &ControllerContext) -> f64 {
        let kv = opts.gains.kv;
        if kv > 0.0 && kv.is_finite() {
            kv / 3.0
        } else {
            1.0 / ctx.plan.duration.max(ctx.control_period)
        }
    }

    /// The sizes of `opts` on this arm, plan and control period.
    fn derive(
        opts: &RobustOptions,
        ctx: &ControllerContext,
        chain: &Chain,
        terms: &NodeTerms,
        sampling_peak: f64,
    ) -> Self {
        let n = chain.dof();
        let limits = chain.effort_limits();
        let omega = Self::omega(opts, ctx);
        let reserve_model = opts
            .reserve_accel
            .unwrap_or(opts.reserve_fraction * terms.largest.0.min(f64::MAX));
        let reserve_hold = opts.reserve_hold.unwrap_or(3.0 / omega);
        let observer_gain = opts
            .observer_gain
            .unwrap_or((2.5 * omega).min(1.0 / ctx.control_period));
        let top = terms.peak_speed[..n].iter().fold(0.0f64, |a, v| a.max(*v));
        let mut sign_width = [0.0; MAX_N];
        let mut sign_band = [0.0; MAX_N];
        for i in 0..n {
            sign_width[i] = SIGN_FRACTION * terms.peak_speed[i].max(1e-3 * top);
            sign_band[i] = sign_width[i];
        }
        let len = ctx.plan.s.len();
        let periods = (reserve_hold / ctx.control_period).max(1.0);
        let refresh_nodes = opts
            .refresh_nodes
            .unwrap_or(((len as f64 / periods).ceil() as usize).max(1));
        // The tip body's scales: its mass, a length (the tip's and the centre of mass's
        // distances from its origin, the radius of gyration) and an inertia.
        let (mass, length, inertia) = chain.tip.body.map_or((1.0, 1.0, 1.0), |b| {
            let body = &chain.bodies[b];
            let m = body.mass.max(f64::MIN_POSITIVE);
            let i_max = body.inertia.symmetric_eigen().eigenvalues.max().max(0.0);
            let l = chain
                .tip
                .offset
                .translation
                .vector
                .norm()
                .max(body.com.norm())
                .max((i_max / m).sqrt());
            (m, l, (m * l * l).max(i_max))
        });
        let weakest = limits.iter().fold(f64::INFINITY, |a, v| a.min(*v));
        let identify = IdentifyOptions {
            observer_gain,
            // Friction always among the columns (else it would pass for inertia);
            // `friction_model` decides whether it enters b̃.
            friction: true,
            // The changes a bench expects (a payload up to half the tip body's mass at the
            // tip, a link 30 % off its model) cheap, others dear (5 % of its mass, a 60th of
            // its mass times its length, a 180th of its inertia); friction up to the weakest
            // joint's limit (its Coulomb level; the viscous coefficient that makes it at one
            // radian per plan duration); no update about a joint's reversal (slower than the
            // sign model's width).
            prior_payload_kg: 0.5 * mass,
            prior_scale: 0.3,
            prior_mass: 0.05 * mass,
            prior_moment: mass * length / 60.0,
            prior_inertia: inertia / 180.0,
            prior_coulomb: weakest,
            prior_viscous: weakest * ctx.plan.duration,
            residual_noise: 0.01 * weakest,
            max_payload_kg: 5.0 * mass,
            sign_width,
            sign_band,
        };
        RobustSizes {
            omega,
            largest_reserve: terms.largest.0,
            reserve_model,
            reserve_min: opts.reserve_min.unwrap_or(0.1 * reserve_model),
            reserve_doubt: opts.reserve_doubt.unwrap_or(0.1 * reserve_model),
            reserve_hold,
            sampling_reserve: sampling_peak,
            observer_gain,
            friction_gain: opts.friction_gain.unwrap_or(omega / 3.0),
            sign_width,
            rest_speed: omega * opts.rest_band_m,
            refresh_nodes,
            body_doubt: (0.04 * mass, mass * length / 75.0),
            identify,
        }
    }
}

/// Deliberate faults of `arai-tachi-robust`, for proving that the bench's bounds catch a
/// broken controller (`tests/suite/broken_controllers.rs`). Test-only: reachable through the
/// hidden [`super::testing`] alone. (Its other broken variants are configurations:
/// `reserve_accel = 0`, `online_sets = false`.) Compiled only with the test-only `sabotage`
/// feature.
#[cfg(feature = "sabotage")]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum RobustSabotage {
    /// As specified.
    #[default]
    None,
    /// The observed disturbance enters b̃ with the wrong sign.
    ObserverSignFlipped,
}

/// The robust Arai–Tachi controller (see the module documentation).
pub struct AraiTachiRobust {
    name: String,
    chain: Chain,
    data: ModelData,
    path: Arc<dyn PathMap>,
    plan: Arc<Plan>,
    dynm: PathDynamics,
    proj: Projector,
    opts: RobustOptions,
    sizes: RobustSizes,
    sets: Option<ControllableSets>,
    limits: Vec<f64>,
    /// The joints' velocity limits the path-speed command keeps (infinite: none), and whether
    /// any is finite.
    vlimits: [f64; MAX_N],
    speed_capped: bool,
    period: f64,
    n: usize,
    s_terminal: f64,
    brake: f64,
    // State.
    s_prev: f64,
    integral: [f64; MAX_NORMALS],
    s_integral: f64,
    phase: Phase,
    obs: Observer,
    estimate: [f64; MAX_N],
    /// The online refresh: each node's reserve (its model and sampling parts) and θ', the
    /// limits of the sets, the sweep's buffers, the next node to compute and the friction it
    /// uses.
    reserve: Vec<NodeReserve>,
    /// Per sets node: whether it lies where a curvature break's crossing shakes the normal
    /// loop (see [`break_nodes`]), and keeps the full reserve whatever the doubt.
    at_break: Vec<bool>,
    dtheta: Vec<[f64; MAX_N]>,
    set_limits: [f64; MAX_N],
    work_lower: Vec<f64>,
    work_upper: Vec<f64>,
    refresh_k: usize,
    sweep_friction: ([f64; MAX_N], [f64; MAX_N]),
    /// The shift of the node after the one the sweep computes next.
    next_shift: Shift,
    /// The doubt in the model (see [`RobustOptions::reserve_min`]) and the fraction of the full
    /// reserve the running sweep uses.
    doubt: f64,
    sweep_reserve: f64,
    /// The online identification, the sets' coefficient change per unit of each of its body
    /// parameters at each node, and the body change the running sweep uses.
    est: Option<PayloadEstimator>,
    columns: Vec<[Coefficients; BODY_PARAMS]>,
    sweep_body: [f64; BODY_PARAMS],
    /// The offline sets, restored by `reset`.
    initial: Option<(Vec<f64>, Vec<f64>)>,
    #[cfg(feature = "sabotage")]
    sabotage: RobustSabotage,
    /// The arm has come to rest in the terminal phase: the disturbance channel is off.
    rested: bool,
    /// The normal integrators have been started (see [`RobustOptions::integral_preset`]), and
    /// the preset's factor of the gains (None with `integral_preset` off).
    started: bool,
    preset: Option<(f64, f64)>,
}

impl AraiTachiRobust {
    /// The largest normal-correction reserve (`reserve_accel`, m/s²) whose torque alone stays
    /// within every joint's limit at every node of the plan (`limit_i / Σ_dir |M̃_i,dir|`), with
    /// the joint (1-based) and the s where it is smallest.
    pub(crate) fn largest_reserve(
        ctx: &ControllerContext,
    ) -> Result<(f64, usize, f64), ModelError> {
        let chain = ctx.chain();
        Ok(NodeTerms::measure(ctx, &chain, &chain.effort_limits())?.largest)
    }

    /// Builds the controller from what it may see ([`ControllerContext`]) with its parts and
    /// sizes `opts`; `name` is the scenario's name for it. In stages: the plan's terms at its
    /// nodes, the sizes derived from them, each node's reserve, the reserved sets, the
    /// identification and the sets' columns of its parameters.
    pub fn new(
        name: &str,
        ctx: &ControllerContext,
        opts: RobustOptions,
    ) -> Result<Self, ModelError> {
        let chain = ctx.chain();
        let n = chain.dof();
        let limits = chain.effort_limits();
        let (s0, _) = ctx.path.s_range();
        let plan = &ctx.plan;
        let (t_end_s, _, _) = plan.at_time(plan.duration - opts.gains.terminal_time);
        let terms = NodeTerms::measure(ctx, &chain, &limits)?;
        let window = (1.0 / RobustSizes::omega(&opts, ctx)).max(3.0 * ctx.control_period);
        let sampling = if opts.sampling_reserve {
            terms.sampling_reserve(plan, n, window)
        } else {
            vec![[0.0; MAX_N]; plan.s.len()]
        };
        let peak = sampling
            .iter()
            .flat_map(|d| d[..n - 1].iter())
            .fold(0.0f64, |a, v| a.max(*v));
        let sizes = RobustSizes::derive(&opts, ctx, &chain, &terms, peak);
        let reserve = Self::node_reserves(&terms, &sampling, n, &sizes);
        let sets = if opts.feasibility {
            Some(Self::reserved_sets(ctx, &chain, &limits, &opts, &reserve)?)
        } else {
            None
        };
        let est = if opts.identify {
            PayloadEstimator::new(&chain, sizes.identify)
        } else {
            None
        };
        let columns = match (est.as_ref(), sets.as_ref(), opts.online_sets) {
            (Some(e), Some(k), true) => Self::parameter_columns(ctx, &chain, &limits, e, k)?,
            _ => Vec::new(),
        };
        let mut set_limits = [0.0; MAX_N];
        for i in 0..n {
            set_limits[i] = limits[i] * (1.0 - opts.set_margin);
        }
        let len = plan.s.len();
        let initial = sets.as_ref().map(|k| (k.lower.clone(), k.upper.clone()));
        let at_break = sets.as_ref().map_or_else(Vec::new, |k| {
            break_nodes(ctx.path.as_ref(), k, &opts.gains, ctx.control_period)
        });
        let (vlimits, speed_capped) = super::online_velocity_limits(&chain, plan);
        Ok(AraiTachiRobust {
            name: name.to_string(),
            data: ModelData::new(&chain),
            limits,
            vlimits,
            speed_capped,
            chain,
            path: ctx.path.clone(),
            plan: ctx.plan.clone(),
            dynm: PathDynamics::new(n),
            proj: Projector::new(n),
            opts,
            sizes,
            sets,
            period: ctx.control_period,
            n,
            s_terminal: t_end_s,
            brake: terminal_brake(plan),
            s_prev: s0,
            integral: [0.0; MAX_NORMALS],
            s_integral: 0.0,
            phase: Phase::Tracking,
            obs: Observer::default(),
            estimate: [0.0; MAX_N],
            at_break,
            reserve,
            dtheta: terms.dtheta,
            set_limits,
            work_lower: vec![0.0; len],
            work_upper: vec![0.0; len],
            refresh_k: len - 1,
            sweep_friction: ([0.0; MAX_N], [0.0; MAX_N]),
            next_shift: Shift::default(),
            doubt: 1.0,
            sweep_reserve: 1.0,
            est,
            columns,
            sweep_body: [0.0; BODY_PARAMS],
            initial,
            #[cfg(feature = "sabotage")]
            sabotage: RobustSabotage::None,
            rested: false,
            started: false,
            preset: opts
                .integral_preset
                .then(|| preset_factor(&opts.gains))
                .flatten(),
        })
    }

    /// Each node's reserve: the torque of `ẍ = ±δ` per normal direction, for the model's δ and
    /// for the sampling's. Empty where neither has any.
    fn node_reserves(
        terms: &NodeTerms,
        sampling: &[[f64; MAX_N]],
        n: usize,
        sizes: &RobustSizes,
    ) -> Vec<NodeReserve> {
        if sizes.reserve_model <= 0.0 && sizes.sampling_reserve <= 0.0 {
            return Vec::new();
        }
        let model = [sizes.reserve_model; MAX_N];
        terms
            .m_tilde
            .iter()
            .zip(sampling)
            .map(|(mt, d)| NodeReserve {
                model: reserve_offsets(mt, n, &model[..n - 1]),
                sampling: reserve_offsets(mt, n, &d[..n - 1]),
            })
            .collect()
    }

    /// The reserved controllable sets at the full reserve.
    fn reserved_sets(
        ctx: &ControllerContext,
        chain: &Chain,
        limits: &[f64],
        opts: &RobustOptions,
        reserve: &[NodeReserve],
    ) -> Result<ControllableSets, ModelError> {
        let n = chain.dof();
        let full: Vec<Reserve> = reserve.iter().map(|r| r.at(1.0)).collect();
        ControllableSets::compute_reserved(
            chain,
            ctx.path.as_ref(),
            &ctx.plan.s,
            &ctx.plan.theta[0][..n],
            limits,
            opts.set_margin,
            &full,
            opts.mvc_margin,
            opts.interval_ends,
            &super::set_velocity_limits(&ctx.plan),
        )
        .map_err(|e| {
            ModelError::invalid(
                chain.source.as_ref(),
                "controllable sets of the path",
                e.to_string(),
            )
        })
    }

    /// The sets' coefficients move with the estimate: their columns, by difference of the
    /// sets' own sampling with each parameter moved (the same θ(s), the kinematics being the
    /// same).
    fn parameter_columns(
        ctx: &ControllerContext,
        chain: &Chain,
        limits: &[f64],
        est: &PayloadEstimator,
        sets: &ControllableSets,
    ) -> Result<Vec<[Coefficients; BODY_PARAMS]>, ModelError> {
        let n = chain.dof();
        let mut columns = vec![[Coefficients::default(); BODY_PARAMS]; sets.len()];
        let b = est.body();
        let mass = chain.bodies[b].mass.max(f64::MIN_POSITIVE);
        for (j, unit) in COLUMN_STEP.iter().enumerate() {
            let step = unit * mass;
            let mut moved = chain.clone();
            moved.bodies[b] = PayloadEstimator::body_with_change(&chain.bodies[b], j, step);
            let other = ControllableSets::compute(
                &moved,
                ctx.path.as_ref(),
                &ctx.plan.s,
                &ctx.plan.theta[0][..n],
                limits,
                0.0,
            )
            .map_err(|e| {
                ModelError::invalid(
                    chain.source.as_ref(),
                    "controllable sets of the path",
                    e.to_string(),
                )
            })?;
            for (node, (c1, c0)) in other
                .coefficients()
                .iter()
                .zip(sets.coefficients())
                .enumerate()
            {
                let col = &mut columns[node][j];
                col.n = n;
                for i in 0..n {
                    col.a[i] = (c1.a[i] - c0.a[i]) / step;
                    col.b[i] = (c1.b[i] - c0.b[i]) / step;
                    col.c[i] = (c1.c[i] - c0.c[i]) / step;
                }
            }
        }
        Ok(columns)
    }

    /// The controller with a deliberate fault (test use only, through [`super::testing`]).
    #[cfg(feature = "sabotage")]
    pub(crate) fn sabotaged(mut self, sabotage: RobustSabotage) -> Self {
        self.sabotage = sabotage;
        self
    }

    /// Up to `refresh_nodes` nodes of the backward sweep that recomputes the reserved sets with
    /// the adapted friction `F̂ sgn θ' + D̂ θ' ṡ` (ṡ by its chord `ṡ² / √K⁺` between rest and
    /// the current K⁺); at node 0 the new sets replace the old. No allocation.
    fn refresh_sets(&mut self) {
        let n = self.n;
        let fraction = self.reserve_fraction();
        let Some(sets) = self.sets.as_mut() else {
            return;
        };
        let len = sets.len();
        if self.refresh_k == len - 1 {
            // A new sweep: rest at the end, with the friction as adapted now.
            self.work_lower[len - 1] = 0.0;
            self.work_upper[len - 1] = 0.0;
            self.sweep_friction = match self.est.as_ref() {
                Some(e) => {
                    let p = e.estimate();
                    (p.coulomb, p.viscous)
                }
                None => (self.obs.coulomb, self.obs.viscous),
            };
            if let Some(e) = self.est.as_ref() {
                self.sweep_body = e.body_change();
            }
            self.sweep_reserve = fraction;
        }
        let (fc, fv) = self.sweep_friction;
        let scale = self.sweep_reserve;
        let width = self.sizes.sign_width;
        // The change of node k's coefficients by the estimate: the friction `F̂ sgn θ' + D̂ θ' ṡ`
        // and the body's columns. The viscous term is linear in ṡ, the sets' coefficients in
        // ṡ²: it takes the chord `ṡ ≈ ṡ² / √K⁺`, exact at rest and at the node's K⁺. (The
        // tangent at K⁺, `(√K⁺ + ṡ²/√K⁺)/2`, put half the top speed's viscous torque on the arm
        // at rest: on a fast straight line after a corner, 3.0 N·m of joint 1's 2 N·m, so that
        // the sets saw no way to start from rest there, demanded a speed at the line's start
        // that the corner's velocity curve forbids, and stopped the arm at the corner.)
        let node_shift = |k: usize| {
            let x_ref = sets.upper[k].max(1e-6);
            let v_ref = x_ref.sqrt();
            let mut shift = Shift::default();
            for i in 0..n {
                let dth = self.dtheta[k][i];
                shift.c[i] = fc[i] * friction_sign(dth * v_ref, width[i]);
                shift.b[i] = fv[i] * dth / v_ref;
            }
            if let Some(cols) = self.columns.get(k) {
                for (col, p) in cols.iter().zip(self.sweep_body.iter()) {
                    for i in 0..n {
                        shift.a[i] += p * col.a[i];
                        shift.b[i] += p * col.b[i];
                        shift.c[i] += p * col.c[i];
                    }
                }
            }
            shift
        };
        if self.refresh_k == len - 1 {
            self.next_shift = node_shift(len - 1);
        }
        for _ in 0..self.sizes.refresh_nodes {
            if self.refresh_k == 0 {
                break;
            }
            let k = self.refresh_k - 1;
            let shift = node_shift(k);
            let next = (self.work_lower[k + 1], self.work_upper[k + 1]);
            let at = |j: usize| {
                self.reserve.get(j).map(|r| {
                    if self.at_break.get(j).copied().unwrap_or(false) {
                        r.at(1.0)
                    } else {
                        r.at(scale)
                    }
                })
            };
            let (r0, r1) = (at(k), at(k + 1));
            let (lo, hi) = sets.node_interval(
                k,
                &self.set_limits[..n],
                &shift,
                r0.as_ref(),
                self.opts
                    .interval_ends
                    .then_some((&self.next_shift, r1.as_ref())),
                self.opts.mvc_margin,
                next,
                sets.lower[k],
            );
            self.next_shift = shift;
            self.work_lower[k] = lo;
            self.work_upper[k] = hi;
            self.refresh_k = k;
        }
        if self.refresh_k == 0 {
            std::mem::swap(&mut sets.lower, &mut self.work_lower);
            std::mem::swap(&mut sets.upper, &mut self.work_upper);
            self.refresh_k = len - 1;
        }
    }

    /// The model reserve the next sweep takes, as a fraction of the full one.
    fn reserve_fraction(&self) -> f64 {
        let (full, min) = (self.sizes.reserve_model, self.sizes.reserve_min);
        if full <= 0.0 || self.est.is_none() {
            return 1.0;
        }
        (min + (full - min) * self.doubt) / full
    }

    /// One period of the doubt: decay, then raised by the normal acceleration of what the
    /// estimate leaves unexplained (no allocation: M̃ ẍ_ρ = ρ by elimination on the stack).
    fn update_doubt(&mut self) {
        let Some(e) = self.est.as_ref() else {
            return;
        };
        let n = self.n;
        let mut rho = [0.0; MAX_N];
        e.unexplained(&mut rho[..n]);
        let mut m = [[0.0; MAX_N]; MAX_N];
        for (i, row) in m.iter_mut().enumerate().take(n) {
            for (j, v) in row.iter_mut().enumerate().take(n) {
                *v = self.dynm.m_tilde[(i, j)];
            }
        }
        let accel = solve_small(&mut m, &mut rho, n);
        // A singular M̃ (not finite): full doubt.
        let normal = accel[..n - 1].iter().fold(0.0f64, |a, v| {
            if v.is_finite() {
                a.max(v.abs())
            } else {
                f64::INFINITY
            }
        });
        let z = &self.sizes;
        let decay = (-self.period / z.reserve_hold.max(1e-9)).exp();
        let raised = normal / z.reserve_doubt.max(1e-12);
        self.doubt = (self.doubt * decay).max(raised.min(1.0));
        // A model the estimate had to correct is a model in doubt: the body's change against
        // the sizes the bench's benign cases reach.
        let b = e.body_change();
        let (kg, kgm) = z.body_doubt;
        let moved = (b[0].abs() / kg).max(b[1].hypot(b[2]).hypot(b[3]) / kgm);
        self.doubt = self.doubt.max(moved.min(1.0));
    }

    /// The doubt in the model now (1: the full reserve; see [`RobustOptions::reserve_min`]).
    pub fn model_doubt(&self) -> f64 {
        self.doubt
    }

    /// The sizes it runs with ([`RobustSizes`]: as given, or derived from the arm, the plan,
    /// the gains and the control period).
    pub fn sizes(&self) -> &RobustSizes {
        &self.sizes
    }

    /// The observer's estimate of the torque acting on each joint beyond the model (friction
    /// included; N·m or N), as used in the last step (0 with the observer off).
    pub fn disturbance_estimate(&self) -> &[f64] {
        &self.estimate[..self.n]
    }

    /// What the online identification believes the arm carries (None with `identify` off,
    /// or where the tip sits on the fixed base).
    pub fn payload_estimate(&self) -> Option<crate::control::PayloadEstimate> {
        self.est.as_ref().map(|e| e.estimate())
    }

    /// The reserved controllable sets it aims at (None with `feasibility = false`).
    pub fn sets(&self) -> Option<&ControllableSets> {
        self.sets.as_ref()
    }

    // The stages of a step.

    /// The model at the measured state, corrected by the identified body; the observers' and
    /// the identification's period; the path-coordinate dynamics.
    fn measure(&mut self, q: &[f64], qd: &[f64]) -> Result<(), ControlError> {
        let n = self.n;
        self.data.update(&self.chain, q, qd);
        // With the identification, its own momentum observer and friction replace the adapted
        // channel's.
        match self.est.as_mut() {
            Some(e) => {
                e.update(&self.chain, &self.data, qd, &self.obs.tau[..n], self.period);
                e.correct(&mut self.data);
            }
            None if self.opts.observer => {
                self.obs
                    .update(n, &self.data, qd, self.period, &self.sizes, &self.opts);
            }
            None => {}
        }
        self.dynm.update(
            self.path.as_ref(),
            &self.data,
            qd,
            self.s_prev,
            &self.limits,
        )?;
        Ok(())
    }

    /// The observed disturbance into b̃ (and so T̃, the s̈ interval, Ũ' and eq. 17), held at
    /// zero once at rest in the terminal phase (see `rest_band_m`); the observers run on.
    fn apply_disturbance(&mut self, qd: &[f64], metres_per_s: f64) {
        let n = self.n;
        if self.opts.rest_band_m > 0.0
            && self.phase == Phase::Terminal
            && self.dynm.pd[n - 1].abs() * metres_per_s < self.sizes.rest_speed
        {
            self.rested = true;
        }
        if self.est.is_none() && !self.opts.observer {
            return;
        }
        let mut fresh = [0.0; MAX_N];
        match self.est.as_ref() {
            Some(e) => e.disturbance(
                qd,
                self.opts.observer,
                self.opts.friction_model,
                &mut fresh[..n],
            ),
            None => {
                for (i, f) in fresh.iter_mut().enumerate().take(n) {
                    *f = self.obs.estimate(i);
                }
            }
        }
        for i in 0..n {
            self.estimate[i] = if self.rested { 0.0 } else { fresh[i] };
            #[cfg(feature = "sabotage")]
            if self.sabotage == RobustSabotage::ObserverSignFlipped {
                self.estimate[i] = -self.estimate[i];
            }
            self.dynm.b_tilde[i] -= self.estimate[i];
            self.dynm.lo[i] = -self.limits[i] - self.dynm.b_tilde[i];
            self.dynm.hi[i] = self.limits[i] - self.dynm.b_tilde[i];
        }
    }

    /// The path acceleration wanted at `(s, ṡ)`: the aim at the reserved sets while tracking,
    /// the arrival and the terminal regulator after; then capped by the velocity limits.
    fn path_command(
        &mut self,
        (s, sd): (f64, f64),
        qd: &[f64],
        xdd_c: &[f64; MAX_N],
        metres_per_s: f64,
    ) -> (f64, f64) {
        let n = self.n;
        let g = self.opts.gains;
        let (s0, sf) = self.path.s_range();
        let (x_n, sdd_n) = self.plan.state(s.clamp(s0, sf));
        // A stall is slow against the plan and against the sets this controller aims at: where
        // the sets dip below the plan (a sharp corner the plan takes at its margin's speed) the
        // arm braking to them is not stalled, and the terminal regulator, handed the rest of the
        // path from there, would arrive at the end too fast.
        let stalled = super::stalling(self.path.as_ref(), s, sd, x_n)
            && self
                .sets
                .as_ref()
                .is_none_or(|k| sd < STALL_FRACTION * k.upper_at(s.clamp(s0, sf)).max(0.0).sqrt());
        if s >= self.s_terminal.min(sf - END_BAND * (sf - s0)) || stalled {
            self.phase = Phase::Terminal;
        }
        let x = sd * sd.abs();
        let sdd_c = match (self.phase, &self.sets) {
            (Phase::Tracking, Some(k)) => {
                // Aim ṡ² at the upper edge of the reserved sets one period ahead, under it at
                // every node the period crosses, floored at the lower edge.
                let delta = k.grid_step(s).max(sd.abs() * self.period).max(1e-12);
                // Over the last step to the end, aim at rest at sf itself (the distance left,
                // not a whole step: a full step there would overshoot the end).
                let ahead = (s + delta).min(sf);
                k.aim_through(s, x, ahead)
            }
            (Phase::Tracking, None) => sdd_n + g.ks * (x_n - x),
            // Arriving: within the last band, still moving towards the end faster than rest,
            // the constant deceleration that stops at sf (the aim's last step, continued where a
            // period carries the arm past the band's edge); then the terminal regulator.
            (Phase::Terminal, _)
                if self.opts.rest_band_m > 0.0
                    && s < sf
                    && sd > 0.0
                    && sd * metres_per_s > self.sizes.rest_speed
                    && sf - s <= END_BAND * (sf - s0) =>
            {
                -sd * sd / (2.0 * (sf - s))
            }
            (Phase::Terminal, _) => g.terminal_sdd(self.brake, (s, sd), sf, self.s_integral),
        };
        // The path speed yields to the joints' velocity limits as the paper's method's does.
        let sdd_c = if self.speed_capped {
            let vl = &self.vlimits[..n];
            super::cap_speed_command(&self.dynm, qd, vl, &xdd_c[..n - 1], self.period, sdd_c)
        } else {
            sdd_c
        };
        (sdd_c, x_n)
    }

    /// The integrators after the period's command `r`: frozen while it is not realised
    /// (anti-windup, method §6) and within the rest band of the end point; while the normal
    /// command is projected they follow the preset instead (a conditioned integrator), so that
    /// the transient left when the command is realised again holds no slow pole either.
    fn advance(
        &mut self,
        r: &Realised,
        e: &[f64; MAX_NORMALS],
        at: &PathState,
        sdd_c: f64,
        metres_per_s: f64,
    ) {
        let n = self.n;
        let g = self.opts.gains;
        let (_, sf) = self.path.s_range();
        let band = self.opts.rest_band_m;
        let in_band = band > 0.0
            && self.phase == Phase::Terminal
            && (sf - at.s).abs() * metres_per_s <= band
            && e.iter().all(|v| v.abs() <= band);
        if in_band {
            return;
        }
        let ed: [f64; MAX_NORMALS] =
            std::array::from_fn(|k| if k + 1 < n { self.dynm.pd[k] } else { 0.0 });
        advance_integrals(
            (&mut self.integral, &mut self.s_integral),
            r,
            #[cfg(feature = "sabotage")]
            false,
            e,
            at,
            (sf, sdd_c),
            g.terminal_omega,
            self.period,
        );
        if let (Some(f), true) = (self.preset, r.projected) {
            for k in 0..n - 1 {
                self.integral[k] = preset(f, e[k], ed[k]);
            }
        }
    }
}

impl Controller for AraiTachiRobust {
    fn name(&self) -> &str {
        &self.name
    }
    fn kind(&self) -> &'static str {
        "arai-tachi-robust"
    }
    fn reset(&mut self) {
        self.s_prev = self.path.s_range().0;
        self.integral = [0.0; MAX_NORMALS];
        self.s_integral = 0.0;
        self.phase = Phase::Tracking;
        self.obs = Observer::default();
        self.estimate = [0.0; MAX_N];
        if let Some(e) = self.est.as_mut() {
            e.reset();
        }
        self.sweep_body = [0.0; BODY_PARAMS];
        self.rested = false;
        self.started = false;
        self.doubt = 1.0;
        self.sweep_reserve = 1.0;
        if let (Some(k), Some((lo, hi))) = (self.sets.as_mut(), self.initial.as_ref()) {
            k.lower.copy_from_slice(lo);
            k.upper.copy_from_slice(hi);
        }
        self.refresh_k = self.work_lower.len() - 1;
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
        let (s0, sf) = self.path.s_range();
        let metres_per_s = self.path.length() / (sf - s0);
        self.measure(q, qd)?;
        self.apply_disturbance(qd, metres_per_s);
        if self.opts.online_sets
            && (self.est.is_some() || (self.opts.observer && self.opts.friction_model))
        {
            self.update_doubt();
            self.refresh_sets();
        }
        let s = self.dynm.p[n - 1];
        let sd = self.dynm.pd[n - 1];
        self.s_prev = s;

        // Normal direction first: PID, its integrators started from the first error.
        if !self.started {
            self.started = true;
            if let Some(f) = self.preset {
                for k in 0..n - 1 {
                    self.integral[k] =
                        preset(f, self.dynm.p[k] - self.path.x_d()[k], self.dynm.pd[k]);
                }
            }
        }
        let (e, xdd_c) = self
            .opts
            .gains
            .normal_pid(&self.dynm, self.path.x_d(), &self.integral);

        // Along the path.
        let (sdd_c, x_n) = self.path_command((s, sd), qd, &xdd_c, metres_per_s);

        // Feasibility of ẍ_c, projection onto Ũ' otherwise, and eq. 17 with the observed b̃.
        let r = realise(
            &mut self.proj,
            &self.dynm,
            &self.limits,
            &xdd_c,
            sdd_c,
            (s, sd, s0),
            #[cfg(feature = "sabotage")]
            ProjectionFault::None,
            tau,
        )?;
        // The observer integrates the torque the actuator applies of this command (at the
        // effort limits) over the next period.
        for i in 0..n {
            self.obs.tau[i] = tau[i].clamp(-self.limits[i], self.limits[i]);
        }
        let at = PathState {
            s,
            sdot: sd,
            x_n,
            lambda: self.path.progress(s),
            normal: e,
            phase: self.phase,
        };
        self.advance(&r, &e, &at, sdd_c, metres_per_s);
        *out = r.internals(&at, &xdd_c, sdd_c);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn integral_preset(g: &AraiTachiGains, e0: f64, ed0: f64) -> Option<f64> {
        preset_factor(g).map(|f| preset(f, e0, ed0))
    }

    /// `ë = −K_v ė − K_p e − K_i z`, `ż = e` from `(z0, e0, ė0)` by RK4 with step `dt`: e after
    /// each step (and at 0).
    fn transient(
        g: &AraiTachiGains,
        (z0, e0, ed0): (f64, f64, f64),
        dt: f64,
        n: usize,
    ) -> Vec<f64> {
        let f = |y: [f64; 3]| [y[1], y[2], -g.kv * y[2] - g.kp * y[1] - g.ki * y[0]];
        let mut y = [z0, e0, ed0];
        let mut out = vec![e0];
        for _ in 0..n {
            let k1 = f(y);
            let k2 = f(std::array::from_fn(|i| y[i] + 0.5 * dt * k1[i]));
            let k3 = f(std::array::from_fn(|i| y[i] + 0.5 * dt * k2[i]));
            let k4 = f(std::array::from_fn(|i| y[i] + dt * k3[i]));
            for i in 0..3 {
                y[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
            out.push(y[1]);
        }
        out
    }

    #[test]
    fn the_preset_gives_the_triple_pole_the_critically_damped_transient() {
        let w = 60.0;
        let g = AraiTachiGains::from_omega(w, 20.0);
        let (e0, ed0) = (0.015, -0.2);
        let z0 = integral_preset(&g, e0, ed0).expect("a preset");
        let want = -(ed0 + 2.0 * w * e0) / (w * w);
        assert!(
            (z0 - want).abs() <= 1e-15,
            "preset {z0}, the triple pole's {want}"
        );
        // e(t) = (e0 + (ω e0 + ė0) t) e^{−ωt}, where the integrator from 0 lags by ω² e0 t²/2.
        let dt = 1e-5;
        let e = transient(&g, (z0, e0, ed0), dt, 20_000);
        let worst = e
            .iter()
            .enumerate()
            .map(|(k, v)| {
                let t = k as f64 * dt;
                (v - (e0 + (w * e0 + ed0) * t) * (-w * t).exp()).abs()
            })
            .fold(0.0, f64::max);
        assert!(worst <= 1e-12, "largest departure {worst:e} m");
    }

    #[test]
    fn the_preset_removes_the_slowest_pole_from_the_transient() {
        // Poles −20, −60, −100.
        let g = AraiTachiGains {
            kv: 180.0,
            kp: 9200.0,
            ki: 120_000.0,
            ..AraiTachiGains::from_omega(60.0, 20.0)
        };
        let e0 = 0.015;
        let z0 = integral_preset(&g, e0, 0.0).expect("a preset");
        let with = transient(&g, (z0, e0, 0.0), 1e-5, 30_000);
        let without = transient(&g, (0.0, e0, 0.0), 1e-5, 30_000);
        // At 0.3 s the slowest mode alone is e^{−6} ≈ 2.5e-3 of its size, the next e^{−18}.
        let (a, b) = (with[30_000].abs() / e0, without[30_000].abs() / e0);
        assert!(a <= 1e-6, "with the preset |e(0.3 s)|/e0 = {a:e}");
        assert!(b >= 1e-3, "from 0 |e(0.3 s)|/e0 = {b:e}");
        // Without integral action there is nothing to preset.
        let pd = AraiTachiGains {
            ki: 0.0,
            ..AraiTachiGains::from_omega(60.0, 20.0)
        };
        assert_eq!(integral_preset(&pd, e0, 0.0), None);
    }

    #[test]
    fn small_systems_are_solved_with_pivoting() {
        // A zero leading entry needs the row swap; 3 × 3 and 2 × 2 blocks of the same array.
        let m = [[0.0, 2.0, 1.0], [1.0, 1.0, 0.0], [3.0, 0.0, 4.0]];
        let x = [1.5, -2.0, 0.25];
        let mut rhs = [0.0; MAX_N];
        for i in 0..3 {
            rhs[i] = (0..3).map(|j| m[i][j] * x[j]).sum();
        }
        let mut a = [[0.0; MAX_N]; MAX_N];
        for i in 0..3 {
            a[i][..3].copy_from_slice(&m[i]);
        }
        let y = solve_small(&mut a, &mut rhs, 3);
        for i in 0..3 {
            assert!((y[i] - x[i]).abs() < 1e-14, "{y:?} against {x:?}");
        }
        let mut a = [[0.0; MAX_N]; MAX_N];
        a[0][..2].copy_from_slice(&[0.0, 2.0]);
        a[1][..2].copy_from_slice(&[4.0, 1.0]);
        let mut rhs = [0.0; MAX_N];
        rhs[..2].copy_from_slice(&[2.0, 9.0]);
        let y = solve_small(&mut a, &mut rhs, 2);
        assert_eq!((y[0], y[1]), (2.0, 1.0));
        // Singular: not finite, which the doubt reads as full doubt.
        let mut a = [[0.0; MAX_N]; MAX_N];
        a[0][..2].copy_from_slice(&[1.0, 2.0]);
        a[1][..2].copy_from_slice(&[2.0, 4.0]);
        let mut rhs = [0.0; MAX_N];
        rhs[..2].copy_from_slice(&[1.0, 1.0]);
        assert!(!solve_small(&mut a, &mut rhs, 2)
            .iter()
            .take(2)
            .all(|v| v.is_finite()));
    }
}

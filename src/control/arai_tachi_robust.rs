//! `arai-tachi-robust` (issues 15 and 28): the Arai–Tachi structure (normal direction first,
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
use super::projection::Projector;
#[cfg(feature = "sabotage")]
use super::ProjectionFault;
use super::{
    realise, AraiTachiGains, ControlError, Controller, ControllerContext, Internals, PathState,
    Phase, MAX_N, MAX_NORMALS,
};
use crate::model::{Chain, ModelData, ModelError};
use crate::path::{PathDynamics, PathMap};
use crate::plan::constraints::Coefficients;
use crate::plan::{ControllableSets, Plan, Reserve, Shift};

/// The change of each parameter by which the sets' coefficient columns are differenced (the
/// estimator's prior scales: kg, kg·m, kg·m²); the coefficients are linear in the parameters,
/// so any size gives the same columns up to rounding.
const COLUMN_STEP: [f64; BODY_PARAMS] = [1.0, 0.1, 0.1, 0.1, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01];

/// The parts of `arai-tachi-robust` and their sizes (scenario keys in parentheses). Start from
/// [`RobustOptions::from_omega`] and set fields (the struct is `#[non_exhaustive]`).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct RobustOptions {
    /// The PID, ṡ² and terminal gains, as `arai-tachi`.
    pub gains: AraiTachiGains,
    /// Aim at the reserved controllable sets (`feasibility`, default true); false: the ṡ² law
    /// on the plan, as the paper.
    pub feasibility: bool,
    /// Normal-acceleration reserve δ of the sets, m/s² per normal direction
    /// (`reserve_accel`, default 0.5): the reserve while the model is in doubt.
    pub reserve_accel: f64,
    /// The reserve where the model explains what the arm does (`reserve_min`, m/s², default
    /// 0.05, at most `reserve_accel`). With `identify` and `online_sets`, each sweep of the
    /// sets takes `δ = δ_min + (δ_max − δ_min) w`, the doubt `w ∈ [0, 1]` starting at 1,
    /// decaying with `reserve_hold` and raised to `|ẍ_ρ| / reserve_doubt` by the normal
    /// acceleration `ẍ_ρ = (M̃⁻¹ ρ)_x` of the torque `ρ` the estimate leaves unexplained.
    pub reserve_min: f64,
    /// `|ẍ_ρ|` at which the full reserve returns (`reserve_doubt`, m/s², default 0.05).
    pub reserve_doubt: f64,
    /// The doubt's decay time (`reserve_hold`, s, default 0.05).
    pub reserve_hold: f64,
    /// Velocity margin ε under the MVC, fraction of ṡ² (`mvc_margin`, default 0.01).
    pub mvc_margin: f64,
    /// Uniform shrink of every limit for the sets (`set_margin`, default 0).
    pub set_margin: f64,
    /// The momentum observer (`observer`, default true) and its gain K_O, 1/s
    /// (`observer_gain`, default 150).
    pub observer: bool,
    pub observer_gain: f64,
    /// The adapted Coulomb-and-viscous channel (`friction_model`, default true) and its
    /// adaptation gain, 1/s (`friction_gain`, default 20).
    pub friction_model: bool,
    pub friction_gain: f64,
    /// Recompute the reserved sets online with the adapted friction (`online_sets`, default
    /// true; needs `feasibility` and `friction_model`), `refresh_nodes` nodes per period
    /// (default 8), one backward sweep after the other.
    pub online_sets: bool,
    pub refresh_nodes: usize,
    /// Identify what the arm carries (`identify`, default true): the tip body's inertial
    /// parameters and, with `friction_model`, each joint's Coulomb and viscous friction, online
    /// by least squares on the momentum observer's regressor ([`PayloadEstimator`]). The
    /// estimate corrects the model that `M̃`, `b̃` and, with `online_sets`, the reserved sets
    /// use; it replaces the adapted friction channel.
    pub identify: bool,
    /// Stiction-aware terminal regulation (`rest_band_m`, m, default 2e-5; 0: off). In the
    /// terminal phase, while the tip is at rest (slower than 1 mm/s), the disturbance estimate
    /// is held at its last value: at rest, dry friction holds the arm with whatever torque it
    /// is given, which the observer would read as a disturbance and compensate until the joint
    /// breaks away (a stick-slip limit cycle). Within `rest_band_m` of the end point, along
    /// the path and normal to it, the integrators are frozen. And where a period carries the
    /// arm into the terminal band still moving (the aim's last step ends a little before sf),
    /// it first brakes to rest at sf at the constant deceleration that does so, instead of the
    /// terminal regulator's exponential approach (which took some 7 ms below 1 mm/s).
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
            reserve_accel: 0.5,
            reserve_min: 0.05,
            reserve_doubt: 0.05,
            reserve_hold: 0.05,
            mvc_margin: 0.01,
            set_margin: 0.0,
            observer: true,
            observer_gain: 150.0,
            friction_model: true,
            friction_gain: 20.0,
            online_sets: true,
            refresh_nodes: 8,
            identify: true,
            rest_band_m: 2e-5,
            integral_preset: true,
            interval_ends: true,
        }
    }
}

/// Velocity below which the sign of a joint's motion is taken as uncertain (rad/s or m/s):
/// the Coulomb channel is linear in q̇ there.
const SIGN_BAND: f64 = 0.02;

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

/// The identified body change that counts as a model in doubt (see
/// [`RobustOptions::reserve_min`]): added mass, kg, and first moment, kg·m. Measured on the
/// cases where the URDF is right: up to 0.007 kg and 0.0016 kg·m with the plant's friction
/// (the estimate's early confusion of friction and inertia), 0.019 kg and 0.0027 kg·m on the
/// heavier arm in its first 50 ms; a 0.15 kg payload with masses 20 % off reaches 0.2 kg.
const BODY_DOUBT_KG: f64 = 0.04;
const BODY_DOUBT_KGM: f64 = 0.004;

/// Below this tip speed (m/s) the arm counts as at rest for the terminal regulation.
const REST_SPEED: f64 = 1e-3;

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

fn smooth_sign(v: f64) -> f64 {
    (v / SIGN_BAND).clamp(-1.0, 1.0)
}

/// The generalised-momentum observer with the adapted friction channel; fixed-size state.
#[derive(Debug, Clone, Copy, Default)]
struct Observer {
    started: bool,
    p0: [f64; MAX_N],
    integral: [f64; MAX_N],
    r: [f64; MAX_N],
    /// The previous period: M, q̇, bias, applied torque and the friction channel.
    mass: [[f64; MAX_N]; MAX_N],
    qd: [f64; MAX_N],
    bias: [f64; MAX_N],
    tau: [f64; MAX_N],
    chan: [f64; MAX_N],
    /// Adapted Coulomb level F̂ and viscous coefficient D̂ per joint.
    coulomb: [f64; MAX_N],
    viscous: [f64; MAX_N],
}

impl Observer {
    /// One period with the model at the measured state in `data`; `dt` the period.
    fn update(&mut self, n: usize, data: &ModelData, qd: &[f64], dt: f64, o: &RobustOptions) {
        let mut p = [0.0; MAX_N];
        for (i, pi) in p.iter_mut().enumerate().take(n) {
            for (k, v) in qd.iter().enumerate().take(n) {
                *pi += data.mass[(i, k)] * v;
            }
        }
        if !self.started {
            self.started = true;
            self.p0 = p;
        } else {
            for i in 0..n {
                // ∫ Ṁ q̇ dt ≈ (M_k − M_{k−1}) (q̇_k + q̇_{k−1}) / 2.
                let mut mdot_qd = 0.0;
                for k in 0..n {
                    mdot_qd += (data.mass[(i, k)] - self.mass[i][k]) * 0.5 * (qd[k] + self.qd[k]);
                }
                self.integral[i] += dt
                    * (self.tau[i] + self.chan[i] + self.r[i]
                        - 0.5 * (data.bias[i] + self.bias[i]))
                    + mdot_qd;
            }
            for i in 0..n {
                self.r[i] = o.observer_gain * (p[i] - self.p0[i] - self.integral[i]);
            }
        }
        for i in 0..n {
            for k in 0..n {
                self.mass[i][k] = data.mass[(i, k)];
            }
            self.qd[i] = qd[i];
            self.bias[i] = data.bias[i];
        }
        // The friction channel: gradient adaptation on the residual, then the channel for the
        // coming period at the measured velocity.
        for i in 0..n {
            let sg = smooth_sign(qd[i]);
            if o.friction_model {
                // r ≈ τ_d − ĉ ≈ −(F − F̂) sgn q̇ − (D − D̂) q̇.
                self.coulomb[i] =
                    (self.coulomb[i] - o.friction_gain * dt * self.r[i] * sg).max(0.0);
                self.viscous[i] =
                    (self.viscous[i] - o.friction_gain * dt * self.r[i] * qd[i]).max(0.0);
                self.chan[i] = -self.coulomb[i] * sg - self.viscous[i] * qd[i];
            } else {
                self.chan[i] = 0.0;
            }
        }
    }

    /// The disturbance estimate `d̂ = ĉ + r` (torque acting on the joints beyond the model).
    fn estimate(&self, i: usize) -> f64 {
        self.chan[i] + self.r[i]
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
    /// The online refresh: reserve and θ' per node, limits of the sets, the sweep's buffers,
    /// the next node to compute and the friction it uses.
    reserve: Vec<Reserve>,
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
        let n = chain.dof();
        let limits = chain.effort_limits();
        let mut data = ModelData::new(&chain);
        let mut dynm = PathDynamics::new(n);
        let mut best = (f64::INFINITY, 1, ctx.path.s_range().0);
        for (k, &s) in ctx.plan.s.iter().enumerate() {
            let mut dth = [0.0; MAX_N];
            dynm.on_path_at_rest(
                ctx.path.as_ref(),
                &chain,
                &mut data,
                &ctx.plan.theta[k][..n],
                s,
                &limits,
                &mut dth[..n],
            )
            .map_err(|e| {
                ModelError::invalid(chain.source.as_ref(), "reserve of the path", e.to_string())
            })?;
            for i in 0..n {
                let sum: f64 = (0..n - 1).map(|dir| dynm.m_tilde[(i, dir)].abs()).sum();
                if sum > 0.0 && limits[i] / sum < best.0 {
                    best = (limits[i] / sum, i + 1, s);
                }
            }
        }
        Ok(best)
    }

    /// Builds the controller from what it may see ([`ControllerContext`]) with its parts and sizes
    /// `opts`; `name` is the scenario's name for it.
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
        let mut data = ModelData::new(&chain);
        let mut dynm = PathDynamics::new(n);
        let mut reserve = Vec::new();
        let mut dtheta = Vec::new();
        let sets = if opts.feasibility {
            // The reserve: the torque of ẍ = ±δ per normal direction at each node; θ' too.
            {
                for (k, &s) in plan.s.iter().enumerate() {
                    let mut dth = [0.0; MAX_N];
                    dynm.on_path_at_rest(
                        ctx.path.as_ref(),
                        &chain,
                        &mut data,
                        &plan.theta[k][..n],
                        s,
                        &limits,
                        &mut dth[..n],
                    )
                    .map_err(|e| {
                        ModelError::invalid(
                            chain.source.as_ref(),
                            "reserve of the path",
                            e.to_string(),
                        )
                    })?;
                    dtheta.push(dth);
                    if opts.reserve_accel <= 0.0 {
                        continue;
                    }
                    let mut r = Reserve::default();
                    let corners = 1usize << (n - 1);
                    for c in 0..corners {
                        for i in 0..n {
                            let mut t = 0.0;
                            for dir in 0..n - 1 {
                                let sign = if c >> dir & 1 == 1 { 1.0 } else { -1.0 };
                                t += dynm.m_tilde[(i, dir)] * sign * opts.reserve_accel;
                            }
                            r.offsets[c][i] = t;
                        }
                    }
                    r.count = corners;
                    reserve.push(r);
                }
            }
            Some(
                ControllableSets::compute_reserved(
                    &chain,
                    ctx.path.as_ref(),
                    &plan.s,
                    &plan.theta[0][..n],
                    &limits,
                    opts.set_margin,
                    &reserve,
                    opts.mvc_margin,
                    opts.interval_ends,
                    &super::set_velocity_limits(plan),
                )
                .map_err(|e| {
                    ModelError::invalid(
                        chain.source.as_ref(),
                        "controllable sets of the path",
                        e.to_string(),
                    )
                })?,
            )
        } else {
            None
        };
        let est = if opts.identify {
            PayloadEstimator::new(
                &chain,
                IdentifyOptions {
                    observer_gain: opts.observer_gain,
                    // Friction always among the columns (else it would pass for inertia);
                    // `friction_model` decides whether it enters b̃.
                    friction: true,
                    // The changes a bench expects (a payload up to about 0.5 kg at the tip, a
                    // link 30 % off its model) cheap, others dear (0.05 kg, 5 mm of centre of
                    // mass); no update about a joint's reversal.
                    prior_payload_kg: 0.5,
                    prior_scale: 0.3,
                    prior_mass: 0.05,
                    prior_moment: 0.005,
                    prior_inertia: 0.0005,
                    sign_band: 0.02,
                    ..IdentifyOptions::default()
                },
            )
        } else {
            None
        };
        // The sets' coefficients move with the estimate: their columns, by difference of the
        // sets' own sampling with each parameter moved (the same θ(s), the kinematics being
        // the same).
        let mut columns = Vec::new();
        if let (Some(e), Some(k), true) = (est.as_ref(), sets.as_ref(), opts.online_sets) {
            columns = vec![[Coefficients::default(); BODY_PARAMS]; k.len()];
            let b = e.body();
            for (j, step) in COLUMN_STEP.iter().enumerate() {
                let mut moved = chain.clone();
                moved.bodies[b] = PayloadEstimator::body_with_change(&chain.bodies[b], j, *step);
                let other = ControllableSets::compute(
                    &moved,
                    ctx.path.as_ref(),
                    &plan.s,
                    &plan.theta[0][..n],
                    &limits,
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
                    .zip(k.coefficients())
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
        }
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
            data,
            limits,
            vlimits,
            speed_capped,
            chain,
            path: ctx.path.clone(),
            plan: ctx.plan.clone(),
            dynm,
            proj: Projector::new(n),
            opts,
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
            dtheta,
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

    /// The controller with a deliberate fault (test use only, through [`super::testing`]).
    #[cfg(feature = "sabotage")]
    pub(crate) fn sabotaged(mut self, sabotage: RobustSabotage) -> Self {
        self.sabotage = sabotage;
        self
    }

    /// Up to `refresh_nodes` nodes of the backward sweep that recomputes the reserved sets with
    /// the adapted friction `F̂ sgn θ' + D̂ θ' ṡ` (ṡ by its chord `ṡ² / √K⁺` between rest and
    /// the current K⁺); at node 0
    /// the new sets replace the old. No allocation.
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
        let scaled = |r: Option<&Reserve>| {
            r.map(|r| {
                let mut r = *r;
                if scale != 1.0 {
                    for o in r.offsets[..r.count].iter_mut() {
                        for v in o[..n].iter_mut() {
                            *v *= scale;
                        }
                    }
                }
                r
            })
        };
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
                shift.c[i] = fc[i] * smooth_sign(dth * v_ref);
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
        for _ in 0..self.opts.refresh_nodes {
            if self.refresh_k == 0 {
                break;
            }
            let k = self.refresh_k - 1;
            let shift = node_shift(k);
            let next = (self.work_lower[k + 1], self.work_upper[k + 1]);
            let at = |j: usize| {
                let r = self.reserve.get(j);
                if self.at_break.get(j).copied().unwrap_or(false) {
                    r.copied()
                } else {
                    scaled(r)
                }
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

    /// The reserve the next sweep takes, as a fraction of the full one (`reserve_accel`).
    fn reserve_fraction(&self) -> f64 {
        let (full, min) = (self.opts.reserve_accel, self.opts.reserve_min);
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
        let decay = (-self.period / self.opts.reserve_hold.max(1e-9)).exp();
        let raised = normal / self.opts.reserve_doubt.max(1e-12);
        self.doubt = (self.doubt * decay).max(raised.min(1.0));
        // A model the estimate had to correct is a model in doubt: the body's change against
        // the sizes the bench's benign cases reach.
        let b = e.body_change();
        let moved = (b[0].abs() / BODY_DOUBT_KG).max(b[1].hypot(b[2]).hypot(b[3]) / BODY_DOUBT_KGM);
        self.doubt = self.doubt.max(moved.min(1.0));
    }

    /// The doubt in the model now (1: the full reserve; see [`RobustOptions::reserve_min`]).
    pub fn model_doubt(&self) -> f64 {
        self.doubt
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
        let g = self.opts.gains;
        let (s0, sf) = self.path.s_range();
        self.data.update(&self.chain, q, qd);
        // The identified body corrects the model (M and b at the measured state) before the
        // path-coordinate dynamics are formed from it.
        // With the identification, its own momentum observer and friction replace the adapted
        // channel's.
        match self.est.as_mut() {
            Some(e) => {
                e.update(&self.chain, &self.data, qd, &self.obs.tau[..n], self.period);
                e.correct(&mut self.data);
            }
            None if self.opts.observer => {
                self.obs.update(n, &self.data, qd, self.period, &self.opts);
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
        // At rest in the terminal phase the estimate is held (see `rest_band_m`).
        let metres_per_s = self.path.length() / (sf - s0);
        if self.opts.rest_band_m > 0.0
            && self.phase == Phase::Terminal
            && self.dynm.pd[n - 1].abs() * metres_per_s < REST_SPEED
        {
            self.rested = true;
        }
        let resting = self.rested;
        // The observed disturbance enters b̃ (and so T̃, the s̈ interval, Ũ' and eq. 17). The
        // observers run on while it is held.
        if self.est.is_some() || self.opts.observer {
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
                self.estimate[i] = if resting { 0.0 } else { fresh[i] };
                #[cfg(feature = "sabotage")]
                if self.sabotage == RobustSabotage::ObserverSignFlipped {
                    self.estimate[i] = -self.estimate[i];
                }
                self.dynm.b_tilde[i] -= self.estimate[i];
                self.dynm.lo[i] = -self.limits[i] - self.dynm.b_tilde[i];
                self.dynm.hi[i] = self.limits[i] - self.dynm.b_tilde[i];
            }
        }
        if self.opts.online_sets
            && (self.est.is_some() || (self.opts.observer && self.opts.friction_model))
        {
            self.update_doubt();
            self.refresh_sets();
        }
        let d = &self.dynm;
        let s = d.p[n - 1];
        let sd = d.pd[n - 1];
        self.s_prev = s;

        // Normal direction first: PID, its integrators started from the first error.
        if !self.started {
            self.started = true;
            if let Some(f) = self.preset {
                for k in 0..n - 1 {
                    self.integral[k] = preset(f, d.p[k] - self.path.x_d()[k], d.pd[k]);
                }
            }
        }
        let (e, xdd_c) = g.normal_pid(d, self.path.x_d(), &self.integral);

        // Along the path.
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
                // Aim ṡ² at the upper edge of the next reserved set, floored at its lower edge.
                let delta = k.grid_step(s).max(sd.abs() * self.period).max(1e-12);
                // Over the last step to the end, aim at rest at sf itself (the distance left,
                // not a whole step: a full step there would overshoot the end).
                let ahead = (s + delta).min(sf);
                k.aim(ahead, x, (ahead - s).max(1e-9))
            }
            (Phase::Tracking, None) => sdd_n + g.ks * (x_n - x),
            // Arriving: within the last band, still moving towards the end faster than rest,
            // the constant deceleration that stops at sf (the aim's last step, continued where a
            // period carries the arm past the band's edge); then the terminal regulator.
            (Phase::Terminal, _)
                if self.opts.rest_band_m > 0.0
                    && s < sf
                    && sd > 0.0
                    && sd * metres_per_s > REST_SPEED
                    && sf - s <= END_BAND * (sf - s0) =>
            {
                -sd * sd / (2.0 * (sf - s))
            }
            (Phase::Terminal, _) => g.terminal_sdd(self.brake, (s, sd), sf, self.s_integral),
        };

        // The path speed yields to the joints' velocity limits as the paper's method's does.
        let sdd_c = if self.speed_capped {
            let vl = &self.vlimits[..n];
            super::cap_speed_command(d, qd, vl, &xdd_c[..n - 1], self.period, sdd_c)
        } else {
            sdd_c
        };

        // Feasibility of ẍ_c, projection onto Ũ' otherwise, and eq. 17 with the observed b̃.
        let r = realise(
            &mut self.proj,
            d,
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
        // Integrators, frozen while the command is not realised (anti-windup, method §6) and
        // within the rest band of the end point.
        let band = self.opts.rest_band_m;
        let in_band = band > 0.0
            && self.phase == Phase::Terminal
            && (sf - s).abs() * metres_per_s <= band
            && e.iter().all(|v| v.abs() <= band);
        let ed: [f64; MAX_NORMALS] =
            std::array::from_fn(|k| if k + 1 < n { self.dynm.pd[k] } else { 0.0 });
        if !in_band {
            advance_integrals(
                (&mut self.integral, &mut self.s_integral),
                &r,
                #[cfg(feature = "sabotage")]
                false,
                &e,
                &at,
                (sf, sdd_c),
                g.terminal_omega,
                self.period,
            );
            // While the normal command is projected the integrators do not wind up (above): they
            // follow the preset instead, so that the transient left when the command is
            // realised again holds no slow pole either (a conditioned integrator).
            if let (Some(f), true) = (self.preset, r.projected) {
                for k in 0..n - 1 {
                    self.integral[k] = preset(f, e[k], ed[k]);
                }
            }
        }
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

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
use super::{
    realise, AraiTachiGains, ControlError, Controller, ControllerContext, Internals, PathState,
    Phase, ProjectionFault, MAX_N,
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
    /// (`reserve_accel`, default 0.5).
    pub reserve_accel: f64,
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
    /// the path and normal to it, the integrators are frozen.
    pub rest_band_m: f64,
}

impl RobustOptions {
    /// The defaults with the PID placed at a triple pole −ω.
    pub fn from_omega(omega: f64) -> Self {
        RobustOptions {
            gains: AraiTachiGains::from_omega(omega, 20.0),
            feasibility: true,
            reserve_accel: 0.5,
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
        }
    }
}

/// Velocity below which the sign of a joint's motion is taken as uncertain (rad/s or m/s):
/// the Coulomb channel is linear in q̇ there.
const SIGN_BAND: f64 = 0.02;

/// Below this tip speed (m/s) the arm counts as at rest for the terminal regulation.
const REST_SPEED: f64 = 1e-3;

/// The terminal regulator takes over this fraction of the path before its end.
const END_BAND: f64 = 1e-5;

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
/// `reserve_accel = 0`, `online_sets = false`.)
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
    period: f64,
    n: usize,
    s_terminal: f64,
    brake: f64,
    // State.
    s_prev: f64,
    integral: [f64; 2],
    s_integral: f64,
    phase: Phase,
    obs: Observer,
    estimate: [f64; MAX_N],
    /// The online refresh: reserve and θ' per node, limits of the sets, the sweep's buffers,
    /// the next node to compute and the friction it uses.
    reserve: Vec<Reserve>,
    dtheta: Vec<[f64; MAX_N]>,
    set_limits: [f64; MAX_N],
    work_lower: Vec<f64>,
    work_upper: Vec<f64>,
    refresh_k: usize,
    sweep_friction: ([f64; MAX_N], [f64; MAX_N]),
    /// The online identification, the sets' coefficient change per unit of each of its body
    /// parameters at each node, and the body change the running sweep uses.
    est: Option<PayloadEstimator>,
    columns: Vec<[Coefficients; BODY_PARAMS]>,
    sweep_body: [f64; BODY_PARAMS],
    /// The offline sets, restored by `reset`.
    initial: Option<(Vec<f64>, Vec<f64>)>,
    sabotage: RobustSabotage,
    /// The arm has come to rest in the terminal phase: the disturbance channel is off.
    rested: bool,
}

impl AraiTachiRobust {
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
        Ok(AraiTachiRobust {
            name: name.to_string(),
            data,
            limits,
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
            integral: [0.0; 2],
            s_integral: 0.0,
            phase: Phase::Tracking,
            obs: Observer::default(),
            estimate: [0.0; MAX_N],
            reserve,
            dtheta,
            set_limits,
            work_lower: vec![0.0; len],
            work_upper: vec![0.0; len],
            refresh_k: len - 1,
            sweep_friction: ([0.0; MAX_N], [0.0; MAX_N]),
            est,
            columns,
            sweep_body: [0.0; BODY_PARAMS],
            initial,
            sabotage: RobustSabotage::None,
            rested: false,
        })
    }

    /// The controller with a deliberate fault (test use only, through [`super::testing`]).
    pub(crate) fn sabotaged(mut self, sabotage: RobustSabotage) -> Self {
        self.sabotage = sabotage;
        self
    }

    /// Up to `refresh_nodes` nodes of the backward sweep that recomputes the reserved sets with
    /// the adapted friction `F̂ sgn θ' + D̂ θ' ṡ` (ṡ linearised at the current K⁺); at node 0
    /// the new sets replace the old. No allocation.
    fn refresh_sets(&mut self) {
        let n = self.n;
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
        }
        let (fc, fv) = self.sweep_friction;
        for _ in 0..self.opts.refresh_nodes {
            if self.refresh_k == 0 {
                break;
            }
            let k = self.refresh_k - 1;
            let x_ref = sets.upper[k].max(1e-6);
            let v_ref = x_ref.sqrt();
            let mut shift = Shift::default();
            for i in 0..n {
                let dth = self.dtheta[k][i];
                shift.c[i] = fc[i] * smooth_sign(dth * v_ref) + 0.5 * fv[i] * dth * v_ref;
                shift.b[i] = 0.5 * fv[i] * dth / v_ref;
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
            let next = (self.work_lower[k + 1], self.work_upper[k + 1]);
            let (lo, hi) = sets.node_interval(
                k,
                &self.set_limits[..n],
                &shift,
                self.reserve.get(k),
                self.opts.mvc_margin,
                next,
                sets.lower[k],
            );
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
        self.integral = [0.0; 2];
        self.s_integral = 0.0;
        self.phase = Phase::Tracking;
        self.obs = Observer::default();
        self.estimate = [0.0; MAX_N];
        if let Some(e) = self.est.as_mut() {
            e.reset();
        }
        self.sweep_body = [0.0; BODY_PARAMS];
        self.rested = false;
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
                self.estimate[i] = match (resting, self.sabotage) {
                    (true, _) => 0.0,
                    (false, RobustSabotage::ObserverSignFlipped) => -fresh[i],
                    (false, RobustSabotage::None) => fresh[i],
                };
                self.dynm.b_tilde[i] -= self.estimate[i];
                self.dynm.lo[i] = -self.limits[i] - self.dynm.b_tilde[i];
                self.dynm.hi[i] = self.limits[i] - self.dynm.b_tilde[i];
            }
        }
        if self.opts.online_sets
            && (self.est.is_some() || (self.opts.observer && self.opts.friction_model))
        {
            self.refresh_sets();
        }
        let d = &self.dynm;
        let s = d.p[n - 1];
        let sd = d.pd[n - 1];
        self.s_prev = s;

        // Normal direction first: PID.
        let (e, xdd_c) = g.normal_pid(d, self.path.x_d(), &self.integral);

        // Along the path.
        let (x_n, sdd_n) = self.plan.state(s.clamp(s0, sf));
        if s >= self.s_terminal.min(sf - END_BAND * (sf - s0))
            || super::stalling(self.path.as_ref(), s, sd, x_n)
        {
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
            (Phase::Terminal, _) => g.terminal_sdd(self.brake, (s, sd), sf, self.s_integral),
        };

        // Feasibility of ẍ_c, projection onto Ũ' otherwise, and eq. 17 with the observed b̃.
        let r = realise(
            &mut self.proj,
            d,
            &self.limits,
            &xdd_c,
            sdd_c,
            (s, sd, s0),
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
        if !in_band {
            advance_integrals(
                (&mut self.integral, &mut self.s_integral),
                &r,
                false,
                &e,
                &at,
                (sf, sdd_c),
                g.terminal_omega,
                self.period,
            );
        }
        *out = r.internals(&at, &xdd_c, sdd_c);
        Ok(())
    }
}

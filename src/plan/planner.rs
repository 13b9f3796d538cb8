//! The minimum-time profile along the path under the joint torque limits (method §3).
//!
//! The method is the classical one (Bobrow; Shin & McKay; Pfeiffer & Johanni) written as two
//! integrations in the phase plane `(s, x = ṡ²)`:
//!
//! 1. Sample the arm on a grid of `resolution` uniform intervals, and insert exact nodes at
//!    every zero-inertia point (`a_i(s) = 0`, found by root finding on the exact dynamics) and at
//!    every local minimum of the maximum velocity curve (MVC), where the optimal profile touches
//!    it. Elsewhere the MVC and the profile are smooth and the grid resolves them to second
//!    order.
//! 2. Backward from `(sf, 0)`, integrate the maximum-deceleration curve `dx/ds = 2 s̈_min(s, x)`
//!    (Heun's second-order scheme), clipped to the MVC: `B(s)`, the fastest state from which
//!    the arm can still stop at sf.
//! 3. Forward from `(s0, 0)`, integrate the maximum-acceleration curve `dx/ds = 2 s̈_max`,
//!    clipped to `B`. The result is bang-bang: acceleration arcs and deceleration arcs meeting
//!    at switching points, touching the MVC at zero-inertia and tangent points.
//!
//! The clipped curves are upper bounds on every feasible profile (no feasible state lies above
//! a maximum-deceleration curve that ends on the MVC or at sf), and the forward curve is
//! realised, so the result is the optimum up to the second-order integration error; the
//! convergence test doubles and halves the resolution.

use std::time::Instant;

use super::constraints::{velocity_curve, Coefficients, MAX_DOF};
use super::profile::{
    layer_mode, ActiveBound, Bound, Plan, SingularPoint, SwitchKind, SwitchPoint, VelocitySegment,
};
use super::sampler::{Sample, Sampler};
use super::{verify, PlanError};
use crate::model::Chain;
use crate::path::PathMap;

/// Planner options. Start from `Default::default()` and set fields (the struct is
/// `#[non_exhaustive]`).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct PlanOptions {
    /// Uniform intervals over `[s0, sf]`; `None` (the default): chosen by the planner, which
    /// starts from [`DEFAULT_RESOLUTION`] uniform intervals and refines the grid locally where
    /// the plan's torque leaves the limits, until the largest excess is at most
    /// [`TARGET_EXCESS`] ([`plan`]).
    pub resolution: Option<usize>,
    /// Fraction of each torque limit the plan may use, in (0, 1] (default 1.0): the feedback's
    /// headroom at the singular points, where the plan touches the velocity curve (method §6,
    /// "singular points"); the controllers use the full limits.
    pub torque_margin: f64,
    /// Sub-samples per interval of the verification replay (default 10).
    pub verify_factor: usize,
    /// Whether each joint's URDF `<limit velocity>` bounds the plan (default true): joint i
    /// moves at `θ'_i(s) ṡ`, so `ṡ² ≤ (margin · v_i / θ'_i(s))²`, and the maximum velocity
    /// curve is the lower of this velocity curve and the torque one. A joint whose
    /// `<limit velocity>` is 0 has none (as the plant's overspeed trip reads it). False: the
    /// paper's torque-only problem, the same plan bit for bit as before velocity limits.
    pub velocity_limits: bool,
    /// Fraction of each velocity limit the plan may use, in (0, 1] (default 1.0), as
    /// [`torque_margin`](Self::torque_margin) is of each torque limit.
    pub velocity_margin: f64,
}

impl Default for PlanOptions {
    fn default() -> Self {
        PlanOptions {
            resolution: None,
            torque_margin: 1.0,
            verify_factor: 10,
            velocity_limits: true,
            velocity_margin: 1.0,
        }
    }
}

/// The uniform intervals the adaptive default starts from (and today's explicit default).
pub const DEFAULT_RESOLUTION: usize = 500;

/// The replay excess the adaptive default refines to (0.05 % of a limit), a tenth of the
/// verification bound [`verify::MAX_REPLAY_EXCESS`].
pub const TARGET_EXCESS: f64 = 5e-4;

/// The adaptive default's cap: at most this many intervals in its grid (before the inserted
/// points) and this many refinement rounds; a plan that reaches either is kept as it is (its
/// replay still has to pass [`verify::MAX_REPLAY_EXCESS`]).
pub const MAX_ADAPTIVE_INTERVALS: usize = 200_000;
/// See [`MAX_ADAPTIVE_INTERVALS`].
pub const MAX_ADAPTIVE_ROUNDS: usize = 24;

/// The grid the planner samples before its inserted points: the nodes, and the uniform step
/// they were laid out with (the IK seeds' prediction step, kept exactly as the uniform grid had
/// it so that an unrefined adaptive plan is bit for bit the explicit plan at the same count).
struct Base {
    s: Vec<f64>,
    uniform_h: Option<f64>,
    /// The uniform count it started from (the zero-inertia slopes' difference step).
    count: usize,
}

impl Base {
    fn uniform(s0: f64, sf: f64, count: usize) -> Self {
        Base {
            s: (0..=count)
                .map(|k| s0 + (sf - s0) * k as f64 / count as f64)
                .collect(),
            uniform_h: Some((sf - s0) / count as f64),
            count,
        }
    }

    fn intervals(&self) -> usize {
        self.s.len() - 1
    }
}

/// Where the velocity curve has no bound (no velocity-dependent torque), `x` is capped here.
const X_CAP: f64 = 1e12;

/// The profile as it is built, node by node.
struct Profile {
    s: Vec<f64>,
    x: Vec<f64>,
    u_start: Vec<f64>,
    u_end: Vec<f64>,
    layer: Vec<[f64; 2]>,
    theta: Vec<[f64; MAX_DOF]>,
    mvc: Vec<f64>,
    /// The velocity limits' curve at each node.
    vel: Vec<f64>,
    /// The arc each interval lies on.
    arcs: Vec<Arc>,
    /// The arm at each node (its coefficients, for the adaptive default's estimate).
    samples: Vec<Sample>,
}

impl Profile {
    fn with_capacity(m: usize) -> Self {
        Profile {
            s: Vec::with_capacity(m),
            x: Vec::with_capacity(m),
            u_start: Vec::with_capacity(m),
            u_end: Vec::with_capacity(m),
            layer: Vec::with_capacity(m),
            theta: Vec::with_capacity(m),
            mvc: Vec::with_capacity(m),
            vel: Vec::with_capacity(m),
            arcs: Vec::with_capacity(m),
            samples: Vec::with_capacity(m),
        }
    }
    fn push_node(&mut self, nd: &Sample, x: f64, mvc: f64, vel: f64) {
        self.s.push(nd.s);
        self.x.push(x);
        self.theta.push(nd.theta);
        self.mvc.push(mvc);
        self.vel.push(vel);
        self.samples.push(*nd);
    }
    fn push_interval(&mut self, u0: f64, u1: f64) {
        self.push_layer(u0, u1, [0.0; 2]);
    }
    fn push_layer(&mut self, u0: f64, u1: f64, layer: [f64; 2]) {
        self.u_start.push(u0);
        self.u_end.push(u1);
        self.layer.push(layer);
    }
}

/// One step of the maximum-acceleration curve from `(s_0, x0)` over `h`, Heun's, or a
/// boundary layer's where it is stiff ([`layer_step`]): `(s̈ at the start, s̈ at the end, x at
/// the end, the layer's rates J at both ends)` (`0, 0` for Heun's).
fn heun_accel(
    n0: &Sample,
    n1: &Sample,
    limits: &[f64],
    x0: f64,
    h: f64,
    mvc0: f64,
    mvc1: f64,
) -> (f64, f64, f64, f64, f64) {
    let a0 = accel(n0, limits, x0, mvc0);
    if let Some(r) = layer_step((n0, x0, a0, mvc0), (n1, mvc1), limits, h, true) {
        return r;
    }
    let pred = clamp_or_point(x0 + 2.0 * h * a0, 0.0, mvc1);
    let a1 = accel(n1, limits, pred, mvc1);
    (a0, a1, x0 + h * (a0 + a1), 0.0, 0.0)
}

/// One backward step of the maximum-deceleration curve from `(s_1, x1)` over `h`, Heun's, or a
/// boundary layer's where it is stiff ([`layer_step`]): `(s̈ at the start, s̈ at the end, x at
/// the start, the layer's rates J at both ends)` (`0, 0` for Heun's).
fn heun_decel(
    n0: &Sample,
    n1: &Sample,
    limits: &[f64],
    x1: f64,
    h: f64,
    mvc0: f64,
    mvc1: f64,
) -> (f64, f64, f64, f64, f64) {
    let d1 = decel(n1, limits, x1, mvc1);
    if let Some(r) = layer_step((n1, x1, d1, mvc1), (n0, mvc0), limits, h, false) {
        return r;
    }
    let pred = clamp_or_point(x1 - 2.0 * h * d1, 0.0, mvc0);
    let d0 = decel(n0, limits, pred, mvc0);
    (d0, d1, x1 - h * (d0 + d1), 0.0, 0.0)
}

/// A step is stiff, and taken as a boundary layer ([`layer_step`]), where the bound's slope in
/// `ṡ²` times the interval, `|J h|` with `J = 2 ∂s̈/∂(ṡ²)`, is above this on the interval's mean
/// and above half of it at each end (of one sign): Heun's scheme has a mode `e^{Jτ}` right to
/// second order only where `|J h|` is small (and is unstable above 2), and next to a curvature
/// break `|J h|` reaches 17 at 500 intervals, 2 at 4000 (docs/planner.md, the sharp layer).
const LAYER_STIFFNESS: f64 = 0.2;
/// ... and below this (`e^{40}`: the mode's range within an interval that f64 keeps).
const LAYER_STIFFNESS_MAX: f64 = 40.0;
/// A layer step is kept only where the bound at the end it reached is on the piece it was
/// linearised on (its slope within 5 %) and its path acceleration there within this fraction of
/// the step's larger one; else the interval takes Heun's step.
const LAYER_CONSISTENCY: f64 = 0.03;

/// The maximum acceleration (`upper`) or deceleration at a sample and `x`.
fn bound_of(nd: &Sample, limits: &[f64], x: f64, mvc: f64, upper: bool) -> f64 {
    if upper {
        accel(nd, limits, x, mvc)
    } else {
        decel(nd, limits, x, mvc)
    }
}

/// `J = 2 ∂f/∂x` of a bound f (accel or decel) at a sample, by a one-sided difference toward
/// `dir` (the side the step goes to), kept within `[0, mvc]`.
fn bound_slope(nd: &Sample, limits: &[f64], x: f64, mvc: f64, upper: bool, dir: f64) -> f64 {
    let f = |x: f64| bound_of(nd, limits, x, mvc, upper);
    let dx = 1e-7 * x.abs().max(1e-6);
    let mut sgn = if dir < 0.0 { -1.0 } else { 1.0 };
    if x + sgn * dx > mvc || x + sgn * dx < 0.0 {
        sgn = -sgn;
    }
    2.0 * (f(x + sgn * dx) - f(x)) / (sgn * dx)
}

/// x over one interval in a layer: `x = A + Bτ + K E(τ)`, `A + Bτ` the outer solution
/// (the slow course `x*` and its first correction `x*'/J`), `E` the layer's mode. Given x at
/// one end, returns `(x at the other end, u0, u1)`.
fn layer_solve(
    xs0: f64,
    xs1: f64,
    j0: f64,
    j1: f64,
    h: f64,
    x_known: f64,
    known_at_end: bool,
) -> (f64, f64, f64) {
    let b = (xs1 - xs0) / h;
    let jm = 0.5 * (j0 + j1);
    let a = xs0 + b / jm;
    let (e0, e1) = (layer_mode(j0, j1, h, 0.0), layer_mode(j0, j1, h, h));
    let (k, other) = if known_at_end {
        let k = (x_known - a - b * h) / e1;
        (k, a + k * e0)
    } else {
        let k = (x_known - a) / e0;
        (k, a + b * h + k * e1)
    };
    (other, 0.5 * (b + k * j0 * e0), 0.5 * (b + k * j1 * e1))
}

/// One step of an arc as a boundary layer, or `None` where it is not stiff (Heun's step then):
/// the arc's bound (`upper`: the maximum acceleration, integrated forward from the interval's
/// start; else the maximum deceleration, backward from its end) linearised in `ṡ²` at each end,
/// `2 s̈ = J (x − x*)`, and `x' = J (x − x*)` solved over the interval with `x*` and `J` linear
/// between the ends ([`layer_solve`]). `known`/`other` are the interval's end it starts from and
/// its far end, `(sample, x, s̈ there, velocity curve)` at the first, `(sample, velocity curve)`
/// at the second. Returns `(s̈ at the start, s̈ at the end, x at the far end, J at the start, J
/// at the end)`.
fn layer_step(
    known: (&Sample, f64, f64, f64),
    other: (&Sample, f64),
    limits: &[f64],
    h: f64,
    upper: bool,
) -> Option<(f64, f64, f64, f64, f64)> {
    let (nk, xk, uk, mvck) = known;
    let (no, mvco) = other;
    if h <= 0.0 || nk.slope.is_some() || no.slope.is_some() {
        return None;
    }
    // Forward (accel) or backward (decel) in s.
    let dir = if upper { 1.0 } else { -1.0 };
    let bound = |nd: &Sample, x: f64, mvc: f64| bound_of(nd, limits, x, mvc, upper);
    let stiff = |j: f64, share: f64| j.abs() * h > share * LAYER_STIFFNESS;
    // A cheap bound first: below the velocity curve the bound is the max (or min) of the rows'
    // linear functions of x = ṡ², so its difference quotient is at most the steepest row's
    // slope `|b_i / a_i|` (plus the quotient's rounding); where even that is not stiff, no
    // step is, and the quotient need not be taken (the same decision, without its two
    // evaluations of the bound).
    if xk < mvck * (1.0 - 1e-6) {
        let c = &nk.coef;
        let steepest = (0..c.n).fold(0.0f64, |m, i| m.max((c.b[i] / c.a[i]).abs()));
        let dx = 1e-7 * xk.abs().max(1e-6);
        let rounding = 8.0 * f64::EPSILON * (uk.abs() + 1.0) / dx;
        if (2.0 * steepest + rounding) * h <= 0.25 * LAYER_STIFFNESS {
            return None;
        }
    }
    let jk = bound_slope(nk, limits, xk, mvck, upper, dir * uk);
    if !(stiff(jk, 0.5) && jk.abs() * h < LAYER_STIFFNESS_MAX) {
        return None;
    }
    let xsk = xk - 2.0 * uk / jk;
    // The far end's linearisation about the mode of the known end's, frozen.
    let xo_pred = clamp_or_point(xsk + (xk - xsk) * (dir * jk * h).exp(), 0.0, mvco);
    let uo_pred = bound(no, xo_pred, mvco);
    let jo = bound_slope(no, limits, xo_pred, mvco, upper, dir * uo_pred);
    if !(stiff(jo, 0.5) && stiff(0.5 * (jk + jo), 1.0) && jk * jo > 0.0) {
        return None;
    }
    let xso = xo_pred - 2.0 * uo_pred / jo;
    let (j0, j1, xs0, xs1) = if upper {
        (jk, jo, xsk, xso)
    } else {
        (jo, jk, xso, xsk)
    };
    let (xo, u0, u1) = layer_solve(xs0, xs1, j0, j1, h, xk, !upper);
    if !(xo.is_finite() && xo >= 0.0 && xo <= mvco) {
        return None;
    }
    // The far end on the piece of the bound it was linearised on, and the step's path
    // acceleration there on the bound; else Heun's step.
    let uo = if upper { u1 } else { u0 };
    let bo = bound(no, xo, mvco);
    let jx = bound_slope(no, limits, xo, mvco, upper, dir * bo);
    let ok = (jx - jo).abs() <= 0.05 * jo.abs()
        && (bo - uo).abs() <= LAYER_CONSISTENCY * u0.abs().max(u1.abs());
    ok.then_some((u0, u1, xo, j0, j1))
}

/// Where an acceleration arc meets the deceleration bound inside an interval.
struct Crossing {
    sample: Sample,
    x: f64,
    mvc: f64,
    /// Acceleration arc stages on `[s_k, s_c]`, deceleration stages on `[s_c, s_k+1]`.
    a0: f64,
    a1: f64,
    d0: f64,
    d1: f64,
    d_layer: [f64; 2],
}

/// The Illinois variant of regula falsi, shared by the planner's two root searches: the
/// function's values at the bracket's ends, and which end moved last (an end kept twice in a
/// row has its value halved, so that the bracket closes from both sides).
struct Illinois {
    flo: f64,
    fhi: f64,
    side: i8,
}

impl Illinois {
    fn new(flo: f64, fhi: f64) -> Self {
        Illinois { flo, fhi, side: 0 }
    }

    /// Where the secant through the ends crosses zero, as a fraction of the bracket.
    fn fraction(&self) -> f64 {
        self.flo / (self.flo - self.fhi)
    }

    /// The new point, of value `f`, replaces the low end (`to_lo`) or the high end.
    fn update(&mut self, f: f64, to_lo: bool) {
        if to_lo {
            self.flo = f;
            if self.side == -1 {
                self.fhi *= 0.5;
            }
            self.side = -1;
        } else {
            self.fhi = f;
            if self.side == 1 {
                self.flo *= 0.5;
            }
            self.side = 1;
        }
    }
}

/// Finds the s in an interval where the Heun acceleration arc from `(s_k, x_k)` equals the
/// Heun deceleration arc ending at `(s_k+1, B_k+1)` (Illinois regula falsi on the fraction of
/// the interval). `None` if the crossing is within rounding of an end.
fn find_crossing(
    sampler: &mut Sampler,
    left: (&Sample, f64, f64),
    right: (&Sample, f64, f64),
    limits: &[f64],
    chain: &Chain,
) -> Result<Option<Crossing>, PlanError> {
    let (n0, x0, mvc0) = left;
    let (n1, x1, mvc1) = right;
    let h = n1.s - n0.s;
    let eval = |sampler: &mut Sampler, w: f64| -> Result<(f64, Crossing), PlanError> {
        let s = n0.s + w * h;
        let sample = sampler.sample(s, &Sampler::predict(n0, w * h))?;
        let mvc = speed_limit(&sample, limits, chain)?.min(X_CAP);
        let (a0, a1, xf, _, _) = heun_accel(n0, &sample, limits, x0, w * h, mvc0, mvc);
        let (d0, d1, xb, dj0, dj1) = heun_decel(&sample, n1, limits, x1, (1.0 - w) * h, mvc, mvc1);
        let xb = xb.min(mvc);
        // Make the accel side end exactly on the crossing value.
        let a1 = if w > 0.0 {
            (xb - x0) / (w * h) - a0
        } else {
            a1
        };
        let c = Crossing {
            sample,
            x: xb,
            mvc,
            a0,
            a1,
            d0,
            d1,
            d_layer: [dj0, dj1],
        };
        Ok((xf - xb, c))
    };
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    let (flo, _) = eval(sampler, 1e-9)?;
    let (fhi, _) = eval(sampler, 1.0 - 1e-9)?;
    if flo >= 0.0 || fhi <= 0.0 {
        return Ok(None);
    }
    let mut rf = Illinois::new(flo, fhi);
    let mut best: Option<(f64, Crossing)> = None;
    for _ in 0..40 {
        // Regula falsi kept 1e-12 inside the bracket; a bracket narrower than that is a
        // point (its midpoint), never an inverted interval.
        let w = clamp_or_point(
            lo + (hi - lo) * rf.flo / (rf.flo - rf.fhi),
            lo + 1e-12,
            hi - 1e-12,
        );
        let (f, c) = eval(sampler, w)?;
        let done = f.abs() <= 1e-13 * c.x.max(1e-9) || hi - lo < 1e-12;
        if best.as_ref().is_none_or(|(bf, _)| f.abs() < bf.abs()) {
            best = Some((f, c));
        }
        if done {
            break;
        }
        if f < 0.0 {
            lo = w;
        } else {
            hi = w;
        }
        rf.update(f, f < 0.0);
    }
    Ok(best.map(|(_, c)| c))
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Arc {
    Accel,
    Decel,
    /// On a joint's velocity limit.
    Velocity,
}

/// Plans the minimum-time rest-to-rest motion of `chain` along `path`, starting the
/// inverse kinematics at `ik_seed` (joint positions near the wanted solution at s0).
///
/// With an explicit [`PlanOptions::resolution`] the grid is that many uniform intervals (plus
/// the inserted points). Without one the planner chooses: it plans on
/// [`DEFAULT_RESOLUTION`] uniform intervals, estimates each interval's torque excess from its
/// own coefficients (at both ends and the middle) and Heun's error in `ṡ²` there, splits every
/// interval whose estimate is above 40 % of [`TARGET_EXCESS`] into `⌈√(excess / that)⌉` (2–16)
/// parts and plans again, until no estimate is above 80 % of the target; then the verification
/// replay must find at most [`TARGET_EXCESS`], or every interval where it finds more than 40 %
/// of it is split too, while each such round cuts the replay's excess by a tenth. It stops at
/// [`MAX_ADAPTIVE_INTERVALS`] or [`MAX_ADAPTIVE_ROUNDS`]. A plan that needs no refinement is
/// bit for bit the plan at the explicit default resolution. [`Plan::resolution`] is the
/// grid's interval count, [`Plan::resolution_auto`] says it was chosen.
pub fn plan(
    chain: &Chain,
    path: &dyn PathMap,
    ik_seed: &[f64],
    options: &PlanOptions,
) -> Result<Plan, PlanError> {
    let started = Instant::now();
    check_options(options)?;
    let n = chain.dof();
    let auto = options.resolution.is_none();
    // Only the adaptive default's rounds ask for a sample (or a replay point) again: a plan on
    // an explicit grid remembers nothing (the same bits, and a tenth of the memory at 10⁶
    // intervals).
    let mut sampler = if auto {
        Sampler::remembering(chain, path)?
    } else {
        Sampler::new(chain, path)?
    };
    let mut replayer = None;
    let mut per_interval = Vec::new();
    let mut last_replay = f64::INFINITY;
    if ik_seed.len() != n {
        return Err(PlanError::Option {
            field: "ik_seed",
            value: format!("{ik_seed:?}"),
            reason: format!("needs {n} joint values"),
        });
    }
    let limits: Vec<f64> = chain
        .joints
        .iter()
        .map(|j| j.effort * options.torque_margin)
        .collect();
    let vlimits = velocity_limits(chain, options);
    let (s0, sf) = path.s_range();
    let count = options.resolution.unwrap_or(DEFAULT_RESOLUTION);
    let mut base = Base::uniform(s0, sf, count);
    let mut verify_ms = 0.0;
    let mut rounds = 0;
    loop {
        let planned = plan_on(
            &mut sampler,
            chain,
            path,
            ik_seed,
            &base,
            (&limits, &vlimits),
            options,
        );
        let (mut plan, samples) = match planned {
            Ok(p) => p,
            // A grid too coarse for a short piece of the path (a blend of a millimetre against
            // intervals of several) can leave no positive speed where the path is feasible: the
            // adaptive default refines there instead of giving that verdict, and says so where
            // its caps stop it.
            Err(PlanError::Infeasible { s, reason }) if auto => {
                if rounds < MAX_ADAPTIVE_ROUNDS && refine_at_failure(&mut base, &path.breaks(), s) {
                    rounds += 1;
                    continue;
                }
                return Err(PlanError::Infeasible {
                    s,
                    reason: format!(
                        "{reason} (the adaptive default refined its grid to {} intervals in {rounds} rounds, and stopped at its cap of {MAX_ADAPTIVE_INTERVALS} intervals or {MAX_ADAPTIVE_ROUNDS} rounds)",
                        base.intervals()
                    ),
                });
            }
            Err(e) => return Err(e),
        };
        plan.resolution_auto = auto;
        let can_refine = auto && rounds < MAX_ADAPTIVE_ROUNDS;
        if can_refine {
            let estimate = estimate_excess(&mut sampler, &plan, &samples, chain)?;
            let worst = estimate.iter().fold(0.0f64, |m, v| m.max(*v));
            if worst > ESTIMATE_DONE * TARGET_EXCESS
                && refine(
                    &mut base,
                    &plan.s,
                    &estimate,
                    ESTIMATE_SPLIT * TARGET_EXCESS,
                )
            {
                rounds += 1;
                continue;
            }
        }
        plan.plan_time_ms = started.elapsed().as_secs_f64() * 1e3 - verify_ms;
        if options.verify_factor > 0 {
            let t = Instant::now();
            let replayer = match &mut replayer {
                Some(r) => r,
                None => replayer.insert(verify::Replayer::new(chain, path, auto)?),
            };
            let v = replayer.replay(&plan, options.verify_factor, Some(&mut per_interval))?;
            verify_ms += t.elapsed().as_secs_f64() * 1e3;
            // The estimate missed it: split every interval where the replay finds more than
            // the estimate's threshold (what the replay sees, not the coefficients), as long as
            // each such round cuts the replay's excess by a tenth at least (where it does not,
            // the excess is the replay's own floor, not the grid's: a curvature radius of a few
            // millimetres against its difference step).
            // Torque and speed alike (each relative to its own limit).
            let worst = v.max_excess.max(v.max_velocity_excess);
            let progress = worst < 0.9 * last_replay;
            last_replay = worst;
            if can_refine
                && progress
                && worst > TARGET_EXCESS
                && refine(
                    &mut base,
                    &plan.s,
                    &per_interval,
                    ESTIMATE_SPLIT * TARGET_EXCESS,
                )
            {
                rounds += 1;
                continue;
            }
            plan.max_torque_excess = v.max_excess;
            plan.max_excess_s = v.at_s;
            plan.max_velocity_excess = v.max_velocity_excess;
            plan.max_velocity_excess_s = v.velocity_at_s;
            if v.max_excess.is_nan() || v.max_excess > verify::MAX_REPLAY_EXCESS {
                return Err(PlanError::Verification {
                    s: v.at_s,
                    excess: v.max_excess,
                    bound: verify::MAX_REPLAY_EXCESS,
                });
            }
            if v.max_velocity_excess.is_nan() || v.max_velocity_excess > verify::MAX_REPLAY_EXCESS {
                return Err(PlanError::VelocityVerification {
                    s: v.velocity_at_s,
                    excess: v.max_velocity_excess,
                    bound: verify::MAX_REPLAY_EXCESS,
                });
            }
        }
        return Ok(plan);
    }
}

/// The planning velocity limits: margin × `<limit velocity>` per joint, infinite for a joint
/// whose limit is 0 (none, as the plant's overspeed trip reads it) or with velocity limits off.
pub(crate) fn velocity_limits(chain: &Chain, options: &PlanOptions) -> Vec<f64> {
    chain
        .joints
        .iter()
        .map(|j| {
            if options.velocity_limits && j.velocity > 0.0 {
                j.velocity * options.velocity_margin
            } else {
                f64::INFINITY
            }
        })
        .collect()
}

/// The adaptive default stops refining when no interval's estimate is above this fraction of
/// [`TARGET_EXCESS`] (the replay's ten points per interval find a little more than the
/// estimate's three).
const ESTIMATE_DONE: f64 = 0.8;
/// ... and, when it refines, splits the intervals whose estimate is above this fraction.
const ESTIMATE_SPLIT: f64 = 0.4;

/// The integration error of `x = ṡ²` over one interval, relative to `x` there, that the
/// adaptive default refines to: where an arc's path acceleration bends within an interval
/// (the start from rest, say), the trapezoid of Heun's scheme misses Simpson's correction
/// `(4h/3)(s̈_mid − (s̈_0 + s̈_1)/2)`, a profile slower than the optimum but within the
/// limits, which the torque estimate cannot see. It counts as the target excess when this
/// large.
const X_ERROR_TARGET: f64 = 1e-3;

/// The torque excess of the plan's own `(x, s̈)` under the planner's coefficients, relative to
/// each effort, per interval: the largest at its two ends (the nodes' coefficients) and at its
/// middle (the arm placed on the path there). Zero-length intervals (the two sides of a
/// curvature break) have none.
fn estimate_excess(
    sampler: &mut Sampler,
    plan: &Plan,
    samples: &[Sample],
    chain: &Chain,
) -> Result<Vec<f64>, PlanError> {
    let n = plan.n;
    let (s0, sf) = plan.s_range();
    let h_min = 1e-9 * (sf - s0);
    let excess = |c: &Coefficients, x: f64, u: f64| {
        (0..n).fold(0.0f64, |m, i| {
            m.max((c.torque(i, x, u).abs() - plan.limits[i]) / chain.joints[i].effort)
        })
    };
    // Speed beyond the velocity limits, relative to each `<limit velocity>` (0 within them).
    let speeding = |dtheta: &[f64; MAX_DOF], x: f64| {
        let sd = x.max(0.0).sqrt();
        (0..n).fold(0.0f64, |m, i| {
            let v = plan.velocity_limits[i];
            if v.is_finite() {
                m.max((dtheta[i].abs() * sd - v) / chain.joints[i].velocity)
            } else {
                m
            }
        })
    };
    let on_mvc = |k: usize| plan.mvc[k] < X_CAP && plan.x[k] >= plan.mvc[k] * (1.0 - 1e-9);
    let m = plan.s.len();
    let mut out = vec![0.0; m - 1];
    for k in 0..m - 1 {
        let h = plan.s[k + 1] - plan.s[k];
        if h < h_min {
            continue;
        }
        let ends = excess(&samples[k].coef, plan.x[k], plan.u_start[k]).max(excess(
            &samples[k + 1].coef,
            plan.x[k + 1],
            plan.u_end[k],
        ));
        let s = plan.s[k] + 0.5 * h;
        let mut seed = [0.0; MAX_DOF];
        for i in 0..n {
            seed[i] = 0.5 * (plan.theta[k][i] + plan.theta[k + 1][i]);
        }
        let mid = sampler.sample(s, &seed)?;
        let (x, u) = plan.state(s);
        out[k] = ends.max(excess(&mid.coef, x, u)).max(0.0);
        out[k] = out[k]
            .max(speeding(&samples[k].dtheta, plan.x[k]))
            .max(speeding(&samples[k + 1].dtheta, plan.x[k + 1]))
            .max(speeding(&mid.dtheta, x));
        if !(on_mvc(k) || on_mvc(k + 1)) {
            // The arc's own path acceleration at the middle: the bound the plan follows there.
            if let Some((d, a)) = mid.coef.accel_bounds(&plan.limits, x) {
                let bend = if (u - a).abs() <= (u - d).abs() {
                    a - u
                } else {
                    d - u
                };
                let scale = plan.x[k].max(plan.x[k + 1]).max(x);
                if scale > 0.0 {
                    let error = (4.0 * h / 3.0 * bend).abs() / scale;
                    out[k] = out[k].max(error / X_ERROR_TARGET * TARGET_EXCESS);
                }
            }
        }
    }
    // The intervals from and to rest: the node times' `2h / (ṡ_k + ṡ_k+1)` is the time of a
    // constant path acceleration, and where it changes over an interval that starts (or ends)
    // at rest the time is off by a fraction of the interval's own, first order in the interval.
    // The two ends' errors have opposite signs (the start's time too long, the end's too short)
    // and cancel on a symmetric motion: their sum is the duration's error, and where it is above
    // the target both rest intervals are refined alike.
    let m = plan.s.len();
    let ends = [(0, true), (m - 2, false)];
    let mut net = 0.0;
    for (k, rest_at_start) in ends {
        let (x0, x1) = (plan.x[k], plan.x[k + 1]);
        if (rest_at_start && x0 != 0.0) || (!rest_at_start && x1 != 0.0) {
            continue;
        }
        let h = plan.s[k + 1] - plan.s[k];
        let (u_rest, u_other) = if rest_at_start {
            (plan.u_start[k], plan.u_end[k])
        } else {
            (-plan.u_end[k], -plan.u_start[k])
        };
        if let Some(t) = time_from_rest(h, u_rest, u_other) {
            net += plan.t[k + 1] - plan.t[k] - t;
        }
    }
    if plan.duration > 0.0 && net.is_finite() {
        let error = net.abs() / plan.duration / T_ERROR_TARGET * TARGET_EXCESS;
        for (k, _) in ends {
            out[k] = out[k].max(error);
        }
    }
    Ok(out)
}

/// The error in the duration, relative to it, from the time stamps of the intervals from and to
/// rest, that the adaptive default refines them to (a tenth of the goal of 2e-4 from the
/// converged optimum).
const T_ERROR_TARGET: f64 = 2e-5;

/// The time the plan's own profile takes over an interval of length h from rest, its path
/// acceleration linear from `u_rest` at rest to `u_other`: `x(τ) = 2 u_rest τ + (u_other −
/// u_rest) τ²/h`, and with `τ = h v²` the integral `∫ dτ/√x = 2√h ∫₀¹ dv / √(2 u_rest +
/// (u_other − u_rest) v²)` has a smooth integrand (five-point Gauss–Legendre). `None` where the
/// profile does not leave rest.
fn time_from_rest(h: f64, u_rest: f64, u_other: f64) -> Option<f64> {
    const GAUSS: [(f64, f64); 5] = [
        (-0.906_179_845_938_664, 0.236_926_885_056_189),
        (-0.538_469_310_105_683, 0.478_628_670_499_366),
        (0.0, 0.568_888_888_888_889),
        (0.538_469_310_105_683, 0.478_628_670_499_366),
        (0.906_179_845_938_664, 0.236_926_885_056_189),
    ];
    if !(u_rest > 0.0 && u_rest + u_other > 0.0 && h > 0.0) {
        return None;
    }
    let sum: f64 = GAUSS
        .iter()
        .map(|&(z, w)| {
            let v = 0.5 * (z + 1.0);
            0.5 * w / (2.0 * u_rest + (u_other - u_rest) * v * v).sqrt()
        })
        .sum();
    Some(2.0 * h.sqrt() * sum)
}

/// Splits every interval of the base grid that holds the middle of a plan interval whose
/// estimate is above `threshold` into `⌈√(estimate / threshold)⌉` (2–16) equal parts (the
/// excess falls with the square of the interval). False if nothing was split or the grid would
/// pass [`MAX_ADAPTIVE_INTERVALS`].
fn refine(base: &mut Base, s: &[f64], estimate: &[f64], threshold: f64) -> bool {
    let mut split = vec![1usize; base.intervals()];
    for (k, &e) in estimate.iter().enumerate() {
        if e.is_nan() || e <= threshold {
            continue;
        }
        let mid = 0.5 * (s[k] + s[k + 1]);
        let j = base
            .s
            .partition_point(|v| *v <= mid)
            .saturating_sub(1)
            .min(base.intervals() - 1);
        let parts = ((e / threshold).sqrt().ceil() as usize).clamp(2, 16);
        split[j] = split[j].max(parts);
    }
    let total: usize = split.iter().sum();
    if total == base.intervals() || total > MAX_ADAPTIVE_INTERVALS {
        return false;
    }
    let mut out = Vec::with_capacity(total + 1);
    for (j, &parts) in split.iter().enumerate() {
        let (a, b) = (base.s[j], base.s[j + 1]);
        out.push(a);
        for i in 1..parts {
            out.push(a + (b - a) * i as f64 / parts as f64);
        }
    }
    out.push(base.s[base.s.len() - 1]);
    base.s = out;
    base.uniform_h = None;
    true
}

/// Where a plan on the base grid found no positive speed at `s_fail`: splits the base intervals
/// within two of it into four, and where a curvature break lies that near (a blend shorter than
/// the intervals, the usual cause), those within two of every break of the path alike (a path of
/// many laps or corners has the same short pieces everywhere: one round refines them all).
/// False if the grid would pass [`MAX_ADAPTIVE_INTERVALS`].
fn refine_at_failure(base: &mut Base, breaks: &[f64], s_fail: f64) -> bool {
    let m = base.intervals();
    let at = |s: f64| {
        base.s
            .partition_point(|v| *v <= s)
            .saturating_sub(1)
            .min(m - 1)
    };
    let near = |j: usize, k: usize| j.abs_diff(k) <= 2;
    let j = at(s_fail);
    let mut marked = vec![false; m];
    for (k, mark) in marked.iter_mut().enumerate() {
        *mark = near(j, k);
    }
    if breaks.iter().any(|b| near(at(*b), j)) {
        for b in breaks {
            let jb = at(*b);
            for (k, mark) in marked
                .iter_mut()
                .enumerate()
                .skip(jb.saturating_sub(2))
                .take(5)
            {
                *mark |= near(jb, k);
            }
        }
    }
    // `refine` splits the base interval holding each marked interval's middle, into
    // ⌈√(16)⌉ = 4 parts.
    let estimate: Vec<f64> = marked.iter().map(|m| if *m { 16.0 } else { 0.0 }).collect();
    let nodes = base.s.clone();
    refine(base, &nodes, &estimate, 1.0)
}

/// One plan on the grid `base` (with the inserted points), not yet verified: the plan and the
/// arm at each of its nodes.
fn plan_on(
    sampler: &mut Sampler,
    chain: &Chain,
    path: &dyn PathMap,
    ik_seed: &[f64],
    base: &Base,
    (limits, vlimits): (&[f64], &[f64]),
    options: &PlanOptions,
) -> Result<(Plan, Vec<Sample>), PlanError> {
    let n = chain.dof();
    let (s0, sf) = path.s_range();
    let Grid {
        nodes,
        mvc,
        vel,
        singular_s,
    } = build_grid(sampler, chain, path, ik_seed, base, (limits, vlimits))?;
    let back = integrate_backward(&nodes, &mvc, &vel, limits);
    let (out, mut switching_points) = integrate_forward(
        sampler,
        chain,
        &nodes,
        (&mvc, &vel),
        &back,
        (limits, vlimits),
    )?;
    let Profile {
        s: out_s,
        x,
        u_start,
        u_end,
        layer,
        theta,
        mvc,
        vel,
        arcs,
        samples,
    } = out;
    let m = out_s.len();
    // Touches of the velocity curve.
    let singular_at = |s: f64| {
        singular_s
            .iter()
            .any(|(v, _)| (v - s).abs() < 1e-9 * (sf - s0))
    };
    for k in 1..m - 1 {
        if mvc[k] < X_CAP && x[k] >= mvc[k] * (1.0 - 1e-9) {
            switching_points.push(SwitchPoint {
                s: out_s[k],
                kind: if singular_at(out_s[k]) {
                    SwitchKind::SingularTouch
                } else {
                    SwitchKind::TangentTouch
                },
            });
        }
    }
    switching_points.sort_by(|a, b| a.s.total_cmp(&b.s));

    let t = time_stamp(&out_s, &x)?;
    let duration = t[m - 1];
    if !duration.is_finite() {
        // Where the time first runs away; next to a kinematic singularity (a path that ends a
        // hair inside the reach, say) that is the cause to name.
        let k = t.iter().position(|v| !v.is_finite()).unwrap_or(m - 1);
        let at = out_s[k];
        let node = nodes.partition_point(|nd| nd.s < at).min(nodes.len() - 1);
        return Err(
            near_singularity(&nodes, node).unwrap_or(PlanError::NonFinite {
                s: at,
                what: "duration".into(),
            }),
        );
    }

    let singular_points = singular_s
        .iter()
        .map(|&(s, i)| {
            let k = out_s
                .partition_point(|v| *v < s - 1e-9 * (sf - s0))
                .min(m - 1);
            let mvc_sdot = mvc[k].sqrt();
            let profile_sdot = x[k].sqrt();
            SingularPoint {
                s,
                joint: i,
                joint_name: chain.joints[i].name.clone(),
                mvc_sdot,
                profile_sdot,
                touches_mvc: profile_sdot >= mvc_sdot * (1.0 - 1e-6),
            }
        })
        .collect();

    let velocity_segments = velocity_segments(chain, &out_s, &x, &mvc, &vel, &samples, vlimits);
    let active_bounds = active_bounds(&out_s, &arcs, &velocity_segments);
    // The maximum velocity curve: the lower of the torque and the velocity limits' curves.
    let mvc = mvc.iter().zip(&vel).map(|(m, v)| m.min(*v)).collect();
    let plan = Plan {
        n,
        s: out_s,
        x,
        u_start,
        u_end,
        layer,
        t,
        mvc,
        theta,
        duration,
        switching_points,
        singular_points,
        max_torque_excess: 0.0,
        max_excess_s: s0,
        resolution: base.intervals(),
        resolution_auto: false,
        torque_margin: options.torque_margin,
        limits: limits.to_vec(),
        velocity_limits: vlimits.to_vec(),
        velocity_segments,
        active_bounds,
        max_velocity_excess: 0.0,
        max_velocity_excess_s: s0,
        plan_time_ms: 0.0,
    };
    Ok((plan, samples))
}

/// The bound each stretch of the profile follows: maximal runs of intervals on one arc.
fn active_bounds(s: &[f64], arcs: &[Arc], vsegs: &[VelocitySegment]) -> Vec<ActiveBound> {
    let mut out: Vec<ActiveBound> = Vec::new();
    for (k, arc) in arcs.iter().enumerate() {
        let bound = match arc {
            Arc::Accel => Bound::MaxAccel,
            Arc::Decel => Bound::MaxDecel,
            Arc::Velocity => Bound::Velocity,
        };
        let joint = match arc {
            // The limit the interval ends on (or, leaving one, starts on).
            Arc::Velocity => [s[k + 1], s[k]]
                .iter()
                .find_map(|at| vsegs.iter().find(|v| v.s_from <= *at && *at <= v.s_to))
                .map(|v| v.joint_name.clone()),
            _ => None,
        };
        match out.last_mut() {
            Some(last) if last.bound == bound && last.joint == joint => last.s_to = s[k + 1],
            _ => out.push(ActiveBound {
                s_from: s[k],
                s_to: s[k + 1],
                bound,
                joint,
            }),
        }
    }
    out
}

/// The stretches of nodes on a joint's velocity limit (below the torque curve), one per run of
/// nodes with the same limiting joint.
fn velocity_segments(
    chain: &Chain,
    s: &[f64],
    x: &[f64],
    mvc: &[f64],
    vel: &[f64],
    samples: &[Sample],
    vlimits: &[f64],
) -> Vec<VelocitySegment> {
    let mut out: Vec<VelocitySegment> = Vec::new();
    let mut open = false;
    for k in 0..s.len() {
        let on = vel[k] < mvc[k] && vel[k].is_finite() && x[k] >= vel[k] * (1.0 - 1e-9);
        let joint = if on {
            velocity_curve(&samples[k].dtheta[..chain.dof()], vlimits).1
        } else {
            None
        };
        match (joint, out.last_mut()) {
            (Some(j), Some(last)) if open && last.joint == j => last.s_to = s[k],
            (Some(j), _) => {
                out.push(VelocitySegment {
                    s_from: s[k],
                    s_to: s[k],
                    joint: j,
                    joint_name: chain.joints[j].name.clone(),
                });
                open = true;
            }
            (None, _) => open = false,
        }
    }
    out
}

/// How far either side of a curvature break its two nodes sit: a few units in the last place
/// of s, so that each falls on its own side of the break however s was rounded.
pub(crate) fn break_offset(s: f64) -> f64 {
    16.0 * f64::EPSILON * s.abs().max(1.0)
}

/// Makes each curvature break `b` of the path ([`PathMap::breaks`]) a pair of nodes at
/// `b ∓ break_offset(b)`, one on each side, replacing grid nodes within `h_min` of it: the
/// coefficients `b(s)` and the velocity curve jump there, and every interval then lies on
/// one smooth piece. Breaks within `h_min` of the ends are left out.
fn insert_breaks(
    sampler: &mut Sampler,
    nodes: &mut Vec<Sample>,
    breaks: &[f64],
    h_min: f64,
) -> Result<(), PlanError> {
    let (s0, sf) = (nodes[0].s, nodes[nodes.len() - 1].s);
    for &b in breaks {
        if !(b > s0 + h_min && b < sf - h_min) {
            continue;
        }
        let e = break_offset(b);
        let pos = nodes.partition_point(|nd| nd.s < b - h_min);
        let mut end = pos;
        while end < nodes.len() && nodes[end].s <= b + h_min {
            end += 1;
        }
        let before = &nodes[pos - 1];
        let left = sampler.sample(b - e, &Sampler::predict(before, b - e - before.s))?;
        let right = sampler.sample(b + e, &Sampler::predict(&left, 2.0 * e))?;
        nodes.splice(pos..end, [left, right]);
    }
    Ok(())
}

/// Makes each knot `k` of the path ([`PathMap::knots`]: C², the derivative of the curvature
/// jumping) a node at `k`, replacing grid nodes within `h_min` of it: `θ''` and with it the
/// coefficients and the velocity curve have a corner there, where the optimal profile can touch
/// the curve (a tangent touch at the corner, not at the nearest grid node), and every interval
/// then lies on one piece smooth beyond C². Knots within `h_min` of the ends or of a node pair of
/// a curvature break are left out.
fn insert_knots(
    sampler: &mut Sampler,
    nodes: &mut Vec<Sample>,
    knots: &[f64],
    h_min: f64,
) -> Result<(), PlanError> {
    let (s0, sf) = (nodes[0].s, nodes[nodes.len() - 1].s);
    for &k in knots {
        if !(k > s0 + h_min && k < sf - h_min) {
            continue;
        }
        let pos = nodes.partition_point(|nd| nd.s < k - h_min);
        let mut end = pos;
        while end < nodes.len() && nodes[end].s <= k + h_min {
            end += 1;
        }
        let pair = (pos..end).any(|j| {
            (j > 0 && nodes[j].s - nodes[j - 1].s < h_min)
                || (j + 1 < nodes.len() && nodes[j + 1].s - nodes[j].s < h_min)
        });
        if pair {
            continue;
        }
        let before = &nodes[pos - 1];
        let node = sampler.sample(k, &Sampler::predict(before, k - before.s))?;
        nodes.splice(pos..end, [node]);
    }
    Ok(())
}

/// The resolutions the planner takes (intervals over the path): the one owner of the rule,
/// which the scenario's `plan.resolution` checks against.
pub const RESOLUTIONS: std::ops::RangeInclusive<usize> = 10..=1_000_000;

fn check_options(o: &PlanOptions) -> Result<(), PlanError> {
    if let Some(r) = o.resolution.filter(|r| !RESOLUTIONS.contains(r)) {
        return Err(PlanError::Option {
            field: "resolution",
            value: r.to_string(),
            reason: format!(
                "must be between {} and {}",
                RESOLUTIONS.start(),
                RESOLUTIONS.end()
            ),
        });
    }
    if !(o.torque_margin > 0.0 && o.torque_margin <= 1.0) {
        return Err(PlanError::Option {
            field: "torque_margin",
            value: o.torque_margin.to_string(),
            reason: "must be in (0, 1]".into(),
        });
    }
    if !(o.velocity_margin > 0.0 && o.velocity_margin <= 1.0) {
        return Err(PlanError::Option {
            field: "velocity_margin",
            value: o.velocity_margin.to_string(),
            reason: "must be in (0, 1]".into(),
        });
    }
    Ok(())
}

/// Where the path cannot be traversed near node k, a nearby kinematic singularity is the
/// likely cause: the worst-conditioned node within 2 % of the path around it, if its relative
/// `det J2` is below 0.05.
fn near_singularity(nodes: &[Sample], k: usize) -> Option<PlanError> {
    let (s0, sf) = (nodes[0].s, nodes[nodes.len() - 1].s);
    let span = 0.02 * (sf - s0);
    let worst = nodes
        .iter()
        .filter(|nd| (nd.s - nodes[k].s).abs() <= span)
        .min_by(|a, b| a.conditioning.abs().total_cmp(&b.conditioning.abs()))?;
    (worst.conditioning.abs() < 0.05).then_some(PlanError::Singularity {
        s: worst.s,
        det: worst.conditioning,
    })
}

/// The MVC `x_max` at a sample, or the error that the arm cannot even stand still there.
fn speed_limit(nd: &Sample, limits: &[f64], chain: &Chain) -> Result<f64, PlanError> {
    match nd.coef.speed_range(limits) {
        // At rest (x = 0) must be feasible, up to rounding.
        Some((x_min, x_max)) if x_min <= 1e-9 => Ok(x_max),
        _ => {
            // Name the joint that cannot hold the path at rest: the largest |c_i|/limit_i.
            let n = nd.coef.n;
            let i = (0..n)
                .max_by(|a, b| {
                    (nd.coef.c[*a].abs() / limits[*a])
                        .total_cmp(&(nd.coef.c[*b].abs() / limits[*b]))
                })
                .unwrap_or(0);
            if nd.coef.c[i].abs() > limits[i] {
                Err(PlanError::HoldAtRest {
                    s: nd.s,
                    joint: chain.joints[i].name.clone(),
                    needed: nd.coef.c[i].abs(),
                    limit: limits[i],
                })
            } else {
                Err(PlanError::Infeasible {
                    s: nd.s,
                    reason: "the torque limits leave no feasible path acceleration at rest".into(),
                })
            }
        }
    }
}

/// `v` clamped to `[lo, hi]`, like `f64::clamp` whenever `lo ≤ hi`. An inverted interval
/// (`lo > hi`, from rounding when the two ends meet) is degenerate: a point, its midpoint. A NaN
/// end leaves `v` as it is. Never panics, unlike `f64::clamp`.
pub(crate) fn clamp_or_point(v: f64, lo: f64, hi: f64) -> f64 {
    if lo <= hi {
        v.clamp(lo, hi)
    } else if lo.is_nan() || hi.is_nan() {
        v
    } else {
        0.5 * (lo + hi)
    }
}

/// `[s̈_min, s̈_max]` at a sample and `x` (clamped to the velocity curve). On the curve at a
/// zero-inertia point both ends are the sample's forced slope.
fn bounds(nd: &Sample, limits: &[f64], x: f64, mvc: f64) -> (f64, f64) {
    let c: &Coefficients = &nd.coef;
    let (d, a) = c
        .accel_bounds(limits, x.min(mvc))
        .or_else(|| c.accel_bounds(limits, mvc))
        .unwrap_or((0.0, 0.0));
    match nd.slope {
        Some(u) if x >= mvc * (1.0 - 1e-9) => {
            let u = clamp_or_point(u, d, a);
            (u, u)
        }
        _ => (d, a),
    }
}

fn accel(nd: &Sample, limits: &[f64], x: f64, mvc: f64) -> f64 {
    bounds(nd, limits, x, mvc).1
}

fn decel(nd: &Sample, limits: &[f64], x: f64, mvc: f64) -> f64 {
    bounds(nd, limits, x, mvc).0
}

/// The forced slope `u*` at a zero-inertia point of joint i (see [`Sample::slope`]), from
/// central differences of the exact coefficients.
fn singular_slope(
    sampler: &mut Sampler,
    nd: &Sample,
    i: usize,
    x: f64,
    ds: f64,
) -> Result<Option<f64>, PlanError> {
    let plus = sampler.sample(nd.s + ds, &Sampler::predict(nd, ds))?;
    let minus = sampler.sample(nd.s - ds, &Sampler::predict(nd, -ds))?;
    let d = |f: fn(&Coefficients) -> f64| (f(&plus.coef) - f(&minus.coef)) / (2.0 * ds);
    let da = match i {
        0 => d(|c| c.a[0]),
        1 => d(|c| c.a[1]),
        _ => d(|c| c.a[2]),
    };
    let db = match i {
        0 => d(|c| c.b[0]),
        1 => d(|c| c.b[1]),
        _ => d(|c| c.b[2]),
    };
    let dc = match i {
        0 => d(|c| c.c[0]),
        1 => d(|c| c.c[1]),
        _ => d(|c| c.c[2]),
    };
    let den = da + 2.0 * nd.coef.b[i];
    if den.abs() < 1e-300 || !x.is_finite() {
        return Ok(None);
    }
    Ok(Some(-(db * x + dc) / den))
}

/// The s in `(left.s, right.s)` where `a_i` changes sign (Illinois regula falsi on the exact
/// dynamics).
fn find_root(
    sampler: &mut Sampler,
    left: &Sample,
    right: &Sample,
    i: usize,
) -> Result<Sample, PlanError> {
    let (mut lo, mut hi) = (*left, *right);
    let mut rf = Illinois::new(lo.coef.a[i], hi.coef.a[i]);
    let mut best = if rf.flo.abs() < rf.fhi.abs() { lo } else { hi };
    for _ in 0..60 {
        let w = rf.fraction();
        let s = lo.s + w * (hi.s - lo.s);
        let seed = Sampler::predict(&lo, s - lo.s);
        let mid = sampler.sample(s, &seed)?;
        let f = mid.coef.a[i];
        if f.abs() < best.coef.a[i].abs() {
            best = mid;
        }
        if f == 0.0 || (hi.s - lo.s) < 1e-13 * (1.0 + s.abs()) {
            break;
        }
        let to_lo = f.signum() == rf.flo.signum();
        if to_lo {
            lo = mid;
        } else {
            hi = mid;
        }
        rf.update(f, to_lo);
        if f.abs() <= 1e-15 * (left.coef.a[i].abs() + right.coef.a[i].abs()) {
            break;
        }
    }
    Ok(best)
}

/// The minimum of the velocity curve between two samples (golden-section search).
fn find_mvc_minimum(
    sampler: &mut Sampler,
    left: &Sample,
    right: &Sample,
    limits: &[f64],
    chain: &Chain,
) -> Result<Sample, PlanError> {
    const PHI: f64 = 0.618_033_988_749_895;
    let eval = |s: f64, sampler: &mut Sampler| -> Result<(Sample, f64), PlanError> {
        let seed = Sampler::predict(left, s - left.s);
        let smp = sampler.sample(s, &seed)?;
        let x = speed_limit(&smp, limits, chain)?;
        Ok((smp, x))
    };
    let (mut a, mut b) = (left.s, right.s);
    let mut c = b - PHI * (b - a);
    let mut d = a + PHI * (b - a);
    let (mut sc, mut fc) = eval(c, sampler)?;
    let (mut sd, mut fd) = eval(d, sampler)?;
    while b - a > 1e-10 * (1.0 + a.abs()) {
        if fc < fd {
            b = d;
            d = c;
            sd = sc;
            fd = fc;
            c = b - PHI * (b - a);
            (sc, fc) = eval(c, sampler)?;
        } else {
            a = c;
            c = d;
            sc = sd;
            fc = fd;
            d = a + PHI * (b - a);
            (sd, fd) = eval(d, sampler)?;
        }
    }
    Ok(if fc < fd { sc } else { sd })
}

/// The planner's grid: the nodes, the velocity curve there, and the zero-inertia points found.
struct Grid {
    nodes: Vec<Sample>,
    mvc: Vec<f64>,
    /// The velocity limits' curve at the nodes (infinite where no joint bounds the speed).
    vel: Vec<f64>,
    /// `(s, joint)` of each zero-inertia point.
    singular_s: Vec<(f64, usize)>,
}

/// Step 1: the base grid's intervals (`count` uniform ones, or the adaptive default's refined
/// grid), the curvature breaks as node pairs, and exact nodes at the zero-inertia points and
/// the velocity curve's local minima.
fn build_grid(
    sampler: &mut Sampler,
    chain: &Chain,
    path: &dyn PathMap,
    ik_seed: &[f64],
    base: &Base,
    (limits, vlimits): (&[f64], &[f64]),
) -> Result<Grid, PlanError> {
    let n = chain.dof();
    let (s0, sf) = path.s_range();
    let count = base.count;
    let mut nodes: Vec<Sample> = Vec::with_capacity(base.s.len() + 16);
    let mut seed = [0.0; MAX_DOF];
    seed[..n].copy_from_slice(ik_seed);
    for (k, &s) in base.s.iter().enumerate() {
        let sample = sampler.sample(s, &seed)?;
        let step = match base.uniform_h {
            Some(h) => h,
            None => base.s.get(k + 1).map_or(0.0, |next| next - s),
        };
        seed = Sampler::predict(&sample, step);
        nodes.push(sample);
    }
    let h_min = 1e-9 * (sf - s0);
    insert_breaks(sampler, &mut nodes, &path.breaks(), h_min)?;
    insert_knots(sampler, &mut nodes, &path.knots(), h_min)?;
    let mut mvc = Vec::with_capacity(nodes.len());
    for nd in &nodes {
        mvc.push(speed_limit(nd, limits, chain)?);
    }

    // Zero-inertia points: sign changes of a_i, refined on the exact dynamics.
    let mut inserts: Vec<(Sample, Option<usize>)> = Vec::new();
    let grid = nodes.len() - 1;
    for k in 0..grid {
        for i in 0..n {
            if nodes[k + 1].s - nodes[k].s < h_min {
                // The two sides of a curvature break.
                continue;
            }
            let (a0, a1) = (nodes[k].coef.a[i], nodes[k + 1].coef.a[i]);
            if a0 != 0.0 && a0.signum() != a1.signum() && a1 != 0.0 {
                let root = find_root(sampler, &nodes[k], &nodes[k + 1], i)?;
                inserts.push((root, Some(i)));
            }
        }
    }
    // Local minima of the velocity curve, refined by golden-section search.
    for k in 1..grid {
        if nodes[k + 1].s - nodes[k].s < h_min || nodes[k].s - nodes[k - 1].s < h_min {
            // A jump of the velocity curve at a curvature break, already a node.
            continue;
        }
        let (l, m, r) = (mvc[k - 1], mvc[k], mvc[k + 1]);
        if m.is_finite() && m < l && m <= r {
            let min = find_mvc_minimum(sampler, &nodes[k - 1], &nodes[k + 1], limits, chain)?;
            inserts.push((min, None));
        }
    }
    let mut singular_s: Vec<(f64, usize)> = Vec::new();
    for (mut sample, joint) in inserts {
        if let Some(i) = joint {
            singular_s.push((sample.s, i));
            let x = speed_limit(&sample, limits, chain)?;
            let ds = 1e-4 * (sf - s0) / count as f64 * 10.0;
            sample.slope = singular_slope(sampler, &sample, i, x, ds)?;
        }
        let pos = nodes.partition_point(|nd| nd.s < sample.s);
        let near = |k: usize| {
            nodes
                .get(k)
                .is_some_and(|nd| (nd.s - sample.s).abs() < h_min)
        };
        if near(pos) || (pos > 0 && near(pos - 1)) {
            continue;
        }
        let x = speed_limit(&sample, limits, chain)?;
        nodes.insert(pos, sample);
        mvc.insert(pos, x);
    }
    let mvc: Vec<f64> = mvc.into_iter().map(|x| x.min(X_CAP)).collect();
    let vel = nodes
        .iter()
        .map(|nd| velocity_curve(&nd.dtheta[..n], vlimits).0)
        .collect();
    Ok(Grid {
        nodes,
        mvc,
        vel,
        singular_s,
    })
}

/// The maximum-deceleration bound `B` at the nodes, with its path accelerations at the start
/// and end of each interval.
struct Backward {
    b: Vec<f64>,
    b_start: Vec<f64>,
    b_end: Vec<f64>,
    b_layer: Vec<[f64; 2]>,
    /// Whether `b` at the node is the velocity limits' curve (below the torque curve).
    b_vel: Vec<bool>,
}

/// Step 2: backward from `(sf, 0)`, the maximum-deceleration curve clipped to the maximum
/// velocity curve (the lower of the torque curve `mvc` and the velocity limits' curve `vel`).
/// Where it is clipped to the velocity limits' curve the interval to the next node is that
/// curve's chord, at a constant path acceleration: the profile follows the velocity limit as
/// long as the chord's path acceleration is within the torque limits, and leaves it on a
/// maximum-deceleration arc where the limit falls faster than the arm can slow down.
fn integrate_backward(nodes: &[Sample], mvc: &[f64], vel: &[f64], limits: &[f64]) -> Backward {
    let m = nodes.len();
    let mut b = vec![0.0; m];
    let mut b_start = vec![0.0; m - 1];
    let mut b_end = vec![0.0; m - 1];
    let mut b_layer = vec![[0.0; 2]; m - 1];
    let mut b_vel = vec![false; m];
    for k in (0..m - 1).rev() {
        let h = nodes[k + 1].s - nodes[k].s;
        let x1 = b[k + 1];
        let (d0, d1, x0, dj0, dj1) =
            heun_decel(&nodes[k], &nodes[k + 1], limits, x1, h, mvc[k], mvc[k + 1]);
        if x0 > vel[k] && vel[k] < mvc[k] {
            b[k] = vel[k];
            let u = (x1 - vel[k]) / (2.0 * h);
            b_start[k] = u;
            b_end[k] = u;
            b_vel[k] = true;
        } else if x0 > mvc[k] {
            b[k] = mvc[k];
            b_end[k] = d1;
            b_start[k] = (x1 - mvc[k]) / h - d1;
        } else if x0 < 0.0 {
            b[k] = 0.0;
            b_end[k] = d1;
            b_start[k] = x1 / h - d1;
        } else {
            b[k] = x0;
            b_start[k] = d0;
            b_end[k] = d1;
            b_layer[k] = [dj0, dj1];
        }
    }
    Backward {
        b,
        b_start,
        b_end,
        b_layer,
        b_vel,
    }
}

/// Step 3: forward from `(s0, 0)`, the maximum-acceleration curve clipped to `B`; where it
/// meets `B` inside an interval, the crossing becomes a node of its own, so that the path
/// acceleration can jump from s̈_max to s̈_min there. The profile and its switching points.
fn integrate_forward(
    sampler: &mut Sampler,
    chain: &Chain,
    nodes: &[Sample],
    (mvc, vel): (&[f64], &[f64]),
    back: &Backward,
    (limits, vlimits): (&[f64], &[f64]),
) -> Result<(Profile, Vec<SwitchPoint>), PlanError> {
    let m = nodes.len();
    let n = chain.dof();
    let Backward {
        b,
        b_start,
        b_end,
        b_layer,
        b_vel,
    } = back;
    let mut out = Profile::with_capacity(m + 8);
    out.push_node(&nodes[0], 0.0, mvc[0], vel[0]);
    let mut switching_points = Vec::new();
    let mut prev_arc = Arc::Accel;
    for k in 0..m - 1 {
        let h = nodes[k + 1].s - nodes[k].s;
        let x0 = *out.x.last().unwrap_or(&0.0);
        let (a0, a1, x1, aj0, aj1) =
            heun_accel(&nodes[k], &nodes[k + 1], limits, x0, h, mvc[k], mvc[k + 1]);
        let arc;
        let mut crossed = false;
        if x1 <= b[k + 1] {
            out.push_layer(a0, a1, [aj0, aj1]);
            out.push_node(&nodes[k + 1], x1, mvc[k + 1], vel[k + 1]);
            arc = Arc::Accel;
        } else if x0 >= b[k] * (1.0 - 1e-12) {
            out.push_layer(b_start[k], b_end[k], b_layer[k]);
            out.push_node(&nodes[k + 1], b[k + 1], mvc[k + 1], vel[k + 1]);
            arc = if b_vel[k] && b_vel[k + 1] {
                Arc::Velocity
            } else {
                Arc::Decel
            };
        } else if b_vel[k + 1] {
            // The acceleration arc reaches a velocity limit inside the interval: it joins the
            // limit at the next node, at the constant path acceleration of the chord (below the
            // arc's, above the deceleration's).
            let u = (b[k + 1] - x0) / (2.0 * h);
            out.push_interval(u, u);
            out.push_node(&nodes[k + 1], b[k + 1], mvc[k + 1], vel[k + 1]);
            switching_points.push(SwitchPoint {
                s: nodes[k + 1].s,
                kind: SwitchKind::VelocityEnter,
            });
            crossed = true;
            arc = Arc::Velocity;
        } else {
            // The accel arc crosses B inside (s_k, s_k+1): find the crossing.
            let cross = find_crossing(
                sampler,
                (&nodes[k], x0, mvc[k]),
                (&nodes[k + 1], b[k + 1], mvc[k + 1]),
                limits,
                chain,
            )?;
            match cross {
                Some(c) => {
                    let c_vel = velocity_curve(&c.sample.dtheta[..n], vlimits).0;
                    out.push_interval(c.a0, c.a1);
                    out.push_node(&c.sample, c.x, c.mvc, c_vel);
                    out.push_layer(c.d0, c.d1, c.d_layer);
                    out.push_node(&nodes[k + 1], b[k + 1], mvc[k + 1], vel[k + 1]);
                    switching_points.push(SwitchPoint {
                        s: c.sample.s,
                        kind: SwitchKind::AccelToDecel,
                    });
                    crossed = true;
                }
                None => {
                    // The crossing is within rounding of a node: join B directly.
                    let u1 = b_end[k];
                    out.push_interval((b[k + 1] - x0) / h - u1, u1);
                    out.push_node(&nodes[k + 1], b[k + 1], mvc[k + 1], vel[k + 1]);
                    let at_start = b[k] - x0 < x1 - b[k + 1];
                    switching_points.push(SwitchPoint {
                        s: if at_start { nodes[k].s } else { nodes[k + 1].s },
                        kind: SwitchKind::AccelToDecel,
                    });
                    crossed = true;
                }
            }
            arc = Arc::Decel;
        }
        // The intervals this step added: one, or two at a crossing (its acceleration part).
        while out.arcs.len() + 1 < out.u_start.len() {
            out.arcs.push(Arc::Accel);
        }
        out.arcs.push(arc);
        if arc != prev_arc && !crossed {
            // The arcs meet at a node.
            switching_points.push(SwitchPoint {
                s: nodes[k].s,
                kind: match (prev_arc, arc) {
                    (_, Arc::Velocity) => SwitchKind::VelocityEnter,
                    (Arc::Velocity, _) => SwitchKind::VelocityLeave,
                    (_, Arc::Accel) => SwitchKind::DecelToAccel,
                    _ => SwitchKind::AccelToDecel,
                },
            });
        }
        prev_arc = arc;
        if k + 1 < m - 1 && *out.x.last().unwrap_or(&0.0) <= 0.0 {
            return Err(
                near_singularity(nodes, k + 1).unwrap_or(PlanError::Infeasible {
                    s: nodes[k + 1].s,
                    reason: "the arm cannot keep moving along the path within the torque limits"
                        .into(),
                }),
            );
        }
    }
    Ok((out, switching_points))
}

/// Node times: `t_{k+1} − t_k = 2h / (ṡ_k + ṡ_{k+1})`.
fn time_stamp(s: &[f64], x: &[f64]) -> Result<Vec<f64>, PlanError> {
    let m = s.len();
    let mut t = vec![0.0; m];
    for k in 0..m - 1 {
        let h = s[k + 1] - s[k];
        let v = x[k].sqrt() + x[k + 1].sqrt();
        if v <= 0.0 {
            return Err(PlanError::Infeasible {
                s: s[k],
                reason: "zero speed on an interval".into(),
            });
        }
        t[k + 1] = t[k] + 2.0 * h / v;
    }
    Ok(t)
}

#[cfg(test)]
mod tests {
    use super::{clamp_or_point, time_from_rest};

    #[test]
    fn the_time_from_rest_is_that_of_the_plans_own_profile() {
        // Constant path acceleration: √(2h/u), as the node times' 2h/ṡ_1.
        let (h, u) = (1.38e-3, 6.358);
        let t = time_from_rest(h, u, u).unwrap();
        let exact = (2.0 * h / u).sqrt();
        assert!((t - exact).abs() <= 1e-15 * exact, "{t} vs {exact}");
        // Linear in s, 5 % over the interval (the 3-D ring's first interval): against the closed
        // form of ∫ dτ/√(A τ + C τ²) = (2/√C) asinh(√(C τ / A)) at τ = h.
        let (ur, uo) = (6.358, 6.039);
        let (a, c) = (2.0 * ur, (uo - ur) / h);
        let t = time_from_rest(h, ur, uo).unwrap();
        let exact = if c > 0.0 {
            2.0 / c.sqrt() * (c * h / a).sqrt().asinh()
        } else {
            2.0 / (-c).sqrt() * (-c * h / a).sqrt().asin()
        };
        assert!((t - exact).abs() <= 1e-12 * exact, "{t} vs {exact}");
        // The node times' constant-acceleration time is off by about (Δu/u)/6 of it (measured
        // 0.84 % here: the ring's 1.5e-4 of its duration before the adaptive default saw it).
        let stamped = 2.0 * h / (h * (ur + uo)).sqrt();
        let off = (stamped - t) / t;
        assert!((off - 8.4e-3).abs() < 0.5e-3, "{off:.3e}");
        // Not leaving rest: none.
        assert!(time_from_rest(h, 0.0, 1.0).is_none());
        assert!(time_from_rest(h, 1.0, -2.0).is_none());
    }

    #[test]
    fn a_degenerate_interval_is_a_point_not_a_panic() {
        // As f64::clamp on an ordered interval.
        assert_eq!(clamp_or_point(5.0, 0.0, 1.0), 1.0);
        assert_eq!(clamp_or_point(-5.0, 0.0, 1.0), 0.0);
        assert_eq!(clamp_or_point(0.25, 0.0, 1.0), 0.25);
        // The regula-falsi bracket narrower than its 2e-12 margin: the midpoint.
        let (lo, hi) = (2.0f64, 2.0 + 1e-12);
        assert_eq!(clamp_or_point(7.0, lo + 1e-12, hi - 1e-12), 0.5 * (lo + hi));
        // A NaN end leaves the value as it is.
        assert_eq!(clamp_or_point(3.0, f64::NAN, 1.0), 3.0);
    }
}

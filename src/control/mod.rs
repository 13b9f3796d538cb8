//! Controllers (method §4). Each owns its analytic model of the arm, built from the URDF, and
//! sees only the measured joint state: never the plant.
//!
//! The kinds a scenario can name live in a registry: the built-in ones (`arai-tachi`,
//! `arai-tachi-robust`, `controllable-set`, `computed-torque`, `time-scaling`; `process`: a
//! controller in another process, [`ProcessController`]) and any a user registers
//! ([`ControllerKind`], [`register`]).

mod arai_tachi;
mod arai_tachi_robust;
mod builtin_kinds;
mod computed_torque;
mod identify;
mod kind;
mod momentum;
mod process;
pub(crate) mod projection;
mod registry;
#[cfg(feature = "sabotage")]
#[doc(hidden)]
pub mod testing;
mod time_scaling;

pub use arai_tachi::{AraiTachi, AraiTachiGains, YAW_OMEGA_FACTOR};
pub use arai_tachi_robust::{AraiTachiRobust, RobustOptions, RobustSizes};
pub use builtin_kinds::ControllableSetConfig;
pub use computed_torque::{ComputedTorque, ComputedTorqueGains};
pub use identify::{IdentifyOptions, PayloadEstimate, PayloadEstimator};
pub use kind::{BuildError, ConfigError, ControllerKind, ControllerTable};
pub use momentum::{friction_sign, MomentumObserver};
pub use process::{
    ProcessConfig, ProcessController, Setup, SetupArm, SetupJoint, SetupPath, SetupPlan, SetupTip,
};
pub use registry::{kinds, register, ControllerSpec};
pub use time_scaling::{TimeScaling, TimeScalingGains};
// The limits of the controller keys and the process port, for `cli::limits`.
pub(crate) use builtin_kinds::MAX_OMEGA;
pub(crate) use process::{MAX_LINE_BYTES, MAX_QUEUED_LINES, MIN_TIMEOUT_S};

use std::sync::Arc;

use serde::Serialize;

use crate::model::Chain;
use crate::path::{DynamicsError, PathMap};
use crate::plan::Plan;
use projection::Projector;

/// Most path coordinates a controller handles: [`crate::model::MAX_DOF`].
pub(crate) use crate::model::MAX_DOF as MAX_N;
/// Most normal coordinates of a path (n − 1): the position's one or two, and the tool yaw's
/// error for n = 4.
pub const MAX_NORMALS: usize = MAX_N - 1;

/// What a controller is given to build itself: its own analytic model of the arm (the
/// controller-side [`Chain`], built once from the URDF), the path and the offline plan.
///
/// Nothing of the plant is here, by type: a [`Chain`] holds the kinematics, the inertias, the
/// effort and position limits, the robot's name and its URDF's file name for messages
/// ([`Chain::source`], a name without its folder, not a path to read), and no `<dynamics>`
/// (joint friction, damping), payload, friction scale or engine state. Nothing in the context
/// leads to the URDF's file: the door through the model's path is closed,
///
/// ```compile_fail
/// // The URDF's <dynamics> (the paper's unmodelled friction) through the model's file: the
/// // controller-side chain has no path to its URDF.
/// fn friction(ctx: &pathtrack::control::ControllerContext) -> Option<f64> {
///     let urdf = pathtrack::model::UrdfSource::load(&ctx.model.file).ok()?;
///     urdf.robot.joints[0].dynamics.as_ref().map(|d| d.friction)
/// }
/// ```
///
/// and so is the parsed URDF itself (the context holds none):
///
/// ```compile_fail
/// fn friction(ctx: &pathtrack::control::ControllerContext) -> f64 {
///     ctx.urdf.robot.joints[0].dynamics.as_ref().unwrap().friction
/// }
/// ```
///
/// while the model it does get is there:
///
/// ```
/// fn limits(ctx: &pathtrack::control::ControllerContext) -> Vec<f64> {
///     ctx.chain().effort_limits()
/// }
/// ```
///
/// This is a wall against mistakes, not against hostile code: a Rust controller runs in the
/// bench's process and can do whatever that process can, read any file included (the URDF,
/// at a path it knows or guesses). `docs/custom-controllers.md` says what the bench hands a
/// controller and what it does not stop.
#[derive(Clone)]
pub struct ControllerContext<'a> {
    /// The controller's analytic model (see [`ControllerContext::chain`]).
    pub model: &'a Chain,
    /// The desired path and its path-coordinate map.
    pub path: Arc<dyn PathMap>,
    /// The offline time-optimal plan: `ṡ_n(s)`, `s̈_n(s)`, `θ(s)` and the node times.
    pub plan: Arc<Plan>,
    /// s.
    pub control_period: f64,
}

impl ControllerContext<'_> {
    /// A copy of the controller's own analytic model (kinematics, inertias, effort limits;
    /// no friction), for it to own.
    pub fn chain(&self) -> Chain {
        self.model.clone()
    }
}

/// The phase a path controller is in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Phase {
    /// Following the planned profile along the path.
    #[default]
    Tracking,
    /// Regulating to the end point of the path (method §6, "finishing").
    Terminal,
}

/// A controller's view of its own state, for recording: path coordinates as the controller
/// measures them and the accelerations of method §4.
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct Internals {
    /// Path coordinate s, its rate, and the plan's ṡ_n(s).
    pub s: f64,
    /// ṡ.
    pub sdot: f64,
    /// The plan's ṡ_n(s).
    pub sdot_n: f64,
    /// λ = (s − s0)/(sf − s0).
    pub lambda: f64,
    /// Normal deviation `x − x_d` (first n − 1 entries used; for n = 4 the third is the tool
    /// yaw's error ψ − ψ_d(s), rad).
    pub normal: [f64; MAX_NORMALS],
    /// Wanted and realised normal accelerations `ẍ_c`, `ẍ_a`.
    pub xdd_c: [f64; MAX_NORMALS],
    /// `ẍ_a`.
    pub xdd_a: [f64; MAX_NORMALS],
    /// The feasible path acceleration interval `[s̈_min, s̈_max]` at `ẍ_a`, `s̈_c` and `s̈_a`.
    pub sdd_min: f64,
    /// `s̈_max`.
    pub sdd_max: f64,
    /// `s̈_c`, the path acceleration wanted.
    pub sdd_c: f64,
    /// `s̈_a`, the path acceleration realised.
    pub sdd_a: f64,
    /// Whether `ẍ_c` was infeasible and projected onto Ũ'.
    pub projected: bool,
    /// Ũ' for n = 2: the interval of feasible `ẍ` (both NaN for other controllers).
    pub u_prime: [f64; 2],
    /// Tracking the plan, or regulating to the end (the terminal phase).
    pub phase: Phase,
    /// Reference s of the time-scaling baseline (NaN otherwise).
    pub s_ref: f64,
}

/// Why a controller could not compute a torque.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ControlError {
    #[error("path coordinates undefined at the measured state: {0}")]
    Dynamics(#[from] DynamicsError),
    #[error("inverse kinematics failed on the path at s = {s:.6}")]
    Ik { s: f64 },
    #[error("non-finite torque command")]
    NonFinite,
    /// A controller process failed (see [`ProcessController`]): the reason names the line.
    #[error("{0}")]
    Process(String),
    /// Any other failure of a user's controller.
    #[error("{0}")]
    Other(String),
}

/// A controller: measured joint state in, joint torques out, every control period.
///
/// **What a controller may see**: the time `t`, the measured joint state `q`, `q̇` (with the
/// scenario's sensor noise), and what it was built from ([`ControllerContext`]): its own
/// analytic model of the arm ([`Chain`], from the URDF without `<dynamics>`), the path and
/// the plan. Nothing else: not the plant, its friction, payload or true state, not the tip
/// position the metrics are measured on. A controller returns its command as computed,
/// before any clamp: the actuator clamps it at the effort limits, and the loop measures how
/// far the command is beyond them (`max_eq17_excess`; `max_command_excess` with the torque
/// noise). An error ends the run with status `fault`, and so does a panic.
///
/// The loop calls [`Controller::reset`] once before the first period of a run, then
/// [`Controller::step`] every `control_period` with `t = k · control_period`.
///
/// A controller of your own, run through the bench's loop and plant
/// ([`crate::bench::Prepared::run_controller`]; more in `docs/custom-controllers.md`): here a
/// joint-space PD that holds the arm where it started, which never reaches the end of the path.
///
/// ```
/// use pathtrack::control::{ControlError, Controller, Internals};
/// use pathtrack::record::NullRecorder;
/// use pathtrack::sim::Status;
///
/// struct Hold { start: Option<Vec<f64>> }
///
/// impl Controller for Hold {
///     fn name(&self) -> &str { "hold" }
///     fn kind(&self) -> &'static str { "hold" }
///     fn reset(&mut self) { self.start = None; }
///     fn step(&mut self, _t: f64, q: &[f64], qd: &[f64], tau: &mut [f64], _: &mut Internals)
///         -> Result<(), ControlError> {
///         let start = self.start.get_or_insert_with(|| q.to_vec());
///         for i in 0..q.len() {
///             tau[i] = 50.0 * (start[i] - q[i]) - 5.0 * qd[i]; // the actuator clamps it
///         }
///         Ok(())
///     }
/// }
///
/// let scenario = pathtrack::scenario::Scenario::load("scenarios/paper_nominal.toml")?;
/// let prep = pathtrack::bench::prepare(&scenario)?;
/// let m = prep.run_controller(Box::new(Hold { start: None }), &mut NullRecorder)?;
/// assert_eq!(m.controller, "hold");
/// assert_eq!(m.status, Status::Stalled); // it never moves along the path
/// assert!(m.final_lambda < 0.01);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub trait Controller: Send {
    /// The name the scenario gave it.
    fn name(&self) -> &str;
    /// Its kind (`arai-tachi`, `computed-torque`, `time-scaling`, `process`, or a user's).
    fn kind(&self) -> &'static str;
    /// Forgets all internal state (integrators, reference, phase).
    fn reset(&mut self);
    /// One control period at time `t` (s) with measured `q` (rad or m), `qd` (rad/s or m/s):
    /// writes `tau` (length n, N·m or N) and the internals (for the recordings; leave fields
    /// NaN that do not apply). The built-in controllers allocate nothing here.
    fn step(
        &mut self,
        t: f64,
        q: &[f64],
        qd: &[f64],
        tau: &mut [f64],
        internals: &mut Internals,
    ) -> Result<(), ControlError>;
}

/// Whether motion along the path has stalled short of the end: in the second half of the path,
/// slower than a quarter of the plan's `ṡ_n(s) = √x_n` there. (Under the ṡ² law with Coulomb
/// friction, or as ṡ_n → 0, the arm stops before sf; the controllers then finish with their
/// terminal regulators.)
pub(crate) fn stalling(path: &dyn PathMap, s: f64, sd: f64, x_n: f64) -> bool {
    path.progress(s) > 0.5 && sd < 0.25 * x_n.sqrt()
}

impl Internals {
    /// Internals where the arm could not be measured on the path (every figure NaN): what
    /// a controller records when [`measure_on_path`] fails.
    pub fn unmeasured() -> Self {
        Internals {
            s: f64::NAN,
            sdot: f64::NAN,
            sdot_n: f64::NAN,
            lambda: f64::NAN,
            normal: [f64::NAN; MAX_NORMALS],
            xdd_c: [f64::NAN; MAX_NORMALS],
            xdd_a: [f64::NAN; MAX_NORMALS],
            sdd_min: f64::NAN,
            sdd_max: f64::NAN,
            sdd_c: f64::NAN,
            sdd_a: f64::NAN,
            u_prime: [f64::NAN; 2],
            s_ref: f64::NAN,
            ..Internals::default()
        }
    }
}

/// Where a baseline controller measures the arm on the path: `Internals` with s, ṡ, ṡ_n(s), λ
/// and the normal deviation from its own path-coordinate measurement (s nearest `*s_prev`,
/// updated), the accelerations of method §4 left NaN. `data` holds the model at the measured
/// state ([`ModelData::update`](crate::model::ModelData::update)). A user's controller can
/// fill its recorded internals with it.
pub fn measure_on_path(
    meas: &mut crate::path::PathDynamics,
    path: &dyn PathMap,
    plan: &Plan,
    data: &crate::model::ModelData,
    qd: &[f64],
    s_prev: &mut f64,
    limits: &[f64],
) -> Result<Internals, ControlError> {
    meas.update(path, data, qd, *s_prev, limits)?;
    let n = meas.dim();
    let s = meas.p[n - 1];
    *s_prev = s;
    let mut normal = [0.0; MAX_NORMALS];
    for k in 0..n - 1 {
        normal[k] = meas.p[k] - path.x_d()[k];
    }
    Ok(Internals {
        s,
        sdot: meas.pd[n - 1],
        sdot_n: plan.sdot(s),
        lambda: path.progress(s),
        normal,
        xdd_c: [f64::NAN; MAX_NORMALS],
        xdd_a: [f64::NAN; MAX_NORMALS],
        sdd_min: f64::NAN,
        sdd_max: f64::NAN,
        sdd_c: f64::NAN,
        sdd_a: f64::NAN,
        projected: false,
        u_prime: [f64::NAN; 2],
        phase: Phase::Tracking,
        s_ref: f64::NAN,
    })
}

/// `max_i (|τ_i| − τ_max,i)⁺ / τ_max,i`: how far a torque exceeds its limits, relative.
pub fn torque_excess(tau: &[f64], limits: &[f64]) -> f64 {
    let mut worst: f64 = 0.0;
    for (t, l) in tau.iter().zip(limits) {
        worst = worst.max((t.abs() - l).max(0.0) / l);
    }
    worst
}

/// What the proposed method realises of its command `(ẍ_c, s̈_c)` (method §4.2–4.3).
pub(crate) struct Realised {
    /// The number of path coordinates.
    pub n: usize,
    pub xdd_a: [f64; MAX_N],
    pub sdd_min: f64,
    pub sdd_max: f64,
    pub sdd_a: f64,
    pub projected: bool,
    /// Ũ' for n = 2 (NaN otherwise, or where it was not computed).
    pub u_prime: [f64; 2],
}

/// Where the proposed method's step is along the path, for [`Realised::internals`].
pub(crate) struct PathState {
    pub s: f64,
    pub sdot: f64,
    /// `ṡ_n²` of the plan at s.
    pub x_n: f64,
    pub lambda: f64,
    pub normal: [f64; MAX_NORMALS],
    pub phase: Phase,
}

impl Realised {
    /// The step's internals, for the recordings.
    pub(crate) fn internals(&self, at: &PathState, xdd_c: &[f64; MAX_N], sdd_c: f64) -> Internals {
        Internals {
            s: at.s,
            sdot: at.sdot,
            sdot_n: at.x_n.sqrt(),
            lambda: at.lambda,
            normal: at.normal,
            xdd_c: [xdd_c[0], xdd_c[1], xdd_c[2]],
            xdd_a: [self.xdd_a[0], self.xdd_a[1], self.xdd_a[2]],
            sdd_min: self.sdd_min,
            sdd_max: self.sdd_max,
            sdd_c,
            sdd_a: self.sdd_a,
            projected: self.projected,
            u_prime: self.u_prime,
            phase: at.phase,
            s_ref: f64::NAN,
        }
    }
}

/// The proposed method's integrators after a step (method §6), for both its controllers: the
/// normal error's (`integral`, its n − 1 first entries) moves only while the command is
/// realised (anti-windup), unless `wind_up` (a broken variant); the terminal one (`s_integral`,
/// of `s − sf`) only where the arm lags well behind the approach law (stuck on Coulomb
/// friction), so that a normal approach does not wind it up.
#[allow(clippy::too_many_arguments)]
pub(crate) fn advance_integrals(
    (integral, s_integral): (&mut [f64; MAX_NORMALS], &mut f64),
    r: &Realised,
    #[cfg(feature = "sabotage")] wind_up: bool,
    e: &[f64; MAX_NORMALS],
    at: &PathState,
    (sf, sdd_c): (f64, f64),
    terminal_omega: f64,
    period: f64,
) {
    #[cfg(not(feature = "sabotage"))]
    let wind_up = false;
    if !r.projected || wind_up {
        for k in 0..r.n - 1 {
            integral[k] += e[k] * period;
        }
    }
    let (s, sd) = (at.s, at.sdot);
    let lagging = sd.abs() <= 0.25 * terminal_omega * (s - sf).abs();
    if at.phase == Phase::Terminal
        && lagging
        && (r.sdd_a - sdd_c).abs() <= 1e-9 * (1.0 + sdd_c.abs())
    {
        *s_integral += (s - sf) * period;
    }
}

/// A deliberate fault of the projection onto Ũ' (the broken variants of
/// [`testing`]); `None` in every genuine controller. Test-only (the `sabotage` feature).
#[cfg(feature = "sabotage")]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum ProjectionFault {
    None,
    /// No projection: `ẍ_c` and `s̈_c` are kept, for the actuator's clip to decide.
    Clip,
    /// The projected point moved halfway back towards `ẍ_c`: outside Ũ', so eq. 17's torque
    /// leaves the limits, while the controller believes it projected.
    HalfwayBack,
}

/// Method §4.2–4.3, shared by the controllers of the proposed method: the feasible s̈ interval
/// of `ẍ_c` (eq. 17 row by row); where it is empty, the projection onto Ũ' (unless `fault`);
/// s̈ clipped to the interval and never backwards past s0 (method §6, "sign of ṡ"); and the
/// torque by eq. 17 into `tau`, within `limits` by construction up to rounding. The torque is
/// returned as computed, unclamped: the actuator clamps it, and the loop measures how far it
/// is beyond the limits (`max_eq17_excess`).
#[allow(clippy::too_many_arguments)]
pub(crate) fn realise(
    proj: &mut Projector,
    d: &crate::path::PathDynamics,
    limits: &[f64],
    xdd_c: &[f64; MAX_N],
    sdd_c: f64,
    (s, sd, s0): (f64, f64, f64),
    #[cfg(feature = "sabotage")] fault: ProjectionFault,
    tau: &mut [f64],
) -> Result<Realised, ControlError> {
    let n = limits.len();
    let (mut smin, mut smax) = sdd_interval(&d.m_tilde, &d.lo, &d.hi, &xdd_c[..n - 1]);
    let mut xdd_a = *xdd_c;
    let mut projected = false;
    let mut u_prime = [f64::NAN; 2];
    #[cfg(feature = "sabotage")]
    let clip = fault == ProjectionFault::Clip;
    #[cfg(not(feature = "sabotage"))]
    let clip = false;
    if smin > smax && clip {
        projected = true;
        smin = sdd_c;
        smax = sdd_c;
    } else if smin > smax {
        projected = true;
        let mut a = [0.0; MAX_N];
        let Some(iv) = proj.project(&d.m_tilde, &d.lo, &d.hi, &xdd_c[..n - 1], &mut a[..n - 1])
        else {
            return Err(ControlError::NonFinite);
        };
        u_prime = [iv.0, iv.1];
        xdd_a[..n - 1].copy_from_slice(&a[..n - 1]);
        #[cfg(feature = "sabotage")]
        if fault == ProjectionFault::HalfwayBack {
            for k in 0..n - 1 {
                xdd_a[k] += 0.5 * (xdd_c[k] - xdd_a[k]);
            }
        }
        (smin, smax) = sdd_interval(&d.m_tilde, &d.lo, &d.hi, &xdd_a[..n - 1]);
        if smin > smax {
            // On the boundary of Ũ' the interval is one point, up to rounding.
            let mid = 0.5 * (smin + smax);
            smin = mid;
            smax = mid;
        }
    } else if n == 2 {
        if let Some(iv) = proj.interval(&d.m_tilde, &d.lo, &d.hi) {
            u_prime = [iv.0, iv.1];
        }
    }
    // (Not `clamp`, which panics on a NaN bound: a sabotaged or singular interval gives a
    // non-finite command the loop ends as a fault.)
    let mut sdd_a = sdd_c.max(smin).min(smax);
    if s <= s0 && sd <= 0.0 && smax > 0.0 {
        sdd_a = sdd_a.max(0.0_f64.min(smax));
    }
    for i in 0..n {
        let mut t = d.b_tilde[i] + d.m_tilde[(i, n - 1)] * sdd_a;
        for k in 0..n - 1 {
            t += d.m_tilde[(i, k)] * xdd_a[k];
        }
        if !t.is_finite() {
            return Err(ControlError::NonFinite);
        }
        tau[i] = t;
    }
    Ok(Realised {
        n,
        xdd_a,
        sdd_min: smin,
        sdd_max: smax,
        sdd_a,
        projected,
        u_prime,
    })
}

/// `[s̈_min, s̈_max]` from the n joint rows of eq. 17 at a given `ẍ`:
/// `lo_i ≤ Σ_k M̃_ik ẍ_k + m̃_si s̈ ≤ hi_i`. Empty intervals come back with `min > max`.
pub(crate) fn sdd_interval(
    m_tilde: &nalgebra::DMatrix<f64>,
    lo: &nalgebra::DVector<f64>,
    hi: &nalgebra::DVector<f64>,
    xdd: &[f64],
) -> (f64, f64) {
    let n = lo.len();
    let scale = m_tilde.amax().max(f64::MIN_POSITIVE);
    crate::plan::constraints::sdd_from_rows(
        n,
        |i| {
            let mut mx = 0.0;
            for k in 0..n - 1 {
                mx += m_tilde[(i, k)] * xdd[k];
            }
            (m_tilde[(i, n - 1)], lo[i] - mx, hi[i] - mx)
        },
        // A zero-inertia row: only ẍ is constrained.
        |i| m_tilde[(i, n - 1)].abs() <= 1e-12 * scale,
        |i| 1e-9 * (hi[i] - lo[i]).abs(),
    )
}

/// The path accelerations that keep every joint within its velocity limit one control period
/// ahead: at the normal acceleration `ẍ`, `θ̈ = H ([ẍ, s̈] − J̇θ̇)` (method §1), and
/// `|θ̇_i + T θ̈_i| ≤ v_i` bounds `s̈` joint by joint through `h_s,i = ∂θ_i/∂s`. A joint without a
/// limit (`v_i` infinite) or without a lever on `s̈` bounds nothing; `(−∞, ∞)` where none does,
/// and an empty interval (`lo > hi`) where two joints disagree.
pub(crate) fn speed_sdd_interval(
    d: &crate::path::PathDynamics,
    qd: &[f64],
    vlimits: &[f64],
    xdd: &[f64],
    period: f64,
) -> (f64, f64) {
    let n = qd.len();
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
    for i in 0..n {
        let v = vlimits[i];
        if !v.is_finite() {
            continue;
        }
        let lever = d.h[(i, n - 1)] * period;
        if lever.abs() <= f64::MIN_POSITIVE {
            continue;
        }
        let mut rest = 0.0;
        for k in 0..n - 1 {
            rest += d.h[(i, k)] * xdd[k];
        }
        for k in 0..n {
            rest -= d.h[(i, k)] * d.jdot_qdot[k];
        }
        let base = qd[i] + period * rest;
        let (a, b) = ((-v - base) / lever, (v - base) / lever);
        let (l, h) = if lever > 0.0 { (a, b) } else { (b, a) };
        lo = lo.max(l);
        hi = hi.min(h);
    }
    (lo, hi)
}

/// The path-acceleration command `sdd_c` capped so that no joint passes its velocity limit in
/// the next period at the normal command `xdd` ([`speed_sdd_interval`]); unchanged where the
/// joints disagree (the torque limits decide then).
pub(crate) fn cap_speed_command(
    d: &crate::path::PathDynamics,
    qd: &[f64],
    vlimits: &[f64],
    xdd: &[f64],
    period: f64,
    sdd_c: f64,
) -> f64 {
    let (lo, hi) = speed_sdd_interval(d, qd, vlimits, xdd, period);
    if lo <= hi {
        sdd_c.clamp(lo, hi)
    } else {
        sdd_c
    }
}

/// The fraction below each joint's velocity limit that the controllers' online parts aim at:
/// the plant's overspeed trip is strict (`|θ̇| > v`), and a controller aiming at the limit itself
/// passes it by the rounding of its one-period prediction (on the ICube tutorial arm planned at
/// its full limits, arai-tachi reached 0.500 0x rad/s against 0.5 and tripped; with this
/// headroom it completes).
pub(crate) const SPEED_HEADROOM: f64 = 1e-3;

/// The velocity limits the controllable sets of the online controllers hold: the plan's
/// ([`Plan::velocity_limits`](crate::plan::Plan::velocity_limits)), [`SPEED_HEADROOM`] below.
pub(crate) fn set_velocity_limits(plan: &crate::plan::Plan) -> Vec<f64> {
    plan.velocity_limits
        .iter()
        .map(|v| v * (1.0 - SPEED_HEADROOM))
        .collect()
}

/// The velocity limits a path controller keeps online ([`SPEED_HEADROOM`] below each): each joint's `<limit velocity>` where
/// the plan honours one (its [`Plan::velocity_limits`](crate::plan::Plan::velocity_limits)
/// finite), else none; and whether any joint has one.
pub(crate) fn online_velocity_limits(
    chain: &crate::model::Chain,
    plan: &crate::plan::Plan,
) -> ([f64; MAX_N], bool) {
    let mut out = [f64::INFINITY; MAX_N];
    let mut any = false;
    for (i, j) in chain.joints.iter().enumerate().take(MAX_N) {
        if plan.velocity_limits.get(i).is_some_and(|v| v.is_finite()) {
            out[i] = j.velocity * (1.0 - SPEED_HEADROOM);
            any = true;
        }
    }
    (out, any)
}

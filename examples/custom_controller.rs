//! Bring your own controller: a user's binary with one more controller kind, `joint-pd`, and
//! every `pathtrack` command (`run`, `check`, `sweep`, `montecarlo`, `merge`, ...).
//!
//! ```sh
//! cargo run --release --example custom_controller -- run examples/scenarios/custom_friction.toml
//! cargo run --release --example custom_controller -- check examples/scenarios/*.toml
//! cargo run --release --example custom_controller -- run scenarios/paper_friction.toml
//! cargo run --release --example custom_controller -- sweep examples/scenarios/custom_friction.toml \
//!     --set controller.joint-pd.omega=30,60,90
//! ```
//!
//! `joint-pd` is a saturated joint-space PD with model feedforward (computed torque in joint
//! space) on the plan's time-parameterised joint path `θ_d(t) = θ(s_n(t))`:
//!
//! `τ = sat( M(q) (θ̈_d + K_d (θ̇_d − q̇) + K_p (θ_d − q)) + b(q, q̇) )`,
//!
//! with `M`, `b` (Coriolis, centrifugal, gravity) from its own analytic model and `θ̇_d`, `θ̈_d`
//! by central differences of `θ_d(t)` over ±`fd_step_s`. Unlike the proposed method it has no
//! notion of the path's normal direction: under saturation it falls behind the schedule and
//! cuts the circle. Scenario keys: `omega` (a double pole at −ω: `K_p = ω²`, `K_d = 2ω`) or
//! `kp` and `kd`; `saturate = true|false` (default false: the command is returned as computed
//! and the actuator clips it at the effort limits; true: clip it here, so that the loop's
//! `max_eq17_excess` sees only the clipped torque);
//! `fd_step_s` (default 0.005 s).

use std::sync::Arc;

use pathtrack::control::{
    measure_on_path, BuildError, ConfigError, ControlError, Controller, ControllerContext,
    ControllerKind, ControllerTable, Internals,
};
use pathtrack::model::{Chain, ModelData};
use pathtrack::path::{PathDynamics, PathMap};
use pathtrack::plan::Plan;

/// Most joints this example handles.
const MAX_N: usize = 3;

/// Gains of `joint-pd`, validated at load.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointPdGains {
    /// 1/s².
    pub kp: f64,
    /// 1/s.
    pub kd: f64,
    /// Clip at the effort limits (the plant clips anyway).
    pub saturate: bool,
    /// Central-difference step for θ̇_d, θ̈_d, s.
    pub fd_step_s: f64,
}

/// The kind: parses `[controller.<name>]` with `kind = "joint-pd"`.
pub struct JointPdKind;

impl ControllerKind for JointPdKind {
    type Config = JointPdGains;
    fn kind(&self) -> &'static str {
        "joint-pd"
    }
    fn parse(&self, t: &mut ControllerTable) -> Result<JointPdGains, ConfigError> {
        let omega = t.positive("omega")?;
        let (kp, kd) = (t.positive("kp")?, t.positive("kd")?);
        let saturate = match t.value("saturate") {
            None => false,
            Some(toml::Value::Boolean(b)) => *b,
            Some(other) => return Err(t.error("saturate", format!("{other} is not true or false"))),
        };
        let fd_step_s = t.positive("fd_step_s")?.unwrap_or(0.005);
        t.finish()?;
        let (kp, kd) = match (omega, kp, kd) {
            (Some(w), None, None) => (w * w, 2.0 * w),
            (None, Some(kp), Some(kd)) => (kp, kd),
            (Some(_), _, _) => {
                return Err(t.error("omega", "give omega or kp and kd, not both"));
            }
            _ => return Err(t.error("omega", "a joint-pd controller needs omega (or kp and kd)")),
        };
        Ok(JointPdGains {
            kp,
            kd,
            saturate,
            fd_step_s,
        })
    }
    fn build(
        &self,
        name: &str,
        gains: &JointPdGains,
        ctx: &ControllerContext,
    ) -> Result<Box<dyn Controller>, BuildError> {
        Ok(Box::new(JointPd::new(name, ctx, *gains)?))
    }
}

/// The controller: its own model, the path and the plan; nothing else.
pub struct JointPd {
    name: String,
    gains: JointPdGains,
    chain: Chain,
    data: ModelData,
    path: Arc<dyn PathMap>,
    plan: Arc<Plan>,
    dynm: PathDynamics,
    limits: Vec<f64>,
    n: usize,
    s_prev: f64,
}

impl JointPd {
    pub fn new(
        name: &str,
        ctx: &ControllerContext,
        gains: JointPdGains,
    ) -> Result<Self, pathtrack::model::ModelError> {
        let chain = ctx.chain();
        let n = chain.dof();
        Ok(JointPd {
            name: name.to_string(),
            gains,
            data: ModelData::new(&chain),
            limits: chain.effort_limits(),
            chain,
            path: ctx.path.clone(),
            plan: ctx.plan.clone(),
            dynm: PathDynamics::new(n),
            n,
            s_prev: ctx.path.s_range().0,
        })
    }

    /// `θ(s_n(t))`: the plan's joint positions at its nominal s at time t, linear in s
    /// between nodes.
    fn theta_d(&self, t: f64, out: &mut [f64; MAX_N]) {
        let (s, _, _) = self.plan.at_time(t);
        let k = self.plan.interval(s);
        let (s0, s1) = (self.plan.s[k], self.plan.s[k + 1]);
        let w = ((s - s0) / (s1 - s0)).clamp(0.0, 1.0);
        for i in 0..self.n {
            let (a, b) = (self.plan.theta[k][i], self.plan.theta[k + 1][i]);
            out[i] = a + (b - a) * w;
        }
    }
}

impl Controller for JointPd {
    fn name(&self) -> &str {
        &self.name
    }
    fn kind(&self) -> &'static str {
        "joint-pd"
    }
    fn reset(&mut self) {
        self.s_prev = self.path.s_range().0;
    }
    fn step(
        &mut self,
        t: f64,
        q: &[f64],
        qd: &[f64],
        tau: &mut [f64],
        internals: &mut Internals,
    ) -> Result<(), ControlError> {
        let n = self.n;
        let h = self.gains.fd_step_s;
        let (mut a, mut b, mut c) = ([0.0; MAX_N], [0.0; MAX_N], [0.0; MAX_N]);
        self.theta_d(t - h, &mut a);
        self.theta_d(t, &mut b);
        self.theta_d(t + h, &mut c);
        self.data.update(&self.chain, q, qd);
        let mut acc = [0.0; MAX_N];
        for i in 0..n {
            let v_d = (c[i] - a[i]) / (2.0 * h);
            let a_d = (c[i] - 2.0 * b[i] + a[i]) / (h * h);
            acc[i] = a_d + self.gains.kd * (v_d - qd[i]) + self.gains.kp * (b[i] - q[i]);
        }
        for i in 0..n {
            let mut v = self.data.bias[i];
            for k in 0..n {
                v += self.data.mass[(i, k)] * acc[k];
            }
            if !v.is_finite() {
                return Err(ControlError::NonFinite);
            }
            let l = self.limits[i];
            tau[i] = if self.gains.saturate {
                v.clamp(-l, l)
            } else {
                v
            };
        }
        // Where the arm is on the path by its own model, for the recordings.
        *internals = measure_on_path(
            &mut self.dynm,
            self.path.as_ref(),
            &self.plan,
            &self.data,
            qd,
            &mut self.s_prev,
            &self.limits,
        )?;
        internals.s_ref = self.plan.at_time(t).0;
        Ok(())
    }
}

/// The user's binary: register the kind, then the whole command line.
#[allow(dead_code)]
fn main() -> std::process::ExitCode {
    pathtrack::control::register(JointPdKind);
    pathtrack::cli::main()
}

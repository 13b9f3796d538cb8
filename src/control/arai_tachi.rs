//! The proposed method (Arai & Tachi; method §4): control in path coordinates, the normal
//! direction first.

use std::sync::Arc;

use super::advance_integrals;
use super::projection::Projector;
#[cfg(feature = "sabotage")]
use super::ProjectionFault;
use super::{
    realise, ControlError, Controller, ControllerContext, Internals, PathState, Phase, MAX_N,
    MAX_NORMALS,
};
use crate::model::{Chain, ModelData, ModelError};
use crate::path::{PathDynamics, PathMap};
use crate::plan::Plan;

/// Gains of the proposed controller.
///
/// `#[non_exhaustive]`: outside the crate, start from `AraiTachiGains::from_omega(omega, ks)` and set the
/// fields you need.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct AraiTachiGains {
    /// PID on the normal deviation: `ẍ_c = −K_v ẋ − K_p (x − x_d) − K_i ∫(x − x_d)`.
    pub kp: f64,
    pub kv: f64,
    pub ki: f64,
    /// Squared-velocity feedback along the path, 1/rad (per unit of s):
    /// `s̈_c = s̈_n(s) + K_s (ṡ_n(s)² − ṡ|ṡ|)`.
    pub ks: f64,
    /// Bandwidth of the terminal regulator of s to sf, rad/s (see [`AraiTachi`]).
    pub terminal_omega: f64,
    /// The terminal phase starts where the plan has this much time left, s (default 0: at
    /// the end of the plan), or earlier if the arm stalls in the second half of the path.
    pub terminal_time: f64,
    /// The PID on the tool yaw's error (n = 4, its own coordinate in rad), `ẍ_ψ,c = −K_v,ψ ė
    /// − K_p,ψ e − K_i,ψ ∫e`: a triple pole at −ω_ψ (`yaw_omega`, by default
    /// [`YAW_OMEGA_FACTOR`] × ω). Unused for n ≤ 3.
    pub yaw_kp: f64,
    pub yaw_kv: f64,
    pub yaw_ki: f64,
}

/// The tool yaw's default bandwidth over the position's: a SCARA's wrist carries a small
/// inertia, so the friction it does not know (and the arm's, coupled through the off-axis
/// tool) moves the yaw far more per N·m than the arm moves the tip: at ω = 60 rad/s the yaw
/// of `scenarios/scara4_contour.toml` strays 12.3 mrad at the position's bandwidth, 1.97 at
/// twice it, 0.73 at three times (0.37 at four).
pub const YAW_OMEGA_FACTOR: f64 = 3.0;

impl AraiTachiGains {
    /// PID gains with a triple pole at −ω: `K_v = 3ω`, `K_p = 3ω²`, `K_i = ω³`.
    pub fn from_omega(omega: f64, ks: f64) -> Self {
        let mut g = AraiTachiGains {
            kp: 3.0 * omega * omega,
            kv: 3.0 * omega,
            ki: omega * omega * omega,
            ks,
            terminal_omega: omega,
            terminal_time: 0.0,
            yaw_kp: 0.0,
            yaw_kv: 0.0,
            yaw_ki: 0.0,
        };
        g.set_yaw_omega(YAW_OMEGA_FACTOR * omega);
        g
    }

    /// Places the tool yaw's PID at a triple pole −ω_ψ (rad/s).
    pub fn set_yaw_omega(&mut self, w: f64) {
        self.yaw_kp = 3.0 * w * w;
        self.yaw_kv = 3.0 * w;
        self.yaw_ki = w * w * w;
    }

    /// Method §4.1, the normal direction first: the PID `ẍ_c = −K_v ẋ − K_p e − K_i ∫e` on
    /// `e = x − x_d` for the n − 1 normal coordinates of `d` (with `integral` = `∫e`). Returns
    /// `(e, ẍ_c)`.
    pub(crate) fn normal_pid(
        &self,
        d: &PathDynamics,
        x_d: &[f64],
        integral: &[f64; MAX_NORMALS],
    ) -> ([f64; MAX_NORMALS], [f64; MAX_N]) {
        let n = d.dim();
        let mut e = [0.0; MAX_NORMALS];
        let mut xdd_c = [0.0; MAX_N];
        for k in 0..n - 1 {
            e[k] = d.p[k] - x_d[k];
            xdd_c[k] = if k == 2 {
                // The tool yaw's error (n = 4), with its own gains.
                -self.yaw_kv * d.pd[k] - self.yaw_kp * e[k] - self.yaw_ki * integral[k]
            } else {
                -self.kv * d.pd[k] - self.kp * e[k] - self.ki * integral[k]
            };
        }
        (e, xdd_c)
    }

    /// The terminal regulator of s to `sf` (method §4.4 and §6, "finishing"): `s̈_c` that
    /// tracks the approach speed `v_t` (linear `−ω (s − sf)` near the end, the square-root
    /// braking law `∓√(2 brake |s − sf|)` farther out) with its feed-forward slope, plus the
    /// integral `s_integral` of `s − sf` that pushes through Coulomb friction.
    pub(crate) fn terminal_sdd(
        &self,
        brake: f64,
        (s, sd): (f64, f64),
        sf: f64,
        s_integral: f64,
    ) -> f64 {
        let w = self.terminal_omega;
        let e = s - sf;
        let (v_t, slope) = if w * e.abs() <= (2.0 * brake * e.abs()).sqrt() {
            (-w * e, -w)
        } else {
            let v = -e.signum() * (2.0 * brake * e.abs()).sqrt();
            (v, -brake / v.abs().max(1e-12))
        };
        slope * sd + 2.0 * w * (v_t - sd) - w * w * w * s_integral
    }
}

/// The deceleration the terminal regulator's braking law assumes: 90 % of the plan's last
/// path acceleration (its final braking), at least 10⁻⁶.
pub(crate) fn terminal_brake(plan: &Plan) -> f64 {
    0.9 * plan.u_end.last().map_or(1.0, |u| u.abs()).max(1e-6)
}

/// Deliberate faults of the proposed method, for proving that the bench's bounds catch a
/// broken controller (`tests/suite/broken_controllers.rs`). Test-only: reachable through the
/// hidden [`super::testing`] alone, not from scenario files or the command line, and compiled
/// only with the test-only `sabotage` feature: the shipped `step` has no fault branch.
#[cfg(feature = "sabotage")]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Sabotage {
    /// The method as specified.
    #[default]
    None,
    /// No projection onto Ũ': an infeasible `ẍ_c` is kept and the torque clipped per joint
    /// (by the actuator).
    ClipInsteadOfProject,
    /// The projection returns a point outside Ũ' (halfway back to `ẍ_c`): eq. 17's torque
    /// leaves the limits, while the controller believes it projected.
    InfeasibleProjection,
    /// The tip's `J̇θ̇` enters the path dynamics with the wrong sign.
    FlippedJdotQdot,
    /// A one-period delay inside the controller: each period it returns the torque it
    /// computed the period before (0 at the first).
    OnePeriodDelay,
    /// The PID integral keeps integrating while `ẍ_c` is projected (no anti-windup).
    WindUp,
    /// Regulates the normal error to the offset it started with instead of to the path.
    HoldInitialOffset,
    /// Treats λ = this fraction of the path as its end.
    StopAt(f64),
}

/// The Arai–Tachi path-tracking controller.
///
/// The terminal phase (method §6, "finishing") regulates s to sf with a square-root law that
/// continues the plan's final braking without overshoot:
/// `v_t(e) = −sgn(e) min(√(2 D |e|), ω_t |e|)` for `e = s − sf` and `D` 0.9 of the plan's
/// final deceleration, `s̈_c = (dv_t/de) ṡ + 2ω_t (v_t − ṡ) − ω_t³ ∫e`. Its linear part has
/// poles at −ω_t and −2ω_t; the integral pushes through Coulomb friction that would otherwise
/// stall the arm short of the end. It integrates only while the arm moves at less than a quarter
/// of the approach speed `ω_t |e|` (stuck), and never while the command is clamped.
pub struct AraiTachi {
    name: String,
    chain: Chain,
    data: ModelData,
    path: Arc<dyn PathMap>,
    plan: Arc<Plan>,
    dynm: PathDynamics,
    proj: Projector,
    gains: AraiTachiGains,
    limits: Vec<f64>,
    /// The joints' velocity limits the path speed command keeps (infinite: none), and whether
    /// any is finite.
    vlimits: [f64; MAX_N],
    speed_capped: bool,
    period: f64,
    n: usize,
    /// s where the terminal phase begins.
    s_terminal: f64,
    /// Braking deceleration of the terminal law, rad/s² (per unit of s).
    brake: f64,
    // State.
    s_prev: f64,
    integral: [f64; MAX_NORMALS],
    s_integral: f64,
    phase: Phase,
    #[cfg(feature = "sabotage")]
    sabotage: Sabotage,
    /// The normal offset at the first step (for [`Sabotage::HoldInitialOffset`]).
    #[cfg(feature = "sabotage")]
    x_start: Option<[f64; MAX_NORMALS]>,
    /// The torque computed the period before (for [`Sabotage::OnePeriodDelay`]).
    #[cfg(feature = "sabotage")]
    delayed: [f64; MAX_N],
}

impl AraiTachi {
    /// Builds the controller from what it may see ([`ControllerContext`]: its own model, the path,
    /// the plan) with `gains`; `name` is the scenario's name for it.
    pub fn new(
        name: &str,
        ctx: &ControllerContext,
        gains: AraiTachiGains,
    ) -> Result<Self, ModelError> {
        let chain = ctx.chain();
        let n = chain.dof();
        let (s0, _) = ctx.path.s_range();
        let (t_end_s, _, _) = ctx.plan.at_time(ctx.plan.duration - gains.terminal_time);
        let (vlimits, speed_capped) = super::online_velocity_limits(&chain, &ctx.plan);
        Ok(AraiTachi {
            vlimits,
            speed_capped,
            name: name.to_string(),
            data: ModelData::new(&chain),
            limits: chain.effort_limits(),
            chain,
            path: ctx.path.clone(),
            plan: ctx.plan.clone(),
            dynm: PathDynamics::new(n),
            proj: Projector::new(n),
            gains,
            period: ctx.control_period,
            n,
            s_terminal: t_end_s,
            brake: terminal_brake(&ctx.plan),
            s_prev: s0,
            integral: [0.0; MAX_NORMALS],
            s_integral: 0.0,
            phase: Phase::Tracking,
            #[cfg(feature = "sabotage")]
            sabotage: Sabotage::None,
            #[cfg(feature = "sabotage")]
            x_start: None,
            #[cfg(feature = "sabotage")]
            delayed: [0.0; MAX_N],
        })
    }

    /// The controller with a deliberate fault (test use only, through [`super::testing`]).
    #[cfg(feature = "sabotage")]
    pub(crate) fn sabotaged(mut self, sabotage: Sabotage) -> Self {
        self.sabotage = sabotage;
        if let Sabotage::StopAt(lambda) = sabotage {
            let (s0, sf) = self.path.s_range();
            self.s_terminal = self.s_terminal.min(s0 + lambda * (sf - s0));
        }
        self
    }

    /// The end of the path as this controller regulates to it.
    fn s_end(&self) -> f64 {
        let (_s0, sf) = self.path.s_range();
        #[cfg(feature = "sabotage")]
        if let Sabotage::StopAt(lambda) = self.sabotage {
            return _s0 + lambda * (sf - _s0);
        }
        sf
    }
}

impl Controller for AraiTachi {
    fn name(&self) -> &str {
        &self.name
    }
    fn kind(&self) -> &'static str {
        "arai-tachi"
    }
    fn reset(&mut self) {
        self.s_prev = self.path.s_range().0;
        self.integral = [0.0; MAX_NORMALS];
        self.s_integral = 0.0;
        self.phase = Phase::Tracking;
        #[cfg(feature = "sabotage")]
        {
            self.x_start = None;
            self.delayed = [0.0; MAX_N];
        }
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
        let (s0, _) = self.path.s_range();
        let sf = self.s_end();
        self.data.update(&self.chain, q, qd);
        #[cfg(feature = "sabotage")]
        if self.sabotage == Sabotage::FlippedJdotQdot {
            self.data.jdot_qdot = -self.data.jdot_qdot;
        }
        self.dynm.update(
            self.path.as_ref(),
            &self.data,
            qd,
            self.s_prev,
            &self.limits,
        )?;
        let d = &self.dynm;
        let s = d.p[n - 1];
        let sd = d.pd[n - 1];
        self.s_prev = s;
        let mut x_d = [0.0; MAX_NORMALS];
        x_d[..n - 1].copy_from_slice(&self.path.x_d()[..n - 1]);
        #[cfg(feature = "sabotage")]
        if self.sabotage == Sabotage::HoldInitialOffset {
            let start = *self
                .x_start
                .get_or_insert([d.p[0], d.p[1.min(n - 2)], d.p[2.min(n - 2)]]);
            x_d[..n - 1].copy_from_slice(&start[..n - 1]);
        }

        // 4.1 Normal direction first: PID.
        let (e, xdd_c) = g.normal_pid(d, &x_d, &self.integral);

        // 4.2 Along the path: squared-velocity feedback on the plan, or the terminal regulator.
        let (x_n, sdd_n) = self.plan.state(s.clamp(s0, sf));
        // Terminal phase (method §4.4 and §6, "finishing"): near the end of the plan, or where
        // the arm has all but stopped in the second half of the path while the plan still
        // moves (friction stalls it short).
        if s >= self.s_terminal.min(sf) || super::stalling(self.path.as_ref(), s, sd, x_n) {
            self.phase = Phase::Terminal;
        }
        let sdd_c = match self.phase {
            // Eq. 22's ṡ² feedback on the signed square ṡ|ṡ| (method §6, "sign of ṡ").
            Phase::Tracking => sdd_n + g.ks * (x_n - sd * sd.abs()),
            Phase::Terminal => g.terminal_sdd(self.brake, (s, sd), sf, self.s_integral),
        };
        // The path speed yields to the joints' velocity limits too: the command is capped so
        // that no joint passes its limit in the next period (at the normal command).
        let sdd_c = if self.speed_capped {
            let vl = &self.vlimits[..n];
            super::cap_speed_command(d, qd, vl, &xdd_c[..n - 1], self.period, sdd_c)
        } else {
            sdd_c
        };

        // 4.2–4.3: feasibility of ẍ_c (eq. 17 row by row), projection onto Ũ' otherwise, and
        // the torque by eq. 17, within the limits by construction up to rounding (returned
        // unclamped: the actuator clamps, the loop measures the excess).
        #[cfg(feature = "sabotage")]
        let fault = match self.sabotage {
            Sabotage::ClipInsteadOfProject => ProjectionFault::Clip,
            Sabotage::InfeasibleProjection => ProjectionFault::HalfwayBack,
            _ => ProjectionFault::None,
        };
        let r = realise(
            &mut self.proj,
            d,
            &self.limits,
            &xdd_c,
            sdd_c,
            (s, sd, s0),
            #[cfg(feature = "sabotage")]
            fault,
            tau,
        )?;
        #[cfg(feature = "sabotage")]
        if self.sabotage == Sabotage::OnePeriodDelay {
            for (t, late) in tau.iter_mut().zip(self.delayed.iter_mut()) {
                std::mem::swap(t, late);
            }
        }

        let at = PathState {
            s,
            sdot: sd,
            x_n,
            lambda: self.path.progress(s),
            normal: e,
            phase: self.phase,
        };
        // Integrators, frozen while the command is not realised (anti-windup, method §6).
        advance_integrals(
            (&mut self.integral, &mut self.s_integral),
            &r,
            #[cfg(feature = "sabotage")]
            (self.sabotage == Sabotage::WindUp),
            &e,
            &at,
            (sf, sdd_c),
            g.terminal_omega,
            self.period,
        );
        *out = r.internals(&at, &xdd_c, sdd_c);
        Ok(())
    }
}

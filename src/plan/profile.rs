//! The nominal profile the planner returns: `ṡ_n(s)`, `s̈_n(s)` at any s, and its time
//! parameterisation.

use serde::Serialize;

use super::constraints::MAX_DOF;

/// What happens at a switching point of the bang-bang profile.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum SwitchKind {
    /// Maximum acceleration → maximum deceleration.
    AccelToDecel,
    /// Maximum deceleration → maximum acceleration (the profile leaves the velocity curve).
    DecelToAccel,
    /// The profile touches the maximum velocity curve at a zero-inertia point.
    SingularTouch,
    /// The profile touches the maximum velocity curve where it is smooth or has a corner.
    TangentTouch,
}

impl SwitchKind {
    /// The kebab-case name used in JSON and tables.
    pub fn as_str(self) -> &'static str {
        match self {
            SwitchKind::AccelToDecel => "accel-to-decel",
            SwitchKind::DecelToAccel => "decel-to-accel",
            SwitchKind::SingularTouch => "singular-touch",
            SwitchKind::TangentTouch => "tangent-touch",
        }
    }
}

/// A switching point of the profile.
#[derive(Debug, Clone, Serialize)]
pub struct SwitchPoint {
    pub s: f64,
    pub kind: SwitchKind,
}

/// A zero-inertia (dynamic singular) point: `a_i(s) = 0`.
#[derive(Debug, Clone, Serialize)]
pub struct SingularPoint {
    pub s: f64,
    /// Joint index and name.
    pub joint: usize,
    pub joint_name: String,
    /// `ṡ_max` of the velocity curve there, rad/s (or m/s for a segment).
    pub mvc_sdot: f64,
    /// The profile's `ṡ_n` there.
    pub profile_sdot: f64,
    /// Whether the profile touches the velocity curve there (within 1e-6 relative).
    pub touches_mvc: bool,
}

/// The time-optimal profile along the path.
///
/// Between nodes `s_k < s_{k+1}` (step h) the path acceleration is linear, from
/// `u_start[k]` to `u_end[k]`, and `x = ṡ²` the matching quadratic:
/// `x(s_k + τ) = x_k + 2 u_start τ + (u_end − u_start) τ²/h`, so `x_{k+1} = x_k + h (u_start +
/// u_end)` and `dx/ds = 2 s̈` hold exactly.
#[derive(Debug, Clone, Serialize)]
pub struct Plan {
    /// Number of joints.
    pub n: usize,
    /// Nodes, increasing; `s[0] = s0`, last = sf.
    pub s: Vec<f64>,
    /// `x = ṡ_n²` at the nodes.
    pub x: Vec<f64>,
    /// `s̈_n` at the start and end of each interval.
    pub u_start: Vec<f64>,
    pub u_end: Vec<f64>,
    /// Time at the nodes, s.
    pub t: Vec<f64>,
    /// Maximum velocity curve `ṡ_max²` at the nodes (infinite where unbounded).
    pub mvc: Vec<f64>,
    /// `θ(s)` at the nodes.
    pub theta: Vec<[f64; MAX_DOF]>,
    /// Duration of the rest-to-rest motion, s.
    pub duration: f64,
    pub switching_points: Vec<SwitchPoint>,
    pub singular_points: Vec<SingularPoint>,
    /// Largest torque excess over the planning limits, relative to each limit, found by
    /// replaying the plan at ten times its resolution (see [`verify`](super::verify)).
    pub max_torque_excess: f64,
    /// Where it occurs.
    pub max_excess_s: f64,
    /// Intervals of the planner's grid: the uniform intervals requested, or those the
    /// adaptive default chose (refined locally from 500); the node count also has the inserted
    /// points.
    pub resolution: usize,
    /// Whether the planner chose the grid (no explicit resolution: the adaptive default).
    pub resolution_auto: bool,
    /// Fraction of each torque limit the plan used.
    pub torque_margin: f64,
    /// The planning limits (margin × effort).
    pub limits: Vec<f64>,
    /// Wall time of planning (not of verification), ms. Not deterministic.
    #[serde(skip)]
    pub plan_time_ms: f64,
}

impl Plan {
    /// `(s0, sf)`.
    pub fn s_range(&self) -> (f64, f64) {
        (self.s[0], *self.s.last().unwrap_or(&0.0))
    }

    /// Interval index containing s (clamped to the ends).
    pub fn interval(&self, s: f64) -> usize {
        let last = self.s.len() - 2;
        if s <= self.s[0] {
            return 0;
        }
        match self.s.binary_search_by(|v| v.total_cmp(&s)) {
            Ok(k) => k.min(last),
            Err(k) => (k - 1).min(last),
        }
    }

    /// `(x = ṡ_n², s̈_n)` at any s in `[s0, sf]` (clamped outside).
    pub fn state(&self, s: f64) -> (f64, f64) {
        let (s0, sf) = self.s_range();
        let s = s.clamp(s0, sf);
        self.state_in(self.interval(s), s)
    }

    /// [`state`](Self::state) at an s of `[s0, sf]` known to lie in interval k (as
    /// [`interval`](Self::interval) finds it), without searching for it.
    pub(crate) fn state_in(&self, k: usize, s: f64) -> (f64, f64) {
        let h = self.s[k + 1] - self.s[k];
        let tau = s - self.s[k];
        let (u0, u1) = (self.u_start[k], self.u_end[k]);
        let x = self.x[k] + 2.0 * u0 * tau + (u1 - u0) * tau * tau / h;
        (x.max(0.0), u0 + (u1 - u0) * tau / h)
    }

    /// `ṡ_n(s)`.
    pub fn sdot(&self, s: f64) -> f64 {
        self.state(s).0.sqrt()
    }

    /// `s̈_n(s)`.
    pub fn sddot(&self, s: f64) -> f64 {
        self.state(s).1
    }

    /// `ṡ_max(s)` of the velocity curve, linear in `ṡ²` between nodes.
    pub fn mvc_sdot(&self, s: f64) -> f64 {
        let (s0, sf) = self.s_range();
        let s = s.clamp(s0, sf);
        let k = self.interval(s);
        let w = (s - self.s[k]) / (self.s[k + 1] - self.s[k]);
        let (a, b) = (self.mvc[k], self.mvc[k + 1]);
        if a.is_infinite() || b.is_infinite() {
            return f64::INFINITY;
        }
        (a + (b - a) * w).max(0.0).sqrt()
    }

    /// `(s, ṡ, s̈)` of the nominal motion at time t; at rest at `s0` before 0 and at `sf` after
    /// the duration.
    ///
    /// Within an interval the motion is taken at constant acceleration
    /// `(x_{k+1} − x_k)/(2h)`, consistent with the node times
    /// `t_{k+1} − t_k = 2h/(ṡ_k + ṡ_{k+1})`.
    pub fn at_time(&self, t: f64) -> (f64, f64, f64) {
        if t >= self.duration {
            // At rest at the end.
            return (self.s_range().1, 0.0, 0.0);
        }
        let t = t.max(0.0);
        let k = match self.t.binary_search_by(|v| v.total_cmp(&t)) {
            Ok(k) => k.min(self.s.len() - 2),
            Err(k) => k.saturating_sub(1).min(self.s.len() - 2),
        };
        let h = self.s[k + 1] - self.s[k];
        let v0 = self.x[k].max(0.0).sqrt();
        let acc = (self.x[k + 1] - self.x[k]) / (2.0 * h);
        let dt = (t - self.t[k]).max(0.0);
        let s = (self.s[k] + v0 * dt + 0.5 * acc * dt * dt).min(self.s[k + 1]);
        let sd = (v0 + acc * dt).max(0.0);
        (s, sd, self.sddot(s))
    }
}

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
    /// The profile reaches a joint's velocity limit and follows it ([`VelocitySegment`]).
    VelocityEnter,
    /// The profile leaves a joint's velocity limit.
    VelocityLeave,
}

impl SwitchKind {
    /// The kebab-case name used in JSON and tables.
    pub fn as_str(self) -> &'static str {
        match self {
            SwitchKind::AccelToDecel => "accel-to-decel",
            SwitchKind::DecelToAccel => "decel-to-accel",
            SwitchKind::SingularTouch => "singular-touch",
            SwitchKind::TangentTouch => "tangent-touch",
            SwitchKind::VelocityEnter => "velocity-enter",
            SwitchKind::VelocityLeave => "velocity-leave",
        }
    }
}

/// A switching point of the profile.
#[derive(Debug, Clone, Serialize)]
pub struct SwitchPoint {
    /// Where, in path coordinate s.
    pub s: f64,
    /// What happens there.
    pub kind: SwitchKind,
}

/// A stretch of the profile on a joint's velocity limit: from node `s_from` to node `s_to` the
/// plan moves joint `joint` at its planning velocity limit (`|θ'_i ṡ_n| = margin · v_i`), and
/// the velocity bound, not a torque, is the active one there.
#[derive(Debug, Clone, Serialize, serde::Deserialize, PartialEq)]
pub struct VelocitySegment {
    pub s_from: f64,
    pub s_to: f64,
    /// Joint index and name.
    pub joint: usize,
    pub joint_name: String,
}

/// The bound a stretch of the profile follows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Bound {
    /// The largest path acceleration the torque limits allow.
    MaxAccel,
    /// The largest deceleration.
    MaxDecel,
    /// A joint's velocity limit.
    Velocity,
}

/// Where the profile follows one bound: from `s_from` to `s_to`, `bound`, and for a velocity
/// limit the joint's name.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ActiveBound {
    pub s_from: f64,
    pub s_to: f64,
    pub bound: Bound,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub joint: Option<String>,
}

/// A zero-inertia (dynamic singular) point: `a_i(s) = 0`.
#[derive(Debug, Clone, Serialize)]
pub struct SingularPoint {
    /// Where, in path coordinate s.
    pub s: f64,
    /// Joint index and name.
    pub joint: usize,
    /// The joint's URDF name.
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
/// u_end)` and `dx/ds = 2 s̈` hold exactly — except in an interval of a boundary layer
/// (`layer[k] ≠ [0, 0]`, next to a curvature break, where the bound's slope in `ṡ²` is steep),
/// where `x(s_k + τ) = A + Bτ + K E(τ)`, `E` the layer's mode with its rate `J` linear from
/// `layer[k][0]` to `layer[k][1]` (`E = exp(−∫_τ^h J)` where J > 0, `exp(∫_0^τ J)` where
/// J < 0), and A, B, K fixed by `x_k` and the two path accelerations; `dx/ds = 2 s̈` holds
/// there too.
#[derive(Debug, Clone, Serialize)]
pub struct Plan {
    /// Number of joints.
    pub n: usize,
    /// Nodes, increasing; `s[0] = s0`, last = sf.
    pub s: Vec<f64>,
    /// `x = ṡ_n²` at the nodes.
    pub x: Vec<f64>,
    /// `s̈_n` at the start of each interval.
    pub u_start: Vec<f64>,
    /// `s̈_n` at the end of each interval.
    pub u_end: Vec<f64>,
    /// Per interval: `[0, 0]` where `x` is the quadratic above; else the rate `J = 2
    /// ∂s̈/∂(ṡ²)` of its boundary layer at its start and end, 1/m.
    pub layer: Vec<[f64; 2]>,
    /// Time at the nodes, s.
    pub t: Vec<f64>,
    /// Maximum velocity curve `ṡ_max²` at the nodes (infinite where unbounded): the lower of
    /// the torque limits' curve and the joints' velocity limits' curve.
    pub mvc: Vec<f64>,
    /// `θ(s)` at the nodes.
    pub theta: Vec<[f64; MAX_DOF]>,
    /// Duration of the rest-to-rest motion, s.
    pub duration: f64,
    /// Where acceleration and deceleration arcs meet.
    pub switching_points: Vec<SwitchPoint>,
    /// The zero-inertia points on the path (method §3).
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
    /// The planning velocity limits (velocity margin × `<limit velocity>`), rad/s or m/s;
    /// infinite for a joint without one, or with velocity limits off.
    pub velocity_limits: Vec<f64>,
    /// Where the profile follows a joint's velocity limit.
    pub velocity_segments: Vec<VelocitySegment>,
    /// The bound the profile follows on each stretch (acceleration, deceleration, velocity).
    pub active_bounds: Vec<ActiveBound>,
    /// Largest joint speed beyond the planning velocity limits, relative to each joint's
    /// `<limit velocity>`, found by the verification replay (0 where the limits are off).
    pub max_velocity_excess: f64,
    /// Where it occurs.
    pub max_velocity_excess_s: f64,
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
        // A plan built without layers (an empty `layer`) is all quadratic.
        let [j0, j1] = self.layer.get(k).copied().unwrap_or([0.0; 2]);
        if j0 != 0.0 {
            let e = |t: f64| layer_mode(j0, j1, h, t);
            let (e0, e1) = (e(0.0), e(h));
            let kk = 2.0 * (u1 - u0) / (j1 * e1 - j0 * e0);
            let b = 2.0 * u0 - kk * j0 * e0;
            let a = self.x[k] - kk * e0;
            let et = e(tau);
            let jt = j0 + (j1 - j0) * tau / h;
            return ((a + b * tau + kk * et).max(0.0), 0.5 * (b + kk * jt * et));
        }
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

/// The mode `E(τ)` of a boundary layer over `[0, h]` whose rate `J` is linear from `j0` to `j1`
/// (of one sign): `exp(−∫_τ^h J)` where J > 0 (1 at h, the end it grows to), `exp(∫_0^τ J)`
/// where J < 0 (1 at 0).
pub(crate) fn layer_mode(j0: f64, j1: f64, h: f64, tau: f64) -> f64 {
    if j0 > 0.0 {
        let r = h - tau;
        (-(j1 * r - (j1 - j0) * r * r / (2.0 * h))).exp()
    } else {
        (j0 * tau + (j1 - j0) * tau * tau / (2.0 * h)).exp()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn one_interval(x0: f64, x1: f64, u: [f64; 2], layer: [f64; 2], h: f64) -> Plan {
        Plan {
            n: 2,
            s: vec![0.0, h],
            x: vec![x0, x1],
            u_start: vec![u[0]],
            u_end: vec![u[1]],
            layer: vec![layer],
            t: vec![0.0, 1.0],
            mvc: vec![1.0, 1.0],
            theta: vec![[0.0; MAX_DOF]; 2],
            duration: 1.0,
            switching_points: vec![],
            singular_points: vec![],
            max_torque_excess: 0.0,
            max_excess_s: 0.0,
            resolution: 1,
            resolution_auto: false,
            torque_margin: 1.0,
            limits: vec![1.0, 1.0],
            velocity_limits: vec![f64::INFINITY; 2],
            velocity_segments: vec![],
            active_bounds: vec![],
            max_velocity_excess: 0.0,
            max_velocity_excess_s: 0.0,
            plan_time_ms: 0.0,
        }
    }

    #[test]
    fn a_layer_interval_keeps_its_ends_and_dx_ds_is_twice_its_path_acceleration() {
        // The sharp break of docs/planner.md at 500 intervals: J from 607 to 5709 1/m over
        // 2.9 mm (the mode grows towards the break), and one with J < 0.
        for (layer, h, x0, u) in [
            ([607.5, 5709.0], 2.93e-3, 0.124337, [-0.1246, 8.2713]),
            ([-900.0, -300.0], 1.0e-3, 0.3, [-6.0, -1.5]),
        ] {
            let p = one_interval(x0, f64::NAN, u, layer, h);
            let (xa, ua) = p.state_in(0, 0.0);
            let (_, ub) = p.state_in(0, h);
            assert!((xa - x0).abs() < 1e-15, "x at the start {xa} against {x0}");
            assert!(
                (ua - u[0]).abs() < 1e-9 * u[0].abs().max(1.0),
                "{ua} against {}",
                u[0]
            );
            assert!(
                (ub - u[1]).abs() < 1e-9 * u[1].abs().max(1.0),
                "{ub} against {}",
                u[1]
            );
            for w in [0.1, 0.37, 0.5, 0.8, 0.95] {
                let d = 1e-7 * h;
                let (xp, _) = p.state_in(0, w * h + d);
                let (xm, _) = p.state_in(0, w * h - d);
                let (_, um) = p.state_in(0, w * h);
                let slope = (xp - xm) / (2.0 * d);
                assert!(
                    (slope - 2.0 * um).abs() < 1e-5 * um.abs().max(1.0),
                    "dx/ds {slope} against 2 u {} at {w} of the interval",
                    2.0 * um
                );
            }
        }
    }
}

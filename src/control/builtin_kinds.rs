//! The built-in controller kinds, registered like any other (see [`super::registry`]):
//! `arai-tachi`, `computed-torque` and `time-scaling`, with their gain keys `omega`, `kp`,
//! `kv`, `ki`, `ks`, `terminal_omega`, `terminal_time`.

use super::kind::{BuildError, ConfigError, ControllerKind, ControllerTable};
use super::{
    AraiTachi, AraiTachiGains, AraiTachiRobust, ComputedTorque, ComputedTorqueGains, Controller,
    ControllerContext, RobustOptions, TimeScaling, TimeScalingGains,
};

/// `kind = "controllable-set"`: the peer baseline of Pham & Pham (ICRA 2018), robust
/// controllable-set path tracking ([`TimeScaling::controllable_set`]). Keys: `omega` (or `kp`,
/// `kv`) of the joint tracking law, `margin` (the robustness margin on the limits, default
/// 0.05), `terminal_omega`, `terminal_time`.
pub struct ControllableSetKind;

/// The controllable-set peer's configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControllableSetConfig {
    pub gains: TimeScalingGains,
    /// Fraction by which every limit is shrunk for the sets, in [0, 1).
    pub margin: f64,
}

impl ControllerKind for ControllableSetKind {
    type Config = ControllableSetConfig;
    fn kind(&self) -> &'static str {
        "controllable-set"
    }
    fn parse(&self, t: &mut ControllerTable) -> Result<ControllableSetConfig, ConfigError> {
        let kind = self.kind();
        let margin = match t.number("margin")? {
            None => 0.05,
            Some(m) if (0.0..1.0).contains(&m) => m,
            Some(m) => return Err(ConfigError::new("margin", format!("{m} must be in [0, 1)"))),
        };
        let w = Written::read(t)?;
        let base = w.base(kind)?;
        Written::unused("ki", w.ki, kind)?;
        Written::unused("ks", w.ks, kind)?;
        Written::unused("yaw_omega", w.yaw_omega, kind)?;
        let mut g = TimeScalingGains::from_omega(base, 0.0);
        set(&mut g.kp, w.kp);
        set(&mut g.kv, w.kv);
        w.terminal(g.kp, &mut g.terminal_omega, &mut g.terminal_time);
        Ok(ControllableSetConfig { gains: g, margin })
    }
    fn build(
        &self,
        name: &str,
        c: &ControllableSetConfig,
        ctx: &ControllerContext,
    ) -> Result<Box<dyn Controller>, BuildError> {
        Ok(Box::new(TimeScaling::controllable_set(
            name, ctx, c.gains, c.margin,
        )?))
    }
}

/// The gain keys as written (each > 0 when given).
struct Written {
    omega: Option<f64>,
    kp: Option<f64>,
    kv: Option<f64>,
    ki: Option<f64>,
    ks: Option<f64>,
    t_omega: Option<f64>,
    yaw_omega: Option<f64>,
    t_time: Option<f64>,
}

/// Largest `omega` and `terminal_omega`, rad/s: far beyond what a control period of 1 µs could
/// use, and every gain placed from it (K_p = 3ω², K_i = ω³) keeps the torque finite.
pub const MAX_OMEGA: f64 = 1e4;

/// The accepted range of each gain key (> 0 and at most this): the gains `omega` places at
/// [`MAX_OMEGA`] (K_p ≤ 3ω², K_v ≤ 3ω, K_i ≤ ω³), K_s ≤ 10⁶, `terminal_time` ≤ 10⁴ s.
fn gain_limit(key: &str) -> f64 {
    match key {
        "omega" | "terminal_omega" | "yaw_omega" => MAX_OMEGA,
        "kp" => 3.0 * MAX_OMEGA * MAX_OMEGA,
        "kv" => 3.0 * MAX_OMEGA,
        "ki" => MAX_OMEGA * MAX_OMEGA * MAX_OMEGA,
        "ks" => 1e6,
        _ => 1e4,
    }
}

/// A gain key: > 0 and within [`gain_limit`] (an extreme gain, ω = 1e300, would end every run
/// `fault` with a non-finite torque).
fn gain(t: &mut ControllerTable, key: &str) -> Result<Option<f64>, ConfigError> {
    match t.positive(key)? {
        Some(v) if v > gain_limit(key) => Err(ConfigError::new(
            key,
            format!(
                "{v:e} is outside the accepted range (0, {:e}]",
                gain_limit(key)
            ),
        )),
        v => Ok(v),
    }
}

impl Written {
    fn read(t: &mut ControllerTable) -> Result<Self, ConfigError> {
        let w = Written {
            omega: gain(t, "omega")?,
            kp: gain(t, "kp")?,
            kv: gain(t, "kv")?,
            ki: gain(t, "ki")?,
            ks: gain(t, "ks")?,
            t_omega: gain(t, "terminal_omega")?,
            t_time: gain(t, "terminal_time")?,
            yaw_omega: gain(t, "yaw_omega")?,
        };
        t.finish()?;
        Ok(w)
    }
    fn unused(k: &str, v: Option<f64>, kind: &str) -> Result<(), ConfigError> {
        match v {
            Some(_) => Err(ConfigError::new(
                k,
                format!("is not a gain of a {kind} controller"),
            )),
            None => Ok(()),
        }
    }
    /// ω, or 0 when kp and kv are given instead.
    fn base(&self, kind: &str) -> Result<f64, ConfigError> {
        match self.omega {
            Some(w) => Ok(w),
            None if self.kp.is_some() && self.kv.is_some() => Ok(0.0),
            None => Err(ConfigError::new(
                "omega",
                format!("a {kind} controller needs omega (or kp and kv)"),
            )),
        }
    }
    /// The tool yaw's PID (n = 4): at `yaw_omega` where given; else at
    /// [`YAW_OMEGA_FACTOR`](crate::control::YAW_OMEGA_FACTOR) × ω, or, with
    /// explicit kp/kv/ki instead of ω, the position's gains.
    fn yaw(&self, g: &mut AraiTachiGains) {
        match self.yaw_omega {
            Some(w) => g.set_yaw_omega(w),
            None if self.omega.is_none() => {
                (g.yaw_kp, g.yaw_kv, g.yaw_ki) = (g.kp, g.kv, g.ki);
            }
            None => {}
        }
    }
    /// Without ω the terminal regulator takes the bandwidth √kp.
    fn terminal(&self, kp: f64, t_w: &mut f64, t_t: &mut f64) {
        *t_w = self.t_omega.unwrap_or(if self.omega.is_some() {
            *t_w
        } else {
            kp.sqrt()
        });
        set(t_t, self.t_time);
    }
}

// Explicit gains override the ω placement.
fn set(slot: &mut f64, v: Option<f64>) {
    if let Some(v) = v {
        *slot = v;
    }
}

/// `kind = "arai-tachi"`: the proposed method ([`AraiTachi`]).
pub struct AraiTachiKind;

impl ControllerKind for AraiTachiKind {
    type Config = AraiTachiGains;
    fn kind(&self) -> &'static str {
        "arai-tachi"
    }
    fn parse(&self, t: &mut ControllerTable) -> Result<AraiTachiGains, ConfigError> {
        let w = Written::read(t)?;
        let mut g = AraiTachiGains::from_omega(w.base("arai-tachi")?, w.ks.unwrap_or(20.0));
        set(&mut g.kp, w.kp);
        set(&mut g.kv, w.kv);
        // The integral is off unless given when ω is not.
        g.ki = w.ki.unwrap_or(if w.omega.is_some() { g.ki } else { 0.0 });
        w.terminal(g.kp, &mut g.terminal_omega, &mut g.terminal_time);
        w.yaw(&mut g);
        Ok(g)
    }
    fn build(
        &self,
        name: &str,
        g: &AraiTachiGains,
        ctx: &ControllerContext,
    ) -> Result<Box<dyn Controller>, BuildError> {
        Ok(Box::new(AraiTachi::new(name, ctx, *g)?))
    }
}

/// `kind = "computed-torque"`: the paper's baseline ([`ComputedTorque`]).
pub struct ComputedTorqueKind;

impl ControllerKind for ComputedTorqueKind {
    type Config = ComputedTorqueGains;
    fn kind(&self) -> &'static str {
        "computed-torque"
    }
    fn parse(&self, t: &mut ControllerTable) -> Result<ComputedTorqueGains, ConfigError> {
        let kind = self.kind();
        let w = Written::read(t)?;
        let base = w.base(kind)?;
        Written::unused("ki", w.ki, kind)?;
        Written::unused("ks", w.ks, kind)?;
        Written::unused("terminal_omega", w.t_omega, kind)?;
        Written::unused("terminal_time", w.t_time, kind)?;
        Written::unused("yaw_omega", w.yaw_omega, kind)?;
        let mut g = ComputedTorqueGains::from_omega(base);
        set(&mut g.kp, w.kp);
        set(&mut g.kv, w.kv);
        Ok(g)
    }
    fn build(
        &self,
        name: &str,
        g: &ComputedTorqueGains,
        ctx: &ControllerContext,
    ) -> Result<Box<dyn Controller>, BuildError> {
        Ok(Box::new(ComputedTorque::new(name, ctx, *g)?))
    }
}

/// `kind = "time-scaling"`: Dahl & Nielsen's online time scaling ([`TimeScaling`]).
pub struct TimeScalingKind;

impl ControllerKind for TimeScalingKind {
    type Config = TimeScalingGains;
    fn kind(&self) -> &'static str {
        "time-scaling"
    }
    fn parse(&self, t: &mut ControllerTable) -> Result<TimeScalingGains, ConfigError> {
        let kind = self.kind();
        let w = Written::read(t)?;
        let base = w.base(kind)?;
        Written::unused("ki", w.ki, kind)?;
        Written::unused("yaw_omega", w.yaw_omega, kind)?;
        let mut g = TimeScalingGains::from_omega(base, w.ks.unwrap_or(20.0));
        set(&mut g.kp, w.kp);
        set(&mut g.kv, w.kv);
        w.terminal(g.kp, &mut g.terminal_omega, &mut g.terminal_time);
        Ok(g)
    }
    fn build(
        &self,
        name: &str,
        g: &TimeScalingGains,
        ctx: &ControllerContext,
    ) -> Result<Box<dyn Controller>, BuildError> {
        Ok(Box::new(TimeScaling::new(name, ctx, *g)?))
    }
}

/// `kind = "arai-tachi-robust"`: the bench's own controller beyond the paper (issue 15,
/// [`AraiTachiRobust`]). Keys: the gains of `arai-tachi` (`omega` or `kp`/`kv`/`ki`, `ks`,
/// `terminal_omega`, `terminal_time`), and its parts, each switchable:
/// `feasibility` (bool, default true), `reserve_accel` (m/s², ≥ 0; default: `reserve_fraction`
/// of the largest reserve the arm holds on the path), `reserve_fraction` (in [0, 1), default
/// 0.1), `sampling_reserve` (bool, default true: the zero-order hold's normal acceleration
/// added at each node), `reserve_min` (m/s², in [0, the full reserve]; default a tenth of it:
/// where the identified model explains the arm), `reserve_doubt` (m/s², > 0; default a tenth
/// of the full reserve: the unexplained normal acceleration that brings the full reserve back),
/// `reserve_hold` (s, > 0; default 3/ω: the doubt's decay time), `mvc_margin` (in [0, 1),
/// default 0.01), `set_margin` (in [0, 1), default 0), `observer` (bool, default true),
/// `observer_gain` (1/s, > 0, at most 1/control_period; default 2.5 ω, at most
/// 1/control_period), `friction_model` (bool, default true), `friction_gain` (1/s, > 0;
/// default ω/3), `online_sets` (bool, default true), `refresh_nodes` (whole number ≥ 1;
/// default: a sweep within `reserve_hold`), `identify` (bool, default true: the tip body's
/// inertial parameters and, with `friction_model`, the joints' friction identified online,
/// [`crate::control::PayloadEstimator`]), `rest_band_m` (m, in [0, 0.001], default 2e-5: the
/// stiction-aware terminal regulation; 0: off), `integral_preset` (bool, default true: the
/// normal integrators start, and while the normal command is projected follow, where the error
/// needs them), `interval_ends` (bool, default true: the sets hold each interval's torque
/// limits at both its ends). ω is the normal PID's `K_v / 3` (the `omega` key's triple pole);
/// every default is derived ([`crate::control::RobustSizes`]).
pub struct AraiTachiRobustKind;

fn boolean(t: &mut ControllerTable, key: &str) -> Result<Option<bool>, ConfigError> {
    match t.value(key) {
        None => Ok(None),
        Some(toml::Value::Boolean(b)) => Ok(Some(*b)),
        Some(other) => Err(ConfigError::new(
            key,
            format!("{other} is not a boolean (true or false)"),
        )),
    }
}

fn fraction(t: &mut ControllerTable, key: &str) -> Result<Option<f64>, ConfigError> {
    match t.number(key)? {
        Some(m) if !(0.0..1.0).contains(&m) => {
            Err(ConfigError::new(key, format!("{m} must be in [0, 1)")))
        }
        v => Ok(v),
    }
}

impl ControllerKind for AraiTachiRobustKind {
    type Config = RobustOptions;
    fn kind(&self) -> &'static str {
        "arai-tachi-robust"
    }
    fn parse(&self, t: &mut ControllerTable) -> Result<RobustOptions, ConfigError> {
        let feasibility = boolean(t, "feasibility")?;
        let reserve = match t.number("reserve_accel")? {
            Some(v) if v < 0.0 => {
                return Err(ConfigError::new(
                    "reserve_accel",
                    format!("{v} must be ≥ 0"),
                ))
            }
            v => v,
        };
        let reserve_min = match t.number("reserve_min")? {
            Some(v) if v < 0.0 => {
                return Err(ConfigError::new("reserve_min", format!("{v} must be ≥ 0")))
            }
            v => v,
        };
        let reserve_fraction = fraction(t, "reserve_fraction")?;
        let sampling_reserve = boolean(t, "sampling_reserve")?;
        let reserve_doubt = t.positive("reserve_doubt")?;
        let reserve_hold = t.positive("reserve_hold")?;
        let mvc_margin = fraction(t, "mvc_margin")?;
        let set_margin = fraction(t, "set_margin")?;
        let observer = boolean(t, "observer")?;
        let observer_gain = t.positive("observer_gain")?;
        let friction_model = boolean(t, "friction_model")?;
        let friction_gain = t.positive("friction_gain")?;
        let online_sets = boolean(t, "online_sets")?;
        let identify = boolean(t, "identify")?;
        let integral_preset = boolean(t, "integral_preset")?;
        let interval_ends = boolean(t, "interval_ends")?;
        let rest_band = match t.number("rest_band_m")? {
            Some(v) if !(0.0..=1e-3).contains(&v) => {
                return Err(ConfigError::new(
                    "rest_band_m",
                    format!("{v} must be in [0, 0.001] m"),
                ))
            }
            v => v,
        };
        let refresh_nodes = match t.number("refresh_nodes")? {
            Some(v) if v < 1.0 || v.fract() != 0.0 || v > 1e6 => {
                return Err(ConfigError::new(
                    "refresh_nodes",
                    format!("{v} must be a whole number from 1 to 1000000"),
                ))
            }
            v => v.map(|v| v as usize),
        };
        let w = Written::read(t)?;
        let mut o = RobustOptions::from_omega(w.base(self.kind())?);
        let g = &mut o.gains;
        set(&mut g.ks, w.ks);
        set(&mut g.kp, w.kp);
        set(&mut g.kv, w.kv);
        g.ki = w.ki.unwrap_or(if w.omega.is_some() { g.ki } else { 0.0 });
        let kp = g.kp;
        w.terminal(kp, &mut g.terminal_omega, &mut g.terminal_time);
        w.yaw(g);
        o.feasibility = feasibility.unwrap_or(o.feasibility);
        o.reserve_accel = reserve.or(o.reserve_accel);
        if let Some(f) = reserve_fraction {
            o.reserve_fraction = f;
        }
        o.sampling_reserve = sampling_reserve.unwrap_or(o.sampling_reserve);
        // Without its own key the smaller reserve is a tenth of the full one (derived when the
        // controller is built, and then at most the full one).
        o.reserve_min = reserve_min.or(o.reserve_min);
        if let (Some(min), Some(full)) = (o.reserve_min, o.reserve_accel) {
            if min > full {
                return Err(ConfigError::new(
                    "reserve_min",
                    format!("{min} must be at most reserve_accel ({full})"),
                ));
            }
        }
        o.reserve_doubt = reserve_doubt.or(o.reserve_doubt);
        o.reserve_hold = reserve_hold.or(o.reserve_hold);
        set(&mut o.mvc_margin, mvc_margin);
        set(&mut o.set_margin, set_margin);
        o.observer = observer.unwrap_or(o.observer);
        o.observer_gain = observer_gain.or(o.observer_gain);
        o.friction_model = friction_model.unwrap_or(o.friction_model);
        o.friction_gain = friction_gain.or(o.friction_gain);
        // Online sets need the sets, the observer and the friction channel: asked for without
        // one of them they would be off without a word.
        if online_sets == Some(true) {
            for (key, on) in [
                ("feasibility", o.feasibility),
                ("observer", o.observer),
                ("friction_model", o.friction_model),
            ] {
                if !on {
                    return Err(ConfigError::new(
                        "online_sets",
                        format!("true needs {key} = true (it is false)"),
                    ));
                }
            }
        }
        o.online_sets = online_sets.unwrap_or(o.online_sets);
        o.identify = identify.unwrap_or(o.identify);
        o.integral_preset = integral_preset.unwrap_or(o.integral_preset);
        o.interval_ends = interval_ends.unwrap_or(o.interval_ends);
        set(&mut o.rest_band_m, rest_band);
        o.refresh_nodes = refresh_nodes.or(o.refresh_nodes);
        Ok(o)
    }
    fn build(
        &self,
        name: &str,
        o: &RobustOptions,
        ctx: &ControllerContext,
    ) -> Result<Box<dyn Controller>, BuildError> {
        // The discrete observer is a first-order filter r ← r + K_O T (d − r): stable and
        // without overshoot for K_O T ≤ 1.
        // (The derived gain is at most that.)
        if let (true, Some(gain)) = (o.observer, o.observer_gain) {
            if gain * ctx.control_period > 1.0 {
                return Err(ConfigError::new(
                    "observer_gain",
                    format!(
                        "{gain} exceeds 1 / control_period = {} (the discrete observer would overshoot)",
                        1.0 / ctx.control_period
                    ),
                )
                .into());
            }
        }
        // A reserve whose torque alone exceeds a joint's limit at a node cannot be held there:
        // the sets would drop it without a word (1e3 and 1e300 ran as 0, issue 39 item 8).
        if let (true, Some(reserve)) = (o.feasibility, o.reserve_accel) {
            let (max, joint, s) = AraiTachiRobust::largest_reserve(ctx)?;
            if reserve > 0.0 && reserve >= max {
                return Err(ConfigError::new(
                    "reserve_accel",
                    format!(
                        "{reserve:e} m/s²: the reserve alone needs more than joint {joint}'s torque limit at s = {s:.4} on this path; it must be below {max:.4} m/s² here"
                    ),
                )
                .into());
            }
        }
        let c = AraiTachiRobust::new(name, ctx, *o)?;
        // A smaller reserve given against a full one derived on this arm.
        let z = c.sizes();
        if z.reserve_min > z.reserve_model {
            return Err(ConfigError::new(
                "reserve_min",
                format!(
                    "{} must be at most the full reserve, here {:.6} m/s² (reserve_fraction {} of the largest, {:.6} m/s²)",
                    z.reserve_min, z.reserve_model, o.reserve_fraction, z.largest_reserve
                ),
            )
            .into());
        }
        Ok(Box::new(c))
    }
}

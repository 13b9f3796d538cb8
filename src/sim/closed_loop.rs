//! The closed loop: a controller and a plant at a fixed control period, disturbances, and a
//! status for every run. No run can hang: every run ends by `max_time`.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use super::geometry::PathGeometry;
use super::metrics::{Metrics, Status};
use super::output::{Recorder, StepRecord};
use crate::control::{Controller, Internals};
use crate::plant::Plant;

/// Loop settings.
///
/// `#[non_exhaustive]`: outside the crate, start from `SimConfig::default()` and set the
/// fields you need.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct SimConfig {
    /// Control period, s (default 0.001).
    pub control_period: f64,
    /// Simulated time after which an unfinished run is declared stalled, s (default 3; see
    /// `max_time_per_plan`).
    pub max_time: f64,
    /// Where the scenario gives no `sim.max_time`, the run may last this many times the plan's
    /// duration where that is longer than `max_time` (default 2.5: a user's path whose plan
    /// takes 3.2 s is not cut off at 3 s; 0 with the key given). Applied when a scenario is
    /// prepared, within the bounds on one run's work.
    pub max_time_per_plan: f64,
    /// Finishing (method §4.4: λ ≥ 1): the tip must come within this distance of the end,
    /// along the path and in space, m (default 0.1 mm; scenario key `sim.end_tolerance_m`).
    pub end_tolerance_m: f64,
    /// The normal error has settled once it stays at or below this, m (default 0.1 mm;
    /// `sim.settle_threshold_m`): the `settle_time_s` and `settled_max_normal_error_m` metrics.
    pub settle_threshold_m: f64,
    /// The tail of a run, s (default 0.2; `sim.tail_s`): `tail_max_normal_error_m` is the
    /// largest normal error over the run's last `tail_s`.
    pub tail_s: f64,
    /// At rest: tip speed below this, m/s (default 1 mm/s).
    pub rest_speed: f64,
    /// At rest this long without finishing (after the first 0.1 s) is a stall, s (0.5).
    pub stall_time: f64,
    /// Completed means at rest within `end_tolerance_m` of the end for this long, s (0.05);
    /// the run's periods end where that rest began.
    pub settle_time: f64,
    /// Farther than this from the path is a divergence, m (0.1).
    pub diverge_distance_m: f64,
}

impl Default for SimConfig {
    fn default() -> Self {
        SimConfig {
            control_period: 0.001,
            max_time: 3.0,
            max_time_per_plan: 2.5,
            end_tolerance_m: 1e-4,
            settle_threshold_m: 1e-4,
            tail_s: 0.2,
            rest_speed: 1e-3,
            stall_time: 0.5,
            settle_time: 0.05,
            diverge_distance_m: 0.1,
        }
    }
}

/// Disturbances the loop injects (the plant adds friction and payload itself).
///
/// `#[non_exhaustive]`: outside the crate, start from `Disturbances::default()` and set the
/// fields you need.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[non_exhaustive]
pub struct Disturbances {
    /// White noise added to each commanded torque before the plant clamps it, N·m (std).
    pub torque_noise_std: f64,
    /// White noise on the measured joint positions, rad (std).
    pub sensor_noise_q_std: f64,
    /// White noise on the measured joint velocities, rad/s (std).
    pub sensor_noise_qd_std: f64,
    /// Seed of the noise.
    pub seed: u64,
}

/// What one run is made of: the plant and the controller it drives, the path geometry the
/// metrics measure against, the plan's duration (for the time ratio), the start state, the
/// loop settings and the disturbances. The loop's output goes to a [`Recorder`], apart.
pub struct SimInput<'a> {
    /// The plant the run drives (fresh for each run).
    pub plant: &'a mut dyn Plant,
    /// The controller under test.
    pub controller: &'a mut dyn Controller,
    /// The desired path the metrics measure against.
    pub geometry: &'a PathGeometry,
    /// The plan's duration, s.
    pub plan_duration: f64,
    /// Joint positions at the start.
    pub q0: &'a [f64],
    /// Joint velocities at the start.
    pub qd0: &'a [f64],
    /// The loop's settings.
    pub config: &'a SimConfig,
    /// Torque and sensor noise.
    pub disturbances: &'a Disturbances,
}

/// One run of `input.controller` on `input.plant` from joint state `(q0, qd0)`, each period
/// sent to `recorder`.
///
/// Each period: judge the state the plant is in (the metrics' errors, and whether the run has
/// ended: completed, stalled, diverged, a fault), then measure, control and apply; after the
/// last period, the run's totals.
pub fn simulate(input: SimInput<'_>, recorder: &mut dyn Recorder) -> Metrics {
    let SimInput {
        plant,
        controller,
        geometry,
        plan_duration,
        q0,
        qd0,
        config,
        disturbances,
    } = input;
    let mut m = Metrics::start(controller.name(), controller.kind(), plan_duration);
    recorder.begin_run(controller.name(), controller.kind());
    if let Err(e) = plant.reset(q0, qd0) {
        m.status = Status::Fault;
        m.reason = format!("plant reset failed: {e}");
        recorder.end_run(&m);
        return m;
    }
    controller.reset();

    let mut noise = Noise::new(disturbances);
    let mut run = Run::new(&*plant, geometry, config);
    let mut k = 0usize;
    loop {
        let t = k as f64 * config.control_period;
        if let Some(last) = run.judge(k, t, &*plant, geometry, config, &mut m) {
            k = last;
            break;
        }
        if !run.control_and_apply(t, plant, controller, &mut noise, recorder, &mut m) {
            break;
        }
        k += 1;
    }
    run.finish(k, config, geometry, &mut m);
    recorder.end_run(&m);
    m
}

/// The loop's noise: one seeded generator for the sensor and the torque noise, drawn in a
/// fixed order (per joint q then q̇, then each torque) so that a seed gives the same run.
struct Noise {
    rng: ChaCha8Rng,
    torque: Normal<f64>,
    q: Normal<f64>,
    qd: Normal<f64>,
}

impl Noise {
    fn new(disturbances: &Disturbances) -> Self {
        let noise =
            |std: f64| Normal::new(0.0, std.max(0.0)).unwrap_or(Normal::new(0.0, 0.0).unwrap());
        Noise {
            rng: ChaCha8Rng::seed_from_u64(disturbances.seed),
            torque: noise(disturbances.torque_noise_std),
            q: noise(disturbances.sensor_noise_q_std),
            qd: noise(disturbances.sensor_noise_qd_std),
        }
    }

    /// The measured joint state: the plant's with sensor noise.
    fn measure(&mut self, plant: &dyn Plant, q: &mut [f64], qd: &mut [f64]) {
        for i in 0..q.len() {
            q[i] = plant.q()[i]
                + if self.q.std_dev() > 0.0 {
                    self.q.sample(&mut self.rng)
                } else {
                    0.0
                };
            qd[i] = plant.qd()[i]
                + if self.qd.std_dev() > 0.0 {
                    self.qd.sample(&mut self.rng)
                } else {
                    0.0
                };
        }
    }

    /// The torque noise added to a command.
    fn perturb(&mut self, tau: &mut [f64]) {
        if self.torque.std_dev() > 0.0 {
            for v in tau.iter_mut() {
                *v += self.torque.sample(&mut self.rng);
            }
        }
    }
}

/// The loop's state over one run: its buffers (allocated once, before the first period) and
/// what the metrics gather period by period.
struct Run {
    q: Vec<f64>,
    qd: Vec<f64>,
    tau: Vec<f64>,
    internals: Internals,
    poses: Vec<([f64; 3], [f64; 4])>,
    limits: Vec<f64>,
    saturated: Vec<bool>,
    end: [f64; 3],
    length: f64,
    /// The path segment nearest the tip (the search's hint for the next period).
    segment: usize,
    sum_sq: f64,
    saturated_periods: usize,
    projected_periods: usize,
    rest_since: Option<f64>,
    /// (time, period, Σerr², saturated, projected) when the arm came to rest at the end.
    settled: Option<(f64, usize, f64, usize, usize)>,
    /// This period's tip position (the previous one's until [`Run::judge`]).
    tip: [f64; 3],
    /// This period's tool yaw (NaN on a path without one).
    tip_yaw: f64,
    max_periods: usize,
    /// Settling: the last evaluation above the threshold and the largest error since.
    last_above: Option<f64>,
    max_since_above: f64,
    /// This period's normal error, m.
    err: f64,
    /// The error at t = 0 (for `peak_excess_m`).
    err0: f64,
    /// The errors of the last evaluations in a ring (for `tail_max_normal_error_m`): the
    /// tail's periods, and the settle window a completed run rewinds past.
    tail_periods: usize,
    ring: Vec<f64>,
    /// The state went non-finite: the run's figures are undefined (issue 39 item 1).
    nonfinite: bool,
    /// The tool's yaw error this period (rad; NaN without a yaw), its largest, Σ of its
    /// squares, and that sum where the rest at the end began (rewound to as `sum_sq` is).
    yaw_err: f64,
    yaw_max: f64,
    yaw_sum_sq: f64,
    yaw_sum_sq_settled: f64,
}

impl Run {
    fn new(plant: &dyn Plant, geometry: &PathGeometry, config: &SimConfig) -> Self {
        let n = plant.dof();
        let max_periods = (config.max_time / config.control_period).ceil() as usize;
        let tail_periods = ((config.tail_s / config.control_period) - 1e-9)
            .ceil()
            .clamp(0.0, max_periods as f64) as usize;
        let ring_len =
            tail_periods + (config.settle_time / config.control_period).ceil() as usize + 3;
        Run {
            q: vec![0.0; n],
            qd: vec![0.0; n],
            tau: vec![0.0; n],
            internals: Internals::default(),
            poses: Vec::new(),
            limits: plant.effort_limits().to_vec(),
            saturated: vec![false; n],
            end: geometry.end(),
            length: geometry.length(),
            segment: 0,
            sum_sq: 0.0,
            saturated_periods: 0,
            projected_periods: 0,
            rest_since: None,
            settled: None,
            tip: plant.tip_position(),
            tip_yaw: f64::NAN,
            max_periods,
            last_above: None,
            max_since_above: 0.0,
            err: f64::NAN,
            err0: f64::NAN,
            tail_periods,
            ring: vec![f64::NAN; ring_len],
            nonfinite: false,
            yaw_err: f64::NAN,
            yaw_max: 0.0,
            yaw_sum_sq: 0.0,
            yaw_sum_sq_settled: 0.0,
        }
    }

    /// Period `k` at time `t`, before the controller acts: the tip's error and progress into
    /// the metrics ([`Run::observe`]), and the end of the run if it has come — `Some(k)`, the
    /// run's period count (a completed run's is where its rest at the end began).
    fn judge(
        &mut self,
        k: usize,
        t: f64,
        plant: &dyn Plant,
        geometry: &PathGeometry,
        config: &SimConfig,
        m: &mut Metrics,
    ) -> Option<usize> {
        let (speed, progress) = self.observe(k, t, plant, geometry, config, m);
        let finite = self
            .tip
            .iter()
            .chain(plant.q())
            .chain(plant.qd())
            .all(|v| v.is_finite());
        if !finite {
            m.status = Status::Diverged;
            m.reason = format!("non-finite state at t = {t:.3} s");
            self.nonfinite = true;
            return Some(k);
        }
        m.max_normal_error_m = m.max_normal_error_m.max(self.err);
        // The plant tripped (a hard stop, an overspeed: plant options that are off by default).
        if let Some(reason) = plant.fault() {
            m.status = Status::Fault;
            m.reason = format!("plant fault: {reason}");
            return Some(k);
        }
        if self.err > config.diverge_distance_m {
            m.status = Status::Diverged;
            m.reason = format!(
                "the tip left the path by {:.1} mm at t = {t:.3} s",
                self.err * 1e3
            );
            return Some(k);
        }
        if let Some(last) = self.at_rest(k, t, speed, progress, config, m) {
            return Some(last);
        }
        if let Some(sig) = crate::interrupt::requested() {
            m.status = Status::Fault;
            m.reason = format!("interrupted by {} at t = {t:.3} s", sig.name());
            return Some(k);
        }
        if k >= self.max_periods {
            m.status = Status::Stalled;
            m.reason = format!(
                "not finished within max_time = {} s (λ = {:.5}, {:.3} mm from the end point)",
                config.max_time,
                m.final_lambda,
                m.end_error_m * 1e3
            );
            return Some(k);
        }
        None
    }

    /// Where the tip is at period `k`: its normal error (kept for the tail and the settling
    /// metrics), λ and the distance to the end point; returns its speed since the last period
    /// and its progress along the path.
    fn observe(
        &mut self,
        k: usize,
        t: f64,
        plant: &dyn Plant,
        geometry: &PathGeometry,
        config: &SimConfig,
        m: &mut Metrics,
    ) -> (f64, f64) {
        let tip = plant.tip_position();
        let speed = dist(tip, self.tip) / config.control_period;
        self.tip = tip;
        let progress = geometry.progress(tip, &mut self.segment);
        let err = geometry.distance_near(tip, self.segment);
        self.err = err;
        if geometry.has_yaw() {
            self.tip_yaw = plant.tip_yaw();
            self.yaw_err = geometry.yaw_error(self.tip_yaw, progress, self.segment);
            self.yaw_max = self.yaw_max.max(self.yaw_err);
        }
        if k == 0 {
            self.err0 = err;
        }
        let ring_len = self.ring.len();
        self.ring[k % ring_len] = err;
        if err > config.settle_threshold_m || !err.is_finite() {
            self.last_above = Some(t);
            self.max_since_above = 0.0;
        } else {
            self.max_since_above = self.max_since_above.max(err);
        }
        m.final_lambda = progress / self.length;
        m.end_error_m = dist(tip, self.end);
        (speed, progress)
    }

    /// The two ends of a run at rest: completed (at rest at the end point for `settle_time`;
    /// the run's periods rewound to where that rest began) or stalled (at rest elsewhere for
    /// `stall_time`, after the first 0.1 s).
    fn at_rest(
        &mut self,
        k: usize,
        t: f64,
        speed: f64,
        progress: f64,
        config: &SimConfig,
        m: &mut Metrics,
    ) -> Option<usize> {
        let at_rest = speed <= config.rest_speed;
        // Finished: λ at 1 (within the end tolerance along the path) and at rest at the end point.
        let at_end = self.length - progress <= config.end_tolerance_m
            && m.end_error_m <= config.end_tolerance_m;
        if at_rest && at_end {
            if self.settled.is_none() {
                self.yaw_sum_sq_settled = self.yaw_sum_sq;
            }
            let since = *self.settled.get_or_insert((
                t,
                k,
                self.sum_sq,
                self.saturated_periods,
                self.projected_periods,
            ));
            if t - since.0 >= config.settle_time {
                m.status = Status::Completed;
                m.reason = format!(
                    "at rest {:.3} mm from the end point from t = {:.3} s",
                    m.end_error_m * 1e3,
                    since.0
                );
                // The run ended when the arm came to rest; the settle window only confirmed it.
                m.completion_time_s = Some(since.0);
                let last;
                (
                    _,
                    last,
                    self.sum_sq,
                    self.saturated_periods,
                    self.projected_periods,
                ) = since;
                self.yaw_sum_sq = self.yaw_sum_sq_settled;
                return Some(last);
            }
        } else {
            self.settled = None;
        }
        if at_rest && t >= 0.1 {
            let since = *self.rest_since.get_or_insert(t);
            if t - since >= config.stall_time {
                m.status = Status::Stalled;
                m.reason = format!(
                    "at rest since t = {since:.3} s, {:.3} mm from the end point (λ = {:.5})",
                    m.end_error_m * 1e3,
                    m.final_lambda
                );
                return Some(k);
            }
        } else {
            self.rest_since = None;
        }
        None
    }

    /// Measure (with sensor noise), control, apply (with torque noise), and send the period
    /// to the recorder; false if the controller failed (the run ends `fault`).
    fn control_and_apply(
        &mut self,
        t: f64,
        plant: &mut dyn Plant,
        controller: &mut dyn Controller,
        noise: &mut Noise,
        recorder: &mut dyn Recorder,
        m: &mut Metrics,
    ) -> bool {
        noise.measure(&*plant, &mut self.q, &mut self.qd);
        if let Err(e) = controller.step(t, &self.q, &self.qd, &mut self.tau, &mut self.internals) {
            m.status = Status::Fault;
            m.reason = format!("controller failed at t = {t:.3} s: {e}");
            return false;
        }
        // The torque check is the loop's: the controller's command as returned, before any
        // clamp (the actuator's), and what is sent to the plant (with the torque noise).
        let eq17_excess = crate::control::torque_excess(&self.tau, &self.limits);
        m.max_eq17_excess = m.max_eq17_excess.max(eq17_excess);
        noise.perturb(&mut self.tau);
        m.max_command_excess = m
            .max_command_excess
            .max(crate::control::torque_excess(&self.tau, &self.limits));
        plant.step(&self.tau);
        let applied = plant.applied_torque();
        let mut any = false;
        for i in 0..self.q.len() {
            self.saturated[i] = applied[i].abs() >= self.limits[i] * (1.0 - 1e-6);
            any |= self.saturated[i];
            m.max_torque_excess = m
                .max_torque_excess
                .max((applied[i].abs() - self.limits[i]).max(0.0) / self.limits[i]);
        }
        self.saturated_periods += any as usize;
        self.projected_periods += self.internals.projected as usize;
        self.sum_sq += self.err * self.err;
        if !self.yaw_err.is_nan() {
            self.yaw_sum_sq += self.yaw_err * self.yaw_err;
        }
        if recorder.wants_steps() {
            plant.link_poses(&mut self.poses);
        }
        recorder.step(&StepRecord {
            t,
            q: &self.q,
            qd: &self.qd,
            tau_cmd: plant.commanded_torque(),
            tau_applied: applied,
            limits: &self.limits,
            saturated: &self.saturated,
            tip: self.tip,
            tip_yaw: self.tip_yaw,
            normal_error: self.err,
            lambda: m.final_lambda,
            internals: &self.internals,
            eq17_excess,
            link_poses: &self.poses,
        });
        true
    }

    /// The run's totals after its last period `k`: settling, the tail, the means.
    fn finish(&self, k: usize, config: &SimConfig, geometry: &PathGeometry, m: &mut Metrics) {
        if geometry.has_yaw() {
            m.max_yaw_error_rad = Some(if self.nonfinite {
                f64::NAN
            } else {
                self.yaw_max
            });
            m.rms_yaw_error_rad = Some(if self.nonfinite || k == 0 {
                f64::NAN
            } else {
                (self.yaw_sum_sq / k as f64).sqrt()
            });
        }
        let err = self.err;
        m.periods = k;
        m.final_normal_error_m = err;
        // Settled unless the error was above the threshold at the last evaluation.
        let above_at_end = !err.is_finite() || err > config.settle_threshold_m;
        if !above_at_end {
            m.settle_time_s = Some(self.last_above.unwrap_or(0.0));
            m.settled_max_normal_error_m = Some(self.max_since_above);
        }
        m.sim_time_s = k as f64 * config.control_period;
        // How far the error ever rose above its start, and its largest value over the tail (the
        // evaluations from `k − tail_periods` to `k`, the run's last); NaN if any is not finite.
        m.peak_excess_m = if self.err0.is_finite() {
            (m.max_normal_error_m - self.err0).max(0.0)
        } else {
            f64::NAN
        };
        let ring_len = self.ring.len();
        let mut tail = 0.0_f64;
        for j in k.saturating_sub(self.tail_periods)..=k {
            let e = self.ring[j % ring_len];
            tail = if e.is_nan() || tail.is_nan() {
                f64::NAN
            } else {
                tail.max(e)
            };
        }
        m.tail_max_normal_error_m = tail;
        if k > 0 {
            m.rms_normal_error_m = (self.sum_sq / k as f64).sqrt();
            m.saturation_fraction = self.saturated_periods as f64 / k as f64;
            m.projection_fraction = self.projected_periods as f64 / k as f64;
        }
        if self.nonfinite {
            // A run whose state went non-finite has no figures (the errors so far say nothing
            // of a state that blew up): each is undefined, so that every bound on it fails and
            // JSON writes `null`, not the 0 of a run that diverged in its first period.
            for v in [
                &mut m.max_normal_error_m,
                &mut m.peak_excess_m,
                &mut m.rms_normal_error_m,
                &mut m.final_lambda,
                &mut m.tail_max_normal_error_m,
                &mut m.final_normal_error_m,
                &mut m.saturation_fraction,
                &mut m.projection_fraction,
                &mut m.max_torque_excess,
                &mut m.max_eq17_excess,
                &mut m.max_command_excess,
                &mut m.end_error_m,
            ] {
                *v = f64::NAN;
            }
            m.settle_time_s = None;
            m.settled_max_normal_error_m = None;
        }
    }
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

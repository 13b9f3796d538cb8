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
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimConfig {
    /// Control period, s (default 0.001).
    pub control_period: f64,
    /// Simulated time after which an unfinished run is declared stalled, s.
    pub max_time: f64,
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
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Disturbances {
    /// White noise added to each commanded torque before the plant clamps it, N·m (std).
    pub torque_noise_std: f64,
    /// White noise on the measured joint positions (rad) and velocities (rad/s) (std).
    pub sensor_noise_q_std: f64,
    pub sensor_noise_qd_std: f64,
    /// Seed of the noise.
    pub seed: u64,
}

/// What one run is made of: the plant and the controller it drives, the path geometry the
/// metrics measure against, the plan's duration (for the time ratio), the start state, the
/// loop settings and the disturbances. The loop's output goes to a [`Recorder`], apart.
pub struct SimInput<'a> {
    pub plant: &'a mut dyn Plant,
    pub controller: &'a mut dyn Controller,
    pub geometry: &'a PathGeometry,
    /// The plan's duration, s.
    pub plan_duration: f64,
    /// Joint positions and velocities at the start.
    pub q0: &'a [f64],
    pub qd0: &'a [f64],
    pub config: &'a SimConfig,
    pub disturbances: &'a Disturbances,
}

/// One run of `input.controller` on `input.plant` from joint state `(q0, qd0)`, each period
/// sent to `recorder`.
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
    let n = plant.dof();
    let mut m = Metrics::start(controller.name(), controller.kind(), plan_duration);
    recorder.begin_run(controller.name(), controller.kind());
    if let Err(e) = plant.reset(q0, qd0) {
        m.status = Status::Fault;
        m.reason = format!("plant reset failed: {e}");
        recorder.end_run(&m);
        return m;
    }
    controller.reset();

    let mut rng = ChaCha8Rng::seed_from_u64(disturbances.seed);
    let noise = |std: f64| Normal::new(0.0, std.max(0.0)).unwrap_or(Normal::new(0.0, 0.0).unwrap());
    let (n_tau, n_q, n_qd) = (
        noise(disturbances.torque_noise_std),
        noise(disturbances.sensor_noise_q_std),
        noise(disturbances.sensor_noise_qd_std),
    );
    let mut q = vec![0.0; n];
    let mut qd = vec![0.0; n];
    let mut tau = vec![0.0; n];
    let mut internals = Internals::default();
    let mut poses = Vec::new();
    let limits = plant.effort_limits().to_vec();
    let end = geometry.end();
    let length = geometry.length();
    let mut segment = 0usize;
    let mut sum_sq = 0.0;
    let mut saturated_periods = 0usize;
    let mut projected_periods = 0usize;
    let mut rest_since: Option<f64> = None;
    // (time, period, Σerr², saturated, projected) when the arm came to rest at the end.
    let mut settled: Option<(f64, usize, f64, usize, usize)> = None;
    let mut prev_tip = plant.tip_position();
    let max_periods = (config.max_time / config.control_period).ceil() as usize;
    let mut saturated = vec![false; n];
    // Settling: the last evaluation above the threshold and the largest error since.
    let mut last_above: Option<f64> = None;
    let mut max_since_above = 0.0_f64;
    let mut err: f64;
    // The error at t = 0 (for `peak_excess_m`), and the errors of the last evaluations in a
    // ring (for `tail_max_normal_error_m`): the tail's periods, and the settle window a
    // completed run rewinds past.
    let mut err0 = f64::NAN;
    let tail_periods = ((config.tail_s / config.control_period) - 1e-9)
        .ceil()
        .clamp(0.0, max_periods as f64) as usize;
    let ring_len = tail_periods + (config.settle_time / config.control_period).ceil() as usize + 3;
    let mut ring = vec![f64::NAN; ring_len];

    let mut k = 0usize;
    loop {
        let t = k as f64 * config.control_period;
        let tip = plant.tip_position();
        let speed = dist(tip, prev_tip) / config.control_period;
        prev_tip = tip;
        let progress = geometry.progress(tip, &mut segment);
        err = geometry.distance_near(tip, segment);
        if k == 0 {
            err0 = err;
        }
        ring[k % ring_len] = err;
        if err > config.settle_threshold_m || !err.is_finite() {
            last_above = Some(t);
            max_since_above = 0.0;
        } else {
            max_since_above = max_since_above.max(err);
        }
        m.final_lambda = progress / length;
        m.end_error_m = dist(tip, end);
        let finite = tip
            .iter()
            .chain(plant.q())
            .chain(plant.qd())
            .all(|v| v.is_finite());
        if !finite {
            m.status = Status::Diverged;
            m.reason = format!("non-finite state at t = {t:.3} s");
            break;
        }
        m.max_normal_error_m = m.max_normal_error_m.max(err);
        // The plant tripped (a hard stop, an overspeed: plant options that are off by default).
        if let Some(reason) = plant.fault() {
            m.status = Status::Fault;
            m.reason = format!("plant fault: {reason}");
            break;
        }
        if err > config.diverge_distance_m {
            m.status = Status::Diverged;
            m.reason = format!(
                "the tip left the path by {:.1} mm at t = {t:.3} s",
                err * 1e3
            );
            break;
        }
        let at_rest = speed <= config.rest_speed;
        // Finished: λ at 1 (within the end tolerance along the path) and at rest at the end point.
        let at_end =
            length - progress <= config.end_tolerance_m && m.end_error_m <= config.end_tolerance_m;
        if at_rest && at_end {
            let since =
                *settled.get_or_insert((t, k, sum_sq, saturated_periods, projected_periods));
            if t - since.0 >= config.settle_time {
                m.status = Status::Completed;
                m.reason = format!(
                    "at rest {:.3} mm from the end point from t = {:.3} s",
                    m.end_error_m * 1e3,
                    since.0
                );
                // The run ended when the arm came to rest; the settle window only confirmed it.
                m.completion_time_s = Some(since.0);
                (_, k, sum_sq, saturated_periods, projected_periods) = since;
                break;
            }
        } else {
            settled = None;
        }
        if at_rest && t >= 0.1 {
            let since = *rest_since.get_or_insert(t);
            if t - since >= config.stall_time {
                m.status = Status::Stalled;
                m.reason = format!(
                    "at rest since t = {since:.3} s, {:.3} mm from the end point (λ = {:.5})",
                    m.end_error_m * 1e3,
                    m.final_lambda
                );
                break;
            }
        } else {
            rest_since = None;
        }
        if let Some(sig) = crate::interrupt::requested() {
            m.status = Status::Fault;
            m.reason = format!("interrupted by {} at t = {t:.3} s", sig.name());
            break;
        }
        if k >= max_periods {
            m.status = Status::Stalled;
            m.reason = format!(
                "not finished within max_time = {} s (λ = {:.5}, {:.3} mm from the end point)",
                config.max_time,
                m.final_lambda,
                m.end_error_m * 1e3
            );
            break;
        }

        // Measure (with sensor noise), control, apply (with torque noise).
        for i in 0..n {
            q[i] = plant.q()[i]
                + if n_q.std_dev() > 0.0 {
                    n_q.sample(&mut rng)
                } else {
                    0.0
                };
            qd[i] = plant.qd()[i]
                + if n_qd.std_dev() > 0.0 {
                    n_qd.sample(&mut rng)
                } else {
                    0.0
                };
        }
        if let Err(e) = controller.step(t, &q, &qd, &mut tau, &mut internals) {
            m.status = Status::Fault;
            m.reason = format!("controller failed at t = {t:.3} s: {e}");
            break;
        }
        // The torque check is the loop's: the controller's command as returned, before any
        // clamp (the actuator's), and what is sent to the plant (with the torque noise).
        let eq17_excess = crate::control::torque_excess(&tau, &limits);
        m.max_eq17_excess = m.max_eq17_excess.max(eq17_excess);
        if n_tau.std_dev() > 0.0 {
            for v in tau.iter_mut() {
                *v += n_tau.sample(&mut rng);
            }
        }
        m.max_command_excess = m
            .max_command_excess
            .max(crate::control::torque_excess(&tau, &limits));
        plant.step(&tau);
        let applied = plant.applied_torque();
        let mut any = false;
        for i in 0..n {
            saturated[i] = applied[i].abs() >= limits[i] * (1.0 - 1e-6);
            any |= saturated[i];
            m.max_torque_excess = m
                .max_torque_excess
                .max((applied[i].abs() - limits[i]).max(0.0) / limits[i]);
        }
        saturated_periods += any as usize;
        projected_periods += internals.projected as usize;
        sum_sq += err * err;
        if recorder.wants_steps() {
            plant.link_poses(&mut poses);
        }
        recorder.step(&StepRecord {
            t,
            q: &q,
            qd: &qd,
            tau_cmd: plant.commanded_torque(),
            tau_applied: applied,
            limits: &limits,
            saturated: &saturated,
            tip,
            normal_error: err,
            lambda: m.final_lambda,
            internals: &internals,
            eq17_excess,
            link_poses: &poses,
        });
        k += 1;
    }
    m.periods = k;
    m.final_normal_error_m = err;
    // Settled unless the error was above the threshold at the last evaluation.
    let above_at_end = !err.is_finite() || err > config.settle_threshold_m;
    if !above_at_end {
        m.settle_time_s = Some(last_above.unwrap_or(0.0));
        m.settled_max_normal_error_m = Some(max_since_above);
    }
    m.sim_time_s = k as f64 * config.control_period;
    // How far the error ever rose above its start, and its largest value over the tail (the
    // evaluations from `k − tail_periods` to `k`, the run's last); NaN if any is not finite.
    m.peak_excess_m = if err0.is_finite() {
        (m.max_normal_error_m - err0).max(0.0)
    } else {
        f64::NAN
    };
    let mut tail = 0.0_f64;
    for j in k.saturating_sub(tail_periods)..=k {
        let e = ring[j % ring_len];
        tail = if e.is_nan() || tail.is_nan() {
            f64::NAN
        } else {
            tail.max(e)
        };
    }
    m.tail_max_normal_error_m = tail;
    if k > 0 {
        m.rms_normal_error_m = (sum_sq / k as f64).sqrt();
        m.saturation_fraction = saturated_periods as f64 / k as f64;
        m.projection_fraction = projected_periods as f64 / k as f64;
    }
    recorder.end_run(&m);
    m
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

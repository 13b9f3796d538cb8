//! The drive between a controller's torque command and the joint: a transport delay, the
//! effort limit, a slew-rate limit and the current loop's bandwidth (a first-order lag).
//!
//! Per control period `k` (length `T`), with `τ_c[k]` the command the controller issued:
//! 1. delay of `d` whole periods: `u[k] = τ_c[k − d]` (0 before the first command);
//! 2. effort limit: `u ← clamp(u, −τ_max, τ_max)` (a non-finite command gives 0);
//! 3. slew-rate limit `r` (N·m/s): `ρ[k] = ρ[k−1] + clamp(u − ρ[k−1], −r T, r T)`, `ρ[−1] = 0`;
//! 4. first-order lag at bandwidth `f_c`, `τ̇ = a (ρ − τ)` with `a = 2π f_c`, its input held over
//!    the period. The state at the period's start is `x[k]`; the engine gets the lag's *mean over
//!    the period* (so the impulse it delivers is exact):
//!    `τ̄[k] = ρ + (x − ρ)(1 − e^{−aT})/(aT)`, then `x[k+1] = ρ + (x − ρ) e^{−aT}`, `x[0] = 0`.
//!
//! Each stage is off at its default (`d = 0`, `r = 0`, `f_c = 0`). Every stage keeps the torque
//! within the effort limit (a mean of values within it), so the applied torque never exceeds it.

use super::DriveOptions;

/// The drive model of one arm: preallocated, nothing allocated per period.
#[derive(Debug, Clone)]
pub struct Actuator {
    n: usize,
    limits: Vec<f64>,
    delay: usize,
    /// The last `delay` commands, a ring of `delay × n` values; `head` is the oldest.
    line: Vec<f64>,
    head: usize,
    /// Largest change of the reference per period, `r T` (0: unlimited).
    slew_step: f64,
    reference: Vec<f64>,
    /// `(e^{−aT}, (1 − e^{−aT})/(aT))` of the lag, when it is on.
    lag: Option<(f64, f64)>,
    state: Vec<f64>,
    out: Vec<f64>,
}

impl Actuator {
    /// The drive of `limits.len()` joints at control period `period`, s.
    pub fn new(options: &DriveOptions, limits: &[f64], period: f64) -> Self {
        let n = limits.len();
        let lag = (options.actuator_bandwidth_hz > 0.0).then(|| {
            let at = 2.0 * std::f64::consts::PI * options.actuator_bandwidth_hz * period;
            let decay = (-at).exp();
            (decay, -(-at).exp_m1() / at)
        });
        Actuator {
            n,
            limits: limits.to_vec(),
            delay: options.delay_periods,
            line: vec![0.0; options.delay_periods * n],
            head: 0,
            slew_step: options.torque_slew_rate * period,
            reference: vec![0.0; n],
            lag,
            state: vec![0.0; n],
            out: vec![0.0; n],
        }
    }

    /// Back to rest: no command in flight, the reference and the lag at zero.
    pub fn reset(&mut self) {
        self.line.fill(0.0);
        self.head = 0;
        self.reference.fill(0.0);
        self.state.fill(0.0);
        self.out.fill(0.0);
    }

    /// The torque the joints get over this period for the command `cmd` issued now.
    pub fn step(&mut self, cmd: &[f64]) -> &[f64] {
        let n = self.n;
        // 1. Delay: take the oldest command out of the ring, put this one in.
        if self.delay > 0 {
            let slot = &mut self.line[self.head * n..(self.head + 1) * n];
            for (o, (s, c)) in self.out.iter_mut().zip(slot.iter_mut().zip(cmd)) {
                *o = *s;
                *s = *c;
            }
            self.head = (self.head + 1) % self.delay;
        } else {
            self.out.copy_from_slice(cmd);
        }
        for i in 0..n {
            // 2. Effort limit.
            let l = self.limits[i];
            let u = self.out[i];
            let mut u = if u.is_finite() { u.clamp(-l, l) } else { 0.0 };
            // 3. Slew rate.
            if self.slew_step > 0.0 {
                let r = self.reference[i];
                u = r + (u - r).clamp(-self.slew_step, self.slew_step);
                self.reference[i] = u;
            }
            // 4. Lag: the mean over the period, then the state at its end.
            if let Some((decay, mean)) = self.lag {
                let x = self.state[i];
                self.state[i] = u + (x - u) * decay;
                u = (u + (x - u) * mean).clamp(-l, l);
            }
            self.out[i] = u;
        }
        &self.out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn opts() -> DriveOptions {
        DriveOptions::default()
    }

    #[test]
    fn off_is_the_clamp() {
        let mut a = Actuator::new(&opts(), &[2.0, 1.0], 1e-3);
        assert_eq!(a.step(&[3.0, -0.5]), &[2.0, -0.5]);
        assert_eq!(a.step(&[f64::NAN, -4.0]), &[0.0, -1.0]);
    }

    #[test]
    fn the_delay_shifts_by_whole_periods() {
        let mut a = Actuator::new(
            &DriveOptions {
                delay_periods: 3,
                ..opts()
            },
            &[10.0],
            1e-3,
        );
        let out: Vec<f64> = (1..=8).map(|k| a.step(&[k as f64])[0]).collect();
        assert_eq!(out, [0.0, 0.0, 0.0, 1.0, 2.0, 3.0, 4.0, 5.0]);
    }

    #[test]
    fn the_slew_rate_limits_each_period() {
        let mut a = Actuator::new(
            &DriveOptions {
                torque_slew_rate: 100.0,
                ..opts()
            },
            &[2.0],
            1e-3,
        );
        let out: Vec<f64> = (0..25).map(|_| a.step(&[1.5])[0]).collect();
        for (k, v) in out.iter().enumerate() {
            let want = (0.1 * (k + 1) as f64).min(1.5);
            assert!((v - want).abs() < 1e-12, "period {k}: {v} vs {want}");
        }
    }

    #[test]
    fn the_lag_step_response_is_the_closed_form() {
        // The mean over period k of 1 − e^{−a t}: 1 − e^{−a k T} (1 − e^{−aT})/(aT).
        let (f, t) = (50.0, 1e-3);
        let mut a = Actuator::new(
            &DriveOptions {
                actuator_bandwidth_hz: f,
                ..opts()
            },
            &[2.0],
            t,
        );
        let w = 2.0 * std::f64::consts::PI * f;
        let mut worst: f64 = 0.0;
        for k in 0..200 {
            let got = a.step(&[1.0])[0];
            let exact = 1.0 - (-w * k as f64 * t).exp() * (1.0 - (-w * t).exp()) / (w * t);
            worst = worst.max((got - exact).abs());
        }
        assert!(
            worst < 1e-12,
            "worst deviation from the closed form {worst:e}"
        );
    }
}

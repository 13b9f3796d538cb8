//! Joint sensors as a drive reports them: positions from an encoder, velocities as backward
//! differences of those positions, optionally low-pass filtered.
//!
//! Once per control period `k` (length `T`), from the engine's exact `q`, `q̇`:
//! - quantised position (a mid-tread quantiser of step `Δ`): `q̂ = Δ · round(q / Δ)`, so
//!   `|q̂ − q| ≤ Δ/2` and `q̂` is a whole number of counts; `Δ = 2π / counts_per_rev` for a
//!   revolute joint, `encoder_resolution_m` for a prismatic one; `Δ = 0`: `q̂ = q`;
//! - raw velocity: with an encoder, the backward difference `v = (q̂[k] − q̂[k−1]) / T`; without
//!   one, the engine's exact `q̇`;
//! - measured velocity: with a filter of cut-off `f_v`, the first-order low-pass, exact for an
//!   input held over the period: `q̇̂[k] = q̇̂[k−1] + α (v − q̇̂[k−1])`, `α = 1 − e^{−2π f_v T}`;
//!   without, `v`.
//!
//! At a reset to `(q0, q̇0)` the history is that of a joint that moved at `q̇0` over the previous
//! period (`q̂[−1] = quantised(q0 − q̇0 T)`); the filter starts at `q̇0`.

use super::DriveOptions;

/// The sensors of one arm: preallocated, nothing allocated per period.
#[derive(Debug, Clone)]
pub struct Encoder {
    /// Position step of each joint, rad or m (0: exact).
    resolution: Vec<f64>,
    period: f64,
    /// Filter coefficient α (`None`: no filter).
    alpha: Option<f64>,
    q: Vec<f64>,
    q_prev: Vec<f64>,
    qd: Vec<f64>,
}

impl Encoder {
    /// The sensors of joints whose kinds `prismatic` gives, at control period `period`, s.
    pub fn new(options: &DriveOptions, prismatic: &[bool], period: f64) -> Self {
        let resolution = prismatic
            .iter()
            .map(|&linear| {
                if linear {
                    options.encoder_resolution_m
                } else if options.encoder_counts_per_rev > 0 {
                    2.0 * std::f64::consts::PI / options.encoder_counts_per_rev as f64
                } else {
                    0.0
                }
            })
            .collect();
        let n = prismatic.len();
        Encoder {
            resolution,
            period,
            alpha: (options.velocity_filter_hz > 0.0).then(|| {
                -(-2.0 * std::f64::consts::PI * options.velocity_filter_hz * period).exp_m1()
            }),
            q: vec![0.0; n],
            q_prev: vec![0.0; n],
            qd: vec![0.0; n],
        }
    }

    /// The position step of joint `i`, rad or m (0: exact).
    pub fn resolution(&self, i: usize) -> f64 {
        self.resolution[i]
    }

    fn quantise(&self, i: usize, q: f64) -> f64 {
        let d = self.resolution[i];
        if d > 0.0 {
            d * (q / d).round()
        } else {
            q
        }
    }

    /// Starts the history at the reset state.
    pub fn reset(&mut self, q: &[f64], qd: &[f64]) {
        for i in 0..q.len() {
            self.q[i] = self.quantise(i, q[i]);
            self.q_prev[i] = self.quantise(i, q[i] - qd[i] * self.period);
            self.qd[i] = qd[i];
        }
    }

    /// Reads the sensors at the end of a period from the engine's exact state.
    pub fn read(&mut self, q: &[f64], qd: &[f64]) {
        for i in 0..q.len() {
            self.q_prev[i] = self.q[i];
            self.q[i] = self.quantise(i, q[i]);
            let v = if self.resolution[i] > 0.0 {
                (self.q[i] - self.q_prev[i]) / self.period
            } else {
                qd[i]
            };
            self.qd[i] = match self.alpha {
                Some(a) => self.qd[i] + a * (v - self.qd[i]),
                None => v,
            };
        }
    }

    /// Measured positions, rad or m.
    pub fn q(&self) -> &[f64] {
        &self.q
    }

    /// Measured velocities, rad/s or m/s.
    pub fn qd(&self) -> &[f64] {
        &self.qd
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positions_are_whole_counts_within_half_a_count() {
        let o = DriveOptions {
            encoder_counts_per_rev: 4096,
            encoder_resolution_m: 1e-5,
            ..Default::default()
        };
        let mut e = Encoder::new(&o, &[false, true], 1e-3);
        let step = [2.0 * std::f64::consts::PI / 4096.0, 1e-5];
        e.reset(&[0.0, 0.0], &[0.0, 0.0]);
        let mut worst = [0.0f64; 2];
        for k in 0..1000 {
            let q = [
                0.3 + 1.234567 * k as f64 * 1e-3,
                0.01 - 0.0377 * k as f64 * 1e-3,
            ];
            e.read(&q, &[0.0, 0.0]);
            for i in 0..2 {
                let counts = e.q()[i] / step[i];
                assert!(
                    (counts - counts.round()).abs() < 1e-6,
                    "joint {i}: {counts} counts"
                );
                worst[i] = worst[i].max((e.q()[i] - q[i]).abs() / step[i]);
            }
        }
        assert!(worst.iter().all(|w| *w <= 0.5 + 1e-9), "{worst:?} counts");
    }
}

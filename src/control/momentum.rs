//! The generalised-momentum observer (De Luca & Mattone 2005; method §8) and the one friction
//! sign model of the bench's own controller: the home of both for `arai-tachi-robust` and the
//! online identification ([`super::PayloadEstimator`]).
//!
//! With `p = M(q) q̇` the model's momentum and `b = C q̇ + g` its RNEA bias, the residual
//!
//! ```text
//! r = K_O [ p − p(0) − ∫ (τ_applied + r − b) dt − ∫ Ṁ q̇ dt ]
//! ```
//!
//! (`Ṁ q̇ − C q̇ = Cᵀ q̇`) is a first-order filter `ṙ = K_O (d − r)` of the torque `d` that acts
//! on the joints beyond the model. Discretised per control period: `∫ b dt` by the trapezoid of
//! the bias at the period's ends, `∫ Ṁ q̇ dt ≈ (M_k − M_{k−1}) (q̇_k + q̇_{k−1}) / 2`, and
//! `τ_applied` the torque held over the period that ended. Stable and
//! without overshoot for `K_O T ≤ 1`.

use super::MAX_N;
use crate::model::ModelData;

/// The one sign model of joint friction the controller and its identification share: linear in
/// the velocity within `±width`, `±1` beyond (`clamp(v / width, −1, 1)`). A width of 0 is the
/// sign itself.
pub fn friction_sign(v: f64, width: f64) -> f64 {
    if width > 0.0 {
        (v / width).clamp(-1.0, 1.0)
    } else if v > 0.0 {
        1.0
    } else if v < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// The momentum observer's state, fixed size (no allocation).
#[derive(Debug, Clone, Copy, Default)]
pub struct MomentumObserver {
    started: bool,
    p0: [f64; MAX_N],
    integral: [f64; MAX_N],
    r: [f64; MAX_N],
    /// The previous period: M, q̇ and the bias.
    mass: [[f64; MAX_N]; MAX_N],
    qd: [f64; MAX_N],
    bias: [f64; MAX_N],
}

impl MomentumObserver {
    /// One period with the model at the measured state in `data` (`ModelData::update` at q,
    /// q̇ = `qd`), `applied` the torque that acted over the period that just ended (the command
    /// as the actuator applied it, plus any modelled torque the caller adds, such as a friction
    /// channel), `gain` K_O, `dt` the period. The first call only starts the observer.
    pub fn update(
        &mut self,
        n: usize,
        data: &ModelData,
        qd: &[f64],
        applied: &[f64],
        gain: f64,
        dt: f64,
    ) {
        let mut p = [0.0; MAX_N];
        for (i, pi) in p.iter_mut().enumerate().take(n) {
            for (k, v) in qd.iter().enumerate().take(n) {
                *pi += data.mass[(i, k)] * v;
            }
        }
        if !self.started {
            self.started = true;
            self.p0 = p;
        } else {
            for i in 0..n {
                // ∫ Ṁ q̇ dt ≈ (M_k − M_{k−1}) (q̇_k + q̇_{k−1}) / 2.
                let mut mdot_qd = 0.0;
                for k in 0..n {
                    mdot_qd += (data.mass[(i, k)] - self.mass[i][k]) * 0.5 * (qd[k] + self.qd[k]);
                }
                self.integral[i] +=
                    dt * (applied[i] + self.r[i] - 0.5 * (data.bias[i] + self.bias[i])) + mdot_qd;
            }
            for i in 0..n {
                self.r[i] = gain * (p[i] - self.p0[i] - self.integral[i]);
            }
        }
        for i in 0..n {
            for k in 0..n {
                self.mass[i][k] = data.mass[(i, k)];
            }
            self.qd[i] = qd[i];
            self.bias[i] = data.bias[i];
        }
    }

    /// Whether it has seen a period (its residual is defined).
    pub fn started(&self) -> bool {
        self.started
    }

    /// The residual `r`: the filtered torque beyond the model, per joint.
    pub fn residual(&self) -> &[f64; MAX_N] {
        &self.r
    }

    /// The velocity measured in the last period (before the first, zero).
    pub fn last_velocity(&self) -> &[f64; MAX_N] {
        &self.qd
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sign_model_is_linear_in_its_band_and_saturates_beyond() {
        assert_eq!(friction_sign(0.005, 0.01), 0.5);
        assert_eq!(friction_sign(-0.02, 0.01), -1.0);
        assert_eq!(friction_sign(3.0, 0.0), 1.0);
        assert_eq!(friction_sign(0.0, 0.0), 0.0);
    }
}

//! The paper's planar circle in polar coordinates about its centre (method §1).

use nalgebra::DMatrix;

use super::{nearest_copy, PathError, PathMap};

/// `g(r, s) = c + r [cos α, sin α]`, `α = α0 + σ s` (σ = +1 counter-clockwise, −1 clockwise),
/// `s ∈ [0, 2π·laps]` (rad), `x = r`, `x_d = r0`.
#[derive(Debug, Clone)]
pub struct Circle {
    /// Centre, m.
    pub center: [f64; 2],
    /// Radius `r0`, m.
    pub radius: f64,
    /// Start angle `α0`, rad.
    pub start_angle: f64,
    /// +1 counter-clockwise, −1 clockwise.
    pub direction: f64,
    /// Number of laps (may be fractional).
    pub laps: f64,
    x_d: [f64; 1],
}

impl Circle {
    pub fn new(center: [f64; 2], radius: f64, start_angle: f64, ccw: bool, laps: f64) -> Self {
        Circle {
            center,
            radius,
            start_angle,
            direction: if ccw { 1.0 } else { -1.0 },
            laps,
            x_d: [radius],
        }
    }
    fn angle(&self, s: f64) -> f64 {
        self.start_angle + self.direction * s
    }
}

impl PathMap for Circle {
    fn dim(&self) -> usize {
        2
    }
    fn s_range(&self) -> (f64, f64) {
        (0.0, std::f64::consts::TAU * self.laps)
    }
    fn x_d(&self) -> &[f64] {
        &self.x_d
    }
    fn point(&self, p: &[f64], q: &mut [f64]) {
        let (sin, cos) = self.angle(p[1]).sin_cos();
        q[0] = self.center[0] + p[0] * cos;
        q[1] = self.center[1] + p[0] * sin;
    }
    /// `J1 = [e_r, σ r e_α]`.
    fn jacobian(&self, p: &[f64], j1: &mut DMatrix<f64>) {
        let (sin, cos) = self.angle(p[1]).sin_cos();
        let r = p[0];
        j1[(0, 0)] = cos;
        j1[(1, 0)] = sin;
        j1[(0, 1)] = -self.direction * r * sin;
        j1[(1, 1)] = self.direction * r * cos;
    }
    /// `J̇1 ṗ = −r ṡ² e_r + 2σ ṙ ṡ e_α`.
    fn bias(&self, p: &[f64], pd: &[f64], out: &mut [f64]) {
        let (sin, cos) = self.angle(p[1]).sin_cos();
        let (r, rd, sd) = (p[0], pd[0], pd[1]);
        let er = -r * sd * sd;
        let ea = 2.0 * self.direction * rd * sd;
        out[0] = er * cos - ea * sin;
        out[1] = er * sin + ea * cos;
    }
    fn coords(&self, q: &[f64], s_hint: f64, p: &mut [f64]) -> Result<(), PathError> {
        let dx = q[0] - self.center[0];
        let dy = q[1] - self.center[1];
        if !(dx.is_finite() && dy.is_finite()) {
            return Err(PathError::NotFinite);
        }
        let r = dx.hypot(dy);
        if r < 1e-9 * self.radius.max(1e-3) {
            return Err(PathError::AtCentre { x: q[0], y: q[1] });
        }
        let s = self.direction * (dy.atan2(dx) - self.start_angle);
        p[0] = r;
        p[1] = nearest_copy(s, s_hint, std::f64::consts::TAU);
        Ok(())
    }
    fn length(&self) -> f64 {
        std::f64::consts::TAU * self.laps * self.radius
    }
    fn arc_length(&self, s: f64) -> f64 {
        s * self.radius
    }
    fn describe(&self) -> String {
        format!(
            "circle centre ({}, {}) m, radius {} m, {} lap(s) {}",
            self.center[0],
            self.center[1],
            self.radius,
            self.laps,
            if self.direction > 0.0 { "ccw" } else { "cw" }
        )
    }
}

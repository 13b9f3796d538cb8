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
    /// The circle of `center` and `radius` (m), from `start_angle` (rad), counter-clockwise if
    /// `ccw`, for `laps` laps.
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

    /// The polar maths, shared with [`super::Cylinder`]: the point at radius r and angle
    /// parameter s.
    pub(crate) fn polar_point(&self, r: f64, s: f64) -> [f64; 2] {
        let (sin, cos) = self.angle(s).sin_cos();
        [self.center[0] + r * cos, self.center[1] + r * sin]
    }

    /// The columns `[e_r, σ r e_α]` of the polar Jacobian.
    pub(crate) fn polar_jacobian(&self, r: f64, s: f64) -> [[f64; 2]; 2] {
        let (sin, cos) = self.angle(s).sin_cos();
        [
            [cos, sin],
            [-self.direction * r * sin, self.direction * r * cos],
        ]
    }

    /// `−r ṡ² e_r + 2σ ṙ ṡ e_α`.
    pub(crate) fn polar_bias(&self, r: f64, rd: f64, s: f64, sd: f64) -> [f64; 2] {
        let (sin, cos) = self.angle(s).sin_cos();
        let er = -r * sd * sd;
        let ea = 2.0 * self.direction * rd * sd;
        [er * cos - ea * sin, er * sin + ea * cos]
    }

    /// `(r, s)` of the point `(x, y)`, s the copy nearest `s_hint`; refused at the centre.
    pub(crate) fn polar_coords(
        &self,
        x: f64,
        y: f64,
        s_hint: f64,
    ) -> Result<(f64, f64), PathError> {
        let dx = x - self.center[0];
        let dy = y - self.center[1];
        if !(dx.is_finite() && dy.is_finite()) {
            return Err(PathError::NotFinite);
        }
        let r = dx.hypot(dy);
        if r < 1e-9 * self.radius.max(1e-3) {
            return Err(PathError::AtCentre { x, y });
        }
        let s = self.direction * (dy.atan2(dx) - self.start_angle);
        Ok((r, nearest_copy(s, s_hint, std::f64::consts::TAU)))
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
        q[..2].copy_from_slice(&self.polar_point(p[0], p[1]));
    }
    /// `J1 = [e_r, σ r e_α]`.
    fn jacobian(&self, p: &[f64], j1: &mut DMatrix<f64>) {
        let [er, ea] = self.polar_jacobian(p[0], p[1]);
        j1[(0, 0)] = er[0];
        j1[(1, 0)] = er[1];
        j1[(0, 1)] = ea[0];
        j1[(1, 1)] = ea[1];
    }
    /// `J̇1 ṗ = −r ṡ² e_r + 2σ ṙ ṡ e_α`.
    fn bias(&self, p: &[f64], pd: &[f64], out: &mut [f64]) {
        out[..2].copy_from_slice(&self.polar_bias(p[0], pd[0], p[1], pd[1]));
    }
    fn coords(&self, q: &[f64], s_hint: f64, p: &mut [f64]) -> Result<(), PathError> {
        (p[0], p[1]) = self.polar_coords(q[0], q[1], s_hint)?;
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

//! A circle in a horizontal plane, in cylindrical coordinates (n = 3, method §1).

use nalgebra::DMatrix;

use super::{Circle, PathError, PathMap};

/// `g(x1, x2, s) = [x1 cos α + cx, x1 sin α + cy, x2]`, `α = α0 + σ s`, `s ∈ [0, 2π·laps]`,
/// `x = [r, z]`, `x_d = [r0, z0]`.
#[derive(Debug, Clone)]
pub struct Cylinder {
    pub center: [f64; 2],
    pub radius: f64,
    /// Height of the circle's plane, m.
    pub height: f64,
    pub start_angle: f64,
    pub direction: f64,
    pub laps: f64,
    x_d: [f64; 2],
    /// The polar maths of the horizontal circle.
    polar: Circle,
}

impl Cylinder {
    /// The circle of `center` and `radius` (m) in the horizontal plane at `height` (m), from
    /// `start_angle` (rad), counter-clockwise if `ccw`, for `laps` laps.
    pub fn new(
        center: [f64; 2],
        radius: f64,
        height: f64,
        start_angle: f64,
        ccw: bool,
        laps: f64,
    ) -> Self {
        Cylinder {
            center,
            radius,
            height,
            start_angle,
            direction: if ccw { 1.0 } else { -1.0 },
            laps,
            x_d: [radius, height],
            polar: Circle::new(center, radius, start_angle, ccw, laps),
        }
    }
}

impl PathMap for Cylinder {
    fn dim(&self) -> usize {
        3
    }
    fn s_range(&self) -> (f64, f64) {
        self.polar.s_range()
    }
    fn x_d(&self) -> &[f64] {
        &self.x_d
    }
    fn point(&self, p: &[f64], q: &mut [f64]) {
        q[..2].copy_from_slice(&self.polar.polar_point(p[0], p[2]));
        q[2] = p[1];
    }
    /// `J1 = [e_r, e_z, σ r e_α]`.
    fn jacobian(&self, p: &[f64], j1: &mut DMatrix<f64>) {
        let [er, ea] = self.polar.polar_jacobian(p[0], p[2]);
        j1.fill(0.0);
        j1[(0, 0)] = er[0];
        j1[(1, 0)] = er[1];
        j1[(2, 1)] = 1.0;
        j1[(0, 2)] = ea[0];
        j1[(1, 2)] = ea[1];
    }
    /// `J̇1 ṗ = −r ṡ² e_r + 2σ ṙ ṡ e_α`.
    fn bias(&self, p: &[f64], pd: &[f64], out: &mut [f64]) {
        out[..2].copy_from_slice(&self.polar.polar_bias(p[0], pd[0], p[2], pd[2]));
        out[2] = 0.0;
    }
    fn coords(&self, q: &[f64], s_hint: f64, p: &mut [f64]) -> Result<(), PathError> {
        if !q[2].is_finite() {
            return Err(PathError::NotFinite);
        }
        let (r, s) = self.polar.polar_coords(q[0], q[1], s_hint)?;
        p[0] = r;
        p[1] = q[2];
        p[2] = s;
        Ok(())
    }
    fn length(&self) -> f64 {
        self.polar.length()
    }
    fn arc_length(&self, s: f64) -> f64 {
        self.polar.arc_length(s)
    }
    fn describe(&self) -> String {
        format!(
            "cylinder circle centre ({}, {}) m, z {} m, radius {} m, {} lap(s)",
            self.center[0], self.center[1], self.height, self.radius, self.laps
        )
    }
}

//! A planar straight segment in its own Cartesian frame.

use nalgebra::DMatrix;

use super::{PathError, PathMap};

/// `g(x, s) = a + s t + x n` with `t` the unit direction from `a` to `b`, `n` its left
/// normal, `s ∈ [0, |b − a|]` (m), `x_d = 0`.
#[derive(Debug, Clone)]
pub struct Segment {
    pub start: [f64; 2],
    pub end: [f64; 2],
    t: [f64; 2],
    n: [f64; 2],
    len: f64,
    x_d: [f64; 1],
}

impl Segment {
    /// `start` and `end` must differ (checked by the scenario).
    pub fn new(start: [f64; 2], end: [f64; 2]) -> Self {
        let d = [end[0] - start[0], end[1] - start[1]];
        let len = d[0].hypot(d[1]);
        let t = [d[0] / len, d[1] / len];
        Segment {
            start,
            end,
            t,
            n: [-t[1], t[0]],
            len,
            x_d: [0.0],
        }
    }
}

impl PathMap for Segment {
    fn dim(&self) -> usize {
        2
    }
    fn s_range(&self) -> (f64, f64) {
        (0.0, self.len)
    }
    fn x_d(&self) -> &[f64] {
        &self.x_d
    }
    fn point(&self, p: &[f64], q: &mut [f64]) {
        q[0] = self.start[0] + p[1] * self.t[0] + p[0] * self.n[0];
        q[1] = self.start[1] + p[1] * self.t[1] + p[0] * self.n[1];
    }
    fn jacobian(&self, _p: &[f64], j1: &mut DMatrix<f64>) {
        j1[(0, 0)] = self.n[0];
        j1[(1, 0)] = self.n[1];
        j1[(0, 1)] = self.t[0];
        j1[(1, 1)] = self.t[1];
    }
    fn bias(&self, _p: &[f64], _pd: &[f64], out: &mut [f64]) {
        out[0] = 0.0;
        out[1] = 0.0;
    }
    fn coords(&self, q: &[f64], _s_hint: f64, p: &mut [f64]) -> Result<(), PathError> {
        let d = [q[0] - self.start[0], q[1] - self.start[1]];
        if !(d[0].is_finite() && d[1].is_finite()) {
            return Err(PathError::NotFinite);
        }
        p[0] = d[0] * self.n[0] + d[1] * self.n[1];
        p[1] = d[0] * self.t[0] + d[1] * self.t[1];
        Ok(())
    }
    fn length(&self) -> f64 {
        self.len
    }
    fn arc_length(&self, s: f64) -> f64 {
        s
    }
    fn describe(&self) -> String {
        format!(
            "segment ({}, {}) → ({}, {}) m",
            self.start[0], self.start[1], self.end[0], self.end[1]
        )
    }
}

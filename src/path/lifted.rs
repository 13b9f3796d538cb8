//! A path-coordinate map with one more task coordinate (method §1, n = 3 and n = 4 on a SCARA):
//! the inner map's task point, then a coordinate `q_m = f(s) + e` whose desired value `f(s)`
//! is a function of s along the inner path and whose path coordinate is the error `e`:
//!
//! - the **height** of a planar curve on an arm with a vertical prismatic joint: `f(s) = z`
//!   (a constant, m), the inner map planar (n = 2 → 3);
//! - the **tool yaw** ψ, the fourth task coordinate of a SCARA: `f(s) = ψ_d(s)` (rad), a
//!   constant, the path's horizontal tangent direction plus an offset, or interpolated through
//!   per-point values (n = 3 → 4); its error `e = ψ − ψ_d(s)` is taken on the copy nearest 0
//!   (ψ wraps at ±π).
//!
//! With the inner map's `p_i = [x, s]` (x of length m − 1), `p = [x, e, s]`:
//!
//! ```text
//! g(x, e, s) = [g_i(x, s), f(s) + e]
//! J1 = [ J_i,x  0  J_i,s ]          J̇1 ṗ = [ J̇_i ṗ_i ]
//!      [ 0      1  f′(s) ]                  [ f″(s) ṡ² ]
//! ```
//!
//! The desired path is `x = x_d,i`, `e = 0`. `f` is a C² cubic spline in s (tabulated once at
//! construction), so the planner's `θ''` and the coefficients `b_i(s)` are continuous.

use std::sync::Arc;

use nalgebra::DMatrix;

use super::{PathError, PathMap};
use crate::model::MAX_DOF;

/// Nodes of the tabulated tangent direction.
const TANGENT_NODES: usize = 2048;

/// A C² cubic spline `f(s)` on ascending knots: values and second derivatives at the knots,
/// clamped ends (given end slopes) or natural ends (zero curvature) where none are given.
#[derive(Debug, Clone)]
pub struct Profile {
    s: Vec<f64>,
    y: Vec<f64>,
    m: Vec<f64>,
    /// Knots equally spaced (the interval found by division, not by search).
    uniform: bool,
}

impl Profile {
    /// The constant `value`.
    pub fn constant(value: f64) -> Self {
        Profile {
            s: vec![0.0, 1.0],
            y: vec![value, value],
            m: vec![0.0, 0.0],
            uniform: true,
        }
    }

    /// The cubic spline through `(s_k, y_k)` (s ascending, at least two), clamped to the end
    /// slopes `ends` where given, natural otherwise.
    pub fn spline(s: Vec<f64>, y: Vec<f64>, ends: Option<(f64, f64)>) -> Self {
        let n = s.len();
        assert!(n >= 2 && y.len() == n, "a profile needs two knots or more");
        // Tridiagonal system for the second derivatives (Thomas algorithm).
        let mut a = vec![0.0; n];
        let mut b = vec![0.0; n];
        let mut c = vec![0.0; n];
        let mut d = vec![0.0; n];
        for k in 1..n - 1 {
            let (h0, h1) = (s[k] - s[k - 1], s[k + 1] - s[k]);
            a[k] = h0 / 6.0;
            b[k] = (h0 + h1) / 3.0;
            c[k] = h1 / 6.0;
            d[k] = (y[k + 1] - y[k]) / h1 - (y[k] - y[k - 1]) / h0;
        }
        match ends {
            Some((d0, d1)) => {
                let (h0, hl) = (s[1] - s[0], s[n - 1] - s[n - 2]);
                b[0] = h0 / 3.0;
                c[0] = h0 / 6.0;
                d[0] = (y[1] - y[0]) / h0 - d0;
                a[n - 1] = hl / 6.0;
                b[n - 1] = hl / 3.0;
                d[n - 1] = d1 - (y[n - 1] - y[n - 2]) / hl;
            }
            None => {
                b[0] = 1.0;
                b[n - 1] = 1.0;
            }
        }
        for k in 1..n {
            let w = a[k] / b[k - 1];
            b[k] -= w * c[k - 1];
            d[k] -= w * d[k - 1];
        }
        let mut m = vec![0.0; n];
        m[n - 1] = d[n - 1] / b[n - 1];
        for k in (0..n - 1).rev() {
            m[k] = (d[k] - c[k] * m[k + 1]) / b[k];
        }
        let h = (s[n - 1] - s[0]) / (n - 1) as f64;
        let uniform = s
            .iter()
            .enumerate()
            .all(|(k, v)| (v - (s[0] + h * k as f64)).abs() <= 1e-12 * (1.0 + h * n as f64));
        Profile { s, y, m, uniform }
    }

    /// `(f, f′, f″)` at s (beyond the ends, the end pieces continued).
    pub fn at(&self, s: f64) -> (f64, f64, f64) {
        let n = self.s.len();
        let k = if self.uniform {
            let h = (self.s[n - 1] - self.s[0]) / (n - 1) as f64;
            (((s - self.s[0]) / h).floor().max(0.0) as usize).min(n - 2)
        } else {
            self.s[1..n - 1].partition_point(|v| *v <= s)
        };
        let (s0, s1) = (self.s[k], self.s[k + 1]);
        let h = s1 - s0;
        let (a, b) = ((s1 - s) / h, (s - s0) / h);
        let (m0, m1) = (self.m[k], self.m[k + 1]);
        let (y0, y1) = (self.y[k], self.y[k + 1]);
        let f = a * y0 + b * y1 + ((a * a * a - a) * m0 + (b * b * b - b) * m1) * h * h / 6.0;
        let df =
            (y1 - y0) / h - (3.0 * a * a - 1.0) * h * m0 / 6.0 + (3.0 * b * b - 1.0) * h * m1 / 6.0;
        let ddf = a * m0 + b * m1;
        (f, df, ddf)
    }

    /// The smallest and largest value over the knots' pieces (sampled 8 per piece and at the
    /// knots), for range checks.
    pub fn range(&self, s0: f64, sf: f64) -> (f64, f64) {
        let count = 8 * self.s.len().max(64);
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for k in 0..=count {
            let v = self.at(s0 + (sf - s0) * k as f64 / count as f64).0;
            lo = lo.min(v);
            hi = hi.max(v);
        }
        (lo, hi)
    }
}

/// The horizontal tangent direction of `inner`'s desired path, unwrapped along it, plus
/// `offset`: `ψ_d(s) = atan2(c′_y, c′_x) + offset`, tabulated at `TANGENT_NODES` + 1 values of
/// s, with its exact slope `ψ′ = (c′_x c″_y − c′_y c″_x)/(c′_x² + c′_y²)` at both ends (`c′` is
/// `J1`'s s column and `c″` the bias `J̇1 e_s` on the path).
pub fn tangent_profile(inner: &dyn PathMap, offset: f64) -> Profile {
    let m = inner.dim();
    let (s0, sf) = inner.s_range();
    let mut q = [0.0; MAX_DOF];
    let mut j1 = DMatrix::zeros(m, m);
    let mut bias = [0.0; MAX_DOF];
    let mut at = |s: f64| {
        inner.on_path(s, &mut q[..m], &mut j1, &mut bias[..m]);
        let (dx, dy) = (j1[(0, m - 1)], j1[(1, m - 1)]);
        let (ax, ay) = (bias[0], bias[1]);
        (dy.atan2(dx), (dx * ay - dy * ax) / (dx * dx + dy * dy))
    };
    let n = TANGENT_NODES;
    let mut s = Vec::with_capacity(n + 1);
    let mut y = Vec::with_capacity(n + 1);
    let mut prev = f64::NAN;
    let (mut d0, mut d1) = (0.0, 0.0);
    for k in 0..=n {
        let sk = s0 + (sf - s0) * k as f64 / n as f64;
        let (psi, slope) = at(sk);
        let psi = if prev.is_nan() {
            psi + offset
        } else {
            super::nearest_copy(psi + offset, prev, std::f64::consts::TAU)
        };
        if k == 0 {
            d0 = slope;
        }
        if k == n {
            d1 = slope;
        }
        prev = psi;
        s.push(sk);
        y.push(psi);
    }
    Profile::spline(s, y, Some((d0, d1)))
}

/// What the appended coordinate is (for descriptions and for wrapping its error).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Appended {
    /// The height z, m.
    Height,
    /// The tool yaw ψ, rad (its error wraps at ±π).
    Yaw,
}

/// An inner path map with one more task coordinate (see the module's documentation).
#[derive(Debug)]
pub struct Lifted {
    inner: Arc<dyn PathMap>,
    profile: Profile,
    what: Appended,
    x_d: Vec<f64>,
    describe: String,
}

impl Lifted {
    /// `inner` (dimension m < [`MAX_DOF`]) with the coordinate `what` appended, its desired
    /// value `profile(s)`; `describe` says what the profile is ("z = 0.1 m", "yaw tangent").
    pub fn new(inner: Arc<dyn PathMap>, what: Appended, profile: Profile, describe: &str) -> Self {
        assert!(
            inner.dim() < MAX_DOF,
            "a lifted map has at most MAX_DOF coordinates"
        );
        let mut x_d = inner.x_d().to_vec();
        x_d.push(0.0);
        let describe = format!("{}, {describe}", inner.describe());
        Lifted {
            inner,
            profile,
            what,
            x_d,
            describe,
        }
    }

    /// The inner map.
    pub fn inner(&self) -> &dyn PathMap {
        self.inner.as_ref()
    }

    /// The appended coordinate's desired value and its first two derivatives in s.
    pub fn desired(&self, s: f64) -> (f64, f64, f64) {
        self.profile.at(s)
    }

    /// What the appended coordinate is.
    pub fn appended(&self) -> Appended {
        self.what
    }

    /// The inner map's path coordinates `[x, s]` of `p = [x, e, s]`.
    fn inner_p(&self, p: &[f64], out: &mut [f64; MAX_DOF]) -> usize {
        let m = self.inner.dim();
        out[..m - 1].copy_from_slice(&p[..m - 1]);
        out[m - 1] = p[m];
        m
    }
}

impl PathMap for Lifted {
    fn dim(&self) -> usize {
        self.inner.dim() + 1
    }
    fn s_range(&self) -> (f64, f64) {
        self.inner.s_range()
    }
    fn x_d(&self) -> &[f64] {
        &self.x_d
    }
    fn point(&self, p: &[f64], q: &mut [f64]) {
        let mut pi = [0.0; MAX_DOF];
        let m = self.inner_p(p, &mut pi);
        self.inner.point(&pi[..m], &mut q[..m]);
        q[m] = self.profile.at(p[m]).0 + p[m - 1];
    }
    fn jacobian(&self, p: &[f64], j1: &mut DMatrix<f64>) {
        let mut pi = [0.0; MAX_DOF];
        let m = self.inner_p(p, &mut pi);
        // The inner map writes its m × m block (its maps write entries, never resize).
        self.inner.jacobian(&pi[..m], j1);
        let (_, df, _) = self.profile.at(p[m]);
        for r in 0..m {
            j1[(r, m)] = j1[(r, m - 1)];
            j1[(r, m - 1)] = 0.0;
        }
        for c in 0..m - 1 {
            j1[(m, c)] = 0.0;
        }
        j1[(m, m - 1)] = 1.0;
        j1[(m, m)] = df;
    }
    fn bias(&self, p: &[f64], pd: &[f64], out: &mut [f64]) {
        let mut pi = [0.0; MAX_DOF];
        let mut pdi = [0.0; MAX_DOF];
        let m = self.inner_p(p, &mut pi);
        self.inner_p(pd, &mut pdi);
        self.inner.bias(&pi[..m], &pdi[..m], &mut out[..m]);
        let (_, _, ddf) = self.profile.at(p[m]);
        out[m] = ddf * pd[m] * pd[m];
    }
    fn coords(&self, q: &[f64], s_hint: f64, p: &mut [f64]) -> Result<(), PathError> {
        let m = self.inner.dim();
        let mut pi = [0.0; MAX_DOF];
        self.inner.coords(&q[..m], s_hint, &mut pi[..m])?;
        if !q[m].is_finite() {
            return Err(PathError::NotFinite);
        }
        let s = pi[m - 1];
        p[..m - 1].copy_from_slice(&pi[..m - 1]);
        p[m] = s;
        let e = q[m] - self.profile.at(s).0;
        p[m - 1] = match self.what {
            Appended::Height => e,
            Appended::Yaw => super::nearest_copy(e, 0.0, std::f64::consts::TAU),
        };
        Ok(())
    }
    fn length(&self) -> f64 {
        self.inner.length()
    }
    fn arc_length(&self, s: f64) -> f64 {
        self.inner.arc_length(s)
    }
    fn describe(&self) -> String {
        self.describe.clone()
    }
    fn breaks(&self) -> Vec<f64> {
        self.inner.breaks()
    }
    fn knots(&self) -> Vec<f64> {
        self.inner.knots()
    }
    fn on_path(&self, s: f64, q: &mut [f64], j1: &mut DMatrix<f64>, bias: &mut [f64]) {
        let m = self.inner.dim();
        self.inner.on_path(s, &mut q[..m], j1, &mut bias[..m]);
        let (f, df, ddf) = self.profile.at(s);
        q[m] = f;
        for r in 0..m {
            j1[(r, m)] = j1[(r, m - 1)];
            j1[(r, m - 1)] = 0.0;
        }
        for c in 0..m - 1 {
            j1[(m, c)] = 0.0;
        }
        j1[(m, m - 1)] = 1.0;
        j1[(m, m)] = df;
        bias[m] = ddf;
    }
    fn polyline(&self, count: usize, z: f64) -> Vec<[f64; 3]> {
        let (s0, sf) = self.s_range();
        let n = self.dim();
        (0..=count)
            .map(|k| {
                let s = s0 + (sf - s0) * k as f64 / count as f64;
                let mut q = [0.0; MAX_DOF];
                self.desired_point(s, &mut q[..n]);
                let mut out = [q[0], q[1], q[2]];
                if n == 3 && self.what == Appended::Yaw {
                    out[2] = z;
                }
                out
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::path::testing::{assert_derivatives, assert_on_path_is_the_three_calls};
    use crate::path::{Circle, Cylinder, Segment};

    fn maps() -> Vec<Lifted> {
        let circle: Arc<dyn PathMap> = Arc::new(Circle::new([0.0, 0.3], 0.08, 0.2, true, 1.0));
        let height = Arc::new(Lifted::new(
            circle.clone(),
            Appended::Height,
            Profile::constant(0.2),
            "z = 0.2 m",
        ));
        let cyl: Arc<dyn PathMap> = Arc::new(Cylinder::new([0.1, 0.3], 0.05, 0.1, 0.0, false, 1.0));
        let seg: Arc<dyn PathMap> = Arc::new(Segment::new([0.1, 0.2], [-0.3, 0.5]));
        vec![
            Lifted::new(
                height.clone(),
                Appended::Yaw,
                tangent_profile(height.as_ref(), 0.3),
                "yaw tangent",
            ),
            Lifted::new(height, Appended::Yaw, Profile::constant(0.5), "yaw 0.5"),
            Lifted::new(
                cyl.clone(),
                Appended::Yaw,
                tangent_profile(cyl.as_ref(), 0.0),
                "yaw tangent",
            ),
            Lifted::new(seg, Appended::Height, Profile::constant(-0.1), "z"),
            Lifted::new(
                cyl,
                Appended::Yaw,
                Profile::spline(vec![0.0, 2.0, 4.0, 6.3], vec![0.1, 0.5, -0.2, 0.3], None),
                "yaw per point",
            ),
        ]
    }

    #[test]
    fn on_path_is_the_three_calls_bit_for_bit() {
        for m in maps() {
            assert_on_path_is_the_three_calls(&m, 50);
        }
    }

    #[test]
    fn jacobian_and_bias_match_finite_differences() {
        for m in maps() {
            let n = m.dim();
            let mut p: Vec<f64> = m.x_d().iter().map(|v| v + 0.011).collect();
            p.push(0.7);
            let pd: Vec<f64> = (0..n).map(|i| 0.3 - 0.15 * i as f64).collect();
            assert_derivatives(&m, &p, &pd, 1e-7, |fd| 1e-6 * (1.0 + fd));
        }
    }

    #[test]
    fn inverse_map_round_trips_with_the_yaw_on_its_nearest_copy() {
        for m in maps() {
            let n = m.dim();
            let (s0, sf) = m.s_range();
            for k in 0..=20 {
                let s = s0 + (sf - s0) * k as f64 / 20.0;
                let mut p: Vec<f64> = m.x_d().iter().map(|v| v + 0.004).collect();
                p.push(s);
                let mut q = vec![0.0; n];
                m.point(&p, &mut q);
                if m.appended() == Appended::Yaw {
                    q[n - 1] += std::f64::consts::TAU; // the same tool yaw, another copy
                }
                let mut back = vec![0.0; n];
                m.coords(&q, s + 0.01, &mut back).unwrap();
                for i in 0..n {
                    assert!(
                        (back[i] - p[i]).abs() < 1e-9,
                        "{}: p[{i}] {} vs {} at s {s}",
                        m.describe(),
                        back[i],
                        p[i]
                    );
                }
            }
        }
    }

    #[test]
    fn the_tangent_profile_is_the_tangent_direction() {
        // A ccw circle of radius R from angle α0: tangent α + π/2, ψ′ = 1 (s = α).
        let circle = Circle::new([0.0, 0.3], 0.08, 0.2, true, 1.0);
        let prof = tangent_profile(&circle, 0.0);
        let (_, sf) = circle.s_range();
        for k in 0..=100 {
            let s = sf * k as f64 / 100.0;
            let (f, df, ddf) = prof.at(s);
            let want = 0.2 + s + std::f64::consts::FRAC_PI_2;
            assert!((f - want).abs() < 1e-12, "ψ at {s}: {f} vs {want}");
            assert!((df - 1.0).abs() < 1e-9, "ψ′ at {s}: {df}");
            assert!(ddf.abs() < 1e-6, "ψ″ at {s}: {ddf}");
        }
    }
}

//! Tube coordinates about a space curve (n = 3, method §8): `p = [x1, x2, s]` with `s` the arc
//! length and `x1, x2` the offsets along a rotation-minimising (parallel-transport) normal
//! frame `n1, n2`, `g(x1, x2, s) = c(s) + x1 n1(s) + x2 n2(s)`, the desired path `x = 0`.
//!
//! Along a rotation-minimising frame `t′ = k1 n1 + k2 n2` and `n_i′ = −k_i t` (no twist about
//! t). On a closed curve such a frame does not in general come back to itself after a lap
//! (its holonomy); the frame used here is turned back by a constant rate ω about t, so that it
//! closes, and then `n1′ = −k1 t + ω n2`, `n2′ = −k2 t − ω n1` (ω = 0 on open curves). With
//! `h = 1 − k1 x1 − k2 x2`:
//! `J1 = [n1, n2, h t + ω (x1 n2 − x2 n1)]`, valid inside the tube `h > 0`.
//!
//! The frame is built on a reference normal `u = (a − (a·t) t)/|…|` of a fixed axis `a` (the
//! coordinate axis least aligned with the curve), `v = t × u`, turned by the angle φ whose rate
//! `φ′ = (a·t)(κ·v)/|a − (a·t) t|` cancels the reference's own twist; φ is tabulated on the
//! arc-length table's nodes by Gauss–Legendre quadrature, and from the node below any s by
//! the same quadrature.

use std::sync::Arc;

use nalgebra::DMatrix;

use super::curve::{beyond_ends, integrate, ArcTable, CurveError, SplineCoefficients};
use super::{foot_from_samples, newton_foot, PathError, PathMap};

type V3 = [f64; 3];

fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn axpy(a: f64, x: V3, y: V3) -> V3 {
    [a * x[0] + y[0], a * x[1] + y[1], a * x[2] + y[2]]
}
fn scale(a: f64, x: V3) -> V3 {
    [a * x[0], a * x[1], a * x[2]]
}
fn norm(a: V3) -> f64 {
    dot(a, a).sqrt()
}

/// The cubic spline through 3-D points by chord length: periodic when closed, natural ends
/// when open (per coordinate, as `scipy.interpolate.CubicSpline(chord, points, bc_type=…)`).
#[derive(Debug, Clone)]
pub struct CubicSpline3(SplineCoefficients<3>);

impl CubicSpline3 {
    /// The cubic spline through the 3-D `points` (m) by chord length: periodic if `closed`,
    /// natural ends otherwise.
    pub fn new(points: &[V3], closed: bool) -> Result<Self, CurveError> {
        Ok(CubicSpline3(SplineCoefficients::new(points, closed)?))
    }

    /// `[c, c′, c″, c‴]` at σ.
    fn derivatives(&self, sigma: f64) -> [V3; 4] {
        self.0.derivatives(sigma)
    }
}

/// A point of a space curve by arc length with its normal frame and curvature.
#[derive(Debug, Clone, Copy)]
pub struct Frame3 {
    pub point: V3,
    pub tangent: V3,
    pub n1: V3,
    pub n2: V3,
    /// Curvature along n1, n2 (1/m), and their derivatives along the curve (1/m²).
    pub k1: f64,
    pub k2: f64,
    pub dk1: f64,
    pub dk2: f64,
}

/// Geometry at σ from the derivatives: the tangent, the curvature vector `κ = dt/ds` and
/// `dκ/ds`.
fn geometry(d: &[V3; 4]) -> (V3, V3, V3, f64) {
    let [_, v, a, j] = *d;
    let w = norm(v);
    let t = scale(1.0 / w, v);
    let at = dot(a, t);
    // P = c″ − (c″·t) t, κ = P / w².
    let p = axpy(-at, t, a);
    let kappa = scale(1.0 / (w * w), p);
    // dP/dσ = c‴ − (c‴·t + c″·(w κ)) t − (c″·t) w κ; dw/dσ = c″·t.
    let dp = axpy(-at * w, kappa, axpy(-(dot(j, t) + w * dot(a, kappa)), t, j));
    let dkappa_dsigma = axpy(-2.0 * at / (w * w * w), p, scale(1.0 / (w * w), dp));
    (t, kappa, scale(1.0 / w, dkappa_dsigma), w)
}

/// `dφ/dσ` of the frame's angle from the reference normal of `axis`: `|c′| φ′` with
/// `φ′ = (a·t)(κ·v)/|a − (a·t) t|`.
fn twist_rate(spline: &CubicSpline3, axis: V3, sigma: f64) -> f64 {
    let (t, kappa, _, w) = geometry(&spline.derivatives(sigma));
    let at = dot(axis, t);
    let r = axpy(-at, t, axis);
    let u = scale(1.0 / norm(r), r);
    let v = cross(t, u);
    w * at * dot(kappa, v) / norm(r)
}

/// The reference direction of a space curve's normal frame may come this close to its tangent
/// (|cos| of the angle between them; 0.99 is 8.1°) nowhere along the curve.
const MAX_AXIS_ALIGNMENT: f64 = 0.99;
/// Directions tried over the half sphere where no coordinate axis serves.
const AXIS_CANDIDATES: usize = 512;

/// A [`CubicSpline3`] by arc length, with its closing rotation-minimising frame.
#[derive(Debug)]
pub struct SpaceCurve {
    spline: CubicSpline3,
    table: ArcTable,
    /// The fixed axis of the reference normal.
    axis: V3,
    /// φ at the table's nodes.
    phi: Vec<f64>,
    /// The closing rate ω (rad/m; 0 for open curves).
    omega: f64,
}

impl SpaceCurve {
    /// The spline by arc length, with its rotation-minimising frame (closed curves: turned back at
    /// a constant rate so that the frame closes).
    pub fn new(spline: CubicSpline3) -> Result<Self, CurveError> {
        let table = ArcTable::new(&spline.0.knots, |x| {
            let d = spline.derivatives(x);
            let w = norm(d[1]);
            (w, dot(d[1], d[2]) / w)
        });
        // The coordinate axis least aligned with the tangent anywhere.
        let samples: Vec<V3> = (0..=400)
            .map(|k| {
                let s = table.length() * k as f64 / 400.0;
                geometry(&spline.derivatives(table.sigma_at(s))).0
            })
            .collect();
        let axes = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        // The candidate least aligned with the tangent anywhere, and how close it comes.
        let best = |candidates: &mut dyn Iterator<Item = V3>| {
            candidates
                .map(|a| {
                    let worst = samples
                        .iter()
                        .map(|t| dot(a, *t).abs())
                        .fold(0.0f64, f64::max);
                    (worst, a)
                })
                .min_by(|a, b| a.0.total_cmp(&b.0))
                .unwrap()
        };
        let (mut worst, mut axis) = best(&mut axes.into_iter());
        if worst > MAX_AXIS_ALIGNMENT {
            // The tangent comes near every coordinate axis somewhere (a curve that turns through
            // all three directions): any fixed direction it never comes near serves as well.
            // The best of a spiral of directions over the half sphere.
            (worst, axis) = best(&mut (0..AXIS_CANDIDATES).map(|k| {
                let z = 1.0 - (k as f64 + 0.5) / AXIS_CANDIDATES as f64;
                let r = (1.0 - z * z).sqrt();
                let a = k as f64 * std::f64::consts::PI * (3.0 - 5f64.sqrt());
                [r * a.cos(), r * a.sin(), z]
            }));
        }
        if worst > MAX_AXIS_ALIGNMENT {
            return Err(CurveError::NoNormalFrame);
        }
        let mut phi = vec![0.0];
        for k in 1..table.sigma.len() {
            let (a, b) = (table.sigma[k - 1], table.sigma[k]);
            phi.push(phi[k - 1] + integrate(|x| twist_rate(&spline, axis, x), a, b));
        }
        let omega = if spline.0.closed {
            // Turn back the holonomy to the nearest whole turn.
            let total = *phi.last().unwrap();
            let tau = std::f64::consts::TAU;
            -(total - tau * (total / tau).round()) / table.length()
        } else {
            0.0
        };
        Ok(SpaceCurve {
            spline,
            table,
            axis,
            phi,
            omega,
        })
    }

    /// The curve's length, m.
    pub fn length(&self) -> f64 {
        self.table.length()
    }
    /// Whether the curve is closed.
    pub fn closed(&self) -> bool {
        self.spline.0.closed
    }

    /// The spline's knots by arc length, in `[0, length)` ([`crate::path::curve::Curve::knots`]).
    pub fn knots(&self) -> Vec<f64> {
        self.table.piece_starts(self.closed())
    }

    /// The frame at arc length s in [0, length].
    pub fn frame_at(&self, s: f64) -> Frame3 {
        let sigma = self.table.sigma_at(s);
        let d = self.spline.derivatives(sigma);
        let (t, kappa, dkappa, _) = geometry(&d);
        let r = axpy(-dot(self.axis, t), t, self.axis);
        let u = scale(1.0 / norm(r), r);
        let v = cross(t, u);
        // φ from the table's node below s by quadrature (its rate exact), with the closing turn.
        let j = self.table.interval(s);
        let phi = self.phi[j]
            + integrate(
                |x| twist_rate(&self.spline, self.axis, x),
                self.table.sigma[j],
                sigma,
            )
            + self.omega * s;
        let (sin, cos) = phi.sin_cos();
        let n1 = axpy(cos, u, scale(sin, v));
        let n2 = cross(t, n1);
        let (k1, k2) = (dot(kappa, n1), dot(kappa, n2));
        Frame3 {
            point: d[0],
            tangent: t,
            n1,
            n2,
            k1,
            k2,
            // d(κ·n1)/ds = κ′·n1 + κ·(−k1 t + ω n2) = κ′·n1 + ω k2.
            dk1: dot(dkappa, n1) + self.omega * k2,
            dk2: dot(dkappa, n2) - self.omega * k1,
        }
    }

    /// The frame at any s: a closed curve wraps; an open one continues along its end tangents.
    pub fn frame(&self, s: f64) -> Frame3 {
        beyond_ends(
            s,
            self.length(),
            self.closed(),
            |s| self.frame_at(s),
            |f, past| Frame3 {
                point: axpy(past, f.tangent, f.point),
                k1: 0.0,
                k2: 0.0,
                dk1: 0.0,
                dk2: 0.0,
                ..f
            },
        )
    }

    /// A short description for tables.
    pub fn describe(&self) -> String {
        format!(
            "{} 3-D spline through {} points",
            if self.closed() { "closed" } else { "open" },
            self.spline.0.count()
        )
    }
}

/// The tube map of a [`SpaceCurve`] (closed curves for `laps` laps).
#[derive(Debug, Clone)]
pub struct TubeMap3 {
    curve: Arc<SpaceCurve>,
    s_end: f64,
    laps: f64,
}

impl TubeMap3 {
    /// The tube map about `curve`, for `laps` laps of a closed curve (open curves: end to end).
    pub fn new(curve: Arc<SpaceCurve>, laps: f64) -> Self {
        let laps = if curve.closed() { laps } else { 1.0 };
        TubeMap3 {
            s_end: curve.length() * laps,
            curve,
            laps,
        }
    }

    /// The rate ω at which the frame turns about the tangent to close (rad/m).
    pub fn closing_rate(&self) -> f64 {
        self.curve.omega
    }

    /// Newton for the foot of the normal plane from `s_start` ([`newton_foot`]).
    fn foot(&self, q: &[f64], s_start: f64, p: &mut [f64]) -> Result<(), PathError> {
        let s = newton_foot(s_start, self.curve.length().max(1e-9), |s| {
            let f = self.curve.frame(s);
            let d = [q[0] - f.point[0], q[1] - f.point[1], q[2] - f.point[2]];
            let along = dot(d, f.tangent);
            let (x1, x2) = (dot(d, f.n1), dot(d, f.n2));
            let h = 1.0 - f.k1 * x1 - f.k2 * x2;
            if h <= 1e-9 {
                return Err(PathError::OutsideTube {
                    s,
                    offset: x1.hypot(x2),
                    radius: 1.0 / f.k1.hypot(f.k2),
                });
            }
            Ok(along / h)
        })?;
        let f = self.curve.frame(s);
        let d = [q[0] - f.point[0], q[1] - f.point[1], q[2] - f.point[2]];
        p[0] = dot(d, f.n1);
        p[1] = dot(d, f.n2);
        p[2] = s;
        Ok(())
    }
}

/// `g(p)` from the curve's frame at `p[2]`.
fn point_in(f: &Frame3, p: &[f64], q: &mut [f64]) {
    let g = axpy(p[1], f.n2, axpy(p[0], f.n1, f.point));
    q[..3].copy_from_slice(&g);
}

/// `J1` from the curve's frame at `p[2]`, the frame turning at `w` about the tangent.
fn jacobian_in(f: &Frame3, w: f64, p: &[f64], j1: &mut DMatrix<f64>) {
    let (x1, x2) = (p[0], p[1]);
    let h = 1.0 - f.k1 * x1 - f.k2 * x2;
    let gs = axpy(-w * x2, f.n1, axpy(w * x1, f.n2, scale(h, f.tangent)));
    for r in 0..3 {
        j1[(r, 0)] = f.n1[r];
        j1[(r, 1)] = f.n2[r];
        j1[(r, 2)] = gs[r];
    }
}

/// `J̇1 ṗ` from the curve's frame at `p[2]`, the frame turning at `w` about the tangent.
fn bias_in(f: &Frame3, w: f64, p: &[f64], pd: &[f64], out: &mut [f64]) {
    let (x1, x2) = (p[0], p[1]);
    let (v1, v2, sd) = (pd[0], pd[1], pd[2]);
    let h = 1.0 - f.k1 * x1 - f.k2 * x2;
    let hd = -(f.dk1 * x1 + f.dk2 * x2) * sd - f.k1 * v1 - f.k2 * v2;
    // Rates of the frame per unit ṡ.
    let n1d = axpy(-f.k1, f.tangent, scale(w, f.n2));
    let n2d = axpy(-f.k2, f.tangent, scale(-w, f.n1));
    let td = axpy(f.k1, f.n1, scale(f.k2, f.n2));
    let mut acc = scale(sd * v1, n1d);
    acc = axpy(sd * v2, n2d, acc);
    acc = axpy(sd * hd, f.tangent, acc);
    acc = axpy(sd * sd * h, td, acc);
    let twist = axpy(
        -v2,
        f.n1,
        axpy(v1, f.n2, axpy(x1 * sd, n2d, scale(-x2 * sd, n1d))),
    );
    acc = axpy(sd * w, twist, acc);
    out[..3].copy_from_slice(&acc);
}

impl PathMap for TubeMap3 {
    fn dim(&self) -> usize {
        3
    }
    fn s_range(&self) -> (f64, f64) {
        (0.0, self.s_end)
    }
    fn x_d(&self) -> &[f64] {
        &[0.0, 0.0]
    }
    fn point(&self, p: &[f64], q: &mut [f64]) {
        point_in(&self.curve.frame(p[2]), p, q);
    }
    /// `J1 = [n1, n2, h t + ω (x1 n2 − x2 n1)]`.
    fn jacobian(&self, p: &[f64], j1: &mut DMatrix<f64>) {
        jacobian_in(&self.curve.frame(p[2]), self.curve.omega, p, j1);
    }
    /// `J̇1 ṗ = ṅ1 ẋ1 + ṅ2 ẋ2 + ṡ (ḣ t + h ṫ + ω (ẋ1 n2 + x1 ṅ2 − ẋ2 n1 − x2 ṅ1))` with
    /// `ṫ = ṡ (k1 n1 + k2 n2)`, `ṅ1 = ṡ (−k1 t + ω n2)`, `ṅ2 = ṡ (−k2 t − ω n1)`,
    /// `ḣ = −(k1′ x1 + k2′ x2) ṡ − k1 ẋ1 − k2 ẋ2`.
    fn bias(&self, p: &[f64], pd: &[f64], out: &mut [f64]) {
        bias_in(&self.curve.frame(p[2]), self.curve.omega, p, pd, out);
    }
    /// The three from one frame of the curve.
    fn on_path(&self, s: f64, q: &mut [f64], j1: &mut DMatrix<f64>, bias: &mut [f64]) {
        let f = self.curve.frame(s);
        let p = [0.0, 0.0, s];
        point_in(&f, &p, q);
        jacobian_in(&f, self.curve.omega, &p, j1);
        bias_in(&f, self.curve.omega, &p, &[0.0, 0.0, 1.0], bias);
    }
    /// The foot of the normal plane through `q` nearest `s_hint`: Newton on
    /// `(q − c(s)) · t(s) = 0`, whose derivative is `−h`; outside the tube (`h ≤ 0`) refused.
    /// Where Newton from the hint fails, the nearest of 256 samples around it starts it again.
    fn coords(&self, q: &[f64], s_hint: f64, p: &mut [f64]) -> Result<(), PathError> {
        if !(q[..3].iter().all(|v| v.is_finite()) && s_hint.is_finite()) {
            return Err(PathError::NotFinite);
        }
        match self.foot(q, s_hint, p) {
            Ok(()) => Ok(()),
            Err(first) => foot_from_samples(
                (self.curve.length(), self.curve.closed()),
                s_hint,
                first,
                |s| {
                    let f = self.curve.frame(s);
                    norm([q[0] - f.point[0], q[1] - f.point[1], q[2] - f.point[2]])
                },
                |s| self.foot(q, s, p),
            ),
        }
    }
    fn length(&self) -> f64 {
        self.s_end
    }
    fn arc_length(&self, s: f64) -> f64 {
        s
    }
    fn knots(&self) -> Vec<f64> {
        super::tube::every_lap(
            &self.curve.knots(),
            self.curve.length(),
            self.curve.closed(),
            self.laps,
            self.s_end,
        )
    }
    fn describe(&self) -> String {
        if self.curve.closed() {
            format!("{}, {} lap(s)", self.curve.describe(), self.laps)
        } else {
            self.curve.describe()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::path::testing::{assert_derivatives, uniform};

    #[test]
    fn on_path_is_the_three_calls_bit_for_bit() {
        for m in maps() {
            crate::path::testing::assert_on_path_is_the_three_calls(&m, 400);
        }
    }

    fn maps() -> Vec<TubeMap3> {
        let ring = CubicSpline3::new(
            &[
                [0.1, 0.4, 0.0],
                [0.07, 0.47, 0.05],
                [0.0, 0.5, 0.01],
                [-0.07, 0.47, -0.03],
                [-0.1, 0.4, 0.0],
                [-0.07, 0.33, 0.04],
                [0.0, 0.3, 0.0],
                [0.07, 0.33, -0.02],
            ],
            true,
        )
        .unwrap();
        let seam = CubicSpline3::new(
            &[
                [0.15, 0.3, -0.02],
                [0.05, 0.4, 0.02],
                [-0.05, 0.38, 0.05],
                [-0.12, 0.45, 0.0],
            ],
            false,
        )
        .unwrap();
        vec![
            TubeMap3::new(Arc::new(SpaceCurve::new(ring).unwrap()), 1.5),
            TubeMap3::new(Arc::new(SpaceCurve::new(seam).unwrap()), 1.0),
            TubeMap3::new(Arc::new(SpaceCurve::new(all_directions()).unwrap()), 1.0),
        ]
    }

    /// A closed ring (a random one of the workspace) whose tangent comes within 4° of each
    /// coordinate axis somewhere (|cos| 0.9981, 0.9993, 0.9977 measured): no axis serves as the
    /// reference of its normal frame.
    fn all_directions() -> CubicSpline3 {
        CubicSpline3::new(
            &[
                [0.2937, 0.2476, -0.0204],
                [0.2885, 0.4202, -0.0152],
                [0.0449, 0.3239, -0.0399],
                [-0.3085, 0.1294, -0.002],
                [-0.3458, 0.134, -0.0239],
            ],
            true,
        )
        .unwrap()
    }

    #[test]
    fn a_curve_near_every_axis_takes_another_reference_direction() {
        let c = SpaceCurve::new(all_directions()).unwrap();
        let l = c.length();
        let tangents: Vec<V3> = (0..=2000)
            .map(|k| c.frame_at(l * k as f64 / 2000.0).tangent)
            .collect();
        let worst = |a: V3| {
            tangents
                .iter()
                .map(|t| dot(a, *t).abs())
                .fold(0.0, f64::max)
        };
        for axis in [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]] {
            assert!(
                worst(axis) > MAX_AXIS_ALIGNMENT,
                "{axis:?}: {}",
                worst(axis)
            );
        }
        // The spiral's best direction stays 46° from the tangent (|cos| 0.6947 measured).
        let w = worst(c.axis);
        println!("reference {:?}: |cos| at most {w:.4}", c.axis);
        assert!(w < 0.71, "{w} (measured 0.6947)");
    }

    fn point(m: &TubeMap3, p: &[f64]) -> [f64; 3] {
        let mut q = [0.0; 3];
        m.point(p, &mut q);
        q
    }

    #[test]
    fn the_frame_is_orthonormal_rotation_minimising_and_closes() {
        for m in maps() {
            let c = &m.curve;
            let l = c.length();
            for k in 0..200 {
                let s = l * (k as f64 + 0.37) / 200.0;
                let f = c.frame_at(s);
                for (a, b, want) in [
                    (f.tangent, f.tangent, 1.0),
                    (f.n1, f.n1, 1.0),
                    (f.n2, f.n2, 1.0),
                    (f.tangent, f.n1, 0.0),
                    (f.tangent, f.n2, 0.0),
                    (f.n1, f.n2, 0.0),
                ] {
                    assert!((dot(a, b) - want).abs() < 1e-12, "{}", m.describe());
                }
                // dn1/ds · n2 = ω (the frame's only twist, its closing turn).
                let e = 1e-6;
                let (fa, fb) = (c.frame_at(s + e), c.frame_at(s - e));
                let dn1: V3 = std::array::from_fn(|r| (fa.n1[r] - fb.n1[r]) / (2.0 * e));
                assert!(
                    (dot(dn1, f.n2) - c.omega).abs() < 1e-6,
                    "{}: twist {} vs ω {}",
                    m.describe(),
                    dot(dn1, f.n2),
                    c.omega
                );
            }
            if c.closed() {
                let (a, b) = (c.frame_at(0.0), c.frame_at(l.next_down()));
                for r in 0..3 {
                    assert!((a.n1[r] - b.n1[r]).abs() < 1e-9, "n1 closes: {a:?} {b:?}");
                }
                // This ring's frame would not close by itself.
                println!("closing rate ω = {:.3e} rad/m", c.omega);
                assert!(c.omega.abs() > 1e-3, "ω {}", c.omega);
            }
        }
    }

    #[test]
    fn jacobian_and_bias_match_finite_differences_of_g() {
        let mut next = uniform();
        for m in maps() {
            let (_, sf) = m.s_range();
            for _ in 0..200 {
                let p = [(next() - 0.5) * 0.01, (next() - 0.5) * 0.01, next() * sf];
                let pd = [
                    (next() - 0.5) * 0.2,
                    (next() - 0.5) * 0.2,
                    (next() - 0.5) * 2.0,
                ];
                assert_derivatives(&m, &p, &pd, 1e-6, |fd| 1e-5 * (1.0 + fd));
            }
        }
    }

    #[test]
    fn g_and_its_inverse_round_trip_inside_the_tube_and_refuse_outside() {
        for m in maps() {
            let (_, sf) = m.s_range();
            for k in 0..=40 {
                let s = sf * k as f64 / 40.0;
                for x in [[-0.004, 0.002], [0.0, 0.0], [0.003, -0.003]] {
                    let q = point(&m, &[x[0], x[1], s]);
                    let mut back = [0.0; 3];
                    m.coords(&q, s + 0.002, &mut back).unwrap();
                    assert!(
                        (back[0] - x[0]).abs() < 1e-12
                            && (back[1] - x[1]).abs() < 1e-12
                            && (back[2] - s).abs() < 1e-12,
                        "{}: {back:?} vs {x:?}, {s}",
                        m.describe()
                    );
                }
            }
        }
        // Farther than 1/|κ| on the inner side: outside the tube, refused.
        let maps = maps();
        let m = &maps[0];
        let f = m.curve.frame_at(0.3);
        let k = f.k1.hypot(f.k2);
        let inward = [f.k1 / k, f.k2 / k];
        let r = 1.2 / k;
        let q = point(m, &[inward[0] * r, inward[1] * r, 0.3]);
        let mut p = [0.0; 3];
        let err = m.coords(&q, 0.3, &mut p);
        assert!(
            err.is_err() || (p[2] - 0.3).abs() > 1e-3,
            "a point beyond the centre of curvature is not mapped back to s = 0.3: {p:?}"
        );
    }
}

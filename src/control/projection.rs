//! Projection of the feasible acceleration set onto the normal directions (method §4.1).
//!
//! `M̃` maps the torque box `T̃ = [lo, hi]` to the parallelotope `Ũ` of feasible `(ẍ, s̈)`.
//! `Ũ'`, its projection along the s̈ axis, is spanned by the `ẍ` parts of the vertices
//! `M̃⁻¹ τ̃_v`: an interval for n = 2, a convex polygon (hull of 8 points) for n = 3. The
//! realised `ẍ_a` is the point of `Ũ'` nearest `ẍ_c`.
//!
//! For n = 4 (a SCARA's tip position and tool yaw, `ẍ = [ẍ1, ẍ2, ẍ_ψ]`) the normals are
//! realised in order of priority (docs/method.md, "n = 4"): the position's two first, as the
//! point nearest `(ẍ1, ẍ2)_c` of the polygon that projects `Ũ` along `(ẍ_ψ, s̈)` (hull of 16
//! points); then the yaw, `ẍ_ψ,c` clamped to the interval that `Ũ` leaves it at that position
//! acceleration ([`yaw_interval`]); s̈ last, as for every n.

use nalgebra::{DMatrix, DVector};

use super::MAX_N;

/// Scratch for projections; no allocation after construction.
#[derive(Debug, Clone)]
pub struct Projector {
    n: usize,
    inv: DMatrix<f64>,
    /// Projected vertices (the ẍ parts), up to 2^MAX_N.
    pts: [[f64; 2]; 1 << MAX_N],
    hull: [[f64; 2]; 1 << MAX_N],
}

impl Projector {
    pub fn new(n: usize) -> Self {
        Projector {
            n,
            inv: DMatrix::zeros(n, n),
            pts: [[0.0; 2]; 1 << MAX_N],
            hull: [[0.0; 2]; 1 << MAX_N],
        }
    }

    /// Fills the projected vertices of `Ũ`; returns how many. `false` if `M̃` is singular.
    fn vertices(
        &mut self,
        m_tilde: &DMatrix<f64>,
        lo: &DVector<f64>,
        hi: &DVector<f64>,
    ) -> Option<usize> {
        let n = self.n;
        self.inv.copy_from(m_tilde);
        if !crate::path::dynamics::invert_in_place(&mut self.inv) {
            return None;
        }
        let count = 1usize << n;
        for v in 0..count {
            let mut p = [0.0; 2];
            for (r, pr) in p.iter_mut().enumerate().take(n - 1) {
                let mut acc = 0.0;
                for c in 0..n {
                    let t = if v >> c & 1 == 1 { hi[c] } else { lo[c] };
                    acc += self.inv[(r, c)] * t;
                }
                *pr = acc;
            }
            self.pts[v] = p;
        }
        Some(count)
    }

    /// `Ũ'` as an interval `[min, max]` of ẍ (n = 2 only).
    pub fn interval(
        &mut self,
        m_tilde: &DMatrix<f64>,
        lo: &DVector<f64>,
        hi: &DVector<f64>,
    ) -> Option<(f64, f64)> {
        debug_assert_eq!(self.n, 2);
        let count = self.vertices(m_tilde, lo, hi)?;
        let (mut a, mut b) = (f64::INFINITY, f64::NEG_INFINITY);
        for p in &self.pts[..count] {
            a = a.min(p[0]);
            b = b.max(p[0]);
        }
        Some((a, b))
    }

    /// The point of `Ũ'` nearest `xdd_c` (first n − 1 entries), written to `out`.
    /// Returns the Ũ' interval for n = 2 (NaN for n = 3).
    pub fn project(
        &mut self,
        m_tilde: &DMatrix<f64>,
        lo: &DVector<f64>,
        hi: &DVector<f64>,
        xdd_c: &[f64],
        out: &mut [f64],
    ) -> Option<(f64, f64)> {
        match self.n {
            2 => {
                let (a, b) = self.interval(m_tilde, lo, hi)?;
                out[0] = xdd_c[0].max(a).min(b);
                Some((a, b))
            }
            3 => {
                let count = self.vertices(m_tilde, lo, hi)?;
                let h = convex_hull(&self.pts[..count], &mut self.hull);
                let p = nearest_in_polygon(&self.hull[..h], [xdd_c[0], xdd_c[1]]);
                out[0] = p[0];
                out[1] = p[1];
                Some((f64::NAN, f64::NAN))
            }
            4 => {
                let count = self.vertices(m_tilde, lo, hi)?;
                let h = convex_hull(&self.pts[..count], &mut self.hull);
                let p = nearest_in_polygon(&self.hull[..h], [xdd_c[0], xdd_c[1]]);
                out[0] = p[0];
                out[1] = p[1];
                let (a, b) = yaw_interval(m_tilde, lo, hi, p);
                out[2] = xdd_c[2].clamp(a, b);
                Some((f64::NAN, f64::NAN))
            }
            _ => None,
        }
    }
}

fn cross(o: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
}

/// Andrew's monotone chain on at most 8 points; the hull, counter-clockwise, into `out`.
pub fn convex_hull(points: &[[f64; 2]], out: &mut [[f64; 2]; 1 << MAX_N]) -> usize {
    let mut pts = [[0.0; 2]; 1 << MAX_N];
    let n = points.len();
    pts[..n].copy_from_slice(points);
    pts[..n].sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    if n < 3 {
        out[..n].copy_from_slice(&pts[..n]);
        return n;
    }
    let mut hull = [[0.0; 2]; 2 << MAX_N];
    let mut k = 0;
    for &p in &pts[..n] {
        while k >= 2 && cross(hull[k - 2], hull[k - 1], p) <= 0.0 {
            k -= 1;
        }
        hull[k] = p;
        k += 1;
    }
    let lower = k + 1;
    for &p in pts[..n - 1].iter().rev() {
        while k >= lower && cross(hull[k - 2], hull[k - 1], p) <= 0.0 {
            k -= 1;
        }
        hull[k] = p;
        k += 1;
    }
    let m = (k - 1).min(out.len());
    out[..m].copy_from_slice(&hull[..m]);
    m
}

/// n = 4: the interval of the yaw's normal acceleration `ẍ_ψ` (column 2 of `M̃`) for which some
/// s̈ (column 3) keeps every joint row within `[lo, hi]` at the position normals' `xy`
/// (columns 0 and 1): the `ẍ_ψ` extent of the polygon `lo_i − M̃_i,xy·xy ≤ M̃_i2 ẍ_ψ + M̃_i3 s̈ ≤
/// hi_i − …`, by its vertices (the crossings of two rows' bounds that all rows admit, within
/// 10⁻⁹ of each row's width). Where rounding leaves no crossing admitted (`xy` on the edge of
/// the position's polygon, the slice one point), the crossing that violates least.
pub fn yaw_interval(
    m_tilde: &DMatrix<f64>,
    lo: &DVector<f64>,
    hi: &DVector<f64>,
    xy: [f64; 2],
) -> (f64, f64) {
    let mut l = [0.0; 4];
    let mut h = [0.0; 4];
    for i in 0..4 {
        let r = m_tilde[(i, 0)] * xy[0] + m_tilde[(i, 1)] * xy[1];
        l[i] = lo[i] - r;
        h[i] = hi[i] - r;
    }
    let (mut a, mut b) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut least = (f64::INFINITY, f64::NAN);
    for i in 0..4 {
        for j in i + 1..4 {
            let (a1, b1, a2, b2) = (
                m_tilde[(i, 2)],
                m_tilde[(i, 3)],
                m_tilde[(j, 2)],
                m_tilde[(j, 3)],
            );
            let det = a1 * b2 - a2 * b1;
            if det.abs() <= 1e-300 {
                continue;
            }
            for ri in [l[i], h[i]] {
                for rj in [l[j], h[j]] {
                    let u = (ri * b2 - rj * b1) / det;
                    let v = (a1 * rj - a2 * ri) / det;
                    let mut worst: f64 = 0.0;
                    for k in 0..4 {
                        let t = m_tilde[(k, 2)] * u + m_tilde[(k, 3)] * v;
                        let width = (h[k] - l[k]).abs().max(f64::MIN_POSITIVE);
                        worst = worst.max((l[k] - t).max(t - h[k]).max(0.0) / width);
                    }
                    if worst <= 1e-9 {
                        a = a.min(u);
                        b = b.max(u);
                    }
                    if worst < least.0 {
                        least = (worst, u);
                    }
                }
            }
        }
    }
    if a <= b {
        (a, b)
    } else {
        (least.1, least.1)
    }
}

/// The point of a convex polygon (counter-clockwise vertices) nearest `p`.
pub fn nearest_in_polygon(poly: &[[f64; 2]], p: [f64; 2]) -> [f64; 2] {
    let m = poly.len();
    match m {
        0 => return p,
        1 => return poly[0],
        _ => {}
    }
    let inside = m >= 3 && (0..m).all(|i| cross(poly[i], poly[(i + 1) % m], p) >= 0.0);
    if inside {
        return p;
    }
    let mut best = poly[0];
    let mut best_d = f64::INFINITY;
    for i in 0..m {
        let a = poly[i];
        let b = poly[(i + 1) % m];
        let ab = [b[0] - a[0], b[1] - a[1]];
        let len2 = ab[0] * ab[0] + ab[1] * ab[1];
        let t = if len2 > 0.0 {
            (((p[0] - a[0]) * ab[0] + (p[1] - a[1]) * ab[1]) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let q = [a[0] + t * ab[0], a[1] + t * ab[1]];
        let d = (q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2);
        if d < best_d {
            best_d = d;
            best = q;
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Brute force: the nearest point to `c` of the projection of M̃⁻¹·box, by sampling the
    /// box densely (the projection of a fine grid of torques).
    fn brute_nearest(
        m: &DMatrix<f64>,
        lo: &DVector<f64>,
        hi: &DVector<f64>,
        c: [f64; 2],
    ) -> (f64, [f64; 2]) {
        let inv = m.clone().try_inverse().unwrap();
        let steps = 60;
        let mut best = (f64::INFINITY, [0.0; 2]);
        for i in 0..=steps {
            for j in 0..=steps {
                for k in 0..=steps {
                    let t = [i, j, k].map(|v| v as f64 / steps as f64);
                    let tau = DVector::from_fn(3, |r, _| lo[r] + (hi[r] - lo[r]) * t[r]);
                    let y = &inv * tau;
                    let d = (y[0] - c[0]).powi(2) + (y[1] - c[1]).powi(2);
                    if d < best.0 {
                        best = (d, [y[0], y[1]]);
                    }
                }
            }
        }
        (best.0.sqrt(), best.1)
    }

    #[test]
    fn polygon_projection_is_the_nearest_feasible_normal_acceleration() {
        let m =
            DMatrix::from_row_slice(3, 3, &[0.3, -0.1, 0.05, 0.08, 0.2, -0.07, 0.02, 0.04, 0.5]);
        let lo = DVector::from_row_slice(&[-2.0, -1.0, -3.0]);
        let hi = DVector::from_row_slice(&[1.5, 1.2, 4.0]);
        let mut p = Projector::new(3);
        for c in [[40.0, -3.0], [-25.0, 30.0], [0.5, 0.5], [3.0, -60.0]] {
            let mut out = [0.0; 2];
            p.project(&m, &lo, &hi, &c, &mut out).unwrap();
            let d = ((out[0] - c[0]).powi(2) + (out[1] - c[1]).powi(2)).sqrt();
            let (bd, bp) = brute_nearest(&m, &lo, &hi, c);
            // Never farther than the best sampled feasible point, and within the sampling
            // resolution of it.
            assert!(
                d <= bd + 1e-9,
                "{c:?}: {out:?} at {d} vs sampled {bp:?} at {bd}"
            );
            assert!(
                d >= bd - 0.5,
                "{c:?}: {out:?} at {d} vs sampled {bp:?} at {bd}"
            );
            // The projected point is realisable: some s̈ puts every torque within the box.
            let (smin, smax) = crate::control::sdd_interval(&m, &lo, &hi, &out);
            assert!(
                smin <= smax + 1e-9 * (smin.abs() + 1.0),
                "{c:?}: empty s̈ interval {smin} > {smax}"
            );
        }
        // A point inside stays where it is.
        let mut out = [0.0; 2];
        p.project(&m, &lo, &hi, &[0.1, -0.2], &mut out).unwrap();
        assert_eq!(out, [0.1, -0.2]);
    }

    #[test]
    fn n4_projection_puts_the_position_first_then_the_yaw_and_stays_realisable() {
        let m = DMatrix::from_row_slice(
            4,
            4,
            &[
                0.3, -0.1, 0.05, 0.02, 0.08, 0.2, -0.07, 0.04, 0.02, 0.04, 0.5, -0.1, 0.01, -0.03,
                0.06, 0.4,
            ],
        );
        let lo = DVector::from_row_slice(&[-2.0, -1.0, -3.0, -1.5]);
        let hi = DVector::from_row_slice(&[1.5, 1.2, 4.0, 2.5]);
        let mut p = Projector::new(4);
        let inv = m.clone().try_inverse().unwrap();
        for c in [
            [40.0, -3.0, 5.0],
            [-25.0, 30.0, -80.0],
            [0.5, 0.5, 100.0],
            [3.0, -60.0, 0.0],
        ] {
            let mut out = [0.0; 3];
            p.project(&m, &lo, &hi, &c, &mut out).unwrap();
            // Realisable: some s̈ puts every torque within the box.
            let (smin, smax) = crate::control::sdd_interval(&m, &lo, &hi, &out);
            assert!(
                smin <= smax + 1e-9 * (smin.abs() + 1.0),
                "{c:?}: {out:?}, empty s̈ interval {smin} > {smax}"
            );
            // The position first: no torque in the box brings (ẍ1, ẍ2) nearer its command
            // (checked on a grid of the box's 4-D torques).
            let d = ((out[0] - c[0]).powi(2) + (out[1] - c[1]).powi(2)).sqrt();
            let steps = 16;
            let mut best = f64::INFINITY;
            for k in 0..(steps + 1usize).pow(4) {
                let t = DVector::from_fn(4, |r, _| {
                    let f = (k / (steps + 1).pow(r as u32)) % (steps + 1);
                    lo[r] + (hi[r] - lo[r]) * f as f64 / steps as f64
                });
                let y = &inv * t;
                best = best.min(((y[0] - c[0]).powi(2) + (y[1] - c[1]).powi(2)).sqrt());
            }
            assert!(d <= best + 1e-9, "{c:?}: {out:?} at {d} vs sampled {best}");
        }
        // Feasible as a whole: unchanged.
        let mut out = [0.0; 3];
        p.project(&m, &lo, &hi, &[0.1, -0.2, 0.3], &mut out)
            .unwrap();
        assert_eq!(out, [0.1, -0.2, 0.3]);
    }

    #[test]
    fn interval_projection_for_n2() {
        let m = DMatrix::from_row_slice(2, 2, &[0.2, 0.05, -0.03, 0.1]);
        let lo = DVector::from_row_slice(&[-2.0, -1.0]);
        let hi = DVector::from_row_slice(&[2.0, 1.0]);
        let mut p = Projector::new(2);
        let (a, b) = p.interval(&m, &lo, &hi).unwrap();
        // ẍ of the parallelogram's vertices.
        let inv = m.clone().try_inverse().unwrap();
        let xs: Vec<f64> = [(-2.0, -1.0), (-2.0, 1.0), (2.0, -1.0), (2.0, 1.0)]
            .iter()
            .map(|(t0, t1)| inv[(0, 0)] * t0 + inv[(0, 1)] * t1)
            .collect();
        assert!((a - xs.iter().cloned().fold(f64::INFINITY, f64::min)).abs() < 1e-12);
        assert!((b - xs.iter().cloned().fold(f64::NEG_INFINITY, f64::max)).abs() < 1e-12);
        let mut out = [0.0; 1];
        p.project(&m, &lo, &hi, &[1e3], &mut out).unwrap();
        assert_eq!(out[0], b);
        // At the boundary of Ũ' the s̈ interval is a single point.
        let (smin, smax) = crate::control::sdd_interval(&m, &lo, &hi, &out);
        assert!(
            (smax - smin).abs() < 1e-9 * (1.0 + smax.abs()),
            "{smin} {smax}"
        );
    }
}

//! Tube coordinates about any planar C² curve (method §1 and §8): `p = [x, s]` with `s` the
//! arc length and `x` the signed offset along the left normal `n`, `g(x, s) = c(s) + x n(s)`,
//! the desired path `x = 0`. Valid inside the tube `|x| < 1/|κ|` (there `h = 1 − κ x > 0`).

use std::cell::Cell;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;

use nalgebra::DMatrix;

use super::curve::{Curve, CurveFrame};
use super::{foot_from_samples, newton_foot, PathError, PathMap};

/// The tube map of a [`Curve`] (closed curves for `laps` laps, open ones end to end).
///
/// The curve's frame at s is a pure function of s, and the map's `point`, `jacobian` and `bias`
/// at one s all start from it (a planner sample asks for it four times, a control step three):
/// each thread remembers the last frame a map computed (by the map's identity and the bits of
/// s), so that those at the same s take it without evaluating the curve again — the same bits.
#[derive(Debug, Clone)]
pub struct TubeMap {
    curve: Arc<dyn Curve>,
    /// `sf`: the curve's length × laps (closed) or its length (open), m.
    s_end: f64,
    laps: f64,
    /// This map's identity for the remembered frame (a clone shares the curve and the id).
    id: u64,
}

/// The identities of tube maps, from 1 (0: none).
static NEXT_ID: AtomicU64 = AtomicU64::new(1);

thread_local! {
    /// The last curve frame a tube map computed on this thread: the map's id, the bits of s,
    /// the frame.
    static LAST_FRAME: Cell<(u64, u64, CurveFrame)> = const {
        Cell::new((
            0,
            0,
            CurveFrame {
                point: [0.0; 2],
                tangent: [0.0; 2],
                kappa: 0.0,
                dkappa: 0.0,
            },
        ))
    };
}

impl TubeMap {
    /// `laps` is used for closed curves only.
    pub fn new(curve: Arc<dyn Curve>, laps: f64) -> Self {
        let laps = if curve.closed() { laps } else { 1.0 };
        TubeMap {
            s_end: curve.length() * laps,
            curve,
            laps,
            id: NEXT_ID.fetch_add(1, Ordering::Relaxed),
        }
    }

    /// The curve's frame at s: the one this thread last computed for this map at the same s,
    /// else evaluated (and remembered).
    fn frame(&self, s: f64) -> CurveFrame {
        let key = s.to_bits();
        LAST_FRAME.with(|last| {
            let (id, at, f) = last.get();
            if id == self.id && at == key {
                return f;
            }
            let f = self.curve.frame(s);
            last.set((self.id, key, f));
            f
        })
    }

    /// The curve the map is built about.
    pub fn curve(&self) -> &dyn Curve {
        self.curve.as_ref()
    }
}

/// A curve's points of one lap (arc lengths in `[0, length)`) on every lap of a path of
/// `laps` over it, within `(0, s_end)`, ascending.
pub(crate) fn every_lap(
    per_lap: &[f64],
    length: f64,
    closed: bool,
    laps: f64,
    s_end: f64,
) -> Vec<f64> {
    let laps = if closed { laps.ceil() as usize } else { 1 };
    let mut out = Vec::with_capacity(per_lap.len() * laps);
    for lap in 0..laps {
        for b in per_lap {
            let s = lap as f64 * length + b;
            if s > 0.0 && s < s_end {
                out.push(s);
            }
        }
    }
    out
}

impl PathMap for TubeMap {
    fn dim(&self) -> usize {
        2
    }
    fn s_range(&self) -> (f64, f64) {
        (0.0, self.s_end)
    }
    fn x_d(&self) -> &[f64] {
        &[0.0]
    }
    fn point(&self, p: &[f64], q: &mut [f64]) {
        point_in(&self.frame(p[1]), p, q);
    }
    /// `J1 = [n, h t]`, `h = 1 − κ x`.
    fn jacobian(&self, p: &[f64], j1: &mut DMatrix<f64>) {
        jacobian_in(&self.frame(p[1]), p, j1);
    }
    /// `J̇1 ṗ = −(κ′ x ṡ² + 2 κ ẋ ṡ) t + h κ ṡ² n`.
    fn bias(&self, p: &[f64], pd: &[f64], out: &mut [f64]) {
        bias_in(&self.frame(p[1]), p, pd, out);
    }
    /// The three from one frame of the curve.
    fn on_path(&self, s: f64, q: &mut [f64], j1: &mut DMatrix<f64>, bias: &mut [f64]) {
        let f = self.frame(s);
        let p = [0.0, s];
        point_in(&f, &p, q);
        jacobian_in(&f, &p, j1);
        bias_in(&f, &p, &[0.0, 1.0], bias);
    }
    /// The foot of the normal through `q` nearest `s_hint`: Newton on `(q − c(s)) · t(s) = 0`,
    /// whose derivative is `−h`. A point outside the tube (`h ≤ 0`: farther than 1/κ on the
    /// inner side) is refused. Where Newton from the hint fails (a hint far from the point),
    /// the nearest of 256 samples of the curve around the hint starts it again.
    fn coords(&self, q: &[f64], s_hint: f64, p: &mut [f64]) -> Result<(), PathError> {
        if !(q[0].is_finite() && q[1].is_finite() && s_hint.is_finite()) {
            return Err(PathError::NotFinite);
        }
        match self.foot(q, s_hint, p) {
            Ok(()) => Ok(()),
            Err(first) => foot_from_samples(
                (self.curve.length(), self.curve.closed()),
                s_hint,
                first,
                |s| {
                    let f = self.frame(s);
                    (q[0] - f.point[0]).hypot(q[1] - f.point[1])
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
    fn breaks(&self) -> Vec<f64> {
        every_lap(
            &self.curve.breaks(),
            self.curve.length(),
            self.curve.closed(),
            self.laps,
            self.s_end,
        )
    }
    fn knots(&self) -> Vec<f64> {
        every_lap(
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

/// `g(p)` from the curve's frame at `p[1]`.
fn point_in(f: &CurveFrame, p: &[f64], q: &mut [f64]) {
    let n = f.normal();
    q[0] = f.point[0] + p[0] * n[0];
    q[1] = f.point[1] + p[0] * n[1];
}

/// `J1` from the curve's frame at `p[1]`.
fn jacobian_in(f: &CurveFrame, p: &[f64], j1: &mut DMatrix<f64>) {
    let n = f.normal();
    let h = 1.0 - f.kappa * p[0];
    j1[(0, 0)] = n[0];
    j1[(1, 0)] = n[1];
    j1[(0, 1)] = h * f.tangent[0];
    j1[(1, 1)] = h * f.tangent[1];
}

/// `J̇1 ṗ` from the curve's frame at `p[1]`.
fn bias_in(f: &CurveFrame, p: &[f64], pd: &[f64], out: &mut [f64]) {
    let n = f.normal();
    let (x, xd, sd) = (p[0], pd[0], pd[1]);
    let h = 1.0 - f.kappa * x;
    let along = -(f.dkappa * x * sd * sd + 2.0 * f.kappa * xd * sd);
    let across = h * f.kappa * sd * sd;
    out[0] = along * f.tangent[0] + across * n[0];
    out[1] = along * f.tangent[1] + across * n[1];
}

impl TubeMap {
    /// Newton for the foot of the normal from `s_start` ([`newton_foot`]).
    fn foot(&self, q: &[f64], s_start: f64, p: &mut [f64]) -> Result<(), PathError> {
        let s = newton_foot(s_start, self.curve.length().max(1e-9), |s| {
            let f = self.frame(s);
            let d = [q[0] - f.point[0], q[1] - f.point[1]];
            let along = d[0] * f.tangent[0] + d[1] * f.tangent[1];
            let n = f.normal();
            let x = d[0] * n[0] + d[1] * n[1];
            let h = 1.0 - f.kappa * x;
            if h <= 1e-9 {
                return Err(PathError::OutsideTube {
                    s,
                    offset: x,
                    radius: 1.0 / f.kappa.abs(),
                });
            }
            Ok(along / h)
        })?;
        let f = self.frame(s);
        let n = f.normal();
        p[0] = (q[0] - f.point[0]) * n[0] + (q[1] - f.point[1]) * n[1];
        p[1] = s;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::super::curve::{ArcCircle, ArcLength, CubicSpline, Ellipse};
    use super::super::BlendedPolyline;
    use super::*;
    use crate::path::testing::{assert_derivatives, uniform};

    #[test]
    fn a_closed_polylines_breaks_repeat_every_lap_inside_the_path() {
        let maps = maps();
        let m = &maps[4];
        let per_lap = m.curve().breaks();
        let l = m.curve().length();
        let all = m.breaks();
        // 5 corners, two breaks each; the seam at s = 0 is the path's start, not a break of
        // the path; the seam at one lap is.
        assert_eq!(per_lap.len(), 10);
        assert_eq!(per_lap[0], 0.0);
        let want: Vec<f64> = per_lap
            .iter()
            .chain(per_lap.iter())
            .enumerate()
            .map(|(k, b)| if k < 10 { *b } else { b + l })
            .filter(|s| *s > 0.0 && *s < 1.5 * l)
            .collect();
        assert_eq!(all, want);
        assert!(maps[0].breaks().is_empty() && maps[1].breaks().is_empty());
    }

    #[test]
    fn a_splines_knots_are_where_the_curvatures_slope_jumps_on_every_lap() {
        let maps = maps();
        // The closed spline: 7 knots a lap, 2 laps, the seam at s = 0 being the start; the open
        // one: 4 points, 2 interior knots; the circle and the ellipse: none.
        assert_eq!(maps[1].knots().len(), 13);
        assert_eq!(maps[2].knots().len(), 2);
        assert!(maps[0].knots().is_empty() && maps[3].knots().is_empty());
        for m in &maps[1..3] {
            let l = m.curve().length();
            for k in m.knots() {
                let (a, b) = (m.curve().frame(k - 1e-7), m.curve().frame(k + 1e-7));
                let jump = (a.dkappa - b.dkappa).abs();
                assert!(
                    (a.kappa - b.kappa).abs() < 1e-4 * (1.0 + a.kappa.abs()),
                    "{k}: κ {} → {}",
                    a.kappa,
                    b.kappa
                );
                assert!(jump > 1e-2, "{k} (of {l}): κ' {} → {}", a.dkappa, b.dkappa);
            }
        }
    }

    fn maps() -> Vec<TubeMap> {
        let spline = CubicSpline::new(
            &[
                [0.12, 0.4],
                [0.08, 0.47],
                [0.0, 0.46],
                [-0.06, 0.5],
                [-0.1, 0.42],
                [-0.05, 0.33],
                [0.06, 0.34],
            ],
            true,
        )
        .unwrap();
        let open = CubicSpline::new(
            &[[0.15, 0.3], [0.05, 0.38], [-0.05, 0.36], [-0.12, 0.45]],
            false,
        )
        .unwrap();
        vec![
            TubeMap::new(
                Arc::new(ArcCircle {
                    center: [0.0, 0.4],
                    radius: 0.1,
                    start_angle: 0.0,
                    direction: 1.0,
                }),
                1.0,
            ),
            TubeMap::new(Arc::new(ArcLength::new(spline)), 2.0),
            TubeMap::new(Arc::new(ArcLength::new(open)), 1.0),
            TubeMap::new(
                Arc::new(ArcLength::new(Ellipse::new(
                    [0.0, 0.4],
                    [0.12, 0.06],
                    0.4,
                    0.2,
                    false,
                ))),
                1.0,
            ),
            TubeMap::new(
                Arc::new(
                    BlendedPolyline::new(
                        &[
                            [0.1, 0.3],
                            [0.1, 0.5],
                            [-0.1, 0.5],
                            [-0.05, 0.4],
                            [-0.1, 0.3],
                        ],
                        0.02,
                        true,
                    )
                    .unwrap(),
                ),
                1.5,
            ),
            TubeMap::new(
                Arc::new(
                    BlendedPolyline::new(
                        &[[0.15, 0.3], [0.15, 0.45], [-0.15, 0.45], [-0.15, 0.3]],
                        0.03,
                        false,
                    )
                    .unwrap(),
                ),
                1.0,
            ),
        ]
    }

    fn point(m: &TubeMap, p: &[f64]) -> [f64; 2] {
        let mut q = [0.0; 2];
        m.point(p, &mut q);
        q
    }

    #[test]
    fn on_path_is_the_three_calls_bit_for_bit() {
        // One frame of the curve for the three (the replay's point), the same bits; past the
        // ends of the open curves too.
        for m in maps() {
            crate::path::testing::assert_on_path_is_the_three_calls(&m, 400);
            let l = m.length();
            for s in [-0.01, l + 0.02] {
                let (mut q, mut j, mut b) = ([0.0; 2], DMatrix::zeros(2, 2), [0.0; 2]);
                m.on_path(s, &mut q, &mut j, &mut b);
                let mut q2 = [0.0; 2];
                m.desired_point(s, &mut q2);
                assert_eq!(q.map(f64::to_bits), q2.map(f64::to_bits));
            }
        }
    }

    #[test]
    fn the_remembered_frame_is_the_maps_own_at_that_s() {
        // Maps asked in turn at the same s (and a clone with its original) each get their own
        // curve's frame, bit for bit what the curve gives.
        let maps = maps();
        let clone = maps[1].clone();
        for k in 0..=50 {
            let s = 0.3 * k as f64 / 50.0;
            for m in maps.iter().chain([&clone]) {
                for _ in 0..2 {
                    let mut q = [0.0; 2];
                    m.point(&[0.001, s], &mut q);
                    let f = m.curve().frame(s);
                    let n = f.normal();
                    let want = [f.point[0] + 0.001 * n[0], f.point[1] + 0.001 * n[1]];
                    assert_eq!(
                        q.map(f64::to_bits),
                        want.map(f64::to_bits),
                        "{}",
                        m.describe()
                    );
                }
            }
        }
    }

    #[test]
    fn jacobian_and_bias_match_finite_differences_of_g() {
        let mut next = uniform();
        for m in maps() {
            let (_, sf) = m.s_range();
            for _ in 0..200 {
                let p = [(next() - 0.5) * 0.01, next() * sf];
                let pd = [(next() - 0.5) * 0.2, (next() - 0.5) * 2.0];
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
                for x in [-0.004, 0.0, 0.003] {
                    let q = point(&m, &[x, s]);
                    let mut back = [0.0; 2];
                    m.coords(&q, s + 0.002, &mut back).unwrap();
                    assert!(
                        (back[0] - x).abs() < 1e-12 && (back[1] - s).abs() < 1e-12,
                        "{}: {back:?} vs [{x}, {s}]",
                        m.describe()
                    );
                }
            }
        }
        // The centre of the circle (h = 0 at x = 1/κ) is outside the tube: refused.
        let circle = &maps()[0];
        let mut p = [0.0; 2];
        let err = circle.coords(&[0.0, 0.4], 0.0, &mut p);
        assert!(matches!(err, Err(PathError::OutsideTube { .. })), "{err:?}");
        // A point past the centre is not mapped from the far side (x = 0.15 > 1/κ at s = 0.3):
        // it is mapped to its true foot on the near side, 0.05 m inside the circle.
        let q = point(circle, &[0.15, 0.3]);
        circle.coords(&q, 0.3, &mut p).unwrap();
        assert!((p[0] - 0.05).abs() < 1e-12, "{p:?}");
        let back = point(circle, &p);
        assert!((back[0] - q[0]).abs() < 1e-12 && (back[1] - q[1]).abs() < 1e-12);
    }
}

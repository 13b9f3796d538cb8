//! Blended polylines: straight segments joined by circular arcs of one radius, tangent to both
//! segments at each corner (the industrial "zone" or "blend"). The curve is C¹; its curvature
//! jumps where an arc meets a line, so the planner takes those arc lengths as nodes of its
//! grid ([`super::curve::Curve::breaks`]).
//!
//! At a corner with turning angle φ the arc of radius r leaves the incoming segment and joins
//! the outgoing one at the tangent distance `r tan(|φ|/2)` from the corner; both segments must
//! have room for it (the tangent distances of a segment's two corners together at most its
//! length).

use super::curve::{crosses_itself, Curve, CurveError, CurveFrame};

/// One smooth piece: a line or a circular arc, by arc length from its start.
#[derive(Debug, Clone, Copy)]
enum Piece {
    Line {
        start: [f64; 2],
        dir: [f64; 2],
    },
    Arc {
        center: [f64; 2],
        radius: f64,
        /// Angle of the start point about the centre.
        angle0: f64,
        /// +1 turning left (counter-clockwise), −1 right.
        turn: f64,
    },
}

impl Piece {
    fn frame(&self, u: f64) -> CurveFrame {
        match *self {
            Piece::Line { start, dir } => CurveFrame {
                point: [start[0] + u * dir[0], start[1] + u * dir[1]],
                tangent: dir,
                kappa: 0.0,
                dkappa: 0.0,
            },
            Piece::Arc {
                center,
                radius,
                angle0,
                turn,
            } => {
                let (sin, cos) = (angle0 + turn * u / radius).sin_cos();
                CurveFrame {
                    point: [center[0] + radius * cos, center[1] + radius * sin],
                    tangent: [-turn * sin, turn * cos],
                    kappa: turn / radius,
                    dkappa: 0.0,
                }
            }
        }
    }

    fn kappa(&self) -> f64 {
        match *self {
            Piece::Line { .. } => 0.0,
            Piece::Arc { radius, turn, .. } => turn / radius,
        }
    }
}

/// Straight segments through `points` with each corner rounded by an arc of `blend_radius`;
/// open (from the first point to the last) or closed (the last point joined to the first; the
/// curve starts where the arc of the first point's corner ends).
#[derive(Debug, Clone)]
pub struct BlendedPolyline {
    /// The pieces and the arc length where each starts.
    pieces: Vec<Piece>,
    starts: Vec<f64>,
    length: f64,
    closed: bool,
    radius: f64,
    corners: usize,
}

/// Turning angles above this (a segment doubling back on the previous one) have no blend.
const MAX_TURN: f64 = std::f64::consts::PI - 1e-6;

impl BlendedPolyline {
    /// Straight segments through `points` (m) with each corner rounded by an arc of
    /// `blend_radius` (m); closed if `closed`. A corner without room for its arc is an error naming it.
    pub fn new(points: &[[f64; 2]], blend_radius: f64, closed: bool) -> Result<Self, CurveError> {
        let pts = super::curve::checked_points(points, closed)?;
        if !(blend_radius.is_finite() && blend_radius > 0.0) {
            return Err(CurveError::BadRadius {
                radius: blend_radius,
            });
        }
        let m = pts.len();
        let segs = if closed { m } else { m - 1 };
        // Segment k runs from point k to point k + 1 (mod m when closed).
        let seg = |k: usize| {
            let (a, b) = (pts[k], pts[(k + 1) % m]);
            let l = (b[0] - a[0]).hypot(b[1] - a[1]);
            (a, [(b[0] - a[0]) / l, (b[1] - a[1]) / l], l)
        };
        // Corner at point i joins segment i − 1 and segment i: its signed turn and tangent
        // distance (0 at the open ends and where the segments are collinear).
        let mut turn = vec![0.0; m];
        let mut tangent = vec![0.0; m];
        for i in 0..m {
            if !closed && (i == 0 || i == m - 1) {
                continue;
            }
            let (_, d_in, _) = seg((i + m - 1) % m);
            let (_, d_out, _) = seg(i);
            let cross = d_in[0] * d_out[1] - d_in[1] * d_out[0];
            let dot = d_in[0] * d_out[0] + d_in[1] * d_out[1];
            let phi = cross.atan2(dot);
            if phi.abs() > MAX_TURN {
                return Err(CurveError::Reverses {
                    index: i,
                    x: pts[i][0],
                    y: pts[i][1],
                });
            }
            turn[i] = phi;
            tangent[i] = blend_radius * (0.5 * phi.abs()).tan();
        }
        // Each segment must hold the tangent distances of both its corners.
        for i in 0..m {
            if tangent[i] == 0.0 {
                continue;
            }
            let (prev, next) = ((i + m - 1) % m, (i + 1) % m);
            let room_in = seg(prev).2 - tangent[prev];
            let room_out = seg(i).2 - tangent[next];
            if tangent[i] > room_in.min(room_out) * (1.0 + 1e-12) {
                // One radius blends every corner, and the tangent distances scale with it: the
                // largest that fits is the smallest, over the segments, of the radius that
                // makes its two corners' tangents fill it (a neighbour's tight turn can leave
                // no room at this corner for any radius of its own).
                let fits = (0..segs)
                    .map(|j| {
                        let both = tangent[j] + tangent[(j + 1) % m];
                        if both > 0.0 {
                            blend_radius * seg(j).2 / both
                        } else {
                            f64::INFINITY
                        }
                    })
                    .fold(f64::INFINITY, f64::min);
                return Err(CurveError::BlendTooLarge {
                    index: i,
                    x: pts[i][0],
                    y: pts[i][1],
                    radius: blend_radius,
                    fits,
                });
            }
        }
        let mut pieces = Vec::with_capacity(2 * m);
        let mut starts = Vec::with_capacity(2 * m);
        let mut acc = 0.0;
        let mut push = |piece: Piece, len: f64| {
            if len > 1e-15 {
                pieces.push(piece);
                starts.push(acc);
                acc += len;
            }
        };
        for k in 0..segs {
            let (a, dir, l) = seg(k);
            let (t0, t1) = (tangent[k], tangent[(k + 1) % m]);
            push(
                Piece::Line {
                    start: [a[0] + t0 * dir[0], a[1] + t0 * dir[1]],
                    dir,
                },
                l - t0 - t1,
            );
            // The arc of the corner at the segment's end.
            let c = (k + 1) % m;
            if tangent[c] > 0.0 {
                let phi = turn[c];
                let sign = phi.signum();
                let from = [pts[c][0] - t1 * dir[0], pts[c][1] - t1 * dir[1]];
                // The centre is on the inner side, r along the left normal (left turn) or the
                // right normal.
                let center = [
                    from[0] - sign * blend_radius * dir[1],
                    from[1] + sign * blend_radius * dir[0],
                ];
                push(
                    Piece::Arc {
                        center,
                        radius: blend_radius,
                        angle0: (from[1] - center[1]).atan2(from[0] - center[0]),
                        turn: sign,
                    },
                    blend_radius * phi.abs(),
                );
            }
        }
        let curve = BlendedPolyline {
            pieces,
            starts,
            length: acc,
            closed,
            radius: blend_radius,
            corners: m,
        };
        if closed {
            let count = 64 * m;
            let sampled: Vec<[f64; 2]> = (0..count)
                .map(|k| curve.frame_at(curve.length * k as f64 / count as f64).point)
                .collect();
            if let Some([x, y]) = crosses_itself(&sampled) {
                return Err(CurveError::SelfIntersecting { x, y });
            }
        }
        Ok(curve)
    }

    fn piece_at(&self, s: f64) -> usize {
        self.starts.partition_point(|v| *v <= s).saturating_sub(1)
    }
}

impl Curve for BlendedPolyline {
    fn length(&self) -> f64 {
        self.length
    }
    fn closed(&self) -> bool {
        self.closed
    }
    fn frame_at(&self, s: f64) -> CurveFrame {
        let k = self.piece_at(s);
        self.pieces[k].frame(s - self.starts[k])
    }
    fn breaks(&self) -> Vec<f64> {
        let n = self.pieces.len();
        let mut out = Vec::with_capacity(n);
        for k in 0..n {
            let before = if k > 0 {
                Some(self.pieces[k - 1])
            } else if self.closed {
                Some(self.pieces[n - 1])
            } else {
                None
            };
            if before.is_some_and(|b| b.kappa() != self.pieces[k].kappa()) {
                out.push(self.starts[k]);
            }
        }
        out
    }
    fn describe(&self) -> String {
        format!(
            "{} polyline through {} points, blend radius {} m",
            if self.closed { "closed" } else { "open" },
            self.corners,
            self.radius
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square() -> BlendedPolyline {
        BlendedPolyline::new(
            &[[0.0, 0.0], [0.2, 0.0], [0.2, 0.2], [0.0, 0.2]],
            0.05,
            true,
        )
        .unwrap()
    }

    #[test]
    fn a_blended_square_has_the_length_of_its_lines_and_arcs() {
        let c = square();
        // Four lines of 0.2 − 2·0.05 and four quarter circles of radius 0.05.
        let want = 4.0 * 0.1 + std::f64::consts::TAU * 0.05;
        assert!((c.length() - want).abs() < 1e-14, "{}", c.length());
        assert_eq!(c.breaks().len(), 8);
        assert_eq!(c.breaks()[0], 0.0);
    }

    #[test]
    fn the_curve_is_continuous_with_its_tangent_across_every_break() {
        for c in [
            square(),
            BlendedPolyline::new(
                &[[0.0, 0.0], [0.1, 0.0], [0.1, 0.1], [0.3, 0.05]],
                0.02,
                false,
            )
            .unwrap(),
        ] {
            for b in c.breaks() {
                let (l, r) = (c.frame(b.next_down()), c.frame(b));
                for d in 0..2 {
                    assert!((l.point[d] - r.point[d]).abs() < 1e-14, "point at {b}");
                    assert!(
                        (l.tangent[d] - r.tangent[d]).abs() < 1e-12,
                        "tangent at {b}"
                    );
                }
                assert!(l.kappa != r.kappa, "κ jumps at {b}");
            }
        }
    }

    #[test]
    fn a_blend_that_does_not_fit_names_its_corner() {
        let e =
            BlendedPolyline::new(&[[0.0, 0.0], [0.1, 0.0], [0.1, 0.01]], 0.02, false).unwrap_err();
        match e {
            CurveError::BlendTooLarge { index, fits, .. } => {
                assert_eq!(index, 1);
                assert!((fits - 0.01).abs() < 1e-12, "{fits}");
            }
            other => panic!("{other}"),
        }
        // Two right angles share a 20 mm segment: each holds 10 mm of it, so 10 mm fits every
        // corner (not the 5 mm that 15 mm at the other corner would leave this one).
        let e = BlendedPolyline::new(
            &[[0.0, 0.0], [0.1, 0.0], [0.1, 0.02], [0.0, 0.02]],
            0.015,
            false,
        )
        .unwrap_err();
        match e {
            CurveError::BlendTooLarge { index, fits, .. } => {
                assert_eq!(index, 1);
                assert!((fits - 0.01).abs() < 1e-12, "{fits}");
                assert!(BlendedPolyline::new(
                    &[[0.0, 0.0], [0.1, 0.0], [0.1, 0.02], [0.0, 0.02]],
                    fits,
                    false
                )
                .is_ok());
            }
            other => panic!("{other}"),
        }
        assert!(matches!(
            BlendedPolyline::new(&[[0.0, 0.0], [0.1, 0.0], [0.0, 0.0]], 0.01, false),
            Err(CurveError::Reverses { index: 1, .. })
        ));
    }
}

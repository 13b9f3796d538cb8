//! Planar C² curves for the tube map ([`super::TubeMap`]): a curve by arc length, and the
//! curves users write (cubic splines through points, ellipses), reparametrised by arc length.
//!
//! A curve given in any parameter σ (`c(σ)`, `c′`, `c″`, `c‴`) is turned into one by arc
//! length `s` with a table of `s(σ)` (Gauss–Legendre quadrature of `|c′|` on sub-intervals)
//! inverted by Newton's method. Geometry in σ (method §8, planar tube coordinates):
//! `t = c′/|c′|`, `κ = (c′ × c″)/|c′|³`,
//! `dκ/ds = ((c′ × c‴)/|c′|³ − 3 (c′ × c″)(c′ · c″)/|c′|⁵) / |c′|`.

/// A curve point by arc length: position, unit tangent, signed curvature (κ > 0 turning left)
/// and its derivative along the curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurveFrame {
    pub point: [f64; 2],
    pub tangent: [f64; 2],
    /// 1/m.
    pub kappa: f64,
    /// dκ/ds, 1/m².
    pub dkappa: f64,
}

impl CurveFrame {
    /// The left normal `n` (t turned by +90°).
    pub fn normal(&self) -> [f64; 2] {
        [-self.tangent[1], self.tangent[0]]
    }
}

/// A planar curve by arc length `s ∈ [0, length]`; a closed curve is periodic in s.
pub trait Curve: Send + Sync + std::fmt::Debug {
    /// Length, m.
    fn length(&self) -> f64;
    /// Whether the curve closes on itself (C² across the seam).
    fn closed(&self) -> bool;
    /// The frame at arc length `s` (in [0, length]; closed curves take any s).
    fn frame_at(&self, s: f64) -> CurveFrame;
    /// A short description for tables.
    fn describe(&self) -> String;

    /// The arc lengths in `[0, length)` where the curvature jumps (the curve is only C¹
    /// there); a closed curve lists 0 if its seam is such a point. Empty for C² curves.
    fn breaks(&self) -> Vec<f64> {
        Vec::new()
    }

    /// The arc lengths in `[0, length)` where the curve is C² but the derivative of its
    /// curvature jumps (a cubic spline's knots); a closed curve lists 0 if its seam is such a
    /// point. Empty for curves smooth beyond C².
    fn knots(&self) -> Vec<f64> {
        Vec::new()
    }

    /// The frame at any s: a closed curve wraps; an open one continues along its end
    /// tangents as straight lines (so the tube map is defined past the ends).
    fn frame(&self, s: f64) -> CurveFrame {
        beyond_ends(
            s,
            self.length(),
            self.closed(),
            |s| self.frame_at(s),
            |f, past| CurveFrame {
                point: [
                    f.point[0] + past * f.tangent[0],
                    f.point[1] + past * f.tangent[1],
                ],
                tangent: f.tangent,
                kappa: 0.0,
                dkappa: 0.0,
            },
        )
    }
}

/// The frame of a curve of length `length` at any s, for the 2-D and the 3-D curves: a closed
/// curve wraps (`frame_at(s mod length)`); an open one continues along its end tangents,
/// `straight(frame at the end, distance past it)` (negative before the start).
pub(crate) fn beyond_ends<F>(
    s: f64,
    length: f64,
    closed: bool,
    frame_at: impl Fn(f64) -> F,
    straight: impl FnOnce(F, f64) -> F,
) -> F {
    let l = length;
    if closed {
        return frame_at(s.rem_euclid(l));
    }
    let (end, past) = if s < 0.0 {
        (0.0, s)
    } else if s > l {
        (l, s - l)
    } else {
        return frame_at(s);
    };
    straight(frame_at(end), past)
}

/// A curve in a parameter σ (from the first to the last break), smooth on each piece:
/// `derivatives(σ)` gives `[c, c′, c″, c‴]`. `breaks` are the ends of its smooth pieces.
pub trait ParamCurve: Send + Sync + std::fmt::Debug {
    /// The ends of the smooth pieces in σ, ascending (the first and the last are the curve's ends).
    fn breaks(&self) -> &[f64];
    /// Whether `c‴` jumps at the interior breaks (a cubic spline's knots) rather than the
    /// breaks only cutting a smooth curve into pieces for the arc-length table.
    fn knotted(&self) -> bool {
        false
    }
    /// `[c, c′, c″, c‴]` at σ (derivatives in σ).
    fn derivatives(&self, sigma: f64) -> [[f64; 2]; 4];
    /// Whether the curve is closed (periodic in σ).
    fn closed(&self) -> bool;
    /// A short description for tables.
    fn describe(&self) -> String;
}

/// Gauss–Legendre nodes and weights on [−1, 1], 8 points.
const GL_X: [f64; 8] = [
    -0.960_289_856_497_536_3,
    -0.796_666_477_413_626_7,
    -0.525_532_409_916_329,
    -0.183_434_642_495_649_8,
    0.183_434_642_495_649_8,
    0.525_532_409_916_329,
    0.796_666_477_413_626_7,
    0.960_289_856_497_536_3,
];
const GL_W: [f64; 8] = [
    0.101_228_536_290_376_26,
    0.222_381_034_453_374_47,
    0.313_706_645_877_887_3,
    0.362_683_783_378_362,
    0.362_683_783_378_362,
    0.313_706_645_877_887_3,
    0.222_381_034_453_374_47,
    0.101_228_536_290_376_26,
];

/// Sub-intervals of the arc-length table per smooth piece: fine enough (h κ below 0.03 on the
/// shipped spline contour) that the quintic inverse is exact to rounding.
const SUBDIVISIONS: usize = 128;

/// The table of arc length `s(σ)` of a curve given by its speed `w = |c′(σ)|` and the rate
/// `dw/dσ`: nodes at [`SUBDIVISIONS`] sub-intervals of each smooth piece, the arc length by
/// Gauss–Legendre quadrature. Its inverse σ(s) is the quintic Hermite interpolant of σ,
/// `dσ/ds = 1/w` and `d²σ/ds² = −(dw/dσ)/w³` at the nodes: an error of order h⁶ on each
/// sub-interval (below 1e-15 m on the shipped curves, against Newton's method on the exact
/// arc length: see the tests), with no iteration on the hot path.
#[derive(Debug, Clone)]
pub(crate) struct ArcTable {
    /// σ at the table's nodes, the arc length there, dσ/ds and d²σ/ds² there.
    pub(crate) sigma: Vec<f64>,
    pub(crate) arc: Vec<f64>,
    dsigma: Vec<f64>,
    ddsigma: Vec<f64>,
}

impl ArcTable {
    /// `speed(σ) = (w, dw/dσ)`.
    pub(crate) fn new(breaks: &[f64], speed: impl Fn(f64) -> (f64, f64)) -> Self {
        let mut sigma = vec![breaks[0]];
        let mut arc = vec![0.0];
        for w in breaks.windows(2) {
            for k in 1..=SUBDIVISIONS {
                let s1 = w[0] + (w[1] - w[0]) * k as f64 / SUBDIVISIONS as f64;
                let s0 = *sigma.last().unwrap();
                let l = *arc.last().unwrap() + integrate(|x| speed(x).0, s0, s1);
                sigma.push(s1);
                arc.push(l);
            }
        }
        let (mut dsigma, mut ddsigma) = (Vec::new(), Vec::new());
        for x in &sigma {
            let (w, dw) = speed(*x);
            let w = w.max(f64::MIN_POSITIVE);
            dsigma.push(1.0 / w);
            ddsigma.push(-dw / (w * w * w));
        }
        ArcTable {
            sigma,
            arc,
            dsigma,
            ddsigma,
        }
    }

    pub(crate) fn length(&self) -> f64 {
        *self.arc.last().unwrap()
    }

    /// The arc lengths in `[0, length)` of the breaks the table was built on (its pieces'
    /// starts): 0 only where `closed` (the seam), then every interior one.
    pub(crate) fn piece_starts(&self, closed: bool) -> Vec<f64> {
        let last = self.arc.len() - 1;
        (0..last)
            .step_by(SUBDIVISIONS)
            .filter(|&j| j > 0 || closed)
            .map(|j| self.arc[j])
            .collect()
    }

    /// The table interval holding arc length s (clamped to the ends).
    pub(crate) fn interval(&self, s: f64) -> usize {
        let last = self.arc.len() - 2;
        match self.arc.binary_search_by(|a| a.total_cmp(&s)) {
            Ok(j) => j.min(last),
            Err(0) => 0,
            Err(j) => (j - 1).min(last),
        }
    }

    /// The parameter σ at arc length s ∈ [0, length] (clamped).
    pub(crate) fn sigma_at(&self, s: f64) -> f64 {
        let j = self.interval(s);
        let (a0, a1) = (self.arc[j], self.arc[j + 1]);
        let h = a1 - a0;
        let t = ((s - a0) / h).clamp(0.0, 1.0);
        let (t2, t3) = (t * t, t * t * t);
        let (t4, t5) = (t3 * t, t3 * t2);
        let h0 = 1.0 - 10.0 * t3 + 15.0 * t4 - 6.0 * t5;
        let h1 = t - 6.0 * t3 + 8.0 * t4 - 3.0 * t5;
        let h2 = 0.5 * (t2 - 3.0 * t3 + 3.0 * t4 - t5);
        let h3 = 0.5 * (t3 - 2.0 * t4 + t5);
        let h4 = -4.0 * t3 + 7.0 * t4 - 3.0 * t5;
        let h5 = 10.0 * t3 - 15.0 * t4 + 6.0 * t5;
        h0 * self.sigma[j]
            + h5 * self.sigma[j + 1]
            + h * (h1 * self.dsigma[j] + h4 * self.dsigma[j + 1])
            + h * h * (h2 * self.ddsigma[j] + h3 * self.ddsigma[j + 1])
    }

    /// σ at arc length s by Newton's method on the exact arc length (the reference for
    /// [`ArcTable::sigma_at`]).
    #[cfg(test)]
    pub(crate) fn sigma_exact(&self, s: f64, speed: impl Fn(f64) -> f64) -> f64 {
        let j = self.interval(s);
        let (s0, s1) = (self.sigma[j], self.sigma[j + 1]);
        let mut x = self.sigma_at(s);
        for _ in 0..20 {
            let f = self.arc[j] + integrate(&speed, s0, x) - s;
            let step = f / speed(x).max(f64::MIN_POSITIVE);
            x = (x - step).clamp(s0, s1);
            if step.abs() <= 1e-16 * (1.0 + x.abs()) {
                break;
            }
        }
        x
    }
}

/// `∫ f` over [a, b] by 8-point Gauss–Legendre.
pub(crate) fn integrate(f: impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    let (m, h) = (0.5 * (a + b), 0.5 * (b - a));
    let mut acc = 0.0;
    for k in 0..8 {
        acc += GL_W[k] * f(m + h * GL_X[k]);
    }
    acc * h
}

/// A [`ParamCurve`] by arc length.
#[derive(Debug)]
pub struct ArcLength<P: ParamCurve> {
    curve: P,
    table: ArcTable,
}

impl<P: ParamCurve> ArcLength<P> {
    /// The curve by arc length, through its table of `s(σ)`.
    pub fn new(curve: P) -> Self {
        let table = ArcTable::new(curve.breaks(), |x| {
            let d = curve.derivatives(x);
            let w = d[1][0].hypot(d[1][1]);
            (w, (d[1][0] * d[2][0] + d[1][1] * d[2][1]) / w)
        });
        ArcLength { curve, table }
    }

    /// The parameter σ at arc length s ∈ [0, length].
    fn sigma_at(&self, s: f64) -> f64 {
        self.table.sigma_at(s)
    }

    /// The curve in its own parameter.
    pub fn inner(&self) -> &P {
        &self.curve
    }
}

#[cfg(test)]
fn speed<P: ParamCurve>(c: &P, sigma: f64) -> f64 {
    let d = c.derivatives(sigma)[1];
    d[0].hypot(d[1])
}

impl<P: ParamCurve> Curve for ArcLength<P> {
    fn length(&self) -> f64 {
        self.table.length()
    }
    fn closed(&self) -> bool {
        self.curve.closed()
    }
    fn frame_at(&self, s: f64) -> CurveFrame {
        let sigma = self.sigma_at(s);
        let [c, v, a, j] = self.curve.derivatives(sigma);
        let w = v[0].hypot(v[1]);
        let cross = |p: [f64; 2], q: [f64; 2]| p[0] * q[1] - p[1] * q[0];
        let va = cross(v, a);
        let vj = cross(v, j);
        let dot = v[0] * a[0] + v[1] * a[1];
        let w3 = w * w * w;
        CurveFrame {
            point: c,
            tangent: [v[0] / w, v[1] / w],
            kappa: va / w3,
            dkappa: (vj / w3 - 3.0 * va * dot / (w3 * w * w)) / w,
        }
    }
    fn describe(&self) -> String {
        self.curve.describe()
    }
    fn knots(&self) -> Vec<f64> {
        if self.curve.knotted() {
            self.table.piece_starts(self.curve.closed())
        } else {
            Vec::new()
        }
    }
}

/// A circle of radius `r` by arc length, exactly (for cross-checks of the tube map).
#[derive(Debug, Clone)]
pub struct ArcCircle {
    pub center: [f64; 2],
    pub radius: f64,
    pub start_angle: f64,
    /// +1 counter-clockwise, −1 clockwise.
    pub direction: f64,
}

impl Curve for ArcCircle {
    fn length(&self) -> f64 {
        std::f64::consts::TAU * self.radius
    }
    fn closed(&self) -> bool {
        true
    }
    fn frame_at(&self, s: f64) -> CurveFrame {
        let a = self.start_angle + self.direction * s / self.radius;
        let (sin, cos) = a.sin_cos();
        CurveFrame {
            point: [
                self.center[0] + self.radius * cos,
                self.center[1] + self.radius * sin,
            ],
            tangent: [-self.direction * sin, self.direction * cos],
            kappa: self.direction / self.radius,
            dkappa: 0.0,
        }
    }
    fn describe(&self) -> String {
        format!(
            "circle (tube) centre ({}, {}) m, radius {} m",
            self.center[0], self.center[1], self.radius
        )
    }
}

/// An ellipse `c(σ) = centre + R(rotation) [a cos σ, b sin σ]`, σ from `start_angle`,
/// counter-clockwise or clockwise.
#[derive(Debug, Clone)]
pub struct Ellipse {
    pub center: [f64; 2],
    pub semi_axes: [f64; 2],
    pub rotation: f64,
    pub start_angle: f64,
    pub direction: f64,
    breaks: Vec<f64>,
}

impl Ellipse {
    /// The ellipse of `center`, `semi_axes = [a, b]` (m) turned by `rotation` (rad), from
    /// `start_angle` (rad), counter-clockwise if `ccw`.
    pub fn new(
        center: [f64; 2],
        semi_axes: [f64; 2],
        rotation: f64,
        start_angle: f64,
        ccw: bool,
    ) -> Self {
        let pieces = 16;
        Ellipse {
            center,
            semi_axes,
            rotation,
            start_angle,
            direction: if ccw { 1.0 } else { -1.0 },
            breaks: (0..=pieces)
                .map(|k| std::f64::consts::TAU * k as f64 / pieces as f64)
                .collect(),
        }
    }
}

impl ParamCurve for Ellipse {
    fn breaks(&self) -> &[f64] {
        &self.breaks
    }
    fn derivatives(&self, sigma: f64) -> [[f64; 2]; 4] {
        let d = self.direction;
        let (sin, cos) = (self.start_angle + d * sigma).sin_cos();
        let (a, b) = (self.semi_axes[0], self.semi_axes[1]);
        let (rs, rc) = self.rotation.sin_cos();
        let rot = |x: f64, y: f64| [rc * x - rs * y, rs * x + rc * y];
        let p = rot(a * cos, b * sin);
        let v = rot(-a * sin * d, b * cos * d);
        let acc = rot(-a * cos, -b * sin);
        let j = rot(a * sin * d, -b * cos * d);
        [[self.center[0] + p[0], self.center[1] + p[1]], v, acc, j]
    }
    fn closed(&self) -> bool {
        true
    }
    fn describe(&self) -> String {
        format!(
            "ellipse centre ({}, {}) m, semi-axes {} × {} m",
            self.center[0], self.center[1], self.semi_axes[0], self.semi_axes[1]
        )
    }
}

/// Why points do not make a curve.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CurveError {
    #[error("needs at least {need} points ({got} given)")]
    TooFew { need: usize, got: usize },
    #[error("point {index} {} is not finite", show_point(.point))]
    NotFinite { index: usize, point: Vec<f64> },
    #[error("point {index} repeats point {} ({x}, {y})", .index - 1)]
    Repeated { index: usize, x: f64, y: f64 },
    #[error("the spline doubles back on itself near ({x:.4}, {y:.4}{}): a cusp, where the path has no normal direction; move the point, or use a polyline with blends", .z.map_or(String::new(), |z| format!(", {z:.4}")))]
    Cusp { x: f64, y: f64, z: Option<f64> },
    #[error("the closed curve crosses itself near ({x:.4}, {y:.4})")]
    SelfIntersecting { x: f64, y: f64 },
    #[error("the curve's tangent comes within 8° of every direction somewhere: no fixed reference for its normal frame")]
    NoNormalFrame,
    #[error("blend radius {radius} must be a positive number of metres")]
    BadRadius { radius: f64 },
    #[error("the path doubles back on itself at point {index} ({x}, {y}): no arc can blend it")]
    Reverses { index: usize, x: f64, y: f64 },
    #[error(
        "point {index} ({x}, {y}): its segments are too short for blend radius {radius} m (at most {fits:.6} m fits every corner)"
    )]
    BlendTooLarge {
        index: usize,
        x: f64,
        y: f64,
        radius: f64,
        fits: f64,
    },
}

/// A point as `(x, y)` or `(x, y, z)`, every coordinate shown.
fn show_point(p: &[f64]) -> String {
    let v: Vec<String> = p.iter().map(|x| x.to_string()).collect();
    format!("({})", v.join(", "))
}

/// A cubic spline through points in D dimensions, by chord length σ: the knots σ_k, the points
/// there (closed: the first point repeated last) and the second derivatives there, periodic
/// when closed and natural (zero) at the ends when open, coordinate by coordinate.
#[derive(Debug, Clone)]
pub(crate) struct SplineCoefficients<const D: usize> {
    pub(crate) knots: Vec<f64>,
    pub(crate) points: Vec<[f64; D]>,
    pub(crate) m: Vec<[f64; D]>,
    pub(crate) closed: bool,
}

/// Distance between two points (`hypot` in the plane).
fn distance<const D: usize>(a: &[f64; D], b: &[f64; D]) -> f64 {
    if D == 2 {
        (b[0] - a[0]).hypot(b[1] - a[1])
    } else {
        (0..D).map(|d| (b[d] - a[d]).powi(2)).sum::<f64>().sqrt()
    }
}

impl<const D: usize> SplineCoefficients<D> {
    /// The spline through `points`, checked by [`checked_points`].
    pub(crate) fn new(points: &[[f64; D]], closed: bool) -> Result<Self, CurveError> {
        let mut pts = checked_points(points, closed)?;
        if closed {
            pts.push(pts[0]);
        }
        let mut knots = vec![0.0];
        for w in pts.windows(2) {
            knots.push(knots.last().unwrap() + distance(&w[0], &w[1]));
        }
        let mut m = vec![[0.0; D]; pts.len()];
        for d in 0..D {
            let y: Vec<f64> = pts.iter().map(|p| p[d]).collect();
            let sol = if closed {
                periodic_second_derivatives(&knots, &y)
            } else {
                natural_second_derivatives(&knots, &y)
            };
            for (k, v) in sol.into_iter().enumerate() {
                m[k][d] = v;
            }
        }
        let spline = SplineCoefficients {
            knots,
            points: pts,
            m,
            closed,
        };
        spline.check_no_cusp()?;
        Ok(spline)
    }

    /// A spline whose points double back (`A, B, A`) has a cusp: its tangent vanishes or
    /// turns round within a tiny arc, where no normal direction (and no tube about the curve)
    /// exists. Refused where, on a sampling of 64 per segment, the tangent turns by more than
    /// 90° from one sample to the next or its speed falls below 1e-6 of the chord's.
    fn check_no_cusp(&self) -> Result<(), CurveError> {
        let per = 64;
        let segments = self.knots.len() - 1;
        let total = *self.knots.last().unwrap();
        let mut prev: Option<[f64; D]> = None;
        for k in 0..=per * segments {
            let sigma = total * k as f64 / (per * segments) as f64;
            let [c, v, _, _] = self.derivatives(sigma);
            let speed = v.iter().map(|x| x * x).sum::<f64>().sqrt();
            let turned =
                prev.is_some_and(|p| p.iter().zip(&v).map(|(a, b)| a * b).sum::<f64>() < 0.0);
            if speed < 1e-6 || turned {
                return Err(CurveError::Cusp {
                    x: c[0],
                    y: c[1],
                    z: if D > 2 { Some(c[2]) } else { None },
                });
            }
            prev = Some(v);
        }
        Ok(())
    }

    /// `[c, c′, c″, c‴]` at σ.
    pub(crate) fn derivatives(&self, sigma: f64) -> [[f64; D]; 4] {
        let last = self.knots.len() - 2;
        let k = match self.knots.binary_search_by(|v| v.total_cmp(&sigma)) {
            Ok(k) => k.min(last),
            Err(k) => k.saturating_sub(1).min(last),
        };
        let (t0, t1) = (self.knots[k], self.knots[k + 1]);
        let h = t1 - t0;
        let (u, w) = (t1 - sigma, sigma - t0);
        let mut out = [[0.0; D]; 4];
        for d in 0..D {
            let (m0, m1) = (self.m[k][d], self.m[k + 1][d]);
            let (y0, y1) = (self.points[k][d], self.points[k + 1][d]);
            let (c0, c1) = (y0 / h - m0 * h / 6.0, y1 / h - m1 * h / 6.0);
            out[0][d] = m0 * u * u * u / (6.0 * h) + m1 * w * w * w / (6.0 * h) + c0 * u + c1 * w;
            out[1][d] = -m0 * u * u / (2.0 * h) + m1 * w * w / (2.0 * h) - c0 + c1;
            out[2][d] = m0 * u / h + m1 * w / h;
            out[3][d] = (m1 - m0) / h;
        }
        out
    }

    /// The number of distinct points.
    pub(crate) fn count(&self) -> usize {
        self.points.len() - self.closed as usize
    }
}

/// The cubic spline through points, parametrised by chord length: periodic when closed,
/// with natural ends (zero second derivative) when open — the curve of
/// `scipy.interpolate.CubicSpline(chord, points, bc_type="periodic" | "natural")`.
#[derive(Debug, Clone)]
pub struct CubicSpline(SplineCoefficients<2>);

impl CubicSpline {
    /// The cubic spline through `points` (m) by chord length: periodic if `closed`, natural ends
    /// otherwise. Bad points are an error naming them.
    pub fn new(points: &[[f64; 2]], closed: bool) -> Result<Self, CurveError> {
        let spline = CubicSpline(SplineCoefficients::new(points, closed)?);
        if closed {
            spline.check_simple()?;
        }
        Ok(spline)
    }

    /// A closed curve must not cross itself (a fine sampling, [`crosses_itself`]).
    fn check_simple(&self) -> Result<(), CurveError> {
        let per = 16;
        let total = *self.0.knots.last().unwrap();
        let count = per * (self.0.knots.len() - 1);
        let pts: Vec<[f64; 2]> = (0..count)
            .map(|k| self.derivatives(total * k as f64 / count as f64)[0])
            .collect();
        match crosses_itself(&pts) {
            Some([x, y]) => Err(CurveError::SelfIntersecting { x, y }),
            None => Ok(()),
        }
    }
}

/// Points for a curve through them: finite, at least 2 (open) or 3 (closed), no point
/// repeating the one before. A closed curve's last point may repeat its first (dropped).
pub(crate) fn checked_points<const D: usize>(
    points: &[[f64; D]],
    closed: bool,
) -> Result<Vec<[f64; D]>, CurveError> {
    let mut pts = points.to_vec();
    for (index, p) in pts.iter().enumerate() {
        if !p.iter().all(|v| v.is_finite()) {
            return Err(CurveError::NotFinite {
                index,
                point: p.to_vec(),
            });
        }
    }
    if closed && pts.len() > 1 && pts.first() == pts.last() {
        pts.pop();
    }
    let need = if closed { 3 } else { 2 };
    if pts.len() < need {
        return Err(CurveError::TooFew {
            need,
            got: pts.len(),
        });
    }
    for index in 1..pts.len() {
        let (a, b) = (pts[index - 1], pts[index]);
        if distance(&a, &b) <= 1e-9 {
            return Err(CurveError::Repeated {
                index,
                x: b[0],
                y: b[1],
            });
        }
    }
    Ok(pts)
}

/// Where the closed polygon through `pts` crosses itself (segment `i` from `pts[i]` to
/// `pts[i + 1]`, the last back to the first; neighbours are not tested), if it does: `pts[i]`
/// of the lowest `i` whose segment crosses a later one — the answer of testing every pair in
/// order. About linear in the number of segments for a sampled curve: the segments are binned
/// on a uniform grid of cells about the mean segment's size (each in every cell its bounding
/// box touches), and only segments that share a cell are tested (two segments that cross share
/// the cell of their crossing point).
pub(crate) fn crosses_itself(pts: &[[f64; 2]]) -> Option<[f64; 2]> {
    let count = pts.len();
    if count < 4 {
        return None;
    }
    let seg = |i: usize| (pts[i], pts[(i + 1) % count]);
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let crossing = |i: usize, j: usize| {
        let ((p1, p2), (q1, q2)) = (seg(i), seg(j));
        let d1 = cross(q1, q2, p1);
        let d2 = cross(q1, q2, p2);
        let d3 = cross(p1, p2, q1);
        let d4 = cross(p1, p2, q2);
        d1 * d2 < 0.0 && d3 * d4 < 0.0
    };
    let neighbours = |i: usize, j: usize| {
        let (i, j) = (i.min(j), i.max(j));
        j == i || j == i + 1 || (i == 0 && j == count - 1)
    };
    // The grid: square cells over the bounding box, about one per segment.
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in pts {
        for d in 0..2 {
            lo[d] = lo[d].min(p[d]);
            hi[d] = hi[d].max(p[d]);
        }
    }
    let span = [(hi[0] - lo[0]).max(1e-300), (hi[1] - lo[1]).max(1e-300)];
    // Cells about as large as the mean segment, doubled while the segments' bounding boxes
    // would fill more than 16 cells per segment (a few long segments among short ones).
    let mean = (0..count)
        .map(|i| {
            let (a, b) = seg(i);
            (b[0] - a[0]).abs().max((b[1] - a[1]).abs())
        })
        .sum::<f64>()
        / count as f64;
    let mut cell = mean.max(span[0].max(span[1]) / count as f64);
    let cells_of = |cell: f64| -> [usize; 2] {
        [
            ((span[0] / cell).ceil() as usize).clamp(1, count),
            ((span[1] / cell).ceil() as usize).clamp(1, count),
        ]
    };
    let touched = |dims: [usize; 2]| -> usize {
        let at =
            |v: f64, d: usize| (((v - lo[d]) / span[d] * dims[d] as f64) as usize).min(dims[d] - 1);
        (0..count)
            .map(|i| {
                let (a, b) = seg(i);
                let nx = at(a[0].max(b[0]), 0) - at(a[0].min(b[0]), 0) + 1;
                let ny = at(a[1].max(b[1]), 1) - at(a[1].min(b[1]), 1) + 1;
                nx.saturating_mul(ny)
            })
            .fold(0usize, usize::saturating_add)
    };
    let mut dims = cells_of(cell);
    while dims != [1, 1] && touched(dims) > 16 * count {
        cell *= 2.0;
        dims = cells_of(cell);
    }
    let index =
        |v: f64, d: usize| (((v - lo[d]) / span[d] * dims[d] as f64) as usize).min(dims[d] - 1);
    // Each segment in every cell its bounding box touches (a long segment in several).
    let mut entries: Vec<(usize, usize)> = Vec::with_capacity(2 * count);
    for i in 0..count {
        let (a, b) = seg(i);
        let (x0, x1) = (index(a[0].min(b[0]), 0), index(a[0].max(b[0]), 0));
        let (y0, y1) = (index(a[1].min(b[1]), 1), index(a[1].max(b[1]), 1));
        for y in y0..=y1 {
            for x in x0..=x1 {
                entries.push((y * dims[0] + x, i));
            }
        }
    }
    entries.sort_unstable();
    let mut first: Option<usize> = None;
    let mut start = 0;
    while start < entries.len() {
        let c = entries[start].0;
        let end = start + entries[start..].iter().take_while(|e| e.0 == c).count();
        let cell = &entries[start..end];
        for (a, &(_, i)) in cell.iter().enumerate() {
            if first.is_some_and(|f| i >= f) {
                break;
            }
            for &(_, j) in &cell[a + 1..] {
                if !neighbours(i, j) && crossing(i, j) {
                    first = Some(first.map_or(i, |f| f.min(i)));
                    break;
                }
            }
        }
        start = end;
    }
    first.map(|i| pts[i])
}

/// Natural end conditions: `M_0 = M_last = 0`, the tridiagonal system of the interior knots.
fn natural_second_derivatives(t: &[f64], y: &[f64]) -> Vec<f64> {
    let n = y.len();
    let mut m = vec![0.0; n];
    if n < 3 {
        return m;
    }
    let k = n - 2;
    let (mut a, mut b, mut c, mut d) = (vec![0.0; k], vec![0.0; k], vec![0.0; k], vec![0.0; k]);
    for i in 1..n - 1 {
        let (h0, h1) = (t[i] - t[i - 1], t[i + 1] - t[i]);
        a[i - 1] = h0;
        b[i - 1] = 2.0 * (h0 + h1);
        c[i - 1] = h1;
        d[i - 1] = 6.0 * ((y[i + 1] - y[i]) / h1 - (y[i] - y[i - 1]) / h0);
    }
    let x = thomas(&a, &b, &c, &d);
    m[1..n - 1].copy_from_slice(&x);
    m
}

/// Periodic conditions (`y` closes: `y[last] = y[0]`): the cyclic tridiagonal system of the
/// knots 0..last−1 by Sherman–Morrison; `M_last = M_0`.
fn periodic_second_derivatives(t: &[f64], y: &[f64]) -> Vec<f64> {
    let n = y.len() - 1; // unknowns M_0..M_{n−1}
    let h = |i: usize| t[i + 1] - t[i]; // segment i, i in 0..n
    let (mut a, mut b, mut c, mut d) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    for i in 0..n {
        let im = (i + n - 1) % n;
        let (h0, h1) = (h(im), h(i));
        let yp = y[(i + 1) % n];
        let ym = y[im];
        a[i] = h0;
        b[i] = 2.0 * (h0 + h1);
        c[i] = h1;
        d[i] = 6.0 * ((yp - y[i]) / h1 - (y[i] - ym) / h0);
    }
    let mut m = if n == 2 {
        // Two unknowns, both neighbours the same knot: a 2 × 2 system.
        let (a00, a01, a10, a11) = (b[0], a[0] + c[0], a[1] + c[1], b[1]);
        let det = a00 * a11 - a01 * a10;
        vec![
            (d[0] * a11 - a01 * d[1]) / det,
            (a00 * d[1] - a10 * d[0]) / det,
        ]
    } else {
        // A = T + u vᵀ with the corners a[0] (row 0, col n−1) and c[n−1] (row n−1, col 0).
        let gamma = -b[0];
        let mut bb = b.clone();
        bb[0] -= gamma;
        bb[n - 1] -= c[n - 1] * a[0] / gamma;
        let (mut aa, mut cc) = (a.clone(), c.clone());
        aa[0] = 0.0;
        cc[n - 1] = 0.0;
        let x = thomas(&aa, &bb, &cc, &d);
        let mut u = vec![0.0; n];
        u[0] = gamma;
        u[n - 1] = c[n - 1];
        let z = thomas(&aa, &bb, &cc, &u);
        let v0 = 1.0;
        let vn = a[0] / gamma;
        let fact = (v0 * x[0] + vn * x[n - 1]) / (1.0 + v0 * z[0] + vn * z[n - 1]);
        x.iter().zip(&z).map(|(xi, zi)| xi - fact * zi).collect()
    };
    m.push(m[0]);
    m
}

/// Solves a tridiagonal system (sub-diagonal `a[i]` multiplies x[i−1], `c[i]` x[i+1]).
fn thomas(a: &[f64], b: &[f64], c: &[f64], d: &[f64]) -> Vec<f64> {
    let n = d.len();
    let mut cp = vec![0.0; n];
    let mut dp = vec![0.0; n];
    cp[0] = c[0] / b[0];
    dp[0] = d[0] / b[0];
    for i in 1..n {
        let den = b[i] - a[i] * cp[i - 1];
        cp[i] = c[i] / den;
        dp[i] = (d[i] - a[i] * dp[i - 1]) / den;
    }
    let mut x = vec![0.0; n];
    x[n - 1] = dp[n - 1];
    for i in (0..n - 1).rev() {
        x[i] = dp[i] - cp[i] * x[i + 1];
    }
    x
}

impl ParamCurve for CubicSpline {
    fn breaks(&self) -> &[f64] {
        &self.0.knots
    }
    fn knotted(&self) -> bool {
        true
    }
    fn derivatives(&self, sigma: f64) -> [[f64; 2]; 4] {
        self.0.derivatives(sigma)
    }
    fn closed(&self) -> bool {
        self.0.closed
    }
    fn describe(&self) -> String {
        format!(
            "{} spline through {} points",
            if self.0.closed { "closed" } else { "open" },
            self.0.count()
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn natural_spline_matches_a_hand_solution() {
        // Three points (0,0), (1,1), (2,0) at chord knots h0 = h1 = √2: the one interior
        // equation 2 (h0 + h1) M1 = 6 (Δ1 − Δ0) with the slopes Δ of y.
        let s = CubicSpline::new(&[[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]], false).unwrap();
        let h = 2f64.sqrt();
        let m1y = 6.0 * ((-1.0 / h) - (1.0 / h)) / (2.0 * (2.0 * h));
        assert!(
            (s.0.m[1][1] - m1y).abs() < 1e-12,
            "{} vs {m1y}",
            s.0.m[1][1]
        );
        assert_eq!(s.0.m[0], [0.0, 0.0]);
        // Interpolates its points.
        for (k, p) in [[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]].iter().enumerate() {
            let c = s.derivatives(s.0.knots[k])[0];
            assert!((c[0] - p[0]).abs() < 1e-12 && (c[1] - p[1]).abs() < 1e-12);
        }
    }

    #[test]
    fn periodic_spline_is_c2_across_the_seam_and_derivatives_match_differences() {
        let pts = [
            [0.1, 0.0],
            [0.05, 0.08],
            [-0.06, 0.07],
            [-0.1, -0.01],
            [-0.02, -0.06],
            [0.07, -0.07],
        ];
        let s = CubicSpline::new(&pts, true).unwrap();
        let end = *s.0.knots.last().unwrap();
        let (a, b) = (s.derivatives(0.0), s.derivatives(end));
        for k in 0..3 {
            for d in 0..2 {
                assert!((a[k][d] - b[k][d]).abs() < 1e-10, "derivative {k}");
            }
        }
        let h = 1e-6;
        for sigma in [0.013, 0.11, 0.3, 0.47] {
            let (p, m, c) = (
                s.derivatives(sigma + h),
                s.derivatives(sigma - h),
                s.derivatives(sigma),
            );
            for k in 0..3 {
                for d in 0..2 {
                    let fd = (p[k][d] - m[k][d]) / (2.0 * h);
                    assert!((fd - c[k + 1][d]).abs() < 1e-5 * (1.0 + fd.abs()), "k {k}");
                }
            }
        }
    }

    #[test]
    fn arc_length_reparametrisation_is_exact_on_an_ellipse_circle() {
        // An ellipse with equal axes is a circle: length 2πr, curvature 1/r, frames exact.
        let c = ArcLength::new(Ellipse::new([0.1, 0.2], [0.05, 0.05], 0.3, 0.0, true));
        let r = 0.05;
        assert!((c.length() - std::f64::consts::TAU * r).abs() < 1e-13);
        for k in 0..50 {
            let s = c.length() * k as f64 / 50.0;
            let f = c.frame_at(s);
            assert!((f.kappa - 1.0 / r).abs() < 1e-9, "κ {}", f.kappa);
            let a = s / r + 0.3;
            assert!((f.point[0] - (0.1 + r * a.cos())).abs() < 1e-12);
            assert!((f.point[1] - (0.2 + r * a.sin())).abs() < 1e-12);
        }
    }

    #[test]
    fn the_tabulated_inverse_of_the_arc_length_is_exact() {
        let spline = CubicSpline::new(
            &[
                [0.12, 0.40],
                [0.08, 0.49],
                [0.00, 0.47],
                [-0.08, 0.50],
                [-0.12, 0.41],
                [-0.07, 0.32],
                [0.00, 0.31],
                [0.07, 0.32],
            ],
            true,
        )
        .unwrap();
        let ellipse = Ellipse::new([0.0, 0.4], [0.12, 0.04], 0.4, 0.2, false);
        let mut worst = 0.0f64;
        let c = ArcLength::new(spline);
        let e = ArcLength::new(ellipse);
        for k in 0..=5000 {
            let f = k as f64 / 5000.0;
            let s = f * c.length();
            let exact = c.table.sigma_exact(s, |x| speed(&c.curve, x));
            worst = worst.max((c.sigma_at(s) - exact).abs());
            let s = f * e.length();
            let exact = e.table.sigma_exact(s, |x| speed(&e.curve, x));
            worst = worst.max((e.sigma_at(s) - exact).abs());
        }
        println!("largest σ error of the table: {worst:.1e}");
        assert!(worst < 1e-13, "σ error {worst:.2e} (measured 1.4e-14)");
    }

    #[test]
    fn bad_points_are_named() {
        assert!(matches!(
            CubicSpline::new(&[[0.0, 0.0], [1.0, 0.0]], true),
            Err(CurveError::TooFew { need: 3, got: 2 })
        ));
        assert!(matches!(
            CubicSpline::new(&[[0.0, 0.0], [1.0, 0.0], [1.0, 0.0]], false),
            Err(CurveError::Repeated { index: 2, .. })
        ));
        // A bow tie crosses itself.
        assert!(matches!(
            CubicSpline::new(&[[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]], true),
            Err(CurveError::SelfIntersecting { .. })
        ));
    }
}

//! Path-coordinate maps (method §1): `q = g(p)`, `p = [xᵀ s]ᵀ`, with the desired path the line
//! `x = x_d`, `s0 ≤ s ≤ sf`.
//!
//! Task coordinates `q ∈ Rⁿ` are the first n components of the tip position in the base frame
//! (x, y for a planar arm; x, y, z for n = 3), then the tool yaw ψ for n = 4 (a SCARA's task:
//! [`Lifted`] appends the height to a planar curve and the yaw to a 3-D one).

mod circle;
pub mod curve;
mod cylinder;
pub(crate) mod dynamics;
mod error;
mod lifted;
mod polyline;
mod segment;
mod tube;
mod tube3;

pub use circle::Circle;
pub use cylinder::Cylinder;
pub use dynamics::{DynamicsError, PathDynamics};
pub use error::PathError;
pub use lifted::{tangent_profile, Appended, Lifted, Profile};
pub use polyline::BlendedPolyline;
pub use segment::Segment;
pub use tube::TubeMap;
pub use tube3::{CubicSpline3, Frame3, SpaceCurve, TubeMap3};

use nalgebra::DMatrix;

/// A path-coordinate map. `p` slices have length `dim()`: `p[..dim−1]` is x, `p[dim−1]` is s.
pub trait PathMap: Send + Sync + std::fmt::Debug {
    /// n, the number of task and path coordinates.
    fn dim(&self) -> usize;
    /// `[s0, sf]`.
    fn s_range(&self) -> (f64, f64);
    /// The desired normal coordinates `x_d` (length n − 1).
    fn x_d(&self) -> &[f64];
    /// `q = g(p)`.
    fn point(&self, p: &[f64], q: &mut [f64]);
    /// `J1 = ∂g/∂p` (n × n).
    fn jacobian(&self, p: &[f64], j1: &mut DMatrix<f64>);
    /// `J̇1 ṗ` (length n).
    fn bias(&self, p: &[f64], pd: &[f64], out: &mut [f64]);
    /// The inverse map, task point → path coordinates; among the periodic copies of s it
    /// picks the one nearest `s_hint`. Fails where the map is singular (the centre of a
    /// circle).
    fn coords(&self, q: &[f64], s_hint: f64, p: &mut [f64]) -> Result<(), PathError>;
    /// Length of the desired path in task space, m.
    fn length(&self) -> f64;
    /// Arc length from s0 to `s` along the desired path, m.
    fn arc_length(&self, s: f64) -> f64;
    /// A short description for tables.
    fn describe(&self) -> String;

    /// The values of s in `(s0, sf)` where the path's curvature jumps (a blended polyline's
    /// arc meeting a line), ascending: the map is only C¹ there, so `bias` differs on the two
    /// sides. The planner makes each a pair of nodes, one on each side (the left side taken at
    /// the float just below). Empty for C² paths.
    fn breaks(&self) -> Vec<f64> {
        Vec::new()
    }

    /// The values of s in `(s0, sf)` where the path is C² but the derivative of its curvature
    /// jumps (a cubic spline's knots), ascending: `θ''` has a corner there, and with it the
    /// velocity curve, on which the optimal profile can touch it. The planner puts a node at
    /// each. Empty for paths smooth beyond C².
    fn knots(&self) -> Vec<f64> {
        Vec::new()
    }

    /// A point of the desired path (x = x_d) at `s`.
    fn desired_point(&self, s: f64, q: &mut [f64]) {
        let n = self.dim();
        let mut p = [0.0; crate::model::MAX_DOF];
        p[..n - 1].copy_from_slice(self.x_d());
        p[n - 1] = s;
        self.point(&p[..n], q);
    }

    /// At the desired path's point `p = (x_d, s)`: that point `q` ([`desired_point`]), `J1`
    /// ([`jacobian`]) and the bias `J̇1 ṗ` at unit path speed `ṗ = e_s` ([`bias`]), the same
    /// bits as those three calls; a map whose three share work (the curve's frame at s of a
    /// tube map) does it once.
    ///
    /// [`desired_point`]: PathMap::desired_point
    /// [`jacobian`]: PathMap::jacobian
    /// [`bias`]: PathMap::bias
    fn on_path(&self, s: f64, q: &mut [f64], j1: &mut DMatrix<f64>, bias: &mut [f64]) {
        let n = self.dim();
        self.desired_point(s, q);
        let mut p = [0.0; crate::model::MAX_DOF];
        p[..n - 1].copy_from_slice(self.x_d());
        p[n - 1] = s;
        self.jacobian(&p[..n], j1);
        let mut pd = [0.0; crate::model::MAX_DOF];
        pd[n - 1] = 1.0;
        self.bias(&p[..n], &pd[..n], bias);
    }

    /// `λ = (s − s0)/(sf − s0)` (method §4.4).
    fn progress(&self, s: f64) -> f64 {
        let (s0, sf) = self.s_range();
        (s - s0) / (sf - s0)
    }

    /// The desired path sampled at `count + 1` points, as task points padded to 3-D with
    /// `z` for planar paths (the tip's position only: a yaw coordinate is left out).
    fn polyline(&self, count: usize, z: f64) -> Vec<[f64; 3]> {
        let (s0, sf) = self.s_range();
        let n = self.dim();
        (0..=count)
            .map(|k| {
                let s = s0 + (sf - s0) * k as f64 / count as f64;
                let mut q = [0.0; 3];
                self.desired_point(s, &mut q[..n]);
                if n == 2 {
                    q[2] = z;
                }
                q
            })
            .collect()
    }
}

/// The foot of the normal through a point for the tube maps: Newton from `s_start` on
/// `(q − c(s)) · t(s) = 0`, whose derivative is `−h`, `newton_step(s)` giving `(q − c(s)) · t(s) / h`
/// at s (or refusing the point: outside the tube); each step within a tenth of `scale` (the
/// curve's length) so that a far start cannot jump copies. The foot's s, or
/// [`PathError::NoFoot`] after 50 steps.
pub(crate) fn newton_foot(
    s_start: f64,
    scale: f64,
    mut newton_step: impl FnMut(f64) -> Result<f64, PathError>,
) -> Result<f64, PathError> {
    let mut s = s_start;
    for _ in 0..50 {
        let step = newton_step(s)?.clamp(-0.1 * scale, 0.1 * scale);
        s += step;
        if step.abs() <= 1e-14 * (1.0 + s.abs()) {
            return Ok(s);
        }
    }
    Err(PathError::NoFoot { s: s_start })
}

/// The tube maps' second start where Newton from the hint failed (with `first`): the nearest,
/// by `distance(s)` from the point, of 256 samples of the curve of length `length` (the lap
/// centred on the hint for a closed curve, the whole curve otherwise) starts `foot` again.
/// `first` stands where that sample is the hint itself or the second start fails too.
pub(crate) fn foot_from_samples(
    (length, closed): (f64, bool),
    s_hint: f64,
    first: PathError,
    distance: impl Fn(f64) -> f64,
    foot: impl FnOnce(f64) -> Result<(), PathError>,
) -> Result<(), PathError> {
    let l = length;
    let (lo, hi) = if closed {
        (s_hint - 0.5 * l, s_hint + 0.5 * l)
    } else {
        (0.0, l)
    };
    let mut best = (f64::INFINITY, s_hint);
    for k in 0..=256 {
        let s = lo + (hi - lo) * k as f64 / 256.0;
        let d = distance(s);
        if d < best.0 {
            best = (d, s);
        }
    }
    if (best.1 - s_hint).abs() <= 1e-12 * (1.0 + l) {
        return Err(first);
    }
    foot(best.1).map_err(|_| first)
}

/// Unwraps an angle-like coordinate of period `period` to the copy nearest `hint`.
pub(crate) fn nearest_copy(s: f64, hint: f64, period: f64) -> f64 {
    s + period * ((hint - s) / period).round()
}

/// What the path maps' tests share.
#[cfg(test)]
pub(crate) mod testing {
    use nalgebra::{DMatrix, DVector};

    use super::PathMap;

    /// Asserts that [`PathMap::on_path`] gives, bit for bit, what
    /// [`PathMap::desired_point`], [`PathMap::jacobian`] and [`PathMap::bias`] at `ṗ = e_s`
    /// give, at `count + 1` points of the path (ends and breaks included as they fall).
    pub(crate) fn assert_on_path_is_the_three_calls(m: &dyn PathMap, count: usize) {
        let n = m.dim();
        let (s0, sf) = m.s_range();
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        for k in 0..=count {
            let s = s0 + (sf - s0) * k as f64 / count as f64;
            let (mut q, mut j, mut b) = (vec![0.0; n], DMatrix::zeros(n, n), vec![0.0; n]);
            m.on_path(s, &mut q, &mut j, &mut b);
            let mut p = m.x_d().to_vec();
            p.push(s);
            let mut pd = vec![0.0; n];
            pd[n - 1] = 1.0;
            let (mut q2, mut j2, mut b2) = (vec![0.0; n], DMatrix::zeros(n, n), vec![0.0; n]);
            m.desired_point(s, &mut q2);
            m.jacobian(&p, &mut j2);
            m.bias(&p, &pd, &mut b2);
            assert_eq!(bits(&q), bits(&q2), "{}: point at s {s}", m.describe());
            assert_eq!(
                bits(j.as_slice()),
                bits(j2.as_slice()),
                "{}: J1 at s {s}",
                m.describe()
            );
            assert_eq!(bits(&b), bits(&b2), "{}: bias at s {s}", m.describe());
        }
    }

    /// Uniform numbers in [0, 1) from a fixed xorshift sequence (the same every run).
    pub(crate) fn uniform() -> impl FnMut() -> f64 {
        let mut rng = 0x2545_f491_4f6c_dd1du64;
        move || {
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            (rng >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// Asserts that `m`'s `J1` at `p` and `J̇1 ṗ` at `(p, ṗ)` match central differences (step
    /// 10⁻⁶) of `g` and of `J1 ṗ`: within `j_tol`, and `bias_tol(|difference|)`.
    pub(crate) fn assert_derivatives(
        m: &dyn PathMap,
        p: &[f64],
        pd: &[f64],
        j_tol: f64,
        bias_tol: impl Fn(f64) -> f64,
    ) {
        let n = m.dim();
        let point = |p: &[f64]| {
            let mut q = vec![0.0; n];
            m.point(p, &mut q);
            q
        };
        let mut j1 = DMatrix::zeros(n, n);
        m.jacobian(p, &mut j1);
        let h = 1e-6;
        for c in 0..n {
            let (mut a, mut b) = (p.to_vec(), p.to_vec());
            a[c] += h;
            b[c] -= h;
            let (qa, qb) = (point(&a), point(&b));
            for r in 0..n {
                let fd = (qa[r] - qb[r]) / (2.0 * h);
                assert!(
                    (fd - j1[(r, c)]).abs() < j_tol,
                    "{}: J1[{r},{c}] {fd} vs {} at {p:?}",
                    m.describe(),
                    j1[(r, c)]
                );
            }
        }
        // J̇1 ṗ = d/dt (J1(p + ṗ t) ṗ).
        let vel = |t: f64| {
            let pt: Vec<f64> = p.iter().zip(pd).map(|(a, b)| a + b * t).collect();
            let mut j = DMatrix::zeros(n, n);
            m.jacobian(&pt, &mut j);
            &j * DVector::from_column_slice(pd)
        };
        let fd = (vel(h) - vel(-h)) / (2.0 * h);
        let mut bias = vec![0.0; n];
        m.bias(p, pd, &mut bias);
        for r in 0..n {
            assert!(
                (fd[r] - bias[r]).abs() < bias_tol(fd[r].abs()),
                "{}: J̇1ṗ[{r}] {} vs {} at {p:?}",
                m.describe(),
                fd[r],
                bias[r]
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn maps() -> Vec<Box<dyn PathMap>> {
        vec![
            Box::new(Circle::new([0.1, 0.4], 0.1, 0.3, true, 1.0)),
            Box::new(Circle::new([-0.2, 0.3], 0.05, -1.0, false, 2.5)),
            Box::new(Segment::new([0.1, 0.2], [-0.3, 0.5])),
            Box::new(Cylinder::new([0.0, 0.4], 0.1, 0.05, 0.5, true, 1.0)),
        ]
    }

    fn point(m: &dyn PathMap, p: &[f64]) -> Vec<f64> {
        let mut q = vec![0.0; m.dim()];
        m.point(p, &mut q);
        q
    }

    #[test]
    fn on_path_is_the_three_calls_bit_for_bit() {
        for m in maps() {
            testing::assert_on_path_is_the_three_calls(m.as_ref(), 50);
        }
    }

    #[test]
    fn jacobian_and_bias_match_finite_differences() {
        for m in maps() {
            let n = m.dim();
            let mut p: Vec<f64> = m.x_d().to_vec();
            p.iter_mut().for_each(|v| *v += 0.013);
            p.push(0.7);
            let pd: Vec<f64> = (0..n).map(|i| 0.3 - 0.2 * i as f64).collect();
            testing::assert_derivatives(m.as_ref(), &p, &pd, 1e-8, |_| 1e-7);
        }
    }

    #[test]
    fn inverse_map_round_trips_and_picks_the_copy_nearest_the_hint() {
        for m in maps() {
            let n = m.dim();
            let (s0, sf) = m.s_range();
            for k in 0..=20 {
                let s = s0 + (sf - s0) * k as f64 / 20.0;
                let mut p: Vec<f64> = m.x_d().iter().map(|v| v + 0.004).collect();
                p.push(s);
                let q = point(m.as_ref(), &p);
                let mut back = vec![0.0; n];
                m.coords(&q, s + 0.1, &mut back).unwrap();
                for i in 0..n {
                    assert!(
                        (back[i] - p[i]).abs() < 1e-12,
                        "{}: p[{i}] at s {s}",
                        m.describe()
                    );
                }
            }
        }
        let c = Circle::new([0.0, 0.0], 1.0, 0.0, true, 1.0);
        let mut p = [0.0; 2];
        assert!(c.coords(&[0.0, 0.0], 0.0, &mut p).is_err());
        assert!(c.coords(&[f64::NAN, 0.0], 0.0, &mut p).is_err());
    }

    #[test]
    fn desired_path_has_the_stated_length() {
        for m in maps() {
            let pts = m.polyline(20_000, 0.0);
            let len: f64 = pts
                .windows(2)
                .map(|w| {
                    ((w[1][0] - w[0][0]).powi(2)
                        + (w[1][1] - w[0][1]).powi(2)
                        + (w[1][2] - w[0][2]).powi(2))
                    .sqrt()
                })
                .sum();
            assert!(
                (len - m.length()).abs() < 1e-6 * m.length(),
                "{}",
                m.describe()
            );
            let (_, sf) = m.s_range();
            assert!((m.arc_length(sf) - m.length()).abs() < 1e-12);
        }
    }
}

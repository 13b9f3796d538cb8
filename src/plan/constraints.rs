//! Torque constraints along the path in the phase plane `(s, x = ṡ²)` (method §3).
//!
//! On the path, joint i needs `τ_i = a_i s̈ + b_i ṡ² + c_i`; with `u = s̈`:
//! `lo_i ≤ a_i u + b_i x + c_i ≤ hi_i`. Each joint bounds `u` (ends swapped where `a_i < 0`);
//! where `a_i = 0` (a zero-inertia point) it bounds only `x`. The maximum velocity curve is the
//! largest `x` at which the intersection is not empty.

pub use crate::model::MAX_DOF;

/// The feasible path acceleration of the joint rows `rlo_i ≤ a_i s̈ ≤ rhi_i` (eq. 17 with
/// everything else moved to the bounds): the one home of this intersection, for the planner
/// ([`Coefficients::accel_bounds`]) and the controllers (`control::sdd_interval`). A row for
/// which `zero(i)` holds (a zero-inertia point: `a_i` too small to divide by) constrains only
/// the rest, within `tol(i)`. `(lo, hi)` with `lo > hi` if the rows are infeasible (a zero row
/// violated: `(+∞, −∞)`); the callers decide how to treat a near-empty interval.
pub(crate) fn sdd_from_rows(
    n: usize,
    row: impl Fn(usize) -> (f64, f64, f64),
    zero: impl Fn(usize) -> bool,
    tol: impl Fn(usize) -> f64,
) -> (f64, f64) {
    let mut lo = f64::NEG_INFINITY;
    let mut hi = f64::INFINITY;
    for i in 0..n {
        let (a, rlo, rhi) = row(i);
        if zero(i) {
            let t = tol(i);
            if rlo > t || rhi < -t {
                return (f64::INFINITY, f64::NEG_INFINITY);
            }
            continue;
        }
        let (l, h) = if a > 0.0 {
            (rlo / a, rhi / a)
        } else {
            (rhi / a, rlo / a)
        };
        lo = lo.max(l);
        hi = hi.min(h);
    }
    (lo, hi)
}

/// The velocity curve at a point of the path: the largest `x = ṡ²` at which every joint is
/// within its velocity limit, `|θ'_i ṡ| ≤ v_i`, so `x ≤ (v_i / θ'_i)²`, and the joint that sets
/// it. `(∞, None)` where no joint bounds the speed (infinite limits, or `θ'_i = 0`).
pub(crate) fn velocity_curve(dtheta: &[f64], vlimits: &[f64]) -> (f64, Option<usize>) {
    let mut x = f64::INFINITY;
    let mut joint = None;
    for (i, (d, v)) in dtheta.iter().zip(vlimits).enumerate() {
        if v.is_finite() && *d != 0.0 {
            let r = v / d;
            let xi = r * r;
            if xi < x {
                x = xi;
                joint = Some(i);
            }
        }
    }
    (x, joint)
}

/// Path-dynamics coefficients at one s.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Coefficients {
    pub n: usize,
    /// `a = M θ'` (= m̃_s on the path).
    pub a: [f64; MAX_DOF],
    /// `b = M θ'' + C(θ, θ') θ'`.
    pub b: [f64; MAX_DOF],
    /// `c` = gravity torque.
    pub c: [f64; MAX_DOF],
}

/// `|a_i|` below this fraction of `max_j |a_j|` counts as a zero-inertia point.
pub const ZERO_INERTIA: f64 = 1e-12;

impl Coefficients {
    fn is_zero_inertia(&self, i: usize) -> bool {
        let scale = self.a[..self.n].iter().fold(0.0f64, |m, v| m.max(v.abs()));
        self.a[i].abs() <= ZERO_INERTIA * scale.max(f64::MIN_POSITIVE)
    }

    /// Torque of joint i at `(x, u)`.
    pub fn torque(&self, i: usize, x: f64, u: f64) -> f64 {
        self.a[i] * u + self.b[i] * x + self.c[i]
    }

    /// `[D, A]` = `[s̈_min, s̈_max]` at `x = ṡ²` under `|τ_i| ≤ limit_i`; `None` if empty
    /// (x above the velocity curve). Within rounding of the curve both ends meet.
    pub fn accel_bounds(&self, limit: &[f64], x: f64) -> Option<(f64, f64)> {
        let (lo, hi) = sdd_from_rows(
            self.n,
            |i| {
                let base = self.b[i] * x + self.c[i];
                (self.a[i], -limit[i] - base, limit[i] - base)
            },
            |i| self.is_zero_inertia(i),
            |i| 1e-12 * limit[i],
        );
        if lo == f64::INFINITY && hi == f64::NEG_INFINITY {
            // A zero-inertia row out of its limits.
            return None;
        }
        if lo <= hi {
            Some((lo, hi))
        } else if lo - hi <= 1e-9 * (lo.abs() + hi.abs() + 1.0) {
            let mid = 0.5 * (lo + hi);
            Some((mid, mid))
        } else {
            None
        }
    }

    /// The feasible range `[x_min, x_max]` of `x = ṡ²` (x_max is the maximum velocity curve).
    /// `x_max` is `f64::INFINITY` where no constraint bounds the speed. `None` if no x ≥ 0
    /// is feasible.
    pub fn speed_range(&self, limit: &[f64]) -> Option<(f64, f64)> {
        let mut x_min = 0.0f64;
        let mut x_max = f64::INFINITY;
        let n = self.n;
        // Pair (i lower, j upper) in cross-multiplied form, which stays well conditioned as
        // a_i → 0: P_i σ_i |a_j| ≤ Q_j σ_j |a_i| with P, Q = (±limit − c) − b x.
        let mut bound = |k: f64, g: f64| {
            // k + g x ≤ 0
            if g > 0.0 {
                x_max = x_max.min(-k / g);
            } else if g < 0.0 {
                x_min = x_min.max(-k / g);
            } else if k > 1e-15 {
                x_max = f64::NEG_INFINITY;
            }
        };
        for i in 0..n {
            if self.is_zero_inertia(i) {
                // −limit ≤ b x + c ≤ limit
                bound(-limit[i] - self.c[i], -self.b[i]);
                bound(self.c[i] - limit[i], self.b[i]);
                continue;
            }
            let si = self.a[i].signum();
            // P_i: numerator of the lower bound of joint i.
            let p0 = if si > 0.0 { -limit[i] } else { limit[i] } - self.c[i];
            for j in 0..n {
                if j == i || self.is_zero_inertia(j) {
                    continue;
                }
                let sj = self.a[j].signum();
                let q0 = if sj > 0.0 { limit[j] } else { -limit[j] } - self.c[j];
                let (ai, aj) = (self.a[i].abs(), self.a[j].abs());
                let k = p0 * si * aj - q0 * sj * ai;
                let g = -self.b[i] * si * aj + self.b[j] * sj * ai;
                bound(k, g);
            }
        }
        if x_min <= x_max {
            Some((x_min, x_max))
        } else {
            None
        }
    }
}

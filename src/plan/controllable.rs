//! Controllable sets of the path (method §8, Pham & Pham 2018): on a grid `s_0 < … < s_N`, with
//! `x = ṡ²`, `u = s̈` and `x_{i+1} = x_i + 2 Δ_i u`, the set `K_i = [K_i⁻, K_i⁺]` of the `x` at
//! `s_i` from which the end can still be reached at rest within the torque limits. Backward
//! from `K_N = {0}`: `K_i = { x ≥ 0 : ∃ u, lo ≤ a u + b x + c ≤ hi, x + 2 Δ_i u ∈ K_{i+1} }`, two
//! 2-variable linear programmes per node. A state with `ṡ² > K⁺(s)` can no longer stop at the
//! end within the limits: the quantity a robust tracker keeps a margin from.
//!
//! `margin` shrinks every limit to `(1 − margin)` of itself before the sets are computed: a
//! robustness margin for errors in the coefficients (friction, payload).

use super::constraints::{Coefficients, MAX_DOF};
use super::sampler::Sampler;
use super::PlanError;
use crate::model::Chain;
use crate::path::PathMap;

/// A margin must be a fraction in [0, 1).
fn fraction(field: &'static str, value: f64) -> Result<(), PlanError> {
    if !(0.0..1.0).contains(&value) {
        return Err(PlanError::Option {
            field,
            value: value.to_string(),
            reason: "must be in [0, 1)".into(),
        });
    }
    Ok(())
}

/// Torque offsets a node of [`ControllableSets::compute_reserved`] must absorb (up to 4).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Reserve {
    pub count: usize,
    pub offsets: [[f64; MAX_DOF]; 4],
}

/// A change of a node's coefficients `a` (per unit of u), `b` (per unit of x) and `c`
/// (torque), per joint.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Shift {
    pub a: [f64; MAX_DOF],
    pub b: [f64; MAX_DOF],
    pub c: [f64; MAX_DOF],
}

/// The controllable sets on a grid.
#[derive(Debug, Clone, PartialEq)]
pub struct ControllableSets {
    /// Grid, path coordinate s.
    pub s: Vec<f64>,
    /// `K_i⁻` and `K_i⁺` (ṡ², per unit of s squared); an empty set has `lower > upper`.
    pub lower: Vec<f64>,
    pub upper: Vec<f64>,
    /// The path-dynamics coefficients at the nodes (for the greedy pass).
    coef: Vec<Coefficients>,
}

impl ControllableSets {
    /// Computes the sets of `path` for `chain` on `grid` (increasing, from s0 to sf), the arm
    /// placed on the path by inverse kinematics from `seed`, under `|τ_i| ≤ (1 − margin) limit_i`.
    pub fn compute(
        chain: &Chain,
        path: &dyn PathMap,
        grid: &[f64],
        seed: &[f64],
        limits: &[f64],
        margin: f64,
    ) -> Result<Self, PlanError> {
        fraction("margin", margin)?;
        let mut sampler = Sampler::new(chain, path)?;
        let lim: Vec<f64> = limits.iter().map(|l| l * (1.0 - margin)).collect();
        let mut coef = Vec::with_capacity(grid.len());
        let mut theta = [0.0; MAX_DOF];
        theta[..seed.len()].copy_from_slice(seed);
        for (k, &s) in grid.iter().enumerate() {
            let sample = sampler.sample(s, &theta)?;
            if k + 1 < grid.len() {
                theta = Sampler::predict(&sample, grid[k + 1] - s);
            }
            coef.push(sample.coef);
        }
        let n = grid.len();
        let mut lower = vec![0.0; n];
        let mut upper = vec![0.0; n];
        for i in (0..n - 1).rev() {
            let delta = grid[i + 1] - grid[i];
            let (lo, hi) = stage(&coef[i], &lim, delta, lower[i + 1], upper[i + 1]);
            lower[i] = lo;
            upper[i] = hi;
        }
        Ok(ControllableSets {
            s: grid.to_vec(),
            lower,
            upper,
            coef,
        })
    }

    /// As [`compute`](Self::compute), with two margins placed where the state needs them
    /// (the robust controller, issue 15):
    ///
    /// - `reserve[k]`: torque offsets (up to 4 vectors, `count` of them) that joint torques at
    ///   node k must be able to absorb, each on its own, with some `u` (the offset is the torque
    ///   of a normal correction `M̃_x ẍ` for the corners of a box of `ẍ`). The set is the
    ///   intersection over the offsets: `K_k = ∩_o { x : ∃ u, lo ≤ a u + b x + c + o ≤ hi,
    ///   x + 2Δu ∈ K_{k+1} }` (∀ offset ∃ u: where `u` has lever on every joint the offset
    ///   costs little; where a joint's `a_i → 0` it lowers `K⁺` there and on the braking arc
    ///   behind it). Empty: no reserve.
    /// - `mvc_margin` ε: `K⁺_k ≤ (1 − ε) MVC_k`, a velocity margin under the maximum velocity
    ///   curve, which binds only where the profile comes near the curve (its touches).
    #[allow(clippy::too_many_arguments)]
    pub fn compute_reserved(
        chain: &Chain,
        path: &dyn PathMap,
        grid: &[f64],
        seed: &[f64],
        limits: &[f64],
        margin: f64,
        reserve: &[Reserve],
        mvc_margin: f64,
    ) -> Result<Self, PlanError> {
        fraction("mvc_margin", mvc_margin)?;
        let mut sets = Self::compute(chain, path, grid, seed, limits, margin)?;
        if reserve.is_empty() && mvc_margin == 0.0 {
            return Ok(sets);
        }
        if !reserve.is_empty() && reserve.len() != grid.len() {
            return Err(PlanError::Option {
                field: "reserve",
                value: reserve.len().to_string(),
                reason: format!("needs one entry per grid node ({})", grid.len()),
            });
        }
        let lim: Vec<f64> = limits.iter().map(|l| l * (1.0 - margin)).collect();
        let n = grid.len();
        sets.lower[n - 1] = 0.0;
        sets.upper[n - 1] = 0.0;
        let none = Shift::default();
        for i in (0..n - 1).rev() {
            let next = (sets.lower[i + 1], sets.upper[i + 1]);
            let (lo, hi) = sets.node_interval(
                i,
                &lim,
                &none,
                reserve.get(i),
                mvc_margin,
                next,
                sets.lower[i],
            );
            sets.lower[i] = lo;
            sets.upper[i] = hi;
        }
        Ok(sets)
    }

    /// The path-dynamics coefficients `a, b, c` at each node (nominal: without a shift).
    pub fn coefficients(&self) -> &[Coefficients] {
        &self.coef
    }

    /// Grid nodes.
    pub fn len(&self) -> usize {
        self.s.len()
    }

    /// Whether the grid is empty (never, for computed sets).
    pub fn is_empty(&self) -> bool {
        self.s.is_empty()
    }

    /// `[K_k⁻, K_k⁺]` of node `k < len − 1` given the next node's interval `next`, under
    /// `lim`, with the node's coefficients shifted by `shift` (a torque the model does not
    /// have, e.g. an estimated friction, linear in x), the `reserve` (see
    /// [`compute_reserved`](Self::compute_reserved)) and the MVC margin. Where no `u` absorbs
    /// every offset, the interval without the reserve; where even that is empty,
    /// `[fallback, fallback]`. Allocates nothing (the online refresh of a controller).
    #[allow(clippy::too_many_arguments)]
    pub fn node_interval(
        &self,
        k: usize,
        lim: &[f64],
        shift: &Shift,
        reserve: Option<&Reserve>,
        mvc_margin: f64,
        next: (f64, f64),
        fallback: f64,
    ) -> (f64, f64) {
        let delta = self.s[k + 1] - self.s[k];
        let mut c = self.coef[k];
        for j in 0..c.n {
            c.a[j] += shift.a[j];
            c.b[j] += shift.b[j];
            c.c[j] += shift.c[j];
        }
        let (next_lo, next_hi) = next;
        let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
        let mut robust = false;
        if let Some(r) = reserve {
            for o in &r.offsets[..r.count] {
                let mut shifted = c;
                for (j, v) in shifted.c[..c.n].iter_mut().enumerate() {
                    *v += o[j];
                }
                let (l, h) = stage(&shifted, lim, delta, next_lo, next_hi);
                lo = lo.max(l);
                hi = hi.min(h);
                robust = true;
            }
        }
        if !robust || lo > hi {
            (lo, hi) = stage(&c, lim, delta, next_lo, next_hi);
        }
        if lo > hi {
            // Empty even without the reserve (the MVC clip below would turn it into the
            // infinite point [∞, ∞]).
            return (fallback, fallback);
        }
        if mvc_margin > 0.0 {
            // The curve itself: the stage without the next set (a wide band instead).
            let (_, mvc) = stage(&c, lim, delta, -1e9, 1e9);
            hi = hi.min((1.0 - mvc_margin) * mvc).max(lo);
        }
        if lo > hi {
            return (fallback, fallback);
        }
        (lo, hi)
    }

    /// `K⁺` at any s, linear between nodes (0 outside the grid's end).
    pub fn upper_at(&self, s: f64) -> f64 {
        interpolate(&self.s, &self.upper, s)
    }

    /// `K⁻` at any s, linear between nodes.
    pub fn lower_at(&self, s: f64) -> f64 {
        interpolate(&self.s, &self.lower, s)
    }

    /// The grid step of the interval that holds s (the first one before the grid).
    pub fn grid_step(&self, s: f64) -> f64 {
        let j = self
            .s
            .partition_point(|v| *v <= s)
            .clamp(1, self.s.len() - 1);
        self.s[j] - self.s[j - 1]
    }

    /// The path acceleration that takes `x = ṡ²` to the upper edge `K⁺` of the set at `ahead`,
    /// `dist` farther on (`x + 2 dist u = K⁺`), floored at the one that reaches its lower edge
    /// `K⁻`: the controllable-set trackers' aim.
    pub fn aim(&self, ahead: f64, x: f64, dist: f64) -> f64 {
        let aim = (self.upper_at(ahead) - x) / (2.0 * dist);
        let floor = (self.lower_at(ahead) - x) / (2.0 * dist);
        aim.max(floor)
    }

    /// The duration of the greedy forward pass inside the sets (maximum u under `|τ_i| ≤
    /// limits_i` that keeps `x_{i+1} ≤ K⁺_{i+1}`): the time-optimal profile on this grid
    /// (Pham & Pham).
    pub fn greedy_duration(&self, limits: &[f64]) -> f64 {
        let mut x = 0.0f64;
        let mut t = 0.0;
        for (k, c) in self.coef[..self.s.len() - 1].iter().enumerate() {
            let delta = self.s[k + 1] - self.s[k];
            let mut u = (self.upper[k + 1] - x) / (2.0 * delta);
            for i in 0..c.n {
                let (a, b, cc) = (c.a[i], c.b[i], c.c[i]);
                if a.abs() < 1e-14 {
                    continue;
                }
                let (u1, u2) = ((limits[i] - b * x - cc) / a, (-limits[i] - b * x - cc) / a);
                u = u.min(u1.max(u2));
            }
            let next = (x + 2.0 * delta * u).clamp(0.0, self.upper[k + 1].max(0.0));
            t += 2.0 * delta / (x.sqrt() + next.sqrt()).max(f64::MIN_POSITIVE);
            x = next;
        }
        t
    }
}

fn interpolate(s: &[f64], v: &[f64], at: f64) -> f64 {
    let k = s.partition_point(|x| *x <= at);
    if k == 0 {
        return v[0];
    }
    if k >= s.len() {
        return *v.last().unwrap_or(&0.0);
    }
    let w = (at - s[k - 1]) / (s[k] - s[k - 1]);
    v[k - 1] + w * (v[k] - v[k - 1])
}

/// Rows of the stage programme, at most 2n + 3.
const MAX_ROWS: usize = 2 * MAX_DOF + 3;

/// The stage programme's half-planes `α x + β u ≤ γ`, as `[α, β, γ]`: per joint the two rows
/// of its band (`2i`, `2i + 1`, parallel), then the two rows of the next set's band, then
/// `x ≥ 0` (the last row). Returns the rows and their count.
fn stage_rows(
    c: &Coefficients,
    lim: &[f64],
    delta: f64,
    next_lo: f64,
    next_hi: f64,
) -> ([[f64; 3]; MAX_ROWS], usize) {
    let mut hp = [[0.0f64; 3]; MAX_ROWS];
    let mut m = 0;
    for i in 0..c.n {
        let (a, b, cc) = (c.a[i], c.b[i], c.c[i]);
        hp[m] = [b, a, lim[i] - cc];
        hp[m + 1] = [-b, -a, lim[i] + cc];
        m += 2;
    }
    hp[m] = [1.0, 2.0 * delta, next_hi];
    hp[m + 1] = [-1.0, -2.0 * delta, -next_lo];
    hp[m + 2] = [-1.0, 0.0, 0.0];
    m += 3;
    (hp, m)
}

/// `[min x, max x]` of the stage programme: half-planes `α x + β u ≤ γ` from the joint rows,
/// `K⁻_{next} ≤ x + 2Δu ≤ K⁺_{next}` and `x ≥ 0`. Empty: `(+∞, −∞)`.
///
/// The result is, to the bit, that of enumerating every vertex of the polygon (every pair of
/// lines, kept where it passes every row within a tolerance of `1e-9 (1 + |γ|)`: the
/// [`stage_vertices`] fallback). [`stage_fast`] finds the two extreme vertices directly and
/// proves that the enumeration would pick them; where it cannot (near-parallel rows, a line
/// within the tolerance of an extreme vertex, an empty or degenerate set), the enumeration runs.
fn stage(c: &Coefficients, lim: &[f64], delta: f64, next_lo: f64, next_hi: f64) -> (f64, f64) {
    let (hp, m) = stage_rows(c, lim, delta, next_lo, next_hi);
    let hp = &hp[..m];
    stage_fast(hp).unwrap_or_else(|| stage_vertices(hp))
}

/// The vertex of rows `i < j` as the enumeration computes it (the same operations, so the same
/// bits).
#[inline]
fn vertex(hp: &[[f64; 3]], i: usize, j: usize) -> (f64, f64) {
    let (a1, b1, c1) = (hp[i][0], hp[i][1], hp[i][2]);
    let (a2, b2, c2) = (hp[j][0], hp[j][1], hp[j][2]);
    let det = a1 * b2 - a2 * b1;
    ((c1 * b2 - c2 * b1) / det, (a1 * c2 - a2 * c1) / det)
}

/// The enumeration's feasibility test of a vertex.
#[inline]
fn passes(h: &[f64; 3], x: f64, u: f64) -> bool {
    h[0] * x + h[1] * u <= h[2] + 1e-9 * (1.0 + h[2].abs())
}

/// The stage programme by its structure (u eliminated): a row with `β > 0` bounds u from
/// above by a line in x, one with `β < 0` from below; the feasible x are where the highest
/// lower line is below the lowest upper line, so their ends are crossings of a lower and an
/// upper row (a crossing bounds x from below where the two lines part towards +x), or `x = 0`.
/// The extreme crossings are then certified: the enumeration keeps them (its own test), and no
/// other vertex can pass its test beyond them. A vertex beyond `x₁` that passes must lie in
/// the small triangle the two rows of `x₁` leave open within the tolerance (inside the box
/// `dx × du` below); every other row's line keeps away from that box by a margin that covers
/// the rounding of any vertex (all pairs of rows of different bands are well conditioned), so
/// such a vertex would be the pair's own. None where the proof fails: the caller enumerates.
fn stage_fast(hp: &[[f64; 3]]) -> Option<(f64, f64)> {
    let m = hp.len();
    let z = m - 1;
    let bands = z / 2;
    // Every pair of rows from different bands (and every row against x = 0) at an angle
    // (sine ≥ 1e-6 in the 1-norm): their vertices are accurate to ~1e-10 of their size.
    let mut finite = true;
    for h in hp {
        finite &= h[0].is_finite() && h[1].is_finite() && h[2].is_finite();
    }
    if !finite {
        return None;
    }
    for p in 0..bands {
        let (ap, bp) = (hp[2 * p][0], hp[2 * p][1]);
        let np = ap.abs() + bp.abs();
        if !(bp.abs() >= 1e-6 * np) {
            return None;
        }
        for q in p + 1..bands {
            let (aq, bq) = (hp[2 * q][0], hp[2 * q][1]);
            if !((ap * bq - aq * bp).abs() >= 1e-6 * np * (aq.abs() + bq.abs())) {
                return None;
            }
        }
    }
    // The extreme crossings of a lower and an upper row.
    let (mut lo, mut lo_pair) = (f64::NEG_INFINITY, None);
    let (mut hi, mut hi_pair) = (f64::INFINITY, None);
    for i in 0..z {
        let upper_i = hp[i][1] > 0.0;
        for j in (i / 2 + 1) * 2..z {
            if (hp[j][1] > 0.0) == upper_i {
                continue;
            }
            let det = hp[i][0] * hp[j][1] - hp[j][0] * hp[i][1];
            let x = (hp[i][2] * hp[j][1] - hp[j][2] * hp[i][1]) / det;
            if (det > 0.0) == upper_i {
                if x > lo {
                    (lo, lo_pair) = (x, Some((i, j)));
                }
            } else if x < hi {
                (hi, hi_pair) = (x, Some((i, j)));
            }
        }
    }
    let lo = match lo_pair {
        Some((i, j)) if lo > 0.0 => {
            certify(hp, i, j)?;
            lo
        }
        _ => {
            // x = 0 bounds the set: a vertex on it that the enumeration keeps makes its
            // minimum ≤ 0, which it returns as +0 (its `max(0.0)`).
            let mut best = (f64::NEG_INFINITY, z);
            for (k, h) in hp[..z].iter().enumerate() {
                if h[1] < 0.0 && h[2] / h[1] > best.0 {
                    best = (h[2] / h[1], k);
                }
            }
            let (x, u) = vertex(hp, best.1, z);
            if best.1 == z || !hp.iter().all(|h| passes(h, x, u)) {
                return None;
            }
            0.0
        }
    };
    let (i, j) = hi_pair?;
    if !(hi > 0.0) {
        return None;
    }
    certify(hp, i, j)?;
    Some((lo, hi))
}

/// Some(()) where the vertex of rows `i < j` (a lower and an upper row) passes the
/// enumeration's test and every other row's line keeps clear of the triangle beyond it that
/// rows i and j leave open within the tolerance (see [`stage_fast`]).
fn certify(hp: &[[f64; 3]], i: usize, j: usize) -> Option<()> {
    let (x, u) = vertex(hp, i, j);
    if !hp.iter().all(|h| passes(h, x, u)) {
        return None;
    }
    let scale = x.abs() + u.abs();
    // The tolerance (doubled, plus the test's rounding) of a row, in u at fixed x.
    let widen = |h: &[f64; 3]| {
        (2e-9 * (1.0 + h[2].abs()) + 1e-14 * (h[0].abs() + h[1].abs()) * scale) / h[1].abs()
    };
    let (ei, ej) = (widen(&hp[i]), widen(&hp[j]));
    let (qi, qj) = (-hp[i][0] / hp[i][1], -hp[j][0] / hp[j][1]);
    let dx = (ei + ej) / (qi - qj).abs();
    let du = ei.max(ej) + qi.abs().max(qj.abs()) * dx;
    if !(dx.is_finite() && du.is_finite()) {
        return None;
    }
    for (k, h) in hp.iter().enumerate() {
        if k == i || k == j {
            continue;
        }
        let (na, nb) = (h[0].abs(), h[1].abs());
        let slack = h[2] - (h[0] * x + h[1] * u);
        let reach =
            2.0 * (na * dx + nb * du) + 1e-8 * (1.0 + h[2].abs() + (na + nb) * (scale + dx + du));
        if !(slack > reach) {
            return None;
        }
    }
    Some(())
}

/// `[min x, max x]` of the stage programme by enumerating the vertices of the feasible polygon
/// (at most 2n + 3 lines): the definition [`stage_fast`] reproduces, and its fallback.
fn stage_vertices(hp: &[[f64; 3]]) -> (f64, f64) {
    let m = hp.len();
    let feasible = |x: f64, u: f64| hp.iter().all(|h| passes(h, x, u));
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for i in 0..m {
        for j in i + 1..m {
            let (a1, b1, c1) = (hp[i][0], hp[i][1], hp[i][2]);
            let (a2, b2, c2) = (hp[j][0], hp[j][1], hp[j][2]);
            let det = a1 * b2 - a2 * b1;
            if det.abs() < 1e-14 {
                continue;
            }
            let x = (c1 * b2 - c2 * b1) / det;
            if x >= lo && x <= hi {
                // Inside the interval found so far: it cannot widen it (the same result
                // without its feasibility test).
                continue;
            }
            let u = (a1 * c2 - a2 * c1) / det;
            if x.is_finite() && u.is_finite() && feasible(x, u) {
                lo = lo.min(x);
                hi = hi.max(x);
            }
        }
    }
    // `lo.max(0.0)` before, which compiled to `maxsd` and so gave +0 for a minimum of −0:
    // written out, the same bits whatever the lowering.
    (if lo > 0.0 { lo } else { 0.0 }, hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The stage as it was before the fast path (verbatim): the reference.
    fn stage_reference(
        c: &Coefficients,
        lim: &[f64],
        delta: f64,
        next_lo: f64,
        next_hi: f64,
    ) -> (f64, f64) {
        let mut hp = [[0.0f64; 3]; 2 * MAX_DOF + 3];
        let mut m = 0;
        for i in 0..c.n {
            let (a, b, cc) = (c.a[i], c.b[i], c.c[i]);
            hp[m] = [b, a, lim[i] - cc];
            hp[m + 1] = [-b, -a, lim[i] + cc];
            m += 2;
        }
        hp[m] = [1.0, 2.0 * delta, next_hi];
        hp[m + 1] = [-1.0, -2.0 * delta, -next_lo];
        hp[m + 2] = [-1.0, 0.0, 0.0];
        m += 3;
        let hp = &hp[..m];
        let feasible = |x: f64, u: f64| {
            hp.iter()
                .all(|h| h[0] * x + h[1] * u <= h[2] + 1e-9 * (1.0 + h[2].abs()))
        };
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for i in 0..m {
            for j in i + 1..m {
                let (a1, b1, c1) = (hp[i][0], hp[i][1], hp[i][2]);
                let (a2, b2, c2) = (hp[j][0], hp[j][1], hp[j][2]);
                let det = a1 * b2 - a2 * b1;
                if det.abs() < 1e-14 {
                    continue;
                }
                let x = (c1 * b2 - c2 * b1) / det;
                if x >= lo && x <= hi {
                    continue;
                }
                let u = (a1 * c2 - a2 * c1) / det;
                if x.is_finite() && u.is_finite() && feasible(x, u) {
                    lo = lo.min(x);
                    hi = hi.max(x);
                }
            }
        }
        (lo.max(0.0), hi)
    }

    /// A small deterministic generator (xorshift64*).
    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> f64 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
        }
        fn range(&mut self, lo: f64, hi: f64) -> f64 {
            lo + (hi - lo) * self.next()
        }
        fn pick(&mut self, k: usize) -> usize {
            ((self.next() * k as f64) as usize).min(k - 1)
        }
    }

    /// One programme: coefficients, limits, Δ, next set. `kind` picks a degenerate family.
    fn programme(r: &mut Rng, kind: usize) -> (Coefficients, [f64; MAX_DOF], f64, f64, f64) {
        let n = 1 + r.pick(MAX_DOF);
        let mut c = Coefficients {
            n,
            ..Default::default()
        };
        let mut lim = [0.0; MAX_DOF];
        for i in 0..n {
            c.a[i] = r.range(-2.0, 2.0);
            c.b[i] = r.range(-1.0, 1.0);
            c.c[i] = r.range(-3.0, 3.0);
            lim[i] = r.range(0.5, 5.0);
        }
        let delta = r.range(1e-3, 2e-2);
        let mut next_lo = if r.next() < 0.5 {
            0.0
        } else {
            r.range(0.0, 5.0)
        };
        let mut next_hi = next_lo + r.range(0.0, 20.0);
        let j = r.pick(n);
        match kind {
            // a joint without lever on u (a zero-inertia point), or nearly so.
            1 => {
                c.a[j] = if r.next() < 0.5 {
                    0.0
                } else {
                    r.range(-1e-9, 1e-9)
                }
            }
            // two joints' rows parallel (exactly, or scaled by rounding).
            2 if n > 1 => {
                let k = (j + 1) % n;
                let f = r.range(-3.0, 3.0);
                c.a[k] = f * c.a[j];
                c.b[k] = f * c.b[j];
            }
            // a joint's rows parallel to the next set's band (a = 2Δ b).
            3 => c.a[j] = 2.0 * delta * c.b[j],
            // empty sets: a next set beyond reach, an inverted one, or no torque to spare.
            4 => match r.pick(3) {
                0 => (next_lo, next_hi) = (1e3, 2e3),
                1 => (next_lo, next_hi) = (next_hi + 1.0, next_lo),
                _ => {
                    lim[j] = 1e-3;
                    c.c[j] = 2.0;
                }
            },
            // the next set a point (the end: {0}, or elsewhere).
            5 => {
                next_lo = if r.next() < 0.5 {
                    0.0
                } else {
                    r.range(0.0, 5.0)
                };
                next_hi = next_lo;
            }
            // three lines through one vertex: joint j's upper row through the crossing of
            // another joint's row and the next set's upper edge (ties in the enumeration).
            6 if n > 1 => {
                let k = (j + 1) % n;
                let (x, u) = vertex(
                    &[
                        [c.b[k], c.a[k], lim[k] - c.c[k]],
                        [1.0, 2.0 * delta, next_hi],
                    ],
                    0,
                    1,
                );
                c.c[j] = lim[j] - c.b[j] * x - c.a[j] * u;
            }
            // the MVC's wide band.
            7 => (next_lo, next_hi) = (-1e9, 1e9),
            // a joint's row through the origin (a vertex on x = 0 shared by three lines).
            8 => c.c[j] = lim[j],
            _ => {}
        }
        (c, lim, delta, next_lo, next_hi)
    }

    #[test]
    fn stage_is_the_vertex_enumeration_to_the_bit() {
        let mut r = Rng(0x9e37_79b9_7f4a_7c15);
        let kinds = 9;
        let per_kind = 40_000;
        for kind in 0..kinds {
            let mut fast = 0usize;
            let mut nonempty = 0usize;
            for case in 0..per_kind {
                let (c, lim, delta, next_lo, next_hi) = programme(&mut r, kind);
                let want = stage_reference(&c, &lim, delta, next_lo, next_hi);
                let got = stage(&c, &lim, delta, next_lo, next_hi);
                assert!(
                    got.0.to_bits() == want.0.to_bits() && got.1.to_bits() == want.1.to_bits(),
                    "kind {kind} case {case}: {got:?} against the enumeration's {want:?} \
                     ({c:?}, lim {lim:?}, Δ {delta}, next [{next_lo}, {next_hi}])"
                );
                let (hp, m) = stage_rows(&c, &lim, delta, next_lo, next_hi);
                if want.0 <= want.1 {
                    nonempty += 1;
                }
                if let Some(f) = stage_fast(&hp[..m]) {
                    fast += 1;
                    assert_eq!(
                        (f.0.to_bits(), f.1.to_bits()),
                        (want.0.to_bits(), want.1.to_bits()),
                        "kind {kind} case {case}: the fast path's {f:?} against {want:?}"
                    );
                }
            }
            eprintln!("kind {kind}: fast path {fast} of {per_kind} ({nonempty} non-empty)");
            if kind == 0 {
                // Random programmes: the fast path answers nearly every non-empty one.
                assert!(
                    fast as f64 >= 0.95 * nonempty as f64,
                    "the fast path answered {fast} of {nonempty} non-empty programmes"
                );
            }
        }
    }
}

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
    ///
    /// With `both_ends`, each interval's torque limits hold at both its ends: the `u` that takes
    /// `x` at node k to `x + 2Δu` at node k + 1 must keep node k + 1's torques (with its own
    /// reserve) within the limits too. The node-only sets of [`compute`](Self::compute) (the
    /// collocation of Pham & Pham) take each node's braking for the whole interval after it:
    /// on the reference circle's last braking arc their `K⁺` lies 2–3 % above the replayed
    /// time-optimal profile, and a tracker that aims at it arrives at the end too fast.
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
        both_ends: bool,
    ) -> Result<Self, PlanError> {
        fraction("mvc_margin", mvc_margin)?;
        let mut sets = Self::compute(chain, path, grid, seed, limits, margin)?;
        if reserve.is_empty() && mvc_margin == 0.0 && !both_ends {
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
                both_ends.then(|| (&none, reserve.get(i + 1))),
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
    ///
    /// `ends`: the next node's shift and reserve, for the limits at both ends of the interval
    /// (see [`compute_reserved`](Self::compute_reserved)); None: at node k alone. Where the
    /// interval cannot hold both ends even without the reserve, node k alone.
    #[allow(clippy::too_many_arguments)]
    pub fn node_interval(
        &self,
        k: usize,
        lim: &[f64],
        shift: &Shift,
        reserve: Option<&Reserve>,
        ends: Option<(&Shift, Option<&Reserve>)>,
        mvc_margin: f64,
        next: (f64, f64),
        fallback: f64,
    ) -> (f64, f64) {
        let delta = self.s[k + 1] - self.s[k];
        let c = shifted(&self.coef[k], shift);
        let end = ends.map(|(sh, r)| (shifted(&self.coef[k + 1], sh), r));
        let n = c.n;
        let (next_lo, next_hi) = next;
        let mut rows = [Row::default(); 2 * MAX_DOF];
        // The rows of node k with offset `o` and, with `ends`, those of node k + 1 with `o1`.
        let fill = |rows: &mut [Row; 2 * MAX_DOF],
                    o: Option<&[f64; MAX_DOF]>,
                    o1: Option<&[f64; MAX_DOF]>,
                    with_end: bool| {
            for j in 0..n {
                rows[j] = Row::node(&c, lim, j, o.map_or(0.0, |o| o[j]));
            }
            match (&end, with_end) {
                (Some((c1, _)), true) => {
                    for j in 0..n {
                        rows[n + j] = Row::end(c1, lim, j, o1.map_or(0.0, |o| o[j]), delta);
                    }
                    2 * n
                }
                _ => n,
            }
        };
        let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
        let mut robust = false;
        if let Some(r) = reserve {
            // The next node's reserve, corner for corner (none where it has none).
            let r1 = end.as_ref().and_then(|(_, r1)| *r1);
            for (i, o) in r.offsets[..r.count].iter().enumerate() {
                let o1 = r1.filter(|r1| i < r1.count).map(|r1| &r1.offsets[i]);
                let m = fill(&mut rows, Some(o), o1, true);
                let (l, h) = stage_rows(&rows[..m], delta, next_lo, next_hi);
                lo = lo.max(l);
                hi = hi.min(h);
                robust = true;
            }
        }
        if !robust || lo > hi {
            let m = fill(&mut rows, None, None, true);
            (lo, hi) = stage_rows(&rows[..m], delta, next_lo, next_hi);
            if lo > hi && end.is_some() {
                let m = fill(&mut rows, None, None, false);
                (lo, hi) = stage_rows(&rows[..m], delta, next_lo, next_hi);
            }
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

/// The coefficients moved by `shift`.
fn shifted(c: &Coefficients, shift: &Shift) -> Coefficients {
    let mut c = *c;
    for j in 0..c.n {
        c.a[j] += shift.a[j];
        c.b[j] += shift.b[j];
        c.c[j] += shift.c[j];
    }
    c
}

/// One joint's row of a stage programme: `−neg_lo ≤ b x + a u ≤ hi`.
#[derive(Debug, Clone, Copy, Default)]
struct Row {
    b: f64,
    a: f64,
    hi: f64,
    neg_lo: f64,
}

impl Row {
    /// Joint j at the node: `|a u + b x + c + offset| ≤ lim`.
    fn node(c: &Coefficients, lim: &[f64], j: usize, offset: f64) -> Self {
        let cc = c.c[j] + offset;
        Row {
            b: c.b[j],
            a: c.a[j],
            hi: lim[j] - cc,
            neg_lo: lim[j] + cc,
        }
    }

    /// Joint j at the interval's far end, reached with `x + 2Δu`: `|a' u + b' (x + 2Δu) + c' +
    /// offset| ≤ lim`.
    fn end(c: &Coefficients, lim: &[f64], j: usize, offset: f64, delta: f64) -> Self {
        let mut r = Row::node(c, lim, j, offset);
        r.a += 2.0 * delta * c.b[j];
        r
    }
}

/// `[min x, max x]` of the stage programme of the node-only rows of `c` (see [`stage_rows`]).
fn stage(c: &Coefficients, lim: &[f64], delta: f64, next_lo: f64, next_hi: f64) -> (f64, f64) {
    let mut rows = [Row::default(); MAX_DOF];
    for (j, r) in rows[..c.n].iter_mut().enumerate() {
        *r = Row::node(c, lim, j, 0.0);
    }
    stage_rows(&rows[..c.n], delta, next_lo, next_hi)
}

/// `[min x, max x]` of the stage programme: half-planes `α x + β u ≤ γ` from the joint rows,
/// `K⁻_{next} ≤ x + 2Δu ≤ K⁺_{next}` and `x ≥ 0`, by enumerating the vertices of the feasible
/// polygon (at most 2 rows + 3 lines). Empty: `(+∞, −∞)`.
fn stage_rows(rows: &[Row], delta: f64, next_lo: f64, next_hi: f64) -> (f64, f64) {
    let mut hp = [[0.0f64; 3]; 4 * MAX_DOF + 3];
    let mut m = 0;
    for r in rows {
        hp[m] = [r.b, r.a, r.hi];
        hp[m + 1] = [-r.b, -r.a, r.neg_lo];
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
    (lo.max(0.0), hi)
}

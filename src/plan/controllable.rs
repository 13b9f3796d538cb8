//! Controllable sets of the path (method §8, Pham & Pham 2018): on a grid `s_0 < … < s_N`, with
//! `x = ṡ²`, `u = s̈` and `x_{i+1} = x_i + 2 Δ_i u`, the set `K_i = [K_i⁻, K_i⁺]` of the `x` at
//! `s_i` from which the end can still be reached at rest within the torque limits. Backward
//! from `K_N = {0}`: `K_i = { x ≥ 0 : ∃ u, lo ≤ a u + b x + c ≤ hi, x + 2 Δ_i u ∈ K_{i+1} }`, two
//! 2-variable linear programmes per node (solved by their structure, [`StageProgram`], to the
//! bit what enumerating the polygon's vertices gives). A state with `ṡ² > K⁺(s)` can no longer stop at the
//! end within the limits: the quantity a robust tracker keeps a margin from.
//!
//! `margin` shrinks every limit to `(1 − margin)` of itself before the sets are computed: a
//! robustness margin for errors in the coefficients (friction, payload).

use super::constraints::{velocity_curve, Coefficients, MAX_DOF};
use super::sampler::Sampler;
use super::PlanError;
use crate::model::Chain;
use crate::path::PathMap;

/// `K⁺` under a node's velocity cap: lowered to the cap where the cap is below it, never below
/// `K⁻` (a point there); unchanged where the cap does not bind.
fn cap_speed(hi: f64, lo: f64, vcap: f64) -> f64 {
    if vcap < hi {
        vcap.max(lo)
    } else {
        hi
    }
}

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

/// Most torque offsets a node's reserve holds: the corners of the normal directions' box,
/// 2^(n − 1) (8 for n = 4).
pub const MAX_OFFSETS: usize = 1 << (MAX_DOF - 1);

/// Torque offsets a node of [`ControllableSets::compute_reserved`] must absorb (up to
/// `MAX_OFFSETS`).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Reserve {
    pub count: usize,
    pub offsets: [[f64; MAX_DOF]; MAX_OFFSETS],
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
    /// The joints' velocity limits at the nodes: `K⁺ ≤` this (infinite where none binds;
    /// [`with_velocity_limits`](Self::with_velocity_limits)).
    vcap: Vec<f64>,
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
        Self::with_velocity_limits(chain, path, grid, seed, limits, margin, &[])
    }

    /// As [`compute`](Self::compute), with each joint's velocity limit `vlimits[i]` (rad/s or
    /// m/s; infinite or absent: none) as a bound on `x` at every node: `x ≤ (v_i / θ'_i(s))²`,
    /// so that `K⁺` is at most the velocity curve and the braking ahead of it is in the sets.
    pub fn with_velocity_limits(
        chain: &Chain,
        path: &dyn PathMap,
        grid: &[f64],
        seed: &[f64],
        limits: &[f64],
        margin: f64,
        vlimits: &[f64],
    ) -> Result<Self, PlanError> {
        fraction("margin", margin)?;
        let mut sampler = Sampler::new(chain, path)?;
        let lim: Vec<f64> = limits.iter().map(|l| l * (1.0 - margin)).collect();
        let dof = chain.dof();
        let mut vl = [f64::INFINITY; MAX_DOF];
        for (v, l) in vl.iter_mut().zip(vlimits) {
            *v = *l;
        }
        let mut vcap = Vec::with_capacity(grid.len());
        let mut coef = Vec::with_capacity(grid.len());
        let mut theta = [0.0; MAX_DOF];
        theta[..seed.len()].copy_from_slice(seed);
        for (k, &s) in grid.iter().enumerate() {
            let sample = sampler.sample(s, &theta)?;
            if k + 1 < grid.len() {
                theta = Sampler::predict(&sample, grid[k + 1] - s);
            }
            coef.push(sample.coef);
            vcap.push(velocity_curve(&sample.dtheta[..dof], &vl[..dof]).0);
        }
        let n = grid.len();
        let mut lower = vec![0.0; n];
        let mut upper = vec![0.0; n];
        for i in (0..n - 1).rev() {
            let delta = grid[i + 1] - grid[i];
            let (lo, hi) = stage(&coef[i], &lim, delta, lower[i + 1], upper[i + 1]);
            lower[i] = lo;
            upper[i] = cap_speed(hi, lo, vcap[i]);
        }
        Ok(ControllableSets {
            s: grid.to_vec(),
            lower,
            upper,
            coef,
            vcap,
        })
    }

    /// As [`compute`](Self::compute), with two margins placed where the state needs them
    /// (the robust controller, issue 15):
    ///
    /// - `reserve[k]`: torque offsets (up to `MAX_OFFSETS` vectors, `count` of them) that joint torques at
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
        vlimits: &[f64],
    ) -> Result<Self, PlanError> {
        fraction("mvc_margin", mvc_margin)?;
        let mut sets =
            Self::with_velocity_limits(chain, path, grid, seed, limits, margin, vlimits)?;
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
        let (next_lo, next_hi) = next;
        // Every programme of the node has the same rows' directions: one programme (two with
        // the far end's rows), the right-hand sides per call.
        let program = StageProgram::new(&c, delta);
        let both = end
            .as_ref()
            .map(|(c1, _)| StageProgram::with_end(&c, c1, delta));
        let full = both.as_ref().unwrap_or(&program);
        let mut gamma = [0.0; MAX_ROWS];
        let fill = |gamma: &mut [f64; MAX_ROWS],
                    o: Option<&[f64; MAX_DOF]>,
                    o1: Option<&[f64; MAX_DOF]>,
                    p: &StageProgram| {
            match (&end, p.bands > c.n) {
                (Some((c1, _)), true) => p.gamma_ends(&c, o, c1, o1, lim, next_lo, next_hi, gamma),
                _ => p.gamma(&c, o, lim, next_lo, next_hi, gamma),
            }
        };
        let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
        let mut robust = false;
        if let Some(r) = reserve {
            // The next node's reserve, corner for corner (none where it has none).
            let r1 = end.as_ref().and_then(|(_, r1)| *r1);
            for (i, o) in r.offsets[..r.count].iter().enumerate() {
                let o1 = r1.filter(|r1| i < r1.count).map(|r1| &r1.offsets[i]);
                fill(&mut gamma, Some(o), o1, full);
                let (l, h) = full.solve(&gamma);
                lo = lo.max(l);
                hi = hi.min(h);
                robust = true;
                if lo > hi {
                    // Empty already: the other offsets cannot refill it.
                    break;
                }
            }
        }
        if !robust || lo > hi {
            fill(&mut gamma, None, None, full);
            (lo, hi) = full.solve(&gamma);
            if lo > hi && both.is_some() {
                fill(&mut gamma, None, None, &program);
                (lo, hi) = program.solve(&gamma);
            }
        }
        if lo > hi {
            // Empty even without the reserve (the MVC clip below would turn it into the
            // infinite point [∞, ∞]).
            return (fallback, fallback);
        }
        if mvc_margin > 0.0 {
            // The curve itself: the stage without the next set (a wide band instead).
            program.gamma(&c, None, lim, -1e9, 1e9, &mut gamma);
            // Where the curve is known to reach above hi / (1 − ε), the clip changes nothing.
            let clear =
                matches!(program.reached_max(&gamma), Some(x) if (1.0 - mvc_margin) * x > hi);
            if !(clear && hi > lo) {
                let (_, mvc) = program.solve(&gamma);
                hi = hi.min((1.0 - mvc_margin) * mvc).max(lo);
            }
        }
        if lo > hi {
            return (fallback, fallback);
        }
        (lo, cap_speed(hi, lo, self.vcap[k]))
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

    /// As [`Self::aim`] from `x = ṡ²` at `s`, but the chord `x + 2 (σ − s) u` also stays under
    /// `K⁺` at every node σ it crosses before `ahead`: a sampled controller holds its command for
    /// a period, in which the arm may cross several of the sets' intervals, and a chord aimed at
    /// the far end alone passes above a dip of `K⁺` between (and leaves the sets there).
    pub fn aim_through(&self, s: f64, x: f64, ahead: f64) -> f64 {
        let dist = (ahead - s).max(1e-9);
        let mut aim = (self.upper_at(ahead) - x) / (2.0 * dist);
        let first = self.s.partition_point(|v| *v <= s);
        for (sj, kj) in self.s[first..].iter().zip(&self.upper[first..]) {
            if *sj >= ahead {
                break;
            }
            aim = aim.min((kj - x) / (2.0 * (sj - s).max(1e-12)));
        }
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

/// Joint bands of a stage programme: n at the node, n more at the interval's far end.
const MAX_BANDS: usize = 2 * MAX_DOF;

/// Rows of the stage programme, at most 2 · bands + 3.
const MAX_ROWS: usize = 2 * MAX_BANDS + 3;

/// Crossings of a lower and an upper row from different bands, at most 2 per pair of bands.
const MAX_PAIRS: usize = (MAX_BANDS + 1) * MAX_BANDS;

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

/// The stage programme's half-planes `α x + β u ≤ γ` (`[α, β, γ]`): per joint the two rows
/// of its band (`2i`, `2i + 1`, parallel), then the two rows of the next set's band, then
/// `x ≥ 0` (the last row). Returns the rows and their count.
#[cfg(test)]
fn stage_rows(
    c: &Coefficients,
    lim: &[f64],
    delta: f64,
    next_lo: f64,
    next_hi: f64,
) -> ([[f64; 3]; MAX_ROWS], usize) {
    let program = StageProgram::new(c, delta);
    let mut gamma = [0.0; MAX_ROWS];
    program.gamma(c, None, lim, next_lo, next_hi, &mut gamma);
    let mut hp = [[0.0f64; 3]; MAX_ROWS];
    for k in 0..program.m {
        hp[k] = [program.alpha[k], program.beta[k], gamma[k]];
    }
    (hp, program.m)
}

/// `[min x, max x]` of the stage programme: half-planes `α x + β u ≤ γ` from the joint rows,
/// `K⁻_{next} ≤ x + 2Δu ≤ K⁺_{next}` and `x ≥ 0`. Empty: `(+∞, −∞)`. See [`StageProgram`].
fn stage(c: &Coefficients, lim: &[f64], delta: f64, next_lo: f64, next_hi: f64) -> (f64, f64) {
    let program = StageProgram::new(c, delta);
    let mut gamma = [0.0; MAX_ROWS];
    program.gamma(c, None, lim, next_lo, next_hi, &mut gamma);
    program.solve(&gamma)
}

/// The rows' directions `(α, β)` of a node's stage programmes, and what follows from them
/// alone: the calls of one node (each reserve offset, without it, the MVC) differ only in
/// `γ`, so they share it.
///
/// [`solve`](Self::solve)'s result is, to the bit, that of enumerating every vertex of the
/// polygon (every pair of lines, kept where it passes every row within a tolerance of
/// `1e-9 (1 + |γ|)`: [`stage_vertices`]). It eliminates u instead: a row with `β > 0` bounds u
/// from above by a line in x, one with `β < 0` from below; the feasible x are where the highest
/// lower line is below the lowest upper line, so the set's ends are crossings of a lower and an
/// upper row (a crossing bounds x from below where the two lines part towards +x) or x = 0.
/// The extreme crossings are then certified ([`certify`](Self::certify)): the enumeration
/// keeps them (its own test), and no other vertex can pass its test beyond them. Where the
/// proof fails (near-parallel rows, a line within the tolerance of an extreme vertex, an empty
/// or degenerate set), it enumerates.
struct StageProgram {
    m: usize,
    alpha: [f64; MAX_ROWS],
    beta: [f64; MAX_ROWS],
    /// `|α| + |β|` per row.
    norm: [f64; MAX_ROWS],
    /// Every pair of rows from different bands (and every row against x = 0) at an angle:
    /// sine ≥ 1e-6 in the 1-norm, so that their vertices are accurate to ~1e-10 of their size.
    conditioned: bool,
    /// The lower/upper crossings: rows `i < j`, the enumeration's determinant, and whether
    /// the crossing bounds x from below.
    pairs: [(usize, usize, f64, bool); MAX_PAIRS],
    npairs: usize,
    /// The rows with `β < 0` (lower bounds of u), x = 0 excluded.
    lower_rows: [usize; MAX_ROWS],
    nlower: usize,
    /// The joint bands: the node's n, and with [`with_end`](Self::with_end) the far end's n.
    bands: usize,
}

impl StageProgram {
    /// The programme of node `c` alone.
    fn new(c: &Coefficients, delta: f64) -> Self {
        let mut dirs = [(0.0, 0.0); MAX_BANDS];
        for (i, d) in dirs[..c.n].iter_mut().enumerate() {
            *d = (c.b[i], c.a[i]);
        }
        Self::from_bands(&dirs[..c.n], delta)
    }

    /// The programme of node `c` with the far end `c1`'s rows at `x + 2Δu`: `b' x + (a' + 2Δ
    /// b') u` (after node c's own, in the same order).
    fn with_end(c: &Coefficients, c1: &Coefficients, delta: f64) -> Self {
        let mut dirs = [(0.0, 0.0); MAX_BANDS];
        for i in 0..c.n {
            dirs[i] = (c.b[i], c.a[i]);
            dirs[c.n + i] = (c1.b[i], c1.a[i] + 2.0 * delta * c1.b[i]);
        }
        Self::from_bands(&dirs[..2 * c.n], delta)
    }

    /// The programme of joint bands `lo ≤ b x + a u ≤ hi` with directions `(b, a)`, the next
    /// set's band and `x ≥ 0`.
    fn from_bands(dirs: &[(f64, f64)], delta: f64) -> Self {
        let mut p = StageProgram {
            bands: dirs.len(),
            m: 2 * dirs.len() + 3,
            alpha: [0.0; MAX_ROWS],
            beta: [0.0; MAX_ROWS],
            norm: [0.0; MAX_ROWS],
            conditioned: true,
            pairs: [(0, 0, 0.0, false); MAX_PAIRS],
            npairs: 0,
            lower_rows: [0; MAX_ROWS],
            nlower: 0,
        };
        // Rows past m stay 0 = 0 · x + 0 · u ≤ γ = 1 (see `gamma`): always met, always clear.
        for (i, &(b, a)) in dirs.iter().enumerate() {
            (p.alpha[2 * i], p.beta[2 * i]) = (b, a);
            (p.alpha[2 * i + 1], p.beta[2 * i + 1]) = (-b, -a);
        }
        let z = p.m - 1;
        (p.alpha[z - 2], p.beta[z - 2]) = (1.0, 2.0 * delta);
        (p.alpha[z - 1], p.beta[z - 1]) = (-1.0, -2.0 * delta);
        (p.alpha[z], p.beta[z]) = (-1.0, 0.0);
        for k in 0..MAX_ROWS {
            p.norm[k] = p.alpha[k].abs() + p.beta[k].abs();
        }
        let bands = z / 2;
        let mut conditioned = true;
        for q in 0..bands {
            let (aq, bq, nq) = (p.alpha[2 * q], p.beta[2 * q], p.norm[2 * q]);
            conditioned &= bq.abs() >= 1e-6 * nq && bq != 0.0 && nq.is_finite();
            // Of the band's two rows, the one with β < 0 bounds u from below.
            p.lower_rows[q] = if bq < 0.0 { 2 * q } else { 2 * q + 1 };
            for r in q + 1..bands {
                let (ar, br) = (p.alpha[2 * r], p.beta[2 * r]);
                // The enumeration's determinant of rows 2q and 2r; of the other three pairs
                // of the two bands it is ± this, exactly (the rows are negations).
                let det = aq * br - ar * bq;
                conditioned &= det.abs() >= 1e-6 * nq * p.norm[2 * r];
                // The two pairs of a lower and an upper row; one bounds x from below (where
                // the lines part towards +x), the other from above.
                let same = (bq > 0.0) == (br > 0.0);
                let (j0, j1) = if same {
                    (2 * r + 1, 2 * r)
                } else {
                    (2 * r, 2 * r + 1)
                };
                let d0 = if same { -det } else { det };
                p.pairs[p.npairs] = (2 * q, j0, d0, (d0 > 0.0) == (bq > 0.0));
                p.pairs[p.npairs + 1] = (2 * q + 1, j1, d0, (d0 > 0.0) == (bq < 0.0));
                p.npairs += 2;
            }
        }
        p.nlower = bands;
        p.conditioned = conditioned;
        p
    }

    /// The rows' `γ` under `lim` for coefficients `c` (whose `a`, `b` made this programme),
    /// their torques shifted by `offset`, and the next set `[next_lo, next_hi]`: the same
    /// operations as the rows were built with before, so the same bits.
    fn gamma(
        &self,
        c: &Coefficients,
        offset: Option<&[f64; MAX_DOF]>,
        lim: &[f64],
        next_lo: f64,
        next_hi: f64,
        gamma: &mut [f64; MAX_ROWS],
    ) {
        for i in 0..c.n {
            let cc = match offset {
                Some(o) => c.c[i] + o[i],
                None => c.c[i],
            };
            gamma[2 * i] = lim[i] - cc;
            gamma[2 * i + 1] = lim[i] + cc;
        }
        let z = self.m - 1;
        gamma[z - 2] = next_hi;
        gamma[z - 1] = -next_lo;
        gamma[z] = 0.0;
        for g in &mut gamma[self.m..] {
            *g = 1.0;
        }
    }

    /// As [`gamma`](Self::gamma) for a programme [`with_end`](Self::with_end): node `c`'s
    /// rows with `offset`, then the far end `c1`'s with `offset1`.
    #[allow(clippy::too_many_arguments)]
    fn gamma_ends(
        &self,
        c: &Coefficients,
        offset: Option<&[f64; MAX_DOF]>,
        c1: &Coefficients,
        offset1: Option<&[f64; MAX_DOF]>,
        lim: &[f64],
        next_lo: f64,
        next_hi: f64,
        gamma: &mut [f64; MAX_ROWS],
    ) {
        self.gamma(c, offset, lim, next_lo, next_hi, gamma);
        let n = c.n;
        for i in 0..n {
            let cc = match offset1 {
                Some(o) => c1.c[i] + o[i],
                None => c1.c[i],
            };
            gamma[2 * (n + i)] = lim[i] - cc;
            gamma[2 * (n + i) + 1] = lim[i] + cc;
        }
    }

    /// `[min x, max x]` of the programme with right-hand sides `gamma`.
    fn solve(&self, gamma: &[f64; MAX_ROWS]) -> (f64, f64) {
        self.solve_fast(gamma)
            .unwrap_or_else(|| self.enumerate(gamma))
    }

    fn enumerate(&self, gamma: &[f64; MAX_ROWS]) -> (f64, f64) {
        let mut hp = [[0.0f64; 3]; MAX_ROWS];
        for k in 0..self.m {
            hp[k] = [self.alpha[k], self.beta[k], gamma[k]];
        }
        stage_vertices(&hp[..self.m])
    }

    /// The certified extreme crossings, or None (the caller enumerates).
    fn solve_fast(&self, gamma: &[f64; MAX_ROWS]) -> Option<(f64, f64)> {
        if !self.conditioned {
            return None;
        }
        let m = self.m;
        let z = m - 1;
        let mut finite = true;
        for g in gamma {
            finite &= g.is_finite();
        }
        if !finite {
            return None;
        }
        let (mut lo, mut lo_pair) = (f64::NEG_INFINITY, usize::MAX);
        let (mut hi, mut hi_pair) = (f64::INFINITY, usize::MAX);
        for (p, &(i, j, det, lower)) in self.pairs[..self.npairs].iter().enumerate() {
            let x = (gamma[i] * self.beta[j] - gamma[j] * self.beta[i]) / det;
            if lower {
                if x > lo {
                    (lo, lo_pair) = (x, p);
                }
            } else if x < hi {
                (hi, hi_pair) = (x, p);
            }
        }
        let lo = if lo_pair != usize::MAX && lo > 0.0 {
            self.certify(gamma, lo_pair, lo)?;
            lo
        } else {
            // x = 0 bounds the set: a vertex on it that the enumeration keeps makes its
            // minimum ≤ 0, which it returns as +0.
            // The highest lower row at x = 0 (β < 0: u ≥ γ/β; compared without dividing).
            let mut k = usize::MAX;
            for &r in &self.lower_rows[..self.nlower] {
                if k == usize::MAX || gamma[r] * self.beta[k] > gamma[k] * self.beta[r] {
                    k = r;
                }
            }
            if k == usize::MAX || self.passes_vertex(gamma, k, z).is_none() {
                return None;
            }
            0.0
        };
        if hi_pair == usize::MAX || hi.is_nan() || hi <= 0.0 {
            return None;
        }
        self.certify(gamma, hi_pair, hi)?;
        Some((lo, hi))
    }

    /// Some(x) where the enumeration's vertex of rows `i < j` passes its test (so that its
    /// minimum is at most x and its maximum at least x).
    fn passes_vertex(&self, gamma: &[f64; MAX_ROWS], i: usize, j: usize) -> Option<f64> {
        let det = self.alpha[i] * self.beta[j] - self.alpha[j] * self.beta[i];
        if det.is_nan() || det.abs() < 1e-14 {
            return None;
        }
        let x = (gamma[i] * self.beta[j] - gamma[j] * self.beta[i]) / det;
        let u = (self.alpha[i] * gamma[j] - self.alpha[j] * gamma[i]) / det;
        let mut pass = x.is_finite() && u.is_finite();
        for r in 0..MAX_ROWS {
            pass &=
                self.alpha[r] * x + self.beta[r] * u <= gamma[r] + 1e-9 * (1.0 + gamma[r].abs());
        }
        pass.then_some(x)
    }

    /// A value the programme's maximum (as [`solve`](Self::solve) gives it) is known to reach:
    /// the lowest crossing that bounds x from above, where the enumeration keeps its vertex.
    /// None where that is not shown (cheaper than solving: no certificate).
    fn reached_max(&self, gamma: &[f64; MAX_ROWS]) -> Option<f64> {
        if !self.conditioned {
            return None;
        }
        let (mut hi, mut hi_pair) = (f64::INFINITY, usize::MAX);
        for (p, &(i, j, det, lower)) in self.pairs[..self.npairs].iter().enumerate() {
            if !lower {
                let x = (gamma[i] * self.beta[j] - gamma[j] * self.beta[i]) / det;
                if x < hi {
                    (hi, hi_pair) = (x, p);
                }
            }
        }
        let &(i, j, _, _) = self.pairs.get(hi_pair)?;
        self.passes_vertex(gamma, i, j)
    }

    /// Some(()) where the vertex of crossing `p` (at `x`) passes the enumeration's test and
    /// every other row's line keeps clear of the triangle beyond it that its two rows leave
    /// open within the tolerance: a vertex beyond x that passes the test must lie in that
    /// triangle (inside the box `dx × du` below), and a line that keeps away from the box by
    /// a margin covering the rounding of any vertex (every pair of rows is well conditioned)
    /// holds none of its vertices, so such a vertex could only be the pair's own.
    fn certify(&self, gamma: &[f64; MAX_ROWS], p: usize, x: f64) -> Option<()> {
        let (i, j, det, _) = self.pairs[p];
        let u = (self.alpha[i] * gamma[j] - self.alpha[j] * gamma[i]) / det;
        let scale = x.abs() + u.abs();
        // The tolerance (doubled, plus the test's rounding) of a row, in u at fixed x.
        let widen = |k: usize| {
            (2e-9 * (1.0 + gamma[k].abs()) + 1e-14 * self.norm[k] * scale) / self.beta[k].abs()
        };
        let (ei, ej) = (widen(i), widen(j));
        // The slopes of the two rows' lines (u over x).
        let (qi, qj) = (-self.alpha[i] / self.beta[i], -self.alpha[j] / self.beta[j]);
        let dx = (ei + ej) / (qi - qj).abs();
        let du = ei.max(ej) + qi.abs().max(qj.abs()) * dx;
        if !(dx.is_finite() && du.is_finite() && det.abs() >= 1e-14) {
            return None;
        }
        // A row's line reaches no farther into the box than `(|α| + |β|) · reach` (its
        // clearance), plus the rounding margin of any vertex near it.
        let reach = 2.0 * dx.max(du) + 1e-8 * (scale + dx + du);
        let pass = |k: usize, f: f64| f <= gamma[k] + 1e-9 * (1.0 + gamma[k].abs());
        let mut ok = pass(i, self.alpha[i] * x + self.beta[i] * u)
            && pass(j, self.alpha[j] * x + self.beta[j] * u);
        for k in 0..MAX_ROWS {
            let g = gamma[k];
            let f = self.alpha[k] * x + self.beta[k] * u;
            // Clear of the box (and so also within the enumeration's test: f < g).
            ok &= (k == i) | (k == j) | (g - f > self.norm[k] * reach + 1e-8 * (1.0 + g.abs()));
        }
        ok.then_some(())
    }
}

/// `[min x, max x]` of the stage programme by enumerating the vertices of the feasible polygon
/// (at most 2n + 3 lines): the definition [`StageProgram::solve`] reproduces, and its fallback.
fn stage_vertices(hp: &[[f64; 3]]) -> (f64, f64) {
    let m = hp.len();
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
                // b_k x + a_k u = lim_k − c_k and x + 2Δ u = next_hi.
                let det = c.b[k] * 2.0 * delta - c.a[k];
                let x = ((lim[k] - c.c[k]) * 2.0 * delta - next_hi * c.a[k]) / det;
                let u = (c.b[k] * next_hi - (lim[k] - c.c[k])) / det;
                c.c[j] = lim[j] - c.b[j] * x - c.a[j] * u;
            }
            // the MVC's wide band.
            7 => (next_lo, next_hi) = (-1e9, 1e9),
            // a joint's row through the origin (a vertex on x = 0 shared by three lines).
            8 => c.c[j] = lim[j],
            // tiny coefficients (determinants below the enumeration's 1e-14).
            9 => {
                for i in 0..n {
                    c.a[i] *= 1e-8;
                    c.b[i] *= 1e-8;
                }
            }
            _ => {}
        }
        (c, lim, delta, next_lo, next_hi)
    }

    #[test]
    fn stage_is_the_vertex_enumeration_to_the_bit() {
        let mut r = Rng(0x9e37_79b9_7f4a_7c15);
        let kinds = 10;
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
                let program = StageProgram::new(&c, delta);
                let mut gamma = [0.0; MAX_ROWS];
                program.gamma(&c, None, &lim, next_lo, next_hi, &mut gamma);
                let (hp, m) = stage_rows(&c, &lim, delta, next_lo, next_hi);
                assert_eq!(
                    stage_vertices(&hp[..m]).0.to_bits(),
                    want.0.to_bits(),
                    "the enumeration"
                );
                if want.0 <= want.1 {
                    nonempty += 1;
                }
                if let Some(x) = program.reached_max(&gamma) {
                    assert!(
                        x <= want.1,
                        "kind {kind} case {case}: reached {x} above the maximum {}",
                        want.1
                    );
                }
                if let Some(f) = program.solve_fast(&gamma) {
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

    #[test]
    fn the_programme_with_the_far_end_is_its_vertex_enumeration_to_the_bit() {
        // Node k's rows, then node k + 1's at x + 2Δu (`with_end`, `gamma_ends`), against the
        // enumeration of the same half-planes, with and without offsets.
        let mut r = Rng(0x2545_f491_4f6c_dd1d);
        let (mut fast, mut nonempty, cases) = (0usize, 0usize, 60_000usize);
        for case in 0..cases {
            let kind = case % 10;
            let (c, lim, delta, next_lo, next_hi) = programme(&mut r, kind);
            let (mut c1, _, _, _, _) = programme(&mut r, 0);
            c1.n = c.n;
            let mut o = [0.0; MAX_DOF];
            let mut o1 = [0.0; MAX_DOF];
            for i in 0..c.n {
                o[i] = r.range(-0.3, 0.3);
                o1[i] = r.range(-0.3, 0.3);
            }
            let with_offsets = case % 2 == 0;
            let (oa, ob) = if with_offsets {
                (Some(&o), Some(&o1))
            } else {
                (None, None)
            };
            let program = StageProgram::with_end(&c, &c1, delta);
            let mut gamma = [0.0; MAX_ROWS];
            program.gamma_ends(&c, oa, &c1, ob, &lim, next_lo, next_hi, &mut gamma);
            let mut hp = [[0.0f64; 3]; MAX_ROWS];
            for k in 0..program.m {
                hp[k] = [program.alpha[k], program.beta[k], gamma[k]];
            }
            let want = stage_vertices(&hp[..program.m]);
            let got = program.solve(&gamma);
            assert!(
                got.0.to_bits() == want.0.to_bits() && got.1.to_bits() == want.1.to_bits(),
                "case {case}: {got:?} against the enumeration's {want:?}"
            );
            // The far end's rows as built: node k + 1's torque at x + 2Δu.
            for i in 0..c.n {
                let (x, u) = (0.7, -0.2);
                let row = 2 * (c.n + i);
                let torque = c1.a[i] * u + c1.b[i] * (x + 2.0 * delta * u);
                let via = program.alpha[row] * x + program.beta[row] * u;
                assert!((torque - via).abs() <= 1e-12 * (1.0 + torque.abs()));
            }
            if want.0 <= want.1 {
                nonempty += 1;
            }
            fast += usize::from(program.solve_fast(&gamma).is_some());
        }
        eprintln!("with the far end: fast path {fast} of {cases} ({nonempty} non-empty)");
        assert!(
            nonempty > 0 && fast > 0,
            "{fast} fast of {nonempty} non-empty"
        );
    }
}

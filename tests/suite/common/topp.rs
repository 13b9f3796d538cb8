//! An independent time-optimal path parameterisation for the tests: reachability analysis
//! (TOPP-RA, Pham & Pham 2018) on a fine uniform grid, with each stage's 2-variable linear
//! programme solved by brute-force vertex enumeration. The path dynamics come from Newton–Euler
//! inverse dynamics with θ', θ'' by finite differences of inverse kinematics, not from the
//! planner's own coefficients.
#![allow(dead_code)]

use pathtrack::model::{ik, kinematics, rnea, Chain, ModelData};
use pathtrack::path::PathMap;

/// Torque coefficients `τ = a s̈ + b ṡ² + c` at grid point s, by inverse dynamics.
fn coefficients(
    chain: &Chain,
    path: &dyn PathMap,
    s: f64,
    seed: &[f64],
    ds: f64,
) -> (Vec<[f64; 3]>, [f64; 3], Vec<f64>) {
    let n = chain.dof();
    let mut ik_data = ModelData::new(chain);
    let mut point = [0.0; 3];
    let theta = |ik_data: &mut ModelData, s: f64| {
        let mut target = [0.0; 3];
        path.desired_point(s, &mut target[..n]);
        let mut q = [0.0; 3];
        q[..n].copy_from_slice(&seed[..n]);
        ik::damped_least_squares(chain, ik_data, &target[..n], &mut q[..n]).unwrap();
        q
    };
    path.desired_point(s, &mut point[..n]);
    let q0 = theta(&mut ik_data, s);
    let mut d1 = vec![0.0; n];
    let mut d2 = vec![0.0; n];
    // Within three steps of a curvature break, one-sided differences on s's side (the
    // interval to the right of s is the one whose stage uses these rows).
    if let Some(b) = path.breaks().into_iter().find(|b| (s - b).abs() < 3.0 * ds) {
        let h = if s < b { -ds } else { ds };
        let q1 = theta(&mut ik_data, s + h);
        let q2 = theta(&mut ik_data, s + 2.0 * h);
        let q3 = theta(&mut ik_data, s + 3.0 * h);
        for i in 0..n {
            d1[i] = (-3.0 * q0[i] + 4.0 * q1[i] - q2[i]) / (2.0 * h);
            d2[i] = (2.0 * q0[i] - 5.0 * q1[i] + 4.0 * q2[i] - q3[i]) / (ds * ds);
        }
    } else {
        let qp = theta(&mut ik_data, s + ds);
        let qm = theta(&mut ik_data, s - ds);
        for i in 0..n {
            d1[i] = (qp[i] - qm[i]) / (2.0 * ds);
            d2[i] = (qp[i] - 2.0 * q0[i] + qm[i]) / (ds * ds);
        }
    }
    let mut data = ModelData::new(chain);
    kinematics::forward_kinematics(chain, &mut data, &q0[..n]);
    let zero = vec![0.0; n];
    let mut id = |qd: &[f64], qdd: &[f64]| -> Vec<f64> {
        rnea::inverse_dynamics(chain, &mut data, qd, qdd, true);
        data.tau.iter().copied().collect()
    };
    let c = id(&zero, &zero);
    let a_plus_c = id(&zero, &d1);
    let b_plus_c = id(&d1, &d2);
    let rows = (0..n)
        .map(|i| [a_plus_c[i] - c[i], b_plus_c[i] - c[i], c[i]])
        .collect();
    (rows, q0, d1)
}

/// Maximum x in the stage LP {(x, u): lo ≤ a u + b x + c ≤ hi for every row,
/// x + 2Δu ∈ [0, x_next_max], 0 ≤ x ≤ x_cap}, by enumerating the vertices of the feasible
/// polygon (`x_cap`: the node's velocity rows, `θ'_i² x ≤ v_i²`).
fn max_x(rows: &[[f64; 3]], limits: &[f64], delta: f64, x_next_max: f64, x_cap: f64) -> f64 {
    // Half-planes α x + β u ≤ γ.
    let mut hp: Vec<[f64; 3]> = Vec::new();
    for (r, l) in rows.iter().zip(limits) {
        let [a, b, c] = *r;
        hp.push([b, a, l - c]);
        hp.push([-b, -a, l + c]);
    }
    hp.push([1.0, 2.0 * delta, x_next_max]);
    hp.push([-1.0, -2.0 * delta, 0.0]);
    hp.push([-1.0, 0.0, 0.0]);
    if x_cap.is_finite() {
        hp.push([1.0, 0.0, x_cap]);
    }
    let feasible = |x: f64, u: f64| {
        hp.iter()
            .all(|h| h[0] * x + h[1] * u <= h[2] + 1e-9 * (1.0 + h[2].abs()))
    };
    let mut best = f64::NEG_INFINITY;
    for i in 0..hp.len() {
        for j in i + 1..hp.len() {
            let (a1, b1, c1) = (hp[i][0], hp[i][1], hp[i][2]);
            let (a2, b2, c2) = (hp[j][0], hp[j][1], hp[j][2]);
            let det = a1 * b2 - a2 * b1;
            if det.abs() < 1e-14 {
                continue;
            }
            let x = (c1 * b2 - c2 * b1) / det;
            let u = (a1 * c2 - a2 * c1) / det;
            if feasible(x, u) && x > best {
                best = x;
            }
        }
    }
    best
}

/// Largest feasible u at x under the stage rows and `x + 2Δu ≤ x_next_max`.
fn max_u(rows: &[[f64; 3]], limits: &[f64], delta: f64, x: f64, x_next_max: f64) -> f64 {
    let mut hi = (x_next_max - x) / (2.0 * delta);
    for (r, l) in rows.iter().zip(limits) {
        let [a, b, c] = *r;
        if a.abs() < 1e-14 {
            continue;
        }
        let (u1, u2) = ((l - b * x - c) / a, (-l - b * x - c) / a);
        hi = hi.min(u1.max(u2));
    }
    hi
}

/// The stage coefficients on `n` uniform intervals: the interval Δ, the rows at each node,
/// and each node's velocity cap `min_i (v_i / θ'_i)²` under `vlimits` (infinite where none).
fn rows_on_grid(
    chain: &Chain,
    path: &dyn PathMap,
    seed: &[f64],
    n: usize,
    vlimits: &[f64],
) -> (f64, Vec<Vec<[f64; 3]>>, Vec<f64>) {
    let (s0, sf) = path.s_range();
    let delta = (sf - s0) / n as f64;
    let ds = 1e-4 * (sf - s0);
    let mut rows = Vec::with_capacity(n + 1);
    let mut caps = Vec::with_capacity(n + 1);
    let mut q = seed.to_vec();
    for k in 0..=n {
        let s = s0 + delta * k as f64;
        let (r, q0, d1) = coefficients(chain, path, s, &q, ds);
        q = q0[..chain.dof()].to_vec();
        rows.push(r);
        let cap = d1
            .iter()
            .zip(vlimits)
            .filter(|(d, v)| v.is_finite() && **d != 0.0)
            .map(|(d, v)| (v / d).powi(2))
            .fold(f64::INFINITY, f64::min);
        caps.push(cap);
    }
    (delta, rows, caps)
}

/// Backward: the upper edges `K_i⁺` of the controllable sets (rest at the end).
fn upper_edges(rows: &[Vec<[f64; 3]>], limits: &[f64], delta: f64, caps: &[f64]) -> Vec<f64> {
    let n = rows.len() - 1;
    let mut k_max = vec![0.0; n + 1];
    for i in (0..n).rev() {
        k_max[i] = max_x(&rows[i], limits, delta, k_max[i + 1], caps[i]).max(0.0);
    }
    k_max
}

/// The upper edges `K_i⁺` of the controllable sets on `n` uniform intervals (rest at the end).
pub fn controllable_upper(
    chain: &Chain,
    path: &dyn PathMap,
    seed: &[f64],
    limits: &[f64],
    n: usize,
) -> Vec<f64> {
    let (delta, rows, caps) = rows_on_grid(chain, path, seed, n, &[]);
    upper_edges(&rows, limits, delta, &caps)
}

/// The minimum rest-to-rest duration along `path` under `|τ_i| ≤ limits_i`, on `n` intervals.
pub fn duration(chain: &Chain, path: &dyn PathMap, seed: &[f64], limits: &[f64], n: usize) -> f64 {
    duration_with_velocity(chain, path, seed, limits, &[], n)
}

/// [`duration`] with each joint's speed bounded too, `|θ'_i ṡ| ≤ vlimits_i` at every node (the
/// velocity rows of the stage programmes).
pub fn duration_with_velocity(
    chain: &Chain,
    path: &dyn PathMap,
    seed: &[f64],
    limits: &[f64],
    vlimits: &[f64],
    n: usize,
) -> f64 {
    let (delta, rows, caps) = rows_on_grid(chain, path, seed, n, vlimits);
    let k_max = upper_edges(&rows, limits, delta, &caps);
    // Forward: greedy maximum acceleration within the controllable sets.
    let mut x = vec![0.0; n + 1];
    for i in 0..n {
        let u = max_u(&rows[i], limits, delta, x[i], k_max[i + 1]);
        x[i + 1] = (x[i] + 2.0 * delta * u).clamp(0.0, k_max[i + 1]);
    }
    (0..n)
        .map(|i| 2.0 * delta / (x[i].sqrt() + x[i + 1].sqrt()))
        .sum()
}

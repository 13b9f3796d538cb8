//! Controllable sets (method §8, Pham & Pham 2018) of the paper's lap against the independent
//! reachability reference of `tests/suite/common/topp.rs` (Newton–Euler coefficients by finite
//! differences of inverse kinematics, not the planner's), and the time-optimal profile as the
//! greedy pass inside them.

use crate::common;

use crate::common::repo;
use pathtrack::model::Chain;
use pathtrack::path::{Circle, PathMap};
use pathtrack::plan::{plan, ControllableSets, PlanOptions};

use crate::common::topp;

const SEED: [f64; 2] = [0.0, 1.5];
const LIMITS: [f64; 2] = [2.0, 1.0];

#[test]
fn controllable_sets_of_the_paper_lap_match_the_reachability_reference() {
    let chain = Chain::from_file(repo("models/scara.urdf"), None).unwrap();
    let circle = Circle::new([0.0, 0.4], 0.1, 0.0, true, 1.0);
    let n = 2000;
    let (s0, sf) = circle.s_range();
    let grid: Vec<f64> = (0..=n)
        .map(|k| s0 + (sf - s0) * k as f64 / n as f64)
        .collect();
    let sets = ControllableSets::compute(&chain, &circle, &grid, &SEED, &LIMITS, 0.0).unwrap();
    let reference = topp::controllable_upper(&chain, &circle, &SEED, &LIMITS, n);
    let scale = reference.iter().copied().fold(0.0, f64::max);
    let mut worst: f64 = 0.0;
    for (k, (ours, theirs)) in sets.upper.iter().zip(&reference).enumerate() {
        let d = (ours - theirs).abs() / scale;
        worst = worst.max(d);
        assert!(
            sets.lower[k] <= sets.upper[k] + 1e-12,
            "empty set at s = {}",
            grid[k]
        );
    }
    println!(
        "K⁺ against the reference on {n} intervals: {worst:.2e} of the largest K⁺ ({scale:.3})"
    );
    assert!(
        worst < 1.1e-6,
        "K⁺ differs by {worst:.2e} of its scale (measured 9.55e-7)"
    );
    // Rest at the end; the start is controllable from rest.
    assert_eq!(*sets.upper.last().unwrap(), 0.0);
    assert_eq!(sets.lower[0], 0.0);
    // The greedy forward pass inside the sets is the reference's time-optimal profile on the
    // same grid; both are first order in the grid (u constant per interval), so they sit
    // below the planner's lap by O(Δ) (5.7e-4 at 2000 intervals, 4.8e-5 at 20000).
    let greedy = sets.greedy_duration(&LIMITS);
    let same_grid = topp::duration(&chain, &circle, &SEED, &LIMITS, n);
    let planned = plan(&chain, &circle, &SEED, &PlanOptions::default())
        .unwrap()
        .duration;
    let rel = (greedy - same_grid).abs() / same_grid;
    let to_plan = (greedy - planned).abs() / planned;
    println!("greedy pass {greedy:.7} s, reference on the grid {same_grid:.7} s ({rel:.1e}), planner {planned:.7} s ({to_plan:.1e})");
    assert!(
        rel < 7e-8,
        "greedy {greedy} vs reference {same_grid}: {rel:.2e} (measured 6.0e-8)"
    );
    assert!(
        to_plan < 6.5e-4,
        "greedy {greedy} vs planner {planned}: {to_plan:.2e} (measured 5.7e-4)"
    );
    // A robustness margin shrinks every set.
    let robust = ControllableSets::compute(&chain, &circle, &grid, &SEED, &LIMITS, 0.05).unwrap();
    assert!(robust
        .upper
        .iter()
        .zip(&sets.upper)
        .all(|(r, s)| *r <= *s + 1e-12));
    assert!(ControllableSets::compute(&chain, &circle, &grid, &SEED, &LIMITS, 1.0).is_err());
}

#[test]
fn the_controllable_set_peer_is_a_kind_with_a_checked_margin() {
    let dir = tempfile::tempdir().unwrap();
    let f = common::scenario_variant(dir.path(), "beyond_nominal_full", "bad_margin", |s| {
        s.replace("margin = 0.05 ", "margin = 1.5 ")
    });
    let (code, _, stderr) = common::pathtrack(&["run", &f, "--no-record"]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(
        stderr.contains("controller.controllable-set.margin") && stderr.contains("1.5"),
        "{stderr}"
    );
    // At the full limits, no friction, the peer stays on the path (measured 0.0222 mm) where
    // the paper's method loses 9.5 mm; the bounds of the scenario hold both.
    let (code, stdout, stderr) =
        common::pathtrack(&["check", "scenarios/beyond_nominal_full.toml"]);
    assert_eq!(code, Some(0), "{stdout}{stderr}");
}

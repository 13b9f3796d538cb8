//! The planner at its defaults (issue 26): without a resolution it refines its grid until the
//! replay finds at most 0.05 % torque excess, on every curve type the bench takes, at the
//! duration of a fine uniform plan; an unrefined default is the explicit plan bit for bit; the
//! convergence table of docs/planner.md; random splines and polylines; sweeps over path keys.

use std::sync::Arc;

use crate::common::{repo, scenario_variant};
use pathtrack::bench::prepare;
use pathtrack::model::Chain;
use pathtrack::path::curve::{ArcLength, CubicSpline, Ellipse};
use pathtrack::path::{
    BlendedPolyline, Circle, CubicSpline3, Cylinder, PathMap, Segment, SpaceCurve, TubeMap,
    TubeMap3,
};
use pathtrack::plan::{plan, Plan, PlanOptions, TARGET_EXCESS};
use pathtrack::scenario::Scenario;
use pathtrack::study::{sweep_scenarios, Axis, SweepGrid};
use proptest::prelude::*;
use proptest::test_runner::{Config, FileFailurePersistence};

const MARGIN: f64 = 0.9;
/// The "converged optimum": a uniform plan this fine (its duration moves by < 2e-7 relative
/// from 8000 to 16000 intervals on the 30 mm blends).
const FINE: usize = 16_000;

fn scara() -> Chain {
    Chain::from_file(repo("models/scara.urdf"), None).unwrap()
}

fn rrp() -> Chain {
    Chain::from_file(repo("models/scara_rrp.urdf"), None).unwrap()
}

fn at_default(chain: &Chain, path: &dyn PathMap, seed: &[f64]) -> Plan {
    let mut o = PlanOptions::default();
    o.torque_margin = MARGIN;
    plan(chain, path, seed, &o).unwrap_or_else(|e| panic!("{}: {e}", path.describe()))
}

fn at(chain: &Chain, path: &dyn PathMap, seed: &[f64], resolution: usize, verify: bool) -> Plan {
    let mut o = PlanOptions::default();
    o.resolution = Some(resolution);
    o.torque_margin = MARGIN;
    o.verify_factor = if verify { 10 } else { 0 };
    plan(chain, path, seed, &o).unwrap_or_else(|e| panic!("{}: {e}", path.describe()))
}

fn tube(line: BlendedPolyline) -> TubeMap {
    TubeMap::new(Arc::new(line), 1.0)
}

fn polyline(points: &[[f64; 2]], radius: f64, closed: bool) -> TubeMap {
    tube(BlendedPolyline::new(points, radius, closed).unwrap())
}

fn spline(points: &[[f64; 2]], closed: bool) -> TubeMap {
    TubeMap::new(
        Arc::new(ArcLength::new(CubicSpline::new(points, closed).unwrap())),
        1.0,
    )
}

/// The pick-and-place move of `scenarios/pick_and_place.toml` with blends of `radius`.
fn pick_and_place(radius: f64) -> TubeMap {
    polyline(
        &[[0.15, 0.30], [0.15, 0.45], [-0.15, 0.45], [-0.15, 0.30]],
        radius,
        false,
    )
}

/// A 150° corner: 0.2 m segments, the direction turning by 150° (an interior angle of 30°),
/// a 30 mm blend.
fn corner150() -> TubeMap {
    let a = (-150f64).to_radians();
    let p1 = [0.0, 0.45];
    polyline(
        &[
            [-0.2, 0.45],
            p1,
            [p1[0] + 0.2 * a.cos(), p1[1] + 0.2 * a.sin()],
        ],
        0.03,
        false,
    )
}

/// A random polyline of the workspace with 30 mm blends whose layer at its last break is sharp:
/// with Heun's steps only, 27.1, 15.7, 7.5, 2.8 % at 500–4000 uniform intervals (the excess
/// falling first-order, as in issue 26).
fn sharp_layer() -> TubeMap {
    polyline(
        &[
            [-0.22706431996273888, 0.4843642071515635],
            [0.18025334352988884, 0.4706927971017102],
            [0.44912173835980823, 0.2014338624506069],
            [-0.3093357668261867, 0.22418526297173336],
        ],
        0.03,
        false,
    )
}

const CONTOUR: [[f64; 2]; 8] = [
    [0.12, 0.40],
    [0.08, 0.49],
    [0.00, 0.47],
    [-0.08, 0.50],
    [-0.12, 0.41],
    [-0.07, 0.32],
    [0.00, 0.31],
    [0.07, 0.32],
];

/// A case: its name, the arm, the path, the IK seed.
type Case<'a> = (&'a str, &'a Chain, Box<dyn PathMap>, &'a [f64]);

#[test]
fn every_curve_type_plans_at_the_defaults_within_the_targets() {
    let (scara, rrp) = (scara(), rrp());
    let s2 = [0.0, 1.5];
    let s3 = [0.0, 1.5, 0.0];
    let ring3 = [
        [0.10, 0.40, 0.00],
        [0.07, 0.47, 0.04],
        [0.00, 0.50, 0.01],
        [-0.07, 0.47, -0.03],
        [-0.10, 0.40, 0.00],
        [-0.07, 0.33, 0.04],
        [0.00, 0.30, 0.00],
        [0.07, 0.33, -0.02],
    ];
    let space = |closed: bool| {
        let pts: &[[f64; 3]] = if closed { &ring3 } else { &ring3[..5] };
        TubeMap3::new(
            Arc::new(SpaceCurve::new(CubicSpline3::new(pts, closed).unwrap()).unwrap()),
            1.0,
        )
    };
    // A 2.1 m zig-zag with 30 mm blends: the longest path of the goals.
    let zigzag = polyline(
        &[
            [0.30, 0.20],
            [-0.30, 0.20],
            [-0.30, 0.45],
            [0.30, 0.45],
            [0.30, 0.25],
            [-0.20, 0.30],
        ],
        0.03,
        false,
    );
    let cases: Vec<Case> = vec![
        (
            "circle",
            &scara,
            Box::new(Circle::new([0.0, 0.4], 0.1, 0.0, true, 1.0)),
            &s2,
        ),
        (
            "segment",
            &scara,
            Box::new(Segment::new([0.15, 0.3], [-0.1, 0.45])),
            &s2,
        ),
        (
            "cylinder",
            &rrp,
            Box::new(Cylinder::new([0.0, 0.4], 0.1, 0.02, 0.0, true, 1.0)),
            &s3,
        ),
        (
            "ellipse",
            &scara,
            Box::new(TubeMap::new(
                Arc::new(ArcLength::new(Ellipse::new(
                    [0.0, 0.4],
                    [0.12, 0.06],
                    0.3,
                    0.0,
                    true,
                ))),
                1.0,
            )),
            &s2,
        ),
        (
            "spline closed",
            &scara,
            Box::new(spline(&CONTOUR, true)),
            &s2,
        ),
        (
            "spline open",
            &scara,
            Box::new(spline(&CONTOUR[..5], false)),
            &s2,
        ),
        ("spline 3-D closed", &rrp, Box::new(space(true)), &s3),
        ("spline 3-D open", &rrp, Box::new(space(false)), &s3),
        ("polyline open", &scara, Box::new(pick_and_place(0.03)), &s2),
        (
            "polyline closed",
            &scara,
            Box::new(polyline(
                &[[0.15, 0.30], [0.15, 0.45], [-0.15, 0.45], [-0.15, 0.30]],
                0.03,
                true,
            )),
            &s2,
        ),
        (
            "polyline 10 mm",
            &scara,
            Box::new(pick_and_place(0.01)),
            &s2,
        ),
        ("150° corner", &scara, Box::new(corner150()), &s2),
        // A polyline whose break layer is sharp (convergence_table_at_curvature_breaks).
        (
            "polyline, sharp layer",
            &scara,
            Box::new(sharp_layer()),
            &s2,
        ),
        ("zig-zag 2.1 m", &scara, Box::new(zigzag), &s2),
    ];
    let mut failures = Vec::new();
    for (name, chain, path, seed) in &cases {
        let p = at_default(chain, path.as_ref(), seed);
        let fine = at(chain, path.as_ref(), seed, FINE, false).duration;
        let rel = (p.duration - fine).abs() / fine;
        println!(
            "{name:18} {:.3} m: resolution {:6} ({} nodes), replay excess {:.4} %, duration {:.7} s, {:.1e} from {FINE} intervals, planned in {:.1} ms",
            path.length(),
            p.resolution,
            p.s.len(),
            p.max_torque_excess * 100.0,
            p.duration,
            rel,
            p.plan_time_ms
        );
        assert!(p.resolution_auto, "{name}");
        // The goal is 2e-4; measured at most 8.9e-5 (the 3-D ring, 2.0e-4 before the rest
        // intervals' time error was estimated).
        if p.max_torque_excess > TARGET_EXCESS || rel > 1e-4 {
            failures.push(format!(
                "{name}: excess {:.4} % (target 0.05 %), duration {rel:.1e} from the fine plan (goal 2e-4, measured at most 8.9e-5)",
                p.max_torque_excess * 100.0
            ));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn a_nearly_straight_corner_plans_at_the_default() {
    // Issue 26's refused polyline: its second corner turns by 0.107°, so that its 10 mm blend
    // is an arc of 18.7 µm between two curvature breaks, shorter than the replay's difference
    // step then (2e-4 of the path, 130 µm). The replay's one-sided differences crossed the other
    // break there and found 34.4-35.1 % at every resolution (s = 0.4678); with exact θ'' on
    // the arc's own piece the plan passes (measured 616 intervals, 0.0269 %).
    let chain = scara();
    let path = polyline(
        &[
            [0.2348, 0.0857],
            [0.2369, 0.2666],
            [-0.0532, 0.2861],
            [-0.2312, 0.2984],
        ],
        0.01,
        false,
    );
    let breaks = path.breaks();
    let gap = breaks
        .windows(2)
        .map(|w| w[1] - w[0])
        .fold(f64::INFINITY, f64::min);
    assert!(gap < 2e-5, "the shortest piece: {gap:.3e} m");
    let p = at_default(&chain, &path, &[0.0, 1.5]);
    let fine = at(&chain, &path, &[0.0, 1.5], 8000, true);
    let rel = (p.duration - fine.duration).abs() / fine.duration;
    println!(
        "shortest piece {gap:.3e} m; default: {} intervals, excess {:.4} % at s = {:.4}, duration {:.9} s, {rel:.1e} from 8000 intervals (excess {:.4} %)",
        p.resolution,
        p.max_torque_excess * 100.0,
        p.max_excess_s,
        p.duration,
        fine.max_torque_excess * 100.0
    );
    assert!(
        p.max_torque_excess <= TARGET_EXCESS,
        "{}",
        p.max_torque_excess
    );
    assert!(rel <= 2e-4, "{rel:.1e}");
}

#[test]
fn tight_turns_plan_at_the_default() {
    // docs/planner.md: the paths whose default stalled above the target on the replay's own
    // differences of θ(s) (a step of 2e-4 of the path) before its θ'' was exact — 5 mm blends
    // (0.05-0.23 %), open splines that double back in a hairpin of millimetres (0.0587 % and
    // 0.0922 %) — and the closed spline whose start from rest was slow.
    let chain = scara();
    let cases: [(&str, TubeMap); 4] = [
        ("pick-and-place, 5 mm blends", pick_and_place(0.005)),
        (
            "hairpin spline 1",
            spline(
                &[
                    [0.2348, 0.0857],
                    [0.4064, 0.1483],
                    [0.3424, 0.1524],
                    [0.1948, 0.1567],
                    [0.1249, 0.2166],
                    [-0.1968, 0.1542],
                ],
                false,
            ),
        ),
        (
            "hairpin spline 2",
            spline(
                &[
                    [0.2348, 0.0857],
                    [0.4077, 0.1488],
                    [0.1915, 0.3305],
                    [-0.3143, 0.2640],
                    [-0.2055, 0.1423],
                    [-0.2879, 0.1560],
                ],
                false,
            ),
        ),
        (
            "closed spline, 1.64 m",
            spline(
                &[
                    [0.2344, 0.1390],
                    [0.1478, 0.2017],
                    [0.2376, 0.3794],
                    [-0.0089, 0.4832],
                    [-0.2222, 0.1502],
                    [-0.2639, 0.1290],
                ],
                true,
            ),
        ),
    ];
    let mut failures = Vec::new();
    for (name, path) in &cases {
        let p = at_default(&chain, path, &[0.0, 1.5]);
        let fine = at(&chain, path, &[0.0, 1.5], FINE, false).duration;
        let rel = (p.duration - fine).abs() / fine;
        println!(
            "{name}: {:.3} m, {} intervals, excess {:.4} % at s = {:.4}, duration {:.7} s, {rel:.1e} from {FINE} intervals ({fine:.7} s), planned in {:.1} ms",
            path.length(),
            p.resolution,
            p.max_torque_excess * 100.0,
            p.max_excess_s,
            p.duration,
            p.plan_time_ms
        );
        // Measured at most 5.9e-5 (the closed 1.64 m spline; the goal 2e-4).
        if p.max_torque_excess > TARGET_EXCESS || rel > 1e-4 {
            failures.push(format!(
                "{name}: excess {:.4} %, duration {rel:.1e} from the fine plan (measured at most 5.9e-5)",
                p.max_torque_excess * 100.0
            ));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn an_unrefined_default_is_the_explicit_plan_bit_for_bit() {
    // The paper's circle meets the target at 500 intervals (0.027 %): the default keeps them,
    // and every bit of the plan.
    let chain = scara();
    let circle = Circle::new([0.0, 0.4], 0.1, 0.0, true, 1.0);
    let auto = plan(&chain, &circle, &[0.0, 1.5], &PlanOptions::default()).unwrap();
    let mut o = PlanOptions::default();
    o.resolution = Some(500);
    let fixed = plan(&chain, &circle, &[0.0, 1.5], &o).unwrap();
    assert!(auto.resolution_auto && !fixed.resolution_auto);
    assert_eq!(auto.resolution, 500);
    assert_eq!(auto.duration.to_bits(), fixed.duration.to_bits());
    assert_eq!(auto.s, fixed.s);
    assert_eq!(auto.x, fixed.x);
    assert_eq!(auto.u_start, fixed.u_start);
    assert_eq!(auto.max_torque_excess, fixed.max_torque_excess);
    println!(
        "circle at the default: {} intervals, {:.4} % excess, {:.7} s",
        auto.resolution,
        auto.max_torque_excess * 100.0,
        auto.duration
    );
}

/// One row of the convergence table: replay excess (%) and duration (s) at 500, 1000, 2000,
/// 4000 intervals, as measured.
struct Row {
    name: &'static str,
    path: TubeMap,
    excess: [f64; 4],
    duration: [f64; 4],
}

#[test]
fn convergence_table_at_curvature_breaks() {
    // docs/planner.md, "Convergence at curvature breaks". Measured on the reference arm at a
    // torque margin of 0.9; the planner is deterministic, so the figures are checked to 2 %
    // (excess) and 1e-7 relative (duration).
    let rows = [
        Row {
            name: "10 mm blends",
            path: pick_and_place(0.01),
            excess: [3.2637, 1.3062, 0.3491, 0.0987],
            duration: [0.990132120, 0.990299377, 0.990345350, 0.990357700],
        },
        Row {
            name: "30 mm blends",
            path: pick_and_place(0.03),
            excess: [0.4223, 0.1218, 0.0311, 0.0078],
            duration: [0.915700336, 0.915726666, 0.915734975, 0.915736980],
        },
        Row {
            name: "100 mm blends",
            path: pick_and_place(0.1),
            excess: [0.0206, 0.0083, 0.0016, 0.0004],
            duration: [0.712572994, 0.712574348, 0.712575025, 0.712575175],
        },
        Row {
            name: "sharp layer",
            path: sharp_layer(),
            excess: [2.5054, 1.2161, 0.3204, 0.0822],
            duration: [1.732834399, 1.733091627, 1.733168132, 1.733194342],
        },
        Row {
            name: "150° corner",
            path: corner150(),
            excess: [0.0185, 0.0045, 0.0011, 0.0003],
            duration: [0.612861160, 0.612873937, 0.612877823, 0.612879032],
        },
    ];
    let chain = scara();
    let mut failures = Vec::new();
    for row in &rows {
        let fine = at(&chain, &row.path, &[0.0, 1.5], FINE, false).duration;
        let default = at_default(&chain, &row.path, &[0.0, 1.5]);
        for (j, res) in [500, 1000, 2000, 4000].into_iter().enumerate() {
            let p = at(&chain, &row.path, &[0.0, 1.5], res, false);
            let v = pathtrack::plan::verify::replay(&p, &chain, &row.path, 10).unwrap();
            let e = v.max_excess * 100.0;
            println!(
                "{:14} {res:5}: excess {e:.4} % at s = {:.5}, duration {:.9} s ({:.1e} from {FINE})",
                row.name,
                v.at_s,
                p.duration,
                (p.duration - fine).abs() / fine
            );
            // Printed to four decimals: the smallest figures are checked to half a unit there.
            if (e - row.excess[j]).abs() > 0.02 * row.excess[j] + 5e-5 {
                failures.push(format!(
                    "{} at {res}: {e:.4} % (measured {})",
                    row.name, row.excess[j]
                ));
            }
            if (p.duration - row.duration[j]).abs() > 1e-7 * row.duration[j] {
                failures.push(format!(
                    "{} at {res}: {:.9} s (measured {})",
                    row.name, p.duration, row.duration[j]
                ));
            }
        }
        println!(
            "{:14} default: {} intervals, {} nodes, excess {:.4} %, duration {:.9} s ({:.1e} from {FINE})",
            row.name,
            default.resolution,
            default.s.len(),
            default.max_torque_excess * 100.0,
            default.duration,
            (default.duration - fine).abs() / fine
        );
        if default.max_torque_excess > TARGET_EXCESS {
            failures.push(format!(
                "{} default: {:.4} %",
                row.name,
                default.max_torque_excess * 100.0
            ));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

fn config(cases: u32) -> Config {
    Config {
        cases,
        failure_persistence: Some(Box::new(FileFailurePersistence::Off)),
        ..Config::default()
    }
}

/// Points in the reference arm's workspace, by polar coordinates about its base, in the order
/// of their angle (a curve sweeping across the workspace rather than a knot of loops).
fn workspace_points(count: usize) -> impl Strategy<Value = Vec<[f64; 2]>> {
    prop::collection::vec((0.25f64..0.52, 0.35f64..2.8), count..=count).prop_map(|mut v| {
        v.sort_by(|a, b| a.1.total_cmp(&b.1));
        v.into_iter()
            .map(|(r, a)| [r * a.cos(), r * a.sin()])
            .collect()
    })
}

/// The default's figures on a random path whose fine uniform plan passes its own replay (a
/// random path may leave the workspace or cross a singularity, and such a path is not the
/// default's business). The polyline once refused at every resolution, through
/// [[0.2348, 0.0857], [0.2369, 0.2666], [-0.0532, 0.2861], [-0.2312, 0.2984]] with 10 mm
/// blends, plans since the replay takes exact derivatives on each smooth piece
/// (`a_nearly_straight_corner_plans_at_the_default`, docs/planner.md).
fn check_default(path: &dyn PathMap) -> Result<(), TestCaseError> {
    let chain = scara();
    let mut o = PlanOptions::default();
    o.resolution = Some(8000);
    o.torque_margin = MARGIN;
    o.verify_factor = 10;
    let Ok(fine) = plan(&chain, path, &[0.0, 1.5], &o) else {
        return Err(TestCaseError::reject("no fine plan that passes its replay"));
    };
    let p = at_default(&chain, path, &[0.0, 1.5]);
    let rel = (p.duration - fine.duration).abs() / fine.duration;
    println!(
        "{}: {:.3} m, resolution {}, excess {:.4} %, duration {rel:.1e} from 8000 intervals",
        path.describe(),
        path.length(),
        p.resolution,
        p.max_torque_excess * 100.0
    );
    prop_assert!(
        p.max_torque_excess <= TARGET_EXCESS,
        "excess {:.4} %",
        p.max_torque_excess * 100.0
    );
    prop_assert!(
        rel <= 2e-4,
        "duration {} vs {}: {rel:.1e}",
        p.duration,
        fine.duration
    );
    Ok(())
}

proptest! {
    #![proptest_config(config(12))]

    #[test]
    fn random_polylines_plan_at_the_default(
        points in workspace_points(4),
        radius in 0.005f64..0.08,
    ) {
        // Blend radii that fit: a radius too large for its corner is the user's error. Down to
        // 5 mm since the replay's θ'' is exact (its differences, a step of 2e-4 of the path,
        // were 0.05-0.23 % inexact on a 5 mm arc): 30 random polylines with 5-10 mm blends
        // measured 0.0172-0.0332 % at the default, 1.5e-7 to 6.1e-5 from 8000 intervals.
        let line = BlendedPolyline::new(&points, radius, false);
        prop_assume!(line.is_ok());
        check_default(&tube(line.unwrap()))?;
    }

    // Random splines, a tight hairpin among them: measured at 30 cases, 0.0171-0.0500 % at
    // the default, 6.8e-7 to 1.6e-4 from 8000 intervals. Before the replay's θ'' was exact, splines
    // with a hairpin of a few millimetres' radius stalled at 0.058-0.135 % on its own differences.
    #[test]
    fn random_splines_plan_at_the_default(points in workspace_points(6), closed in any::<bool>()) {
        let curve = CubicSpline::new(&points, closed);
        prop_assume!(curve.is_ok());
        let path = TubeMap::new(Arc::new(ArcLength::new(curve.unwrap())), 1.0);
        check_default(&path)?;
    }
}

#[test]
fn a_sweep_over_path_keys_plans_each_point_at_the_default() {
    // pick_and_place has no resolution key: every blend radius plans at the default, within
    // its target (at 500 intervals 10 mm blends find 3.3 %, refused). (The points are an
    // array, not a key a sweep can set.)
    let dir = tempfile::tempdir().unwrap();
    let text = scenario_variant(dir.path(), "pick_and_place", "sweep", |t| t);
    assert!(!text.contains("resolution"));
    let base = Scenario::load(dir.path().join("sweep.toml")).unwrap();
    let doc: toml::Table = toml::from_str(&base.text).unwrap();
    for axis in ["path.blend_radius=0.01,0.03,0.06"] {
        let grid = SweepGrid {
            axes: vec![Axis::parse(axis, &doc).unwrap()],
        };
        let indices: Vec<usize> = (0..grid.len()).collect();
        for (i, s) in sweep_scenarios(&base, &grid, &indices)
            .unwrap()
            .iter()
            .enumerate()
        {
            let prep = prepare(s).unwrap();
            let p = &prep.plan;
            println!(
                "{axis} #{i}: resolution {}, excess {:.4} %, duration {:.6} s",
                p.resolution,
                p.max_torque_excess * 100.0,
                p.duration
            );
            assert!(p.resolution_auto, "{axis} #{i}");
            assert!(p.max_torque_excess <= TARGET_EXCESS, "{axis} #{i}");
            if i == 1 {
                // The shipped scenario itself: measured 620 intervals, 0.0199 % (0.0441 % before
                // the boundary-layer steps).
                assert_eq!(p.resolution, 620);
                assert!(
                    (p.max_torque_excess - 1.986e-4).abs() < 1e-6,
                    "{}",
                    p.max_torque_excess
                );
            }
        }
    }
}

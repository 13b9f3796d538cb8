//! A user's own path through the tube map (method §8): the tube map of a circle reproduces
//! the polar circle of the paper, the planner converges and is optimal on a spline contour
//! and on a blended polyline (whose curvature breaks it takes as nodes), and bad spline and
//! polyline input is named.

use std::sync::Arc;

use crate::common::{pathtrack, repo, scenario_variant};
use nalgebra::DMatrix;
use pathtrack::bench::prepare;
use pathtrack::model::Chain;
use pathtrack::path::curve::{ArcCircle, ArcLength, CubicSpline};
use pathtrack::path::{BlendedPolyline, Circle, PathError, PathMap, TubeMap};
use pathtrack::plan::{plan, PlanOptions};
use pathtrack::record::NullRecorder;
use pathtrack::scenario::Scenario;

use crate::common::topp;

const SEED: [f64; 2] = [0.0, 1.5];

fn scara() -> Chain {
    Chain::from_file(repo("models/scara.urdf"), None).unwrap()
}

fn duration(path: &dyn PathMap, resolution: usize, margin: f64, verify: bool) -> f64 {
    let mut o = PlanOptions::default();
    o.resolution = Some(resolution);
    o.torque_margin = margin;
    o.verify_factor = if verify { 10 } else { 0 };
    plan(&scara(), path, &SEED, &o).unwrap().duration
}

/// The contour of `scenarios/spline_contour.toml`.
fn contour() -> TubeMap {
    let pts = [
        [0.12, 0.40],
        [0.08, 0.49],
        [0.00, 0.47],
        [-0.08, 0.50],
        [-0.12, 0.41],
        [-0.07, 0.32],
        [0.00, 0.31],
        [0.07, 0.32],
    ];
    TubeMap::new(
        Arc::new(ArcLength::new(CubicSpline::new(&pts, true).unwrap())),
        1.0,
    )
}

#[test]
fn the_tube_map_of_a_circle_plans_the_polar_circle() {
    let polar = Circle::new([0.0, 0.4], 0.1, 0.0, true, 1.0);
    let tube = TubeMap::new(
        Arc::new(ArcCircle {
            center: [0.0, 0.4],
            radius: 0.1,
            start_angle: 0.0,
            direction: 1.0,
        }),
        1.0,
    );
    for margin in [1.0, 0.9] {
        let (a, b) = (
            duration(&polar, 500, margin, true),
            duration(&tube, 500, margin, true),
        );
        let rel = (a - b).abs() / a;
        println!("margin {margin}: polar {a:.9} s, tube {b:.9} s ({rel:.1e})");
        // The two maps differ only in rounding (sin/cos of the polar map against the tube's).
        assert!(
            rel < 4e-15,
            "polar {a} vs tube {b}: {rel:.2e} (measured 1.9e-15 at margin 1, 1.1e-16 at 0.9)"
        );
    }
}

#[test]
fn the_tube_map_of_a_circle_tracks_as_the_polar_circle() {
    // paper_friction on an ellipse with equal semi-axes (a tube map about the same circle).
    // s is metres there, so the ṡ² gain per unit of s is ks / r = 200 1/m for 20 1/rad.
    let dir = tempfile::tempdir().unwrap();
    let f = scenario_variant(dir.path(), "paper_friction", "tube_circle", |s| {
        let a = s.find("[path]").unwrap();
        let b = s.find("[plan]").unwrap();
        let path = "[path]\ntype = \"ellipse\"\ncenter = [0.0, 0.4]\nsemi_axes = [0.1, 0.1]\n\n";
        format!("{}{path}{}", &s[..a], &s[b..]).replace("ks = 20.0", "ks = 200.0")
    });
    let run = |file: &std::path::Path| {
        let s = Scenario::load(file).unwrap();
        prepare(&s).unwrap().run_all(&mut NullRecorder).unwrap()
    };
    let polar = run(&repo("scenarios/paper_friction.toml"));
    let tube = run(std::path::Path::new(&f));
    for (p, t) in polar.runs.iter().zip(&tube.runs) {
        assert_eq!(p.status, t.status, "{}", p.controller);
        for key in [
            "max_normal_error_m",
            "rms_normal_error_m",
            "saturation_fraction",
            "projection_fraction",
        ] {
            let (a, b) = (p.get(key).unwrap(), t.get(key).unwrap());
            println!("{} {key}: polar {a:.6e}, tube {b:.6e}", p.controller);
            // Measured: equal to the last printed digit (the maps differ only in rounding).
            assert!(
                (a - b).abs() <= 1e-6 * a.abs().max(1e-9),
                "{} {key}: polar {a} vs tube {b}",
                p.controller
            );
        }
        assert_eq!(p.completion_time_s, t.completion_time_s, "{}", p.controller);
    }
}

#[test]
fn the_spline_contour_plan_converges_and_is_optimal() {
    let c = contour();
    // At 500 intervals the plan is refused by its replay (0.62 % excess, 1.5 % before the
    // spline's knots were nodes); its duration is still within 1e-4 of the one at 2000.
    let t500 = duration(&c, 500, 0.9, false);
    let t1000 = duration(&c, 1000, 0.9, true);
    let t2000 = duration(&c, 2000, 0.9, true);
    let change = (t500 - t2000).abs() / t2000;
    println!(
        "spline contour: {t500:.7} / {t1000:.7} / {t2000:.7} s at 500 / 1000 / 2000 ({change:.1e})"
    );
    assert!(
        change < 5e-4,
        "500 vs 2000 intervals: {change:.2e} (measured 7.9e-5; 1.0e-4 before the knots were nodes)"
    );
    let reference = topp::duration(&scara(), &c, &SEED, &[1.8, 0.9], 20_000);
    let rel = (t1000 - reference).abs() / reference;
    println!("spline contour: planner {t1000:.7} s, reachability {reference:.7} s ({rel:.1e})");
    assert!(
        rel < 1e-4,
        "planner {t1000} vs reachability {reference}: {rel:.2e} (measured 9.1e-5)"
    );
}

#[test]
fn a_points_file_gives_the_same_path_as_points() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("bean.csv"),
        "# x, y (m)\n0.12,0.40\n0.08,0.49\n0.00,0.47\n-0.08,0.50\n\n-0.12,0.41\n-0.07,0.32\n0.00,0.31\n0.07,0.32\n",
    )
    .unwrap();
    let f = scenario_variant(dir.path(), "spline_contour", "from_file", |s| {
        let a = s.find("points = [").unwrap();
        let b = s.find("laps = 1").unwrap();
        format!("{}points_file = \"bean.csv\"\n{}", &s[..a], &s[b..])
    });
    let from_file = prepare(&Scenario::load(&f).unwrap()).unwrap();
    let inline = prepare(&Scenario::load(repo("scenarios/spline_contour.toml")).unwrap()).unwrap();
    assert_eq!(from_file.plan.duration, inline.plan.duration);
}

/// The move of `scenarios/pick_and_place.toml`.
fn pick_and_place() -> TubeMap {
    let line = BlendedPolyline::new(
        &[[0.15, 0.30], [0.15, 0.45], [-0.15, 0.45], [-0.15, 0.30]],
        0.03,
        false,
    )
    .unwrap();
    TubeMap::new(Arc::new(line), 1.0)
}

/// A path that hides its curvature breaks from the planner (and the replay).
#[derive(Debug)]
struct HiddenBreaks(TubeMap);

impl PathMap for HiddenBreaks {
    fn dim(&self) -> usize {
        2
    }
    fn s_range(&self) -> (f64, f64) {
        self.0.s_range()
    }
    fn x_d(&self) -> &[f64] {
        self.0.x_d()
    }
    fn point(&self, p: &[f64], q: &mut [f64]) {
        self.0.point(p, q)
    }
    fn jacobian(&self, p: &[f64], j1: &mut DMatrix<f64>) {
        self.0.jacobian(p, j1)
    }
    fn bias(&self, p: &[f64], pd: &[f64], out: &mut [f64]) {
        self.0.bias(p, pd, out)
    }
    fn coords(&self, q: &[f64], s_hint: f64, p: &mut [f64]) -> Result<(), PathError> {
        self.0.coords(q, s_hint, p)
    }
    fn length(&self) -> f64 {
        self.0.length()
    }
    fn arc_length(&self, s: f64) -> f64 {
        s
    }
    fn describe(&self) -> String {
        "hidden breaks".into()
    }
}

fn plan_at(path: &dyn PathMap, resolution: usize) -> pathtrack::plan::Plan {
    let mut o = PlanOptions::default();
    o.resolution = Some(resolution);
    o.torque_margin = 0.9;
    o.verify_factor = 0;
    plan(&scara(), path, &SEED, &o).unwrap()
}

#[test]
fn the_blended_polyline_plan_is_exact_at_its_curvature_breaks() {
    let line = pick_and_place();
    let chain = scara();
    // With the breaks as nodes: the replay's excess falls with the square of the interval,
    // and the duration converges.
    let mut with = Vec::new();
    for r in [500, 1000, 2000] {
        let p = plan_at(&line, r);
        let v = pathtrack::plan::verify::replay(&p, &chain, &line, 10).unwrap();
        println!(
            "pick-and-place at {r}: {:.7} s, replay excess {:.4} % at s = {:.4}",
            p.duration,
            100.0 * v.max_excess,
            v.at_s
        );
        with.push((p.duration, v.max_excess));
    }
    let change = (with[0].0 - with[2].0).abs() / with[2].0;
    assert!(
        change < 4.2e-5,
        "500 vs 2000 intervals: {change:.2e} (measured 3.80e-5)"
    );
    assert!(
        with[2].1 <= 5e-4,
        "replay excess at 2000: {:.4} % (measured 0.0327 %)",
        100.0 * with[2].1
    );
    assert!(
        with[1].1 < with[0].1 / 3.0 && with[2].1 < with[1].1 / 3.0,
        "second order: {with:?} (measured 0.42 / 0.12 / 0.033 %)"
    );
    // Without them (the same curve, its breaks hidden) the profile straddles the jumps: the
    // torque the replay needs leaves the limits by percents at every resolution.
    let hidden = HiddenBreaks(line.clone());
    for r in [1000, 2000] {
        let p = plan_at(&hidden, r);
        let v = pathtrack::plan::verify::replay(&p, &chain, &line, 10).unwrap();
        println!(
            "hidden breaks at {r}: replay excess {:.3} %",
            100.0 * v.max_excess
        );
        assert!(
            v.max_excess > 1e-2,
            "hidden breaks at {r}: {:.3} % (measured 1.1 / 2.3 %)",
            100.0 * v.max_excess
        );
    }
    let reference = topp::duration(&chain, &line, &SEED, &[1.8, 0.9], 20_000);
    let rel = (with[2].0 - reference).abs() / reference;
    println!(
        "pick-and-place: planner {:.7} s, reachability {reference:.7} s ({rel:.1e})",
        with[2].0
    );
    assert!(
        rel < 1e-4,
        "planner {} vs reachability {reference}: {rel:.2e} (measured 6.5e-5)",
        with[2].0
    );
}

#[test]
fn the_3d_spline_plan_converges_and_is_optimal() {
    let s = Scenario::load(repo("scenarios/rrp_spline3d.toml")).unwrap();
    let path = s.path.build();
    assert_eq!(path.dim(), 3);
    let chain = Chain::from_file(repo("models/scara_rrp.urdf"), None).unwrap();
    let seed = [0.0, 1.5, 0.0];
    let at = |r: usize, verify: bool| {
        let mut o = PlanOptions::default();
        o.resolution = Some(r);
        o.torque_margin = 0.9;
        o.verify_factor = if verify { 10 } else { 0 };
        plan(&chain, path.as_ref(), &seed, &o).unwrap()
    };
    let (t500, p1000, t2000) = (
        at(500, false).duration,
        at(1000, true),
        at(2000, false).duration,
    );
    let change = (t500 - t2000).abs() / t2000;
    println!(
        "3-D ring: {t500:.7} / {:.7} / {t2000:.7} s at 500 / 1000 / 2000 ({change:.1e}), replay {:.4} % at 1000",
        p1000.duration,
        100.0 * p1000.max_torque_excess
    );
    assert!(
        change < 7.5e-5,
        "500 vs 2000 intervals: {change:.2e} (measured 6.77e-5)"
    );
    let limits: Vec<f64> = chain.joints.iter().map(|j| 0.9 * j.effort).collect();
    let reference = topp::duration(&chain, path.as_ref(), &seed, &limits, 20_000);
    let rel = (p1000.duration - reference).abs() / reference;
    println!(
        "3-D ring: planner {:.7} s, reachability {reference:.7} s ({rel:.1e})",
        p1000.duration
    );
    assert!(
        rel < 1e-4,
        "planner {} vs reachability {reference}: {rel:.2e} (measured 5.1e-5)",
        p1000.duration
    );
}

#[test]
fn bad_polyline_input_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let cases: Vec<Case> = vec![
        (
            "blend_too_large",
            Box::new(|s: String| s.replace("blend_radius = 0.03", "blend_radius = 0.2")),
            vec![
                "path.blend_radius",
                "point 1 (0.15, 0.45)",
                "too short",
                "at most",
            ],
        ),
        (
            "blend_missing",
            Box::new(|s: String| s.replace("blend_radius = 0.03", "")),
            vec!["path.blend_radius", "required"],
        ),
        (
            "blend_negative",
            Box::new(|s: String| s.replace("blend_radius = 0.03", "blend_radius = -0.01")),
            vec!["path.blend_radius", "-0.01"],
        ),
        (
            "one_point",
            Box::new(|s: String| {
                s.replace(
                    "points = [[0.15, 0.30], [0.15, 0.45], [-0.15, 0.45], [-0.15, 0.30]]",
                    "points = [[0.15, 0.30]]",
                )
            }),
            vec!["path.points", "at least 2 points"],
        ),
        (
            "doubles_back",
            Box::new(|s: String| s.replace("[-0.15, 0.45], [-0.15, 0.30]", "[0.15, 0.35]")),
            vec!["path.points", "doubles back", "point 1"],
        ),
        (
            "repeated",
            Box::new(|s: String| s.replace("[-0.15, 0.45],", "[0.15, 0.45],")),
            vec!["path.points", "point 2 repeats point 1"],
        ),
        (
            "csv_bad_line",
            Box::new(|s: String| {
                s.replace(
                    "points = [[0.15, 0.30], [0.15, 0.45], [-0.15, 0.45], [-0.15, 0.30]]",
                    "points_file = \"bad.csv\"",
                )
            }),
            vec!["path.points_file", "line 2", "not x,y"],
        ),
        (
            "out_of_reach",
            Box::new(|s: String| s.replace("[-0.15, 0.45]", "[-0.15, 0.75]")),
            vec!["path", "workspace", "s = "],
        ),
        (
            "three_d",
            Box::new(|s: String| {
                s.replace(
                    "points = [[0.15, 0.30], [0.15, 0.45], [-0.15, 0.45], [-0.15, 0.30]]",
                    "points = [[0.15, 0.30, 0.0], [0.15, 0.45, 0.0], [-0.15, 0.45, 0.0]]",
                )
            }),
            vec!["path.points", "planar"],
        ),
        (
            "mixed_dims",
            Box::new(|s: String| s.replace("[0.15, 0.45], [-0.15", "[0.15, 0.45, 0.01], [-0.15")),
            vec!["path.points", "point 1", "is not [x, y] like point 0"],
        ),
        (
            "spline_key",
            Box::new(|s: String| s.replace("type = \"polyline\"", "type = \"spline\"")),
            vec!["path.blend_radius", "not a field of a spline path"],
        ),
    ];
    std::fs::write(
        dir.path().join("bad.csv"),
        "0.15,0.30
0.15;0.45
",
    )
    .unwrap();
    for (name, edit, words) in cases {
        let f = scenario_variant(dir.path(), "pick_and_place", name, edit);
        let (code, stdout, stderr) = pathtrack(&["run", &f, "--no-record"]);
        assert_eq!(code, Some(2), "{name}: {stdout}{stderr}");
        assert_eq!(
            stderr.trim().lines().count(),
            1,
            "{name}: one line: {stderr}"
        );
        for w in words {
            assert!(stderr.contains(w), "{name}: '{w}' not in {stderr}");
        }
    }
}

/// A case: its name, the edit to the scenario text, the words the error must contain.
type Case = (
    &'static str,
    Box<dyn Fn(String) -> String>,
    Vec<&'static str>,
);

#[test]
fn bad_spline_input_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let cases: Vec<Case> = vec![
        (
            "two_points_closed",
            Box::new(|s: String| {
                let a = s.find("points = [").unwrap();
                let b = s.find("laps = 1").unwrap();
                format!("{}points = [[0.1, 0.4], [0.0, 0.5]]\n{}", &s[..a], &s[b..])
            }),
            vec!["path.points", "at least 3 points"],
        ),
        (
            "repeated",
            Box::new(|s: String| s.replace("[0.00, 0.47],", "[0.08, 0.49],")),
            vec!["path.points", "point 2 repeats point 1"],
        ),
        (
            "crossing",
            Box::new(|s: String| {
                let a = s.find("points = [").unwrap();
                let b = s.find("laps = 1").unwrap();
                format!(
                    "{}points = [[0.1, 0.35], [-0.1, 0.45], [-0.1, 0.35], [0.1, 0.45]]\n{}",
                    &s[..a],
                    &s[b..]
                )
            }),
            vec!["path.points", "crosses itself"],
        ),
        (
            "laps_open",
            Box::new(|s: String| s.replace("closed = true", "closed = false")),
            vec!["path.laps", "closed"],
        ),
        (
            "csv_bad_line",
            Box::new(|s: String| {
                let a = s.find("points = [").unwrap();
                let b = s.find("laps = 1").unwrap();
                format!("{}points_file = \"bad.csv\"\n{}", &s[..a], &s[b..])
            }),
            vec!["path.points_file", "line 3", "not x,y"],
        ),
        (
            "out_of_reach",
            Box::new(|s: String| s.replace("[0.12, 0.40]", "[0.7, 0.40]")),
            vec!["path", "workspace", "s = "],
        ),
    ];
    std::fs::write(dir.path().join("bad.csv"), "0.1,0.4\n0.0,0.5\nabc,0.3\n").unwrap();
    for (name, edit, words) in cases {
        let f = scenario_variant(dir.path(), "spline_contour", name, edit);
        let (code, stdout, stderr) = pathtrack(&["run", &f, "--no-record"]);
        assert_eq!(code, Some(2), "{name}: {stdout}{stderr}");
        assert_eq!(
            stderr.trim().lines().count(),
            1,
            "{name}: one line: {stderr}"
        );
        for w in words {
            assert!(stderr.contains(w), "{name}: '{w}' not in {stderr}");
        }
    }
}

#[test]
fn a_sweep_varies_the_blend_radius_and_names_one_that_does_not_fit() {
    let (code, stdout, stderr) = pathtrack(&[
        "sweep",
        "scenarios/pick_and_place.toml",
        "--set",
        "path.blend_radius=0.02,0.05",
        "--json",
        "-",
    ]);
    assert_eq!(code, Some(0), "{stderr}");
    let study: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let text = study.to_string();
    assert!(text.contains("path.blend_radius"), "{text}");
    // A larger blend shortens the path: the arm completes sooner (measured 1.163 s at 20 mm,
    // 1.036 s at 50 mm).
    let (_, table, _) = pathtrack(&[
        "sweep",
        "scenarios/pick_and_place.toml",
        "--set",
        "path.blend_radius=0.02,0.05",
    ]);
    let completion = |radius: &str| -> f64 {
        let row = table
            .lines()
            .find(|l| l.starts_with(radius) && l.contains("arai-tachi"))
            .unwrap_or_else(|| panic!("no row for {radius}: {table}"));
        row.split_whitespace().nth(5).unwrap().parse().unwrap()
    };
    let (small, large) = (completion("0.02"), completion("0.05"));
    assert!(
        large < small - 0.05,
        "{small} s at 20 mm vs {large} s at 50 mm"
    );
    let (code, _, stderr) = pathtrack(&[
        "sweep",
        "scenarios/pick_and_place.toml",
        "--set",
        "path.blend_radius=0.03,0.2",
    ]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(
        stderr.contains("path.blend_radius") && stderr.contains("point 1"),
        "{stderr}"
    );
}

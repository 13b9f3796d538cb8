//! A user's own path through the tube map (method §8): the tube map of a circle reproduces
//! the polar circle of the paper, the planner converges and is optimal on a spline contour,
//! and bad spline input is named.

mod common;

use std::sync::Arc;

use common::{pathtrack, repo, scenario_variant};
use pathtrack::bench::prepare;
use pathtrack::model::Chain;
use pathtrack::path::curve::{ArcCircle, ArcLength, CubicSpline};
use pathtrack::path::{Circle, PathMap, TubeMap};
use pathtrack::plan::{plan, PlanOptions};
use pathtrack::record::NullRecorder;
use pathtrack::scenario::Scenario;

#[path = "common/topp.rs"]
mod topp;

const SEED: [f64; 2] = [0.0, 1.5];

fn scara() -> Chain {
    Chain::from_file(repo("models/scara.urdf"), None).unwrap()
}

fn duration(path: &dyn PathMap, resolution: usize, margin: f64, verify: bool) -> f64 {
    let o = PlanOptions {
        resolution,
        torque_margin: margin,
        verify_factor: if verify { 10 } else { 0 },
    };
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
        assert!(
            rel < 1e-6,
            "polar {a} vs tube {b}: {rel:.2e} (measured 1e-15)"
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
    // At 500 intervals the plan is refused by its replay (1.5 % excess); its duration is
    // still within 1e-4 of the one at 2000.
    let t500 = duration(&c, 500, 0.9, false);
    let t1000 = duration(&c, 1000, 0.9, true);
    let t2000 = duration(&c, 2000, 0.9, true);
    let change = (t500 - t2000).abs() / t2000;
    println!(
        "spline contour: {t500:.7} / {t1000:.7} / {t2000:.7} s at 500 / 1000 / 2000 ({change:.1e})"
    );
    assert!(
        change < 5e-4,
        "500 vs 2000 intervals: {change:.2e} (measured 1.0e-4)"
    );
    let reference = topp::duration(&scara(), &c, &SEED, &[1.8, 0.9], 20_000);
    let rel = (t1000 - reference).abs() / reference;
    println!("spline contour: planner {t1000:.7} s, reachability {reference:.7} s ({rel:.1e})");
    assert!(
        rel < 1e-4,
        "planner {t1000} vs reachability {reference}: {rel:.2e} (measured 9.0e-5)"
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

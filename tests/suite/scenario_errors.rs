//! Bad scenarios: unknown keys and bad values are one clear line naming the file and the
//! field, exit code 2, never a panic. And the CLI's documented outputs.

use std::path::Path;

use crate::common::{pathtrack, scenario_variant};

/// A copy of paper_nominal with `edit` applied (the URDF path made absolute).
fn variant(dir: &Path, name: &str, edit: impl Fn(String) -> String) -> String {
    scenario_variant(dir, "paper_nominal", name, edit)
}

/// A case: its name, the edit to the scenario text, the words the error must contain.
type Case = (
    &'static str,
    Box<dyn Fn(String) -> String>,
    Vec<&'static str>,
);

#[test]
fn bad_scenarios_get_one_line_naming_the_field_and_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let cases: Vec<Case> = vec![
        (
            "unknown_key",
            Box::new(|s: String| s.replace("[plan]", "[plan]\nresolutoin = 100")),
            vec!["unknown field", "resolutoin"],
        ),
        (
            "unknown_section",
            Box::new(|s: String| s + "\n[plnt]\nx = 1\n"),
            vec!["unknown field", "plnt"],
        ),
        (
            "negative_gain",
            Box::new(|s: String| s.replacen("omega = 60.0", "omega = -60.0", 1)),
            vec!["controller.arai-tachi.omega", "-60"],
        ),
        (
            "missing_urdf",
            Box::new(|s: String| s.replace("models/scara.urdf", "models/nope.urdf")),
            vec!["robot.urdf", "nope.urdf", "does not exist"],
        ),
        (
            "zero_radius",
            Box::new(|s: String| s.replace("radius = 0.1", "radius = 0.0")),
            vec!["path.radius", "0"],
        ),
        (
            "negative_radius",
            Box::new(|s: String| s.replace("radius = 0.1", "radius = -0.1")),
            vec!["path.radius", "-0.1"],
        ),
        (
            "nan_radius",
            Box::new(|s: String| s.replace("radius = 0.1", "radius = nan")),
            vec!["path.radius", "NaN", "finite"],
        ),
        (
            "outside_workspace",
            Box::new(|s: String| s.replace("center = [0.0, 0.4]", "center = [0.0, 0.9]")),
            vec!["path", "workspace", "s = "],
        ),
        (
            "wrong_type",
            Box::new(|s: String| s.replace("radius = 0.1", "radius = \"big\"")),
            vec!["line", "radius"],
        ),
        (
            "bad_margin",
            Box::new(|s: String| s.replace("torque_margin = 0.95", "torque_margin = 1.5")),
            vec!["plan.torque_margin", "1.5"],
        ),
        (
            "bad_path_type",
            Box::new(|s: String| s.replace("type = \"circle\"", "type = \"spiral\"")),
            vec!["path.type", "spiral"],
        ),
        (
            "field_of_other_type",
            Box::new(|s: String| s.replace("laps = 1", "laps = 1\nstart = [0.0, 0.0]")),
            vec!["path.start", "not a field of a circle"],
        ),
        (
            "bad_friction",
            Box::new(|s: String| s.replace("friction = \"none\"", "friction = \"lots\"")),
            vec!["plant.friction", "lots"],
        ),
        (
            "bad_physics_dt",
            Box::new(|s: String| s.replace("[plant]", "[plant]\nphysics_dt = 0.0003")),
            vec!["plant.physics_dt", "divide"],
        ),
        (
            "bad_controller",
            Box::new(|s: String| {
                s.replace(
                    "[controller.time-scaling]",
                    "[controller.time-scaling]\nkind = \"pid\"",
                )
            }),
            vec!["controller.time-scaling.kind", "pid"],
        ),
        (
            "gain_of_other_controller",
            Box::new(|s: String| {
                s.replace(
                    "[controller.computed-torque]",
                    "[controller.computed-torque]\nks = 3.0",
                )
            }),
            vec!["controller.computed-torque.ks", "not a gain"],
        ),
        (
            "expect_unknown_controller",
            Box::new(|s: String| s + "\n[expect.nobody]\nstatus = \"completed\"\n"),
            vec!["expect.nobody", "names no controller"],
        ),
        (
            "expect_unknown_metric",
            Box::new(|s: String| {
                s.replace(
                    "[expect.computed-torque]",
                    "[expect.computed-torque]\nspeed = 1.0",
                )
            }),
            vec!["expect.computed-torque.speed", "not a metric"],
        ),
        (
            "bad_status",
            Box::new(|s: String| s.replace("status = \"completed\"", "status = \"great\"")),
            vec!["status", "great"],
        ),
        (
            "bad_seed",
            Box::new(|s: String| s.replace("ik_seed = [0.0, 1.5]", "ik_seed = [0.0]")),
            vec!["robot.ik_seed", "2 values"],
        ),
        (
            "bad_offset",
            Box::new(|s: String| s.replace("[sim]", "[initial]\nnormal_offset_m = -0.2\n\n[sim]")),
            vec!["initial.normal_offset_m", "centre"],
        ),
        (
            "syntax",
            Box::new(|s: String| s.replace("[plan]", "[plan")),
            vec!["line"],
        ),
    ];
    for (name, edit, words) in cases {
        let file = variant(dir.path(), name, edit);
        for cmd in ["run", "check", "plan"] {
            let (code, _, stderr) = pathtrack(&[cmd, &file]);
            assert_eq!(code, Some(2), "{name} ({cmd}): exit {code:?}: {stderr}");
            assert_eq!(
                stderr.trim_end().lines().count(),
                1,
                "{name} ({cmd}): {stderr}"
            );
            assert!(!stderr.contains("panicked"), "{name}: {stderr}");
            assert!(
                stderr.contains(&format!("{name}.toml")),
                "{name}: file not named: {stderr}"
            );
            for w in &words {
                assert!(
                    stderr.contains(w),
                    "{name} ({cmd}): '{}' lacks '{w}'",
                    stderr.trim()
                );
            }
        }
    }
    let (code, _, stderr) = pathtrack(&["run", "/nonexistent/scenario.toml"]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("/nonexistent/scenario.toml"));
    let (code, _, stderr) = pathtrack(&["run", "--no-such-flag"]);
    assert_eq!(code, Some(2), "{stderr}");
}

#[test]
fn run_json_has_scenario_plan_and_runs() {
    let (code, stdout, stderr) = pathtrack(&[
        "run",
        "scenarios/paper_nominal.toml",
        "--json",
        "--no-record",
    ]);
    assert_eq!(code, Some(0), "{stderr}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["scenario"], "paper_nominal");
    assert!(v["plan"]["duration_s"].as_f64().unwrap() > 0.9);
    let runs = v["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 3);
    for key in [
        "controller",
        "max_normal_error_m",
        "rms_normal_error_m",
        "final_lambda",
        "completion_time_s",
        "plan_duration_s",
        "saturation_fraction",
        "projection_fraction",
        "max_torque_excess",
        "max_eq17_excess",
        "max_command_excess",
        "settle_time_s",
        "settled_max_normal_error_m",
        "final_normal_error_m",
        "end_error_m",
        "status",
        "reason",
    ] {
        assert!(runs[0].get(key).is_some(), "run lacks {key}");
    }
}

#[test]
fn plan_json_has_the_documented_keys() {
    let (code, stdout, stderr) = pathtrack(&["plan", "scenarios/paper_friction.toml", "--json"]);
    assert_eq!(code, Some(0), "{stderr}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    for key in [
        "duration_s",
        "switching_points",
        "singular_points",
        "max_torque_excess",
        "plan_time_ms",
    ] {
        assert!(v.get(key).is_some(), "plan lacks {key}");
    }
    let excess = v["max_torque_excess"].as_f64().unwrap();
    assert!(excess < 1e-3, "replay excess {excess} (measured 2.46e-4)");
}

#[test]
fn check_exits_1_on_a_violated_bound_and_0_when_all_hold() {
    let dir = tempfile::tempdir().unwrap();
    let strict = variant(dir.path(), "strict", |s| {
        s.replace("max_normal_error_m = 8.5e-6", "max_normal_error_m = 1.0e-9")
    });
    let (code, stdout, _) = pathtrack(&["check", &strict]);
    assert_eq!(code, Some(1), "{stdout}");
    assert!(
        stdout.contains("FAIL") && stdout.contains("max_normal_error_m"),
        "{stdout}"
    );
    let (code, stdout, stderr) = pathtrack(&["check", "scenarios/paper_nominal.toml"]);
    assert_eq!(code, Some(0), "{stdout}{stderr}");
    assert!(!stdout.contains("FAIL"));
}

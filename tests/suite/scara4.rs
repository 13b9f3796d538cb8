//! Issue 37: all four axes of a SCARA (n = 4): the tool's height and yaw on the path. The
//! unlocked `models/scara4.urdf` on its two scenarios (a closed contour at a set height with a
//! constant yaw; an open climbing seam with the yaw along the tangent), the four-joint arm
//! locked as before, and one clear error per bad value of the new keys.

use std::path::Path;

use pathtrack::bench::prepare;
use pathtrack::record::NullRecorder;
use pathtrack::scenario::Scenario;
use pathtrack::sim::Status;

use crate::common::{pathtrack, repo};

/// A copy of scenario `base` with `edit` applied, its model paths made absolute.
fn variant(dir: &Path, base: &str, name: &str, edit: impl Fn(String) -> String) -> String {
    let text = std::fs::read_to_string(repo(&format!("scenarios/{base}.toml"))).unwrap();
    let models = repo("models");
    let text = edit(text).replace("\"../models", &format!("\"{}", models.display()));
    let file = dir.join(format!("{name}.toml"));
    std::fs::write(&file, text).unwrap();
    file.to_string_lossy().into_owned()
}

/// (max normal error m, max yaw error rad, status) of each controller of a scenario.
fn figures(file: &str) -> Vec<(String, f64, f64, Status)> {
    let s = Scenario::load(repo(file)).unwrap();
    let prep = prepare(&s).unwrap();
    assert_eq!(prep.chain.dof(), 4, "{file}: all four joints free");
    let out = prep.run_all(&mut NullRecorder).unwrap();
    out.runs
        .iter()
        .map(|m| {
            (
                m.controller.clone(),
                m.max_normal_error_m,
                m.max_yaw_error_rad
                    .expect("a yaw metric on a path with a yaw"),
                m.status,
            )
        })
        .collect()
}

#[test]
fn the_papers_method_tracks_both_scara4_paths_within_half_a_millimetre_and_2_mrad() {
    // Measured (Rapier plant, URDF friction): contour arai-tachi 0.350 mm, 0.734 mrad;
    // computed torque 11.35 mm, 251 mrad (stalled). Seam arai-tachi 0.209 mm, 1.028 mrad;
    // computed torque 9.68 mm, 109 mrad (stalled).
    let cases = [
        ("scenarios/scara4_contour.toml", 0.40e-3, 0.85e-3, 8e-3, 0.2),
        ("scenarios/scara4_seam.toml", 0.24e-3, 1.2e-3, 6e-3, 0.07),
    ];
    for (file, at_err, at_yaw, ct_err, ct_yaw) in cases {
        let runs = figures(file);
        let at = runs.iter().find(|r| r.0 == "arai-tachi").unwrap();
        assert_eq!(at.3, Status::Completed, "{file}: arai-tachi {at:?}");
        assert!(
            at.1 < at_err,
            "{file}: arai-tachi normal error {} m (bound {at_err})",
            at.1
        );
        assert!(
            at.2 < at_yaw,
            "{file}: arai-tachi yaw error {} rad (bound {at_yaw})",
            at.2
        );
        let ct = runs.iter().find(|r| r.0 == "computed-torque").unwrap();
        assert!(
            ct.1 > ct_err && ct.2 > ct_yaw,
            "{file}: computed torque leaves the path and the heading: {ct:?}"
        );
    }
}

#[test]
fn the_four_joint_arm_locked_without_a_yaw_gives_todays_figures_bit_for_bit() {
    // Every shipped scenario on an R R P R arm with joints locked and no yaw: the CAD SCARA
    // planar, and one arm of the dual-arm torso (the rest held).
    for name in ["scara4_locked", "real_dual_arm"] {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_pathtrack"))
            .args([
                "run",
                &format!("scenarios/{name}.toml"),
                "--no-record",
                "--json",
            ])
            .current_dir(repo(""))
            .output()
            .unwrap();
        assert!(out.status.success(), "{name}");
        let golden = std::fs::read(repo(&format!("tests/golden/{name}.json"))).unwrap();
        assert!(
            out.stdout == golden,
            "{name}'s figures moved from tests/golden/{name}.json"
        );
        assert!(
            !String::from_utf8_lossy(&out.stdout).contains("yaw"),
            "{name}"
        );
    }
}

/// A case: its name, the base scenario, the edit, the words the error must contain.
type Case = (
    &'static str,
    &'static str,
    Box<dyn Fn(String) -> String>,
    Vec<&'static str>,
);

#[test]
fn each_bad_value_of_the_height_and_yaw_keys_is_one_line_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    // The SCARA with its wrist turning about x: not a SCARA's wrist.
    let urdf = std::fs::read_to_string(repo("models/scara4.urdf")).unwrap();
    let at = urdf.find("<joint name=\"joint4\"").unwrap();
    let axis = at + urdf[at..].find("<axis xyz=\"0 0 1\"/>").unwrap();
    let tilted = format!(
        "{}<axis xyz=\"1 0 0\"/>{}",
        &urdf[..axis],
        &urdf[axis + "<axis xyz=\"0 0 1\"/>".len()..]
    );
    let tilted_file = dir.path().join("scara4_tilted.urdf");
    std::fs::write(&tilted_file, tilted).unwrap();
    let tilted_path = tilted_file.to_string_lossy().into_owned();
    let cases: Vec<Case> = vec![
        (
            "yaw_on_a_prismatic_last_joint",
            "rrp_spline3d",
            Box::new(|s: String| s.replace("laps = 1", "laps = 1\nyaw = 0.3")),
            vec!["path.yaw", "last joint", "prismatic"],
        ),
        (
            "yaw_on_a_wrist_not_about_the_vertical",
            "scara4_contour",
            Box::new(move |s: String| {
                s.replace("\"../models/scara4.urdf\"", &format!("\"{tilted_path}\""))
            }),
            vec!["path.yaw", "vertical", "joint4"],
        ),
        (
            "height_out_of_the_stroke",
            "scara4_contour",
            Box::new(|s: String| s.replace("z = 0.08 ", "z = 0.2 ")),
            vec!["path.z", "0.2", "stroke", "joint3"],
        ),
        (
            "height_on_an_arm_without_a_quill",
            "paper_nominal",
            Box::new(|s: String| s.replace("laps = 1", "laps = 1\nz = 0.1")),
            vec!["path.z", "vertical prismatic"],
        ),
        (
            "height_on_a_space_spline",
            "scara4_seam",
            Box::new(|s: String| s.replace("\nyaw = \"tangent\"", "\nz = 0.05\nyaw = \"tangent\"")),
            vec!["path.z", "3-D spline"],
        ),
        (
            "per_point_yaw_on_a_circle",
            "scara4_contour",
            Box::new(|s: String| s.replace("yaw = 0.5 ", "yaw = [0.1, 0.2] ")),
            vec!["path.yaw", "ellipse", "per-point"],
        ),
        (
            "tangent_yaw_on_a_closed_curve_past_the_wrist",
            "scara4_contour",
            Box::new(|s: String| s.replace("yaw = 0.5 ", "yaw = \"tangent\" ")),
            vec!["path.yaw", "joint4", "limits", "2π"],
        ),
        (
            "yaw_neither_number_nor_tangent",
            "scara4_contour",
            Box::new(|s: String| s.replace("yaw = 0.5 ", "yaw = \"normal\" ")),
            vec!["path.yaw", "normal", "tangent"],
        ),
        (
            "nan_yaw",
            "scara4_contour",
            Box::new(|s: String| s.replace("yaw = 0.5 ", "yaw = nan ")),
            vec!["path.yaw", "NaN"],
        ),
        (
            "yaw_offset_without_a_tangent",
            "scara4_contour",
            Box::new(|s: String| s.replace("yaw = 0.5 ", "yaw = 0.5\nyaw_offset = 0.1 ")),
            vec!["path.yaw_offset", "tangent"],
        ),
        (
            "per_point_yaw_and_a_yaw",
            "scara4_seam",
            Box::new(|s: String| {
                s.replace("0.0], [0.15", "0.0, 0.1], [0.15")
                    .replace("0.025], [0.0", "0.025, 0.2], [0.0")
                    .replace("0.05], [-0.15", "0.05, 0.3], [-0.15")
                    .replace("0.075],", "0.075, 0.4],")
                    .replace("0.1],\n]", "0.1, 0.5],\n]")
            }),
            vec!["path.yaw", "4th entry"],
        ),
        (
            "yaw_omega_on_computed_torque",
            "scara4_contour",
            Box::new(|s: String| {
                s.replace(
                    "[controller.computed-torque]\nomega = 60.0",
                    "[controller.computed-torque]\nomega = 60.0\nyaw_omega = 100.0",
                )
            }),
            vec!["yaw_omega", "computed-torque"],
        ),
    ];
    for (name, base, edit, words) in cases {
        let file = variant(dir.path(), base, name, edit);
        let (code, _, stderr) = pathtrack(&["run", &file, "--no-record"]);
        assert_eq!(code, Some(2), "{name}: exit {code:?}: {stderr}");
        assert_eq!(stderr.trim_end().lines().count(), 1, "{name}: {stderr}");
        assert!(!stderr.contains("panicked"), "{name}: {stderr}");
        assert!(stderr.contains(&format!("{name}.toml")), "{name}: {stderr}");
        for w in &words {
            assert!(
                stderr.contains(w),
                "{name}: '{}' lacks '{w}'",
                stderr.trim()
            );
        }
    }
}

#[test]
fn a_per_point_yaw_on_the_seam_runs_and_is_measured() {
    let dir = tempfile::tempdir().unwrap();
    let file = variant(dir.path(), "scara4_seam", "seam_points", |s| {
        s.replace("0.0], [0.15", "0.0, 1.0], [0.15")
            .replace("0.025], [0.0", "0.025, 1.2], [0.0")
            .replace("0.05], [-0.15", "0.05, 1.5], [-0.15")
            .replace("0.075],", "0.075, 1.7],")
            .replace("0.1],\n]", "0.1, 1.8],\n]")
            .replace("\nyaw = \"tangent\"", "\n")
    });
    let (code, stdout, stderr) = pathtrack(&["run", &file, "--no-record", "--json"]);
    assert_eq!(code, Some(0), "{stderr}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let at = &v["runs"][0];
    assert_eq!(at["status"], "completed", "{at}");
    // Measured: 0.364 mrad (0.208 mm), the yaw turning 0.8 rad along the seam.
    let yaw = at["max_yaw_error_rad"].as_f64().unwrap();
    assert!(
        yaw < 0.45e-3,
        "per-point yaw error {yaw} rad (measured 0.364 mrad)"
    );
    let err = at["max_normal_error_m"].as_f64().unwrap();
    assert!(err < 0.24e-3, "normal error {err} m (measured 0.208 mm)");
}

#[test]
fn the_mcap_recording_draws_the_tools_x_axis_on_a_path_with_a_yaw() {
    // Foxglove draws a pose's x axis as an arrow: the tip's pose carries the tool's yaw.
    let dir = tempfile::tempdir().unwrap();
    let file = variant(dir.path(), "scara4_contour", "yaw_recorded", |s| s);
    let (code, _, stderr) = pathtrack(&["run", &file, "--out", dir.path().to_str().unwrap()]);
    assert_eq!(code, Some(0), "{stderr}");
    let data = crate::record_support::read_mcap(&dir.path().join("scara4_contour.mcap"));
    let tips = data.on("/arai-tachi/tip");
    assert!(tips.len() > 500, "{} tip poses", tips.len());
    for m in &tips {
        let o = &m.json["pose"]["orientation"];
        let (z, w) = (o["z"].as_f64().unwrap(), o["w"].as_f64().unwrap());
        let yaw = 2.0 * z.atan2(w);
        // The path's yaw is 0.5 rad; the tool holds it within the run's 0.73 mrad.
        assert!((yaw - 0.5).abs() < 1e-3, "tool yaw {yaw} at {}", m.log_time);
    }
}

#[test]
fn a_joint_the_task_does_not_need_stays_lockable_and_a_polyline_takes_a_per_point_yaw() {
    let dir = tempfile::tempdir().unwrap();
    // The wrist locked, no yaw: the contour at its height on the three other joints (n = 3).
    let wrist_locked = variant(dir.path(), "scara4_contour", "wrist_locked", |s| {
        s.replace(
            "ik_seed = [0.0, 1.5, 0.05, 0.0]",
            "ik_seed = [0.0, 1.5, 0.05]\nlocked_joints = { joint4 = 0.3 }",
        )
        .replace("\nyaw = 0.5 ", "\n# ")
        .replace("max_yaw_error_rad", "# ")
        .replace("rms_yaw_error_rad", "# ")
    });
    // A blended polyline at one height with the yaw given per corner, [x, y, z, ψ].
    let polyline = variant(dir.path(), "scara4_contour", "polyline", |s| {
        s.replace("type = \"ellipse\"", "type = \"polyline\"\nblend_radius = 0.03")
            .replace("center = [0.0, 0.3]", "points = [[0.15, 0.25, 0.06, 0.0], [0.15, 0.38, 0.06, 0.5], [-0.15, 0.38, 0.06, 1.0], [-0.15, 0.25, 0.06, 1.5]]")
            .replace("semi_axes = [0.09, 0.06]", "")
            .replace("\nlaps = 1", "\n")
            .replace("\nz = 0.08 ", "\n# ")
            .replace("\nyaw = 0.5 ", "\n# ")
    });
    // Measured: 0.343 mm with the wrist locked; on the polyline 0.572 mm and 0.760 mrad.
    for (file, err_bound, yaw_bound) in [
        (wrist_locked, 0.40e-3, None),
        (polyline, 0.65e-3, Some(0.9e-3)),
    ] {
        let (code, stdout, stderr) = pathtrack(&["run", &file, "--no-record", "--json"]);
        assert_eq!(code, Some(0), "{file}: {stderr}");
        let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
        let at = &v["runs"][0];
        assert_eq!(at["status"], "completed", "{file}: {at}");
        let err = at["max_normal_error_m"].as_f64().unwrap();
        assert!(
            err < err_bound,
            "{file}: normal error {err} m (bound {err_bound})"
        );
        match yaw_bound {
            Some(b) => {
                let yaw = at["max_yaw_error_rad"].as_f64().unwrap();
                assert!(yaw < b, "{file}: yaw error {yaw} rad (bound {b})");
            }
            None => assert!(at.get("max_yaw_error_rad").is_none(), "{file}: {at}"),
        }
    }
}

#[test]
fn drive_effects_mismatch_and_studies_reach_the_quill_and_the_wrist() {
    let dir = tempfile::tempdir().unwrap();
    // Encoders on every joint (the quill's linear one too) and a plant whose quill and wrist
    // are heavier than the controllers' model says.
    let file = variant(dir.path(), "scara4_contour", "drive_mismatch", |s| {
        s.replace(
            "friction = \"urdf\"",
            "friction = \"urdf\"\nencoder_counts_per_rev = 65536\nencoder_resolution_m = 1e-6\n\n[plant.mismatch]\nmass_scale = { wrist = 1.3, quill = 1.2 }",
        )
    });
    let (code, stdout, stderr) = pathtrack(&["run", &file, "--no-record", "--json"]);
    assert_eq!(code, Some(0), "{stderr}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let at = &v["runs"][0];
    assert_eq!(at["status"], "completed", "{at}");
    // Measured: 0.310 mm and 4.34 mrad (the wrist 30 % heavier than its model).
    let yaw = at["max_yaw_error_rad"].as_f64().unwrap();
    assert!(yaw < 5e-3, "yaw error {yaw} rad (measured 4.34 mrad)");
    let err = at["max_normal_error_m"].as_f64().unwrap();
    assert!(err < 0.36e-3, "normal error {err} m (measured 0.310 mm)");
    // A sweep over the new keys: the height and the yaw of the path.
    let sweep = variant(dir.path(), "scara4_contour", "sweep", |s| s);
    let (code, stdout, stderr) = pathtrack(&[
        "sweep",
        "--set",
        "path.z=0.05,0.1",
        "--set",
        "path.yaw=0.0,1.0",
        "--json",
        "-",
        &sweep,
    ]);
    assert_eq!(code, Some(0), "{stderr}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let text = v.to_string();
    assert!(
        text.contains("max_yaw_error_rad"),
        "the study keeps the yaw metrics"
    );
    assert!(text.matches("\"completed\"").count() >= 4, "{text:.400}");
}

//! `robot.locked_joints` (issue 13, the arm they have): the 4-joint CAD-style SCARA with the
//! quill d3 and the wrist θ4 held at a value is, in the controllers' model, the same arm as a
//! URDF written with those joints fixed at that configuration; the Rapier plant holds them; and
//! bad locks are one line naming the field.

use crate::common::{pathtrack, repo, Rng};
use pathtrack::model::{Chain, ModelData, UrdfSource};
use pathtrack::plant::{Plant, PlantOptions, RapierPlant};

const D3: f64 = 0.05;
const TH4: f64 = 0.5;

fn scara4() -> UrdfSource {
    UrdfSource::load(repo("models/scara4.urdf")).expect("scara4 loads")
}

fn locks() -> Vec<(String, f64)> {
    vec![("joint3".into(), D3), ("joint4".into(), TH4)]
}

/// scara4.urdf rewritten by hand with joint3 and joint4 fixed at (D3, TH4): the quill's origin
/// moved D3 along its axis (−z), the wrist's origin turned TH4 about +z.
fn hand_fixed() -> UrdfSource {
    let text = std::fs::read_to_string(repo("models/scara4.urdf")).unwrap();
    let j3 = r#"  <joint name="joint3" type="prismatic">
    <origin xyz="0.2 0 0" rpy="0 0 0"/>"#;
    let j4 = r#"  <joint name="joint4" type="revolute">
    <origin xyz="0 0 -0.15" rpy="0 0 0"/>"#;
    assert!(
        text.contains(j3) && text.contains(j4),
        "the URDF layout changed"
    );
    let text = text
        .replace(
            j3,
            &format!(
                "  <joint name=\"joint3\" type=\"fixed\">\n    <origin xyz=\"0.2 0 {}\" rpy=\"0 0 0\"/>",
                -D3
            ),
        )
        .replace(
            j4,
            &format!(
                "  <joint name=\"joint4\" type=\"fixed\">\n    <origin xyz=\"0 0 -0.15\" rpy=\"0 0 {TH4}\"/>"
            ),
        );
    UrdfSource::from_str(&text, "scara4_fixed_by_hand.urdf").expect("the hand-fixed URDF loads")
}

#[test]
fn the_locked_model_is_the_arm_with_those_joints_fixed() {
    let locked = Chain::from_urdf(
        &scara4().with_locked_joints(&locks()).unwrap(),
        Some("tool0"),
    )
    .unwrap();
    let fixed = Chain::from_urdf(&hand_fixed(), Some("tool0")).unwrap();
    assert_eq!(locked.dof(), 2);
    assert_eq!(
        locked
            .joints
            .iter()
            .map(|j| j.name.as_str())
            .collect::<Vec<_>>(),
        ["joint1", "joint2"]
    );
    // The quill, the wrist and the gripper ride on link 2's body.
    for l in ["link2", "link2_cover", "quill", "wrist", "gripper", "tool0"] {
        assert!(locked.bodies[1].links.iter().any(|b| b == l), "{l}");
    }
    let m_total: f64 = locked.bodies.iter().map(|b| b.mass).sum();
    assert!((m_total - (2.0 + 0.2 + 1.5 + 0.4 + 0.15 + 0.25)).abs() < 1e-12);
    let (mut a, mut b) = (ModelData::new(&locked), ModelData::new(&fixed));
    let mut rng = Rng(13);
    for _ in 0..50 {
        let q = rng.vec(2, -2.5, 2.5);
        let qd = rng.vec(2, -5.0, 5.0);
        a.update(&locked, &q, &qd);
        b.update(&fixed, &q, &qd);
        assert!(
            (&a.mass - &b.mass).abs().max() < 1e-12,
            "{} {}",
            a.mass,
            b.mass
        );
        assert!((&a.bias - &b.bias).abs().max() < 1e-12);
        assert!((a.tip - b.tip).abs().max() < 1e-12);
        assert!((&a.jacobian - &b.jacobian).abs().max() < 1e-12);
        assert!((a.jdot_qdot - b.jdot_qdot).abs().max() < 1e-12);
        let dr = a.tip_pose.rotation.angle_to(&b.tip_pose.rotation);
        assert!(dr < 1e-12, "tip orientation differs by {dr}");
    }
    // The lock is not a no-op: the wrist's angle turns the off-axis gripper, which changes
    // the inertia link 2 carries.
    let other = Chain::from_urdf(
        &scara4()
            .with_locked_joints(&[("joint3".into(), D3), ("joint4".into(), 0.0)])
            .unwrap(),
        Some("tool0"),
    )
    .unwrap();
    let mut c = ModelData::new(&other);
    a.update(&locked, &[0.3, 1.0], &[0.0, 0.0]);
    c.update(&other, &[0.3, 1.0], &[0.0, 0.0]);
    assert!((&a.mass - &c.mass).abs().max() > 1e-6);
}

#[test]
fn locking_leaves_the_other_joints_as_written() {
    let src = scara4();
    let locked = src.with_locked_joints(&[("joint4".into(), 0.0)]).unwrap();
    let chain = Chain::from_urdf(&locked, Some("tool0")).unwrap();
    assert_eq!(chain.dof(), 3);
    let j4 = locked
        .robot
        .joints
        .iter()
        .find(|j| j.name == "joint4")
        .unwrap();
    let orig = src
        .robot
        .joints
        .iter()
        .find(|j| j.name == "joint4")
        .unwrap();
    // A zero lock keeps the origin bit for bit.
    assert_eq!(j4.origin.xyz.0, orig.origin.xyz.0);
    assert_eq!(j4.origin.rpy.0, orig.origin.rpy.0);
}

#[test]
fn the_plant_holds_the_locked_joints_and_the_tip_follows_the_model() {
    let src = scara4().with_locked_joints(&locks()).unwrap();
    let chain = Chain::from_urdf(&src, Some("tool0")).unwrap();
    let opts = PlantOptions::default();
    let mut plant = RapierPlant::new(&src, Some("tool0"), opts).unwrap();
    assert_eq!(plant.dof(), 2);
    assert_eq!(plant.joint_names(), ["joint1", "joint2"]);
    plant.reset(&[0.2, 1.4], &[0.0, 0.0]).unwrap();
    let link = |name: &str| src.link_index(name).unwrap();
    let (l2, quill, wrist) = (link("link2"), link("quill"), link("wrist"));
    let mut poses = Vec::new();
    let mut data = ModelData::new(&chain);
    let mut worst_tip = 0.0f64;
    let (mut worst_d3, mut worst_th4) = (0.0f64, 0.0f64);
    for k in 0..1500 {
        // Torques that swing the arm through large motions, both ways, near the limits.
        let t = k as f64 * 1e-3;
        plant.step(&[6.0 * (7.0 * t).sin(), 3.0 * (11.0 * t).cos()]);
        plant.link_poses(&mut poses);
        let pose = |i: usize| {
            let (p, q) = (poses[i].0, poses[i].1);
            nalgebra::Isometry3::from_parts(
                nalgebra::Translation3::new(p[0], p[1], p[2]),
                nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
                    q[3], q[0], q[1], q[2],
                )),
            )
        };
        // d3: the quill's origin in link 2's frame, along −z from the joint origin.
        let rel = pose(l2).inverse() * pose(quill);
        let d3 = -(rel.translation.vector.z - 0.0);
        worst_d3 = worst_d3.max((d3 - D3).abs());
        assert!((rel.translation.vector.x - 0.2).abs() < 1e-5);
        // θ4: the wrist's turn about z relative to the quill.
        let rel = pose(quill).inverse() * pose(wrist);
        let th4 = rel.rotation.euler_angles().2;
        worst_th4 = worst_th4.max((th4 - TH4).abs());
        // The tip where the model puts it at the plant's joint angles.
        pathtrack::model::kinematics::forward_kinematics(&chain, &mut data, plant.q());
        let tip = plant.tip_position();
        for i in 0..3 {
            worst_tip = worst_tip.max((tip[i] - data.tip[i]).abs());
        }
    }
    eprintln!("over 1.5 s: d3 within {worst_d3:e} m, θ4 within {worst_th4:e} rad, tip within {worst_tip:e} m of the model");
    // The plant is f32: the locks hold to its precision, not a drift (measured: d3 within
    // 1.79e-8 m, θ4 within 1.18e-7 rad, the tip within 1.47e-7 m of the model).
    assert!(
        worst_d3 < 2.5e-8,
        "d3 moved by {worst_d3} m (measured 1.79e-8)"
    );
    assert!(
        worst_th4 < 1.5e-7,
        "θ4 moved by {worst_th4} rad (measured 1.18e-7)"
    );
    assert!(
        worst_tip < 1.9e-7,
        "tip off the model's FK by {worst_tip} m (measured 1.47e-7)"
    );
    // And the arm did move.
    assert!(plant.q()[0].abs() > 0.05 || plant.q()[1].abs() > 0.05);
}

#[test]
fn bad_locks_are_one_line_naming_the_field_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let base = std::fs::read_to_string(repo("scenarios/scara4_locked.toml")).unwrap();
    let cases: Vec<(&str, &str, Vec<&str>)> =
        vec![
        (
            "unknown",
            "locked_joints = { joint3 = 0.05, joint9 = 0.0 }",
            vec!["robot.locked_joints.joint9", "no joint", "joint1, joint2, joint3, joint4"],
        ),
        (
            "fixed",
            "locked_joints = { joint3 = 0.05, joint4 = 0.5, gripper_joint = 0.0 }",
            vec!["robot.locked_joints.gripper_joint", "fixed joint"],
        ),
        (
            "outside_limits",
            "locked_joints = { joint3 = 0.2, joint4 = 0.5 }",
            vec!["robot.locked_joints.joint3", "0.2 m", "outside", "[0, 0.15]"],
        ),
        (
            "outside_limits_rad",
            "locked_joints = { joint3 = 0.05, joint4 = -3.5 }",
            vec!["robot.locked_joints.joint4", "-3.5 rad", "[-3.1, 3.1]"],
        ),
        (
            "too_few_locked",
            "locked_joints = { joint4 = 0.5 }",
            vec!["robot.locked_joints", "leaves 3 free joint", "joint3", "needs 2"],
        ),
        (
            "too_many_locked",
            "locked_joints = { joint2 = 0.5, joint3 = 0.05, joint4 = 0.5 }",
            vec!["robot.locked_joints", "leaves 1 free joint", "needs 2"],
        ),
        (
            "not_a_number",
            "locked_joints = { joint3 = \"down\", joint4 = 0.5 }",
            vec!["locked_joints", "joint3"],
        ),
        (
            "nan",
            "locked_joints = { joint3 = nan, joint4 = 0.5 }",
            vec!["robot.locked_joints.joint3", "finite"],
        ),
        (
            "bad_package_name",
            "locked_joints = { joint3 = 0.05, joint4 = 0.5 }\npackage_paths = { \"a/b\" = \"x\" }",
            vec!["robot.package_paths.a/b", "not a package name"],
        ),
    ];
    for (name, line, words) in cases {
        let text = base
            .replace("locked_joints = { joint3 = 0.05, joint4 = 0.5 }", line)
            .replace(
                "\"../models/scara4.urdf\"",
                &format!("\"{}\"", repo("models/scara4.urdf").display()),
            )
            .replace(
                "package_paths = { scara4_description = \"../models/scara4_description\" }\n",
                "",
            );
        let file = dir.path().join(format!("{name}.toml"));
        std::fs::write(&file, text).unwrap();
        let (code, _, err) = pathtrack(&["check", file.to_str().unwrap()]);
        assert_eq!(code, Some(2), "{name}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{name}: {err}");
        assert!(!err.contains("panicked"), "{name}: {err}");
        assert!(err.contains(file.to_str().unwrap()), "{name}: {err}");
        for w in words {
            assert!(err.contains(w), "{name}: '{w}' not in {err}");
        }
    }
}

#[test]
fn a_malformed_package_path_flag_is_a_cli_error_naming_the_value() {
    for bad in [
        "scara4_description",
        "=models",
        "a/b=models",
        "scara4_description=",
    ] {
        let (code, _, err) = pathtrack(&[
            "run",
            "--no-record",
            "--package-path",
            bad,
            "scenarios/scara4_locked.toml",
        ]);
        assert_eq!(code, Some(2), "{bad}: {err}");
        assert!(
            err.contains(&format!("--package-path '{bad}'")),
            "{bad}: {err}"
        );
        assert_eq!(err.trim().lines().count(), 1, "{bad}: {err}");
    }
}

//! Bad robot descriptions: each is one clear error naming what is wrong, never a panic, both
//! from the library (model and plant) and from the binary (one line, non-zero exit).

use crate::common;

use std::process::Command;

use pathtrack::model::{Chain, UrdfSource};
use pathtrack::plant::{PlantOptions, RapierPlant};

const GOOD_LINK: &str = r#"<inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>"#;

fn link(name: &str) -> String {
    format!(r#"<link name="{name}">{GOOD_LINK}</link>"#)
}

fn joint(name: &str, kind: &str, parent: &str, child: &str, extra: &str) -> String {
    format!(
        r#"<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/><axis xyz="0 0 1"/>{extra}</joint>"#
    )
}

const LIMIT: &str = r#"<limit lower="-1" upper="1" effort="2" velocity="1"/>"#;

fn robot(body: &str) -> String {
    format!(r#"<?xml version="1.0"?><robot name="bad">{body}</robot>"#)
}

/// (case, URDF text, words the error must contain)
fn cases() -> Vec<(&'static str, String, Vec<&'static str>)> {
    let ok_chain = format!(
        "<link name=\"base\"/>{}{}",
        link("a"),
        joint("j", "revolute", "base", "a", LIMIT)
    );
    vec![
        ("malformed xml", "<robot name=\"x\"><link name=\"a\"></robot".to_string(), vec!["malformed URDF"]),
        ("not urdf at all", "hello".to_string(), vec!["malformed URDF"]),
        (
            "missing parent link",
            robot(&format!("{}{}", link("a"), joint("j", "revolute", "ghost", "a", LIMIT))),
            vec!["joint 'j'", "ghost", "does not exist"],
        ),
        (
            "duplicate link",
            robot(&format!("<link name=\"base\"/>{}{}{}", link("a"), link("a"), joint("j", "revolute", "base", "a", LIMIT))),
            vec!["link 'a'", "duplicate"],
        ),
        (
            "duplicate joint",
            robot(&format!(
                "<link name=\"base\"/>{}{}{}{}",
                link("a"),
                link("b"),
                joint("j", "revolute", "base", "a", LIMIT),
                joint("j", "revolute", "a", "b", LIMIT)
            )),
            vec!["joint 'j'", "duplicate"],
        ),
        (
            "cycle",
            robot(&format!(
                "<link name=\"base\"/>{}{}{}{}{}",
                link("a"),
                link("b"),
                joint("j0", "revolute", "base", "a", LIMIT),
                joint("j1", "revolute", "a", "b", LIMIT),
                joint("j2", "revolute", "b", "a", LIMIT)
            )),
            vec!["link 'a'", "two joints"],
        ),
        (
            "pure cycle without root",
            robot(&format!(
                "{}{}{}{}",
                link("a"),
                link("b"),
                joint("j1", "revolute", "a", "b", LIMIT),
                joint("j2", "revolute", "b", "a", LIMIT)
            )),
            vec!["no root", "cycle"],
        ),
        (
            "second root",
            robot(&format!("<link name=\"base\"/>{}{}{}", link("a"), link("loose"), joint("j", "revolute", "base", "a", LIMIT))),
            vec!["more than one root", "loose"],
        ),
        (
            "zero axis",
            robot(&format!(
                "<link name=\"base\"/>{}<joint name=\"j\" type=\"revolute\"><parent link=\"base\"/><child link=\"a\"/><axis xyz=\"0 0 0\"/>{LIMIT}</joint>",
                link("a")
            )),
            vec!["joint 'j' <axis xyz>", "zero"],
        ),
        (
            "negative mass",
            robot(&format!(
                "<link name=\"base\"/><link name=\"a\"><inertial><mass value=\"-1\"/><inertia ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"/></inertial></link>{}",
                joint("j", "revolute", "base", "a", LIMIT)
            )),
            vec!["link 'a'", "mass", "-1", "positive"],
        ),
        (
            "zero mass with inertia",
            robot(&format!(
                "<link name=\"base\"/><link name=\"a\"><inertial><mass value=\"0\"/><inertia ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"/></inertial></link>{}",
                joint("j", "revolute", "base", "a", LIMIT)
            )),
            vec!["link 'a'", "mass", "positive"],
        ),
        (
            "non-finite mass",
            robot(&format!(
                "<link name=\"base\"/><link name=\"a\"><inertial><mass value=\"nan\"/><inertia ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"/></inertial></link>{}",
                joint("j", "revolute", "base", "a", LIMIT)
            )),
            vec!["link 'a'", "mass", "not a finite number"],
        ),
        (
            "inertia not positive definite",
            robot(&format!(
                "<link name=\"base\"/><link name=\"a\"><inertial><mass value=\"1\"/><inertia ixx=\"0.01\" ixy=\"0.02\" ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"/></inertial></link>{}",
                joint("j", "revolute", "base", "a", LIMIT)
            )),
            vec!["link 'a' <inertial> <inertia>", "not positive definite"],
        ),
        (
            "movable joint without effort",
            robot(&format!(
                "<link name=\"base\"/>{}{}",
                link("a"),
                joint("j", "revolute", "base", "a", r#"<limit lower="-1" upper="1" effort="0" velocity="1"/>"#)
            )),
            vec!["joint 'j' <limit effort>", "positive"],
        ),
        (
            "movable joint without limit element",
            robot(&format!("<link name=\"base\"/>{}{}", link("a"), joint("j", "continuous", "base", "a", ""))),
            vec!["joint 'j' <limit effort>", "positive"],
        ),
        (
            "unsupported joint type",
            robot(&format!("<link name=\"base\"/>{}{}", link("a"), joint("j", "floating", "base", "a", LIMIT))),
            vec!["joint 'j' type", "floating", "not supported"],
        ),
        (
            "branching chain",
            robot(&format!(
                "<link name=\"base\"/>{}{}{}{}",
                link("a"),
                link("b"),
                joint("j1", "revolute", "base", "a", LIMIT),
                joint("j2", "revolute", "base", "b", LIMIT)
            )),
            vec!["branches the chain", "serial"],
        ),
        (
            "mimic joint",
            robot(&format!(
                "<link name=\"base\"/>{}{}<joint name=\"m\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/><axis xyz=\"0 0 1\"/>{LIMIT}<mimic joint=\"j\"/></joint>{}",
                link("a"),
                joint("j", "revolute", "base", "a", LIMIT),
                link("b")
            )),
            vec!["joint 'm' <mimic>", "not supported"],
        ),
        (
            // Issue 36: a vendor package's link without <inertial> that a joint moves.
            "massless moving link",
            robot(&format!(
                "<link name=\"base\"/><link name=\"a\"/>{}{}{}",
                link("b"),
                joint("j1", "revolute", "base", "a", LIMIT),
                joint("j2", "revolute", "a", "b", LIMIT)
            )),
            vec!["link 'a'", "moves with joint 'j1'", "no mass or inertia", "<inertial>"],
        ),
        (
            "inertia no rigid body has",
            robot(&format!(
                "<link name=\"base\"/><link name=\"a\"><inertial><mass value=\"1\"/><inertia ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.03\"/></inertial></link>{}",
                joint("j", "revolute", "base", "a", LIMIT)
            )),
            vec!["link 'a' <inertial> <inertia>", "triangle inequality", "I1 + I2 ≥ I3"],
        ),
        (
            "a mass the f32 engine cannot hold",
            robot(&format!(
                "<link name=\"base\"/><link name=\"a\"><inertial><mass value=\"1e300\"/><inertia ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"/></inertial></link>{}",
                joint("j", "revolute", "base", "a", LIMIT)
            )),
            vec!["link 'a' <inertial> <mass value>", "1e300 kg", "f32 engine", "1e30"],
        ),
        (
            "an inertia the f32 engine cannot hold",
            robot(&format!(
                "<link name=\"base\"/><link name=\"a\"><inertial><mass value=\"1\"/><inertia ixx=\"1e-40\" ixy=\"0\" ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"/></inertial></link>{}",
                joint("j", "revolute", "base", "a", LIMIT)
            )),
            vec!["link 'a' <inertial> <inertia>", "f32 engine"],
        ),
        ("the good one parses", robot(&ok_chain), vec![]),
    ]
}

#[test]
fn bad_urdfs_are_rejected_with_a_named_reason_by_model_and_plant() {
    for (case, text, words) in cases() {
        let parsed = UrdfSource::from_str(&text, "case.urdf")
            .and_then(|src| Chain::from_urdf(&src, None).map(|_| src));
        match (parsed, words.is_empty()) {
            (Ok(src), true) => {
                // The good file also builds a plant.
                RapierPlant::new(&src, None, PlantOptions::default())
                    .expect("plant of the good case");
            }
            (Ok(_), false) => panic!("{case}: accepted"),
            (Err(e), true) => panic!("{case}: rejected: {e}"),
            (Err(e), false) => {
                let msg = e.to_string();
                assert!(
                    msg.starts_with("case.urdf: "),
                    "{case}: the file is not named: {msg}"
                );
                assert!(!msg.contains('\n'), "{case}: not one line: {msg}");
                for w in &words {
                    assert!(msg.contains(w), "{case}: '{msg}' lacks '{w}'");
                }
                // The plant path never panics either: it validates the same way.
                if let Ok(src) = UrdfSource::from_str(&text, "case.urdf") {
                    assert!(
                        RapierPlant::new(&src, None, PlantOptions::default()).is_err(),
                        "{case}: plant accepted"
                    );
                }
            }
        }
    }
}

#[test]
fn missing_file_is_named() {
    let e = Chain::from_file("/nonexistent/robot.urdf", None)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("/nonexistent/robot.urdf") && e.contains("cannot read"),
        "{e}"
    );
}

#[test]
fn tip_must_exist_and_leaves_must_be_unambiguous() {
    let e = Chain::from_file(common::repo("models/scara.urdf"), Some("nope"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("tip") && e.contains("nope"), "{e}");
    let text = robot(&format!(
        "<link name=\"base\"/>{}<link name=\"x\"/><link name=\"y\"/>{}{}{}",
        link("a"),
        joint("j", "revolute", "base", "a", LIMIT),
        joint("f1", "fixed", "a", "x", ""),
        joint("f2", "fixed", "a", "y", "")
    ));
    let src = UrdfSource::from_str(&text, "two_tips.urdf").unwrap();
    let e = Chain::from_urdf(&src, None).unwrap_err().to_string();
    assert!(
        e.contains("leaf links") && e.contains("x") && e.contains("y"),
        "{e}"
    );
    assert!(Chain::from_urdf(&src, Some("y")).is_ok());
}

#[test]
fn the_binary_prints_one_line_and_exits_2_on_bad_urdf() {
    let dir = tempfile::tempdir().unwrap();
    for (case, text, words) in cases() {
        if words.is_empty() {
            continue;
        }
        let file = dir.path().join("bad.urdf");
        std::fs::write(&file, &text).unwrap();
        let out = Command::new(env!("CARGO_BIN_EXE_pathtrack"))
            .args(["model", file.to_str().unwrap()])
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(
            out.status.code(),
            Some(2),
            "{case}: exit {:?}, stderr {stderr}",
            out.status
        );
        assert_eq!(stderr.trim_end().lines().count(), 1, "{case}: {stderr}");
        assert!(stderr.contains("bad.urdf"), "{case}: {stderr}");
        assert!(!stderr.contains("panicked"), "{case}: {stderr}");
    }
    let out = Command::new(env!("CARGO_BIN_EXE_pathtrack"))
        .args(["model", "/nonexistent.urdf"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn model_command_json_has_the_documented_keys() {
    let out = Command::new(env!("CARGO_BIN_EXE_pathtrack"))
        .args([
            "model",
            common::repo("models/scara.urdf").to_str().unwrap(),
            "--q",
            "0.3,1.2",
            "--qd",
            "0.5,-0.7",
            "--json",
        ])
        .output()
        .unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in ["joints", "tip", "mass_matrix", "bias", "jacobian", "held"] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert_eq!(v["joints"][0]["velocity"].as_f64(), Some(30.0));
    assert_eq!(v["held"].as_array().map(Vec::len), Some(0));
    let tip = v["tip"].as_array().unwrap();
    assert_eq!(tip.len(), 3);
    // l1 (cos q1, sin q1) + l2 (cos(q1+q2), sin(q1+q2))
    let x = 0.3 * 0.3f64.cos() + 0.3 * 1.5f64.cos();
    assert!((tip[0].as_f64().unwrap() - x).abs() < 1e-12);
    assert_eq!(v["mass_matrix"].as_array().unwrap().len(), 2);
    assert_eq!(v["jacobian"].as_array().unwrap().len(), 3);
    let bad = Command::new(env!("CARGO_BIN_EXE_pathtrack"))
        .args([
            "model",
            common::repo("models/scara.urdf").to_str().unwrap(),
            "--q",
            "0.3",
        ])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&bad.stderr);
    assert!(
        stderr.contains("--q") && stderr.trim_end().lines().count() == 1,
        "{stderr}"
    );
}

#[test]
fn a_mass_matrix_singular_on_the_path_is_refused_naming_the_joint() {
    // The reference arm with a link 2 of 1e-20 kg whose centre of mass is on joint 2's axis: the
    // mass matrix is positive definite but 1e-20 of itself in joint 2's direction, singular to
    // working precision everywhere on the path.
    let urdf = std::fs::read_to_string(common::repo("models/scara.urdf"))
        .unwrap()
        .replacen(
            r#"<origin xyz="0.15 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0075" iyz="0" izz="0.0075"/>
    </inertial>
    <visual>
      <origin xyz="0.15 0 0" rpy="0 0 0"/>
      <geometry><box size="0.3 0.03 0.02"/></geometry>"#,
            r#"<origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1e-20"/>
      <inertia ixx="1e-24" ixy="0" ixz="0" iyy="1e-24" iyz="0" izz="1e-24"/>
    </inertial>
    <visual>
      <origin xyz="0.15 0 0" rpy="0 0 0"/>
      <geometry><box size="0.3 0.03 0.02"/></geometry>"#,
            1,
        );
    assert!(urdf.contains("1e-20"), "the URDF layout changed");
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("weak.urdf"), urdf).unwrap();
    let scenario = common::scenario_variant(dir.path(), "paper_nominal", "weak", |t| {
        t.replace("\"../models/scara.urdf\"", "\"weak.urdf\"")
    });
    let (code, out, err) = common::pathtrack(&["run", &scenario, "--no-record"]);
    assert_eq!(code, Some(2), "{out}{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("robot.urdf")
            && err.contains("the mass matrix is singular")
            && err.contains("of its largest")
            && err.contains("joint 'joint2'")
            && err.contains("link 'link2'"),
        "{err}"
    );
}

#[test]
fn a_held_joint_whose_zero_is_outside_its_limits_is_named() {
    // A tree whose other arm's joint cannot be held at 0: named, with the key that fixes it.
    let text = std::fs::read_to_string(common::repo("models/scara_dual.urdf"))
        .unwrap()
        .replace(
            r#"<limit lower="0.0" upper="0.15" effort="100.0" velocity="0.3"/>
  </joint>
  <link name="upper_link4">"#,
            r#"<limit lower="0.02" upper="0.15" effort="100.0" velocity="0.3"/>
  </joint>
  <link name="upper_link4">"#,
        );
    assert!(text.contains("lower=\"0.02\""), "the URDF layout changed");
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("dual.urdf"), text).unwrap();
    let scenario = std::fs::read_to_string(common::repo("scenarios/real_dual_arm.toml"))
        .unwrap()
        .replace("\"../models/scara_dual.urdf\"", "\"dual.urdf\"");
    let file = dir.path().join("dual.toml");
    std::fs::write(&file, scenario).unwrap();
    let (code, out, err) = common::pathtrack(&["plan", &file.to_string_lossy()]);
    assert_eq!(code, Some(2), "{out}{err}");
    assert!(
        err.contains("robot.locked_joints.upper_joint3")
            && err.contains("off the chain to the tip 'lower_tool'")
            && err.contains("[0.02, 0.15]"),
        "{err}"
    );
}

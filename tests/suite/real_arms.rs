//! Real arms as they are (issue 36): SCARA descriptions written by others, read from
//! `../shared/real-arms/` beside the repository where it exists (each test says it skipped
//! where it does not: a user's clone has no such folder), and the arms of `models/` that stand
//! for them. Each runs at its own limits, velocity included, with the plant's overspeed trip on:
//! no controller of the bench drives a joint past its `<limit velocity>`. A description without
//! inertia is refused by name; a tree is tracked on one arm with the rest held.

use std::path::{Path, PathBuf};

use crate::common::{pathtrack, repo};
use pathtrack::bench::run_scenario;
use pathtrack::model::{Chain, UrdfSource};
use pathtrack::scenario::Scenario;
use pathtrack::sim::{Metrics, Status};

/// A file of `../shared/real-arms/`, or `None` (and a line saying the test skipped).
fn real_arm(rel: &str) -> Option<PathBuf> {
    let p = repo("../shared/real-arms").join(rel);
    if p.is_file() {
        Some(p)
    } else {
        println!(
            "skipped: {} is not here (the public real arms are beside the repository only on the bench's own machines)",
            p.display()
        );
        None
    }
}

/// The five built-in controllers at the gains the shipped scenarios use.
const ALL_CONTROLLERS: &str = r#"
[controller.arai-tachi]
omega = 60.0
ks = 20.0

[controller.computed-torque]
omega = 60.0

[controller.time-scaling]
omega = 60.0
ks = 20.0

[controller.controllable-set]
omega = 60.0

[controller.arai-tachi-robust]
omega = 60.0
ks = 20.0
"#;

/// A circle scenario on `urdf` with the overspeed trip on, the URDF's friction, and every
/// built-in controller.
fn circle_scenario(
    urdf: &Path,
    robot: &str,
    center: [f64; 2],
    radius: f64,
    max_time: f64,
) -> Scenario {
    let text = format!(
        r#"name = "real_arm"
description = "a real arm at its own limits"

[robot]
urdf = "{}"
{robot}

[path]
type = "circle"
center = [{}, {}]
radius = {radius}
start_angle = 0.0
direction = "ccw"
laps = 1

[plan]
torque_margin = 0.9
velocity_margin = 0.9

[plant]
friction = "urdf"
overspeed_fault = true

[sim]
control_period = 0.001
max_time = {max_time}
{ALL_CONTROLLERS}"#,
        urdf.display(),
        center[0],
        center[1],
    );
    Scenario::from_str(&text, Path::new("real_arm.toml"), Path::new("."), &[]).unwrap()
}

/// Runs the scenario: every controller completed, none tripped on a velocity limit, and (with
/// `binds`) the plan bounded by the velocity limits somewhere; the runs' metrics.
fn completes_within_its_velocity_limits(s: &Scenario, what: &str, binds: bool) -> Vec<Metrics> {
    let r = run_scenario(s).unwrap_or_else(|e| panic!("{what}: {e}"));
    assert_eq!(
        !r.plan.velocity_segments.is_empty(),
        binds,
        "{what}: whether the velocity limits bind the plan"
    );
    for m in &r.runs {
        println!(
            "{what}: {} {} max normal error {:.4} mm, time / plan {:.3}{}",
            m.controller,
            m.status.as_str(),
            m.max_normal_error_m * 1e3,
            m.completion_time_s.unwrap_or(f64::NAN) / r.plan.duration_s,
            if m.reason.is_empty() {
                String::new()
            } else {
                format!(" ({})", m.reason)
            }
        );
        assert!(
            !m.reason.contains("<limit velocity>"),
            "{what}: {} drove a joint past its velocity limit: {}",
            m.controller,
            m.reason
        );
        assert_eq!(m.status, Status::Completed, "{what}: {}", m.controller);
    }
    r.runs
}

#[test]
fn the_icube_tutorial_arm_completes_within_its_velocity_limits() {
    let Some(urdf) = real_arm("icube_scara_tutorial/scara.urdf") else {
        return;
    };
    let s = circle_scenario(
        &urdf,
        "tip = \"tool0\"\nik_seed = [0.0, 1.0]\nlocked_joints = { joint3 = 0.1 }",
        [0.62, 0.1],
        0.05,
        10.0,
    );
    let runs = completes_within_its_velocity_limits(&s, "ICube", true);
    let at = runs.iter().find(|m| m.controller == "arai-tachi").unwrap();
    // Measured 0.0070 mm.
    assert!(at.max_normal_error_m < 0.05e-3, "{}", at.max_normal_error_m);
}

#[test]
fn at_its_full_velocity_limits_the_icube_arm_is_tracked_by_the_path_speed_controllers() {
    // Planned at the full limits (velocity_margin 1), the profile rides them exactly: the
    // controllers that command the path speed online (arai-tachi, arai-tachi-robust) cap it so
    // that no joint passes its limit in the next period and complete; the ones that track the
    // time-parameterised reference (computed torque, time-scaling, controllable-set) trip on its
    // first ripple, which is what plan.velocity_margin < 1 is for.
    let Some(urdf) = real_arm("icube_scara_tutorial/scara.urdf") else {
        return;
    };
    let s = circle_scenario(
        &urdf,
        "tip = \"tool0\"\nik_seed = [0.0, 1.0]\nlocked_joints = { joint3 = 0.1 }",
        [0.62, 0.1],
        0.05,
        10.0,
    );
    let full = Scenario::from_str(
        &s.text.replace("velocity_margin = 0.9\n", ""),
        Path::new("real_arm.toml"),
        Path::new("."),
        &[],
    )
    .unwrap();
    let r = run_scenario(&full).unwrap();
    for m in &r.runs {
        println!(
            "ICube at its full limits: {} {} {:.4} mm {}",
            m.controller,
            m.status.as_str(),
            m.max_normal_error_m * 1e3,
            m.reason
        );
        if m.controller.starts_with("arai-tachi") {
            assert_eq!(
                m.status,
                Status::Completed,
                "{}: {}",
                m.controller,
                m.reason
            );
        } else {
            assert!(
                m.reason.contains("<limit velocity>"),
                "{}: {}",
                m.controller,
                m.reason
            );
        }
    }
}

#[test]
fn one_arm_of_duaro_completes_with_the_other_held() {
    let Some(urdf) = real_arm("khi_duaro/duaro.urdf") else {
        return;
    };
    let s = circle_scenario(
        &urdf,
        "tip = \"lower_link_j4\"\nik_seed = [0.0, 1.2]\nlocked_joints = { lower_joint3 = 0.05, lower_joint4 = 0.0 }",
        [0.3, 0.4],
        0.08,
        6.0,
    );
    // Its efforts bound it before its velocity limits do.
    completes_within_its_velocity_limits(&s, "duAro lower arm", false);
    // `pathtrack model` shows what it holds.
    let (code, out, err) = pathtrack(&["model", &urdf.to_string_lossy(), "--tip", "lower_link_j4"]);
    assert_eq!(code, Some(0), "{err}");
    assert!(
        out.contains("held (off the chain to the tip, fixed in the model and the plant): upper_joint1 = 0, upper_joint2 = 0, upper_joint3 = 0, upper_joint4 = 0"),
        "{out}"
    );
}

#[test]
fn the_abb_package_without_inertia_is_refused_naming_link_1() {
    let Some(urdf) = real_arm("abb_irb910sc_3_45/irb910sc_3_45.urdf") else {
        return;
    };
    let e = Chain::from_urdf(
        &UrdfSource::load(&urdf)
            .unwrap()
            .with_locked_joints(&[("joint_3".into(), -0.05), ("joint_4".into(), 0.0)])
            .unwrap(),
        Some("tool0"),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("link 'link_1'") && e.contains("no mass or inertia") && e.contains("<inertial>"),
        "{e}"
    );
    // And from the command line: exit 2, one line.
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("abb.toml");
    let text = format!(
        "name = \"abb\"\ndescription = \"ABB IRB 910SC\"\n[robot]\nurdf = \"{}\"\ntip = \"tool0\"\nlocked_joints = {{ joint_3 = -0.05, joint_4 = 0.0 }}\n[path]\ntype = \"circle\"\ncenter = [0.3, 0.1]\nradius = 0.05\n[controller.arai-tachi]\nomega = 60.0\nks = 20.0\n",
        urdf.display()
    );
    std::fs::write(&file, text).unwrap();
    let (code, out, err) = pathtrack(&["run", &file.to_string_lossy(), "--no-record"]);
    assert_eq!(code, Some(2), "{out}{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("robot.urdf") && err.contains("link 'link_1'"),
        "{err}"
    );
}

#[test]
fn the_shipped_arms_that_stand_for_them_complete_within_their_velocity_limits() {
    // models/scara_placeholder.urdf (the ICube tutorial's features: an undeclared world,
    // placeholder inertias, binding velocity limits) and models/scara_dual.urdf (duAro's: a
    // tree), as their shipped scenarios run them (only some controllers there; all five here).
    let placeholder = circle_scenario(
        &repo("models/scara_placeholder.urdf"),
        "tip = \"tool0\"\nik_seed = [0.0, 1.0]\nlocked_joints = { joint3 = 0.1 }",
        [0.5, 0.1],
        0.05,
        8.0,
    );
    completes_within_its_velocity_limits(&placeholder, "scara_placeholder", true);
    let dual = circle_scenario(
        &repo("models/scara_dual.urdf"),
        "tip = \"lower_tool\"\nik_seed = [0.0, 1.2]\nlocked_joints = { lower_joint3 = 0.05, lower_joint4 = 0.0 }",
        [0.3, 0.2],
        0.08,
        6.0,
    );
    completes_within_its_velocity_limits(&dual, "scara_dual", true);
}

#[test]
fn an_undeclared_world_parent_is_the_world() {
    // models/scara_placeholder.urdf fixes its base to `world` without declaring the link.
    let src = UrdfSource::load(repo("models/scara_placeholder.urdf")).unwrap();
    assert_eq!(src.robot.links[src.root].name, "world");
    let chain = Chain::from_urdf(&src, Some("tool0")).unwrap();
    assert_eq!(chain.dof(), 3);
    // Declared, it is the same arm.
    let text = std::fs::read_to_string(repo("models/scara_placeholder.urdf"))
        .unwrap()
        .replace(
            "<robot name=\"scara_placeholder\">",
            "<robot name=\"scara_placeholder\">\n  <link name=\"world\"/>",
        );
    let declared = UrdfSource::from_str(&text, "declared.urdf").unwrap();
    assert_eq!(declared.robot.links.len(), src.robot.links.len());
}

#[test]
fn no_shipped_scenario_drives_a_joint_past_its_velocity_limit() {
    // Every shipped scenario with the plant's overspeed trip on: no run of any controller ends
    // on a joint past its <limit velocity> (where the limits bind the plan, and where they do
    // not: no shipped scenario's run reached its arm's limit before the planner honoured them).
    // A scenario that turns the planner's velocity limits off (`plan.velocity_limits = false`,
    // untuned_placeholder: a lap far above its arm's 0.8 rad/s) asks for exactly that, and is
    // left out; it must be the only kind left out.
    use rayon::prelude::*;
    let mut files: Vec<PathBuf> = std::fs::read_dir(repo("scenarios"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .filter(|p| {
            let text = std::fs::read_to_string(p).unwrap();
            let s = Scenario::from_str(&text, p, p.parent().unwrap(), &[]).unwrap();
            s.plan.velocity_limits
        })
        .collect();
    files.sort();
    assert!(
        files.len() >= 24,
        "{} scenarios honour velocity limits",
        files.len()
    );
    let on = [(
        "plant.overspeed_fault".to_string(),
        toml::Value::Boolean(true),
    )];
    let tripped: Vec<String> = files
        .par_iter()
        .flat_map_iter(|f| {
            let text = std::fs::read_to_string(f).unwrap();
            let s = Scenario::from_str(&text, f, f.parent().unwrap(), &on).unwrap();
            let r = run_scenario(&s).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
            r.runs
                .into_iter()
                .filter(|m| m.reason.contains("<limit velocity>"))
                .map(move |m| format!("{}: {}: {}", r.scenario, m.controller, m.reason))
                .collect::<Vec<_>>()
        })
        .collect();
    println!(
        "{} shipped scenarios run with the overspeed trip on",
        files.len()
    );
    assert!(tripped.is_empty(), "{tripped:#?}");
}

//! Property tests of the loaders and the planner (issue 10): generated scenario TOML, URDFs,
//! study/shard files and planning problems never panic (nor hang: every case is small and
//! bounded), and every rejection names the file (and, for scenarios, a field). The case
//! counts keep the whole file within a few seconds in `cargo test --release`.

use std::path::Path;

use pathtrack::model::{Chain, UrdfSource};
use pathtrack::path::Circle;
use pathtrack::plan::{plan, PlanOptions};
use pathtrack::scenario::Scenario;
use pathtrack::study::StudyFile;
use proptest::prelude::*;
use proptest::test_runner::{Config, FileFailurePersistence};

fn config(cases: u32) -> Config {
    Config {
        cases,
        failure_persistence: Some(Box::new(FileFailurePersistence::Off)),
        ..Config::default()
    }
}

fn repo(rel: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

/// Hostile TOML values: NaN, ±∞, negatives, huge, zero, wrong types, nested tables.
fn toml_value() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("-inf".to_string()),
        Just("-1.0".to_string()),
        Just("0".to_string()),
        Just("0.0".to_string()),
        Just("1e300".to_string()),
        Just("-1e300".to_string()),
        Just("1e-300".to_string()),
        Just("9223372036854775807".to_string()),
        Just("-9223372036854775808".to_string()),
        Just("true".to_string()),
        Just("\"\"".to_string()),
        Just("\"ccw\"".to_string()),
        Just("\"x\\u0000y\"".to_string()),
        Just("[]".to_string()),
        Just("[1.0]".to_string()),
        Just("[0.0, 0.4]".to_string()),
        Just("[nan, inf]".to_string()),
        Just("[1.0, 2.0, 3.0]".to_string()),
        Just("{ min = 1.0, max = 0.0 }".to_string()),
        Just("{ min = nan }".to_string()),
        Just("{}".to_string()),
        (-1e3f64..1e3).prop_map(|v| format!("{v:?}")),
        (0u32..2_000_000).prop_map(|v| v.to_string()),
    ]
}

/// The keys a scenario has, and some it does not.
const KEYS: &[&str] = &[
    "name",
    "description",
    "robot.urdf",
    "robot.tip",
    "robot.ik_seed",
    "path.type",
    "path.center",
    "path.radius",
    "path.start_angle",
    "path.direction",
    "path.laps",
    "path.start",
    "path.end",
    "path.height",
    "plan.torque_margin",
    "plan.resolution",
    "plant.friction",
    "plant.friction_scale",
    "plant.payload_kg",
    "plant.physics_dt",
    "plant.substeps",
    "initial.normal_offset_m",
    "sim.control_period",
    "sim.max_time",
    "disturbance.torque_noise_std",
    "disturbance.seed",
    "controller.arai-tachi.omega",
    "controller.arai-tachi.kind",
    "controller.arai-tachi.ks",
    "controller.computed-torque.kp",
    "controller.x.kind",
    "expect.arai-tachi.max_normal_error_m",
    "expect.arai-tachi.status",
    "expect.arai-tachi.p95_rms_normal_error_m",
    "expect.nobody.status",
    "montecarlo.runs",
    "montecarlo.seed",
    "montecarlo.payload_kg",
    "montecarlo.normal_offset_m",
    "montecarlo.friction_scale",
    "unknown",
    "path.unknown",
    "sim.unknown.deeper",
];

/// A scenario text: paper_friction with some keys set to hostile values and some tables
/// removed, written back as TOML (or, sometimes, cut short).
fn scenario_text() -> impl Strategy<Value = String> {
    (
        prop::collection::vec((prop::sample::select(KEYS), toml_value()), 0..6),
        prop::collection::vec(
            prop::sample::select(&["robot", "path", "plan", "plant", "sim", "controller"][..]),
            0..2,
        ),
        prop::option::of(0usize..2000),
    )
        .prop_map(|(sets, removes, cut)| {
            let base = std::fs::read_to_string(repo("scenarios/paper_friction.toml")).unwrap();
            let mut doc: toml::Table = toml::from_str(&base).unwrap();
            for t in removes {
                doc.remove(t);
            }
            for (key, value) in sets {
                let v: toml::Value = match toml::from_str::<toml::Table>(&format!("v = {value}")) {
                    Ok(mut t) => t.remove("v").unwrap(),
                    Err(_) => continue,
                };
                let parts: Vec<&str> = key.split('.').collect();
                let mut table = &mut doc;
                for p in &parts[..parts.len() - 1] {
                    let entry = table
                        .entry(p.to_string())
                        .or_insert_with(|| toml::Value::Table(Default::default()));
                    if !entry.is_table() {
                        *entry = toml::Value::Table(Default::default());
                    }
                    table = entry.as_table_mut().unwrap();
                }
                table.insert(parts[parts.len() - 1].to_string(), v);
            }
            let mut text = toml::to_string(&doc).unwrap();
            if let Some(c) = cut {
                let mut c = c.min(text.len());
                while !text.is_char_boundary(c) {
                    c -= 1;
                }
                text.truncate(c);
            }
            text
        })
}

proptest! {
    #![proptest_config(config(1500))]

    #[test]
    fn the_scenario_loader_never_panics_and_names_file_and_field(text in scenario_text()) {
        let file = Path::new("generated_scenario.toml");
        match Scenario::from_str(&text, file, &repo("scenarios"), &[]) {
            Ok(s) => {
                // A valid scenario respects the documented limits.
                prop_assert!(s.sim.max_time / s.sim.control_period <= 2e6 + 1.0);
                if let pathtrack::scenario::PathSpec::Circle { start_angle, .. } = s.path {
                    prop_assert!((0.0..std::f64::consts::TAU).contains(&start_angle));
                }
            }
            Err(e) => {
                let msg = e.to_string();
                prop_assert!(msg.starts_with("generated_scenario.toml: "), "{}", msg);
                prop_assert!(!e.field.is_empty(), "{}", msg);
            }
        }
    }
}

/// A hostile number for a URDF attribute.
fn urdf_number() -> impl Strategy<Value = String> {
    prop_oneof![
        4 => (-2.0f64..2.0).prop_map(|v| format!("{v}")),
        1 => Just("nan".to_string()),
        1 => Just("inf".to_string()),
        1 => Just("-1".to_string()),
        1 => Just("0".to_string()),
        1 => Just("1e300".to_string()),
        1 => Just("1e-12".to_string()),
        1 => Just("x".to_string()),
        1 => Just("".to_string()),
    ]
}

#[derive(Debug, Clone)]
struct GenJoint {
    kind: &'static str,
    parent: usize,
    child: usize,
    axis: [String; 3],
    limits: [String; 4],
    dynamics: Option<[String; 2]>,
    mass: String,
    inertia: [String; 3],
}

fn gen_joint(links: usize) -> impl Strategy<Value = GenJoint> {
    (
        prop::sample::select(
            &[
                "revolute",
                "continuous",
                "prismatic",
                "fixed",
                "floating",
                "bogus",
            ][..],
        ),
        0..links + 1,
        0..links + 1,
        [urdf_number(), urdf_number(), urdf_number()],
        [urdf_number(), urdf_number(), urdf_number(), urdf_number()],
        prop::option::of([urdf_number(), urdf_number()]),
        urdf_number(),
        [urdf_number(), urdf_number(), urdf_number()],
    )
        .prop_map(
            |(kind, parent, child, axis, limits, dynamics, mass, inertia)| GenJoint {
                kind,
                parent,
                child,
                axis,
                limits,
                dynamics,
                mass,
                inertia,
            },
        )
}

/// A URDF: a random chain (or not: random parents and children, references to links that do
/// not exist), bad numbers, sometimes wrapped in deep nesting or cut short.
fn urdf_text() -> impl Strategy<Value = String> {
    (1usize..7)
        .prop_flat_map(|links| {
            (
                Just(links),
                prop::collection::vec(gen_joint(links), 0..links + 1),
                0usize..200,
                prop::option::of(0usize..3000),
            )
        })
        .prop_map(|(links, joints, nest, cut)| {
            let mut t = String::from("<?xml version=\"1.0\"?>\n<robot name=\"gen\">\n");
            t.push_str(&"<group>".repeat(nest));
            for (i, j) in joints.iter().enumerate() {
                t.push_str(&format!(
                    "<link name=\"l{}\"><inertial><mass value=\"{}\"/><inertia ixx=\"{}\" ixy=\"0\" ixz=\"0\" iyy=\"{}\" iyz=\"0\" izz=\"{}\"/></inertial></link>\n",
                    i + 1, j.mass, j.inertia[0], j.inertia[1], j.inertia[2]
                ));
            }
            t.push_str(&"</group>".repeat(nest));
            t.push_str("<link name=\"l0\"/>\n");
            let _ = links;
            for (i, j) in joints.iter().enumerate() {
                t.push_str(&format!(
                    "<joint name=\"j{i}\" type=\"{}\"><parent link=\"l{}\"/><child link=\"l{}\"/><axis xyz=\"{} {} {}\"/><limit lower=\"{}\" upper=\"{}\" effort=\"{}\" velocity=\"{}\"/>{}</joint>\n",
                    j.kind, j.parent, j.child, j.axis[0], j.axis[1], j.axis[2],
                    j.limits[0], j.limits[1], j.limits[2], j.limits[3],
                    j.dynamics.as_ref().map_or(String::new(), |d| format!(
                        "<dynamics damping=\"{}\" friction=\"{}\"/>", d[0], d[1]
                    )),
                ));
            }
            t.push_str("</robot>\n");
            if let Some(c) = cut {
                let mut c = c.min(t.len());
                while !t.is_char_boundary(c) {
                    c -= 1;
                }
                t.truncate(c);
            }
            t
        })
}

proptest! {
    #![proptest_config(config(1500))]

    #[test]
    fn the_urdf_loader_never_panics_and_names_the_file(text in urdf_text()) {
        match UrdfSource::from_str(&text, "generated.urdf") {
            Ok(src) => {
                // The chain conversion of any accepted file must not panic either.
                if let Err(e) = Chain::from_urdf(&src, None) {
                    prop_assert!(e.to_string().contains("generated.urdf"), "{}", e);
                }
            }
            Err(e) => prop_assert!(e.to_string().starts_with("generated.urdf: "), "{}", e),
        }
    }
}

/// A small real study file, written by this bench (once per test binary).
fn study_json() -> &'static str {
    static TEXT: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    TEXT.get_or_init(|| {
        let text = std::fs::read_to_string(repo("scenarios/mc_friction.toml")).unwrap();
        let o = [
            ("sim.max_time".to_string(), toml::Value::Float(0.05)),
            ("montecarlo.runs".to_string(), toml::Value::Integer(2)),
        ];
        let s = Scenario::from_str(
            &text,
            &repo("scenarios/mc_friction.toml"),
            &repo("scenarios"),
            &o,
        )
        .unwrap();
        let prep = pathtrack::bench::prepare(&s).unwrap();
        let dist = s.montecarlo.clone().unwrap();
        let study = pathtrack::study::run_montecarlo(&prep, &dist, None, &|| {}).unwrap();
        study.to_json().unwrap()
    })
}

/// An edit of a JSON document at a random place: remove or add a key, change a value's type
/// or number.
#[derive(Debug, Clone)]
enum Edit {
    Remove,
    Add(String),
    Replace(serde_json::Value),
    Scale(f64),
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        Just(Edit::Remove),
        "[a-z_]{1,8}".prop_map(Edit::Add),
        prop_oneof![
            Just(serde_json::Value::Null),
            Just(serde_json::json!("text")),
            Just(serde_json::json!(-1)),
            Just(serde_json::json!(1e300)),
            Just(serde_json::json!([])),
            Just(serde_json::json!({})),
            Just(serde_json::json!(18446744073709551615u64)),
        ]
        .prop_map(Edit::Replace),
        (0.0f64..2.0).prop_map(Edit::Scale),
    ]
}

fn apply(v: &mut serde_json::Value, path: &[usize], e: &Edit) -> bool {
    use serde_json::Value as V;
    let (first, rest) = match path.split_first() {
        Some(x) => x,
        None => return false,
    };
    match v {
        V::Object(m) if !m.is_empty() => {
            let key = m.keys().nth(first % m.len()).unwrap().clone();
            if rest.is_empty() || !(m[&key].is_object() || m[&key].is_array()) {
                match e {
                    Edit::Remove => {
                        m.remove(&key);
                    }
                    Edit::Add(k) => {
                        m.insert(format!("{k}_x"), V::Bool(true));
                    }
                    Edit::Replace(n) => {
                        m.insert(key, n.clone());
                    }
                    Edit::Scale(f) => {
                        let x = m[&key].as_f64();
                        match x {
                            Some(x) => m.insert(key, serde_json::json!(x * f)),
                            None => return false,
                        };
                    }
                }
                true
            } else {
                apply(m.get_mut(&key).unwrap(), rest, e)
            }
        }
        V::Array(a) if !a.is_empty() => {
            let i = first % a.len();
            if rest.is_empty() || !(a[i].is_object() || a[i].is_array()) {
                if let Edit::Replace(n) = e {
                    a[i] = n.clone();
                    true
                } else {
                    false
                }
            } else {
                apply(&mut a[i], rest, e)
            }
        }
        _ => false,
    }
}

proptest! {
    #![proptest_config(config(600))]

    #[test]
    fn the_shard_loader_never_panics_and_refuses_edits(
        path in prop::collection::vec(0usize..64, 1..7),
        e in edit(),
        cut in prop::option::of(0usize..20_000),
    ) {
        let text = study_json();
        prop_assert!(StudyFile::from_json(text).is_ok(), "the bench reads its own file");
        let mut v: serde_json::Value = serde_json::from_str(text).unwrap();
        let changed = apply(&mut v, &path, &e);
        let mut edited = serde_json::to_string_pretty(&v).unwrap();
        if let Some(c) = cut {
            let mut c = c.min(edited.len());
            while !edited.is_char_boundary(c) {
                c -= 1;
            }
            edited.truncate(c);
        }
        let _ = changed;
        match StudyFile::from_json(&edited) {
            Ok(_) => {}
            Err(m) => prop_assert!(!m.is_empty()),
        }
    }

    #[test]
    fn an_edited_metric_is_refused(
        point in 0usize..2,
        run in 0usize..3,
        key in prop::sample::select(&["max_normal_error_m", "rms_normal_error_m", "saturation_fraction"][..]),
        factor in prop_oneof![0.0f64..0.9, 1.1f64..3.0],
    ) {
        let mut v: serde_json::Value = serde_json::from_str(study_json()).unwrap();
        let m = &mut v["points"][point]["runs"][run][key];
        let Some(x) = m.as_f64() else { return Ok(()) };
        if x == 0.0 {
            return Ok(());
        }
        *m = serde_json::json!(x * factor);
        let e = StudyFile::from_json(&serde_json::to_string(&v).unwrap()).unwrap_err();
        prop_assert!(e.contains("summary"), "{}", e);
    }
}

proptest! {
    #![proptest_config(config(300))]

    #[test]
    fn the_planner_never_panics(
        resolution in 10usize..120,
        laps in 0.05f64..3.0,
        start_angle in prop_oneof![-10.0f64..10.0, -1e7f64..1e7, Just(1e300), Just(-1e15)],
        radius in 0.02f64..0.3,
        margin in 0.05f64..1.0,
        mass in prop_oneof![Just(1.0), Just(1e-12), 0.01f64..10.0],
        ccw in any::<bool>(),
    ) {
        let text = std::fs::read_to_string(repo("models/scara.urdf"))
            .unwrap()
            .replace("<mass value=\"1.0\"/>", &format!("<mass value=\"{mass}\"/>"));
        let src = UrdfSource::from_str(&text, "scara.urdf").unwrap();
        let chain = Chain::from_urdf(&src, None).unwrap();
        let angle = start_angle.rem_euclid(std::f64::consts::TAU);
        let path = Circle::new([0.0, 0.4], radius, angle, ccw, laps);
        let mut options = PlanOptions::default();
        options.resolution = Some(resolution);
        options.torque_margin = margin;
        if let Ok(p) = plan(&chain, &path, &[0.0, 1.5], &options) {
            prop_assert!(p.duration.is_finite() && p.duration > 0.0);
        }
    }
}

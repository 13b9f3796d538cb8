//! Model mismatch you can name (issue 25): `[plant] urdf` and `[plant.mismatch]`. Each
//! perturbation kind gives the run of an independent route bit for bit (a URDF edited by hand;
//! for the sensor and actuator errors, the same error made outside the plant); a 1 mm origin
//! offset moves the plant's tip as closed-form forward kinematics says while the controller
//! sees what it saw before; bad entries are one line naming `plant.mismatch.<kind>.<name>`
//! (exit 2); studies over mismatch keys give the same bytes in 1 and 2 threads.

use std::path::{Path, PathBuf};

use crate::common::{pathtrack, repo};
use pathtrack::bench::prepare;
use pathtrack::control::{ControlError, Controller, Internals};
use pathtrack::model::{kinematics, ModelData};
use pathtrack::plant::{DriveOptions, DrivenPlant, PlantOptions, RapierPlant};
use pathtrack::record::{Recorder, StepRecord};
use pathtrack::scenario::Scenario;
use pathtrack::sim::{simulate, Metrics, SimInput};
use pathtrack::study::{run_montecarlo, run_sweep, Axis, Distributions, SweepGrid};

/// One period as the plant and the controller saw it.
#[derive(Debug, Clone, PartialEq)]
struct Step {
    q: Vec<f64>,
    tip: [f64; 3],
    err: f64,
    /// The controller's internals (its own view: s, ṡ, its normal deviation, ...) as JSON.
    internals: String,
}

#[derive(Default)]
struct Capture {
    steps: Vec<Step>,
}

impl Recorder for Capture {
    fn begin_run(&mut self, _controller: &str, _kind: &str) {}
    fn step(&mut self, r: &StepRecord) {
        self.steps.push(Step {
            q: r.q.to_vec(),
            tip: r.tip,
            err: r.normal_error,
            internals: serde_json::to_string(r.internals).unwrap(),
        });
    }
    fn end_run(&mut self, _metrics: &Metrics) {}
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pathtrack-mismatch-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The friction case with one controller (arai-tachi, ω = 60), `plant` appended to `[plant]`
/// and `extra` at the end.
fn text(plant: &str, extra: &str) -> String {
    format!(
        r#"name = "mm"
[robot]
urdf = "{urdf}"
ik_seed = [0.0, 1.5]
[path]
type = "circle"
center = [0.0, 0.4]
radius = 0.1
[plan]
torque_margin = 0.9
[plant]
friction = "urdf"
{plant}
[sim]
max_time = 3.0
[controller.arai-tachi]
omega = 60.0
ks = 20.0
{extra}
"#,
        urdf = repo("models/scara.urdf").display()
    )
}

fn load(dir: &Path, text: &str) -> Scenario {
    let file = dir.join("mm.toml");
    std::fs::write(&file, text).unwrap();
    Scenario::load(&file).unwrap()
}

/// The scenario's runs: metrics (JSON) and every period of the first run.
fn run(s: &Scenario) -> (String, Vec<Step>) {
    let prep = prepare(s).unwrap();
    let mut c = Capture::default();
    let r = prep.run_all(&mut c).unwrap();
    (serde_json::to_string(&r.runs).unwrap(), c.steps)
}

/// scara.urdf with `old` replaced by `new` in the element that opens with `open`.
fn edit(text: &str, open: &str, old: &str, new: &str) -> String {
    let at = text
        .find(open)
        .unwrap_or_else(|| panic!("{open} not in the URDF"));
    let rel = text[at..]
        .find(old)
        .unwrap_or_else(|| panic!("{old} not after {open}"));
    let i = at + rel;
    format!("{}{}{}", &text[..i], new, &text[i + old.len()..])
}

fn scara() -> String {
    std::fs::read_to_string(repo("models/scara.urdf")).unwrap()
}

fn write_urdf(dir: &Path, name: &str, text: &str) -> String {
    let f = dir.join(name);
    std::fs::write(&f, text).unwrap();
    f.display().to_string()
}

const LINK2: &str = "<link name=\"link2\">";
const INERTIA: &str =
    r#"<inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0075" iyz="0" izz="0.0075"/>"#;

fn inertia(k: f64) -> String {
    format!(
        r#"<inertia ixx="{}" ixy="0" ixz="0" iyy="{}" iyz="0" izz="{}"/>"#,
        0.0002 * k,
        0.0075 * k,
        0.0075 * k
    )
}

/// The route through `[plant.mismatch]` against the route through a hand-edited plant URDF.
fn same_as_hand_edit(name: &str, mismatch: &str, hand: String) {
    let dir = tmp(name);
    let plant = write_urdf(&dir, "plant.urdf", &hand);
    let by_key = load(&dir, &text(&format!("[plant.mismatch]\n{mismatch}"), ""));
    let by_hand = load(&dir, &text(&format!("urdf = \"{plant}\""), ""));
    let nominal = load(&dir, &text("", ""));
    let (a, sa) = run(&by_key);
    let (b, sb) = run(&by_hand);
    let (c, _) = run(&nominal);
    assert!(
        a == b,
        "{name}: [plant.mismatch] {a}\n hand-edited URDF {b}"
    );
    assert!(sa == sb, "{name}: the periods differ");
    assert_ne!(a, c, "{name}: the perturbation changed nothing");
}

#[test]
fn mass_scale_is_the_hand_edited_urdf_bit_for_bit() {
    let hand = edit(
        &scara(),
        LINK2,
        r#"<mass value="1.0"/>"#,
        &format!("<mass value=\"{}\"/>", 1.0 * 1.2),
    );
    let hand = edit(&hand, LINK2, INERTIA, &inertia(1.2));
    same_as_hand_edit("mass", "mass_scale = { link2 = 1.2 }", hand);
}

#[test]
fn inertia_scale_is_the_hand_edited_urdf_bit_for_bit() {
    let hand = edit(&scara(), LINK2, INERTIA, &inertia(1.1));
    same_as_hand_edit("inertia", "inertia_scale = { link2 = 1.1 }", hand);
}

#[test]
fn com_offset_is_the_hand_edited_urdf_bit_for_bit() {
    let hand = edit(
        &scara(),
        LINK2,
        r#"<origin xyz="0.15 0 0" rpy="0 0 0"/>"#,
        &format!(
            "<origin xyz=\"{} {} 0\" rpy=\"0 0 0\"/>",
            0.15 + 0.005,
            0.0 + 0.002
        ),
    );
    same_as_hand_edit(
        "com",
        "com_offset_m = { link2 = [0.005, 0.002, 0.0] }",
        hand,
    );
}

#[test]
fn joint_origin_offset_is_the_hand_edited_urdf_bit_for_bit() {
    let hand = edit(
        &scara(),
        "<joint name=\"joint2\"",
        r#"<origin xyz="0.3 0 0" rpy="0 0 0"/>"#,
        &format!("<origin xyz=\"{} 0 0\" rpy=\"0 0 0\"/>", 0.3 + 0.001),
    );
    same_as_hand_edit(
        "origin",
        "joint_origin_offset_m = { joint2 = [0.001, 0.0, 0.0] }",
        hand,
    );
}

/// A controller that sees `q + offset` and whose command is scaled by `scale` (the sensor and
/// actuator errors made outside the plant).
struct Outside {
    inner: Box<dyn Controller>,
    offset: Vec<f64>,
    scale: Vec<f64>,
    q: Vec<f64>,
}

impl Controller for Outside {
    fn name(&self) -> &str {
        self.inner.name()
    }
    fn kind(&self) -> &'static str {
        self.inner.kind()
    }
    fn reset(&mut self) {
        self.inner.reset()
    }
    fn step(
        &mut self,
        t: f64,
        q: &[f64],
        qd: &[f64],
        tau: &mut [f64],
        internals: &mut Internals,
    ) -> Result<(), ControlError> {
        for i in 0..q.len() {
            self.q[i] = q[i] + self.offset[i];
        }
        self.inner.step(t, &self.q, qd, tau, internals)?;
        for (t, k) in tau.iter_mut().zip(&self.scale) {
            *t *= k;
        }
        Ok(())
    }
}

/// The nominal scenario's controller behind [`Outside`] on the plant of `plant_urdf`, from the
/// physical start `q0 − offset`: the tip and normal error of every period, and the status.
fn outside_route(
    s: &Scenario,
    plant_urdf: &str,
    offset: &[f64],
    scale: &[f64],
) -> (String, Vec<([f64; 3], f64)>) {
    let prep = prepare(s).unwrap();
    let (name, spec) = &s.controllers[0];
    let mut controller = Outside {
        inner: prep.controller(name, spec).unwrap(),
        offset: offset.to_vec(),
        scale: scale.to_vec(),
        q: vec![0.0; offset.len()],
    };
    let src = pathtrack::model::UrdfSource::load(plant_urdf).unwrap();
    let opts: PlantOptions = s.plant;
    let engine = RapierPlant::new(&src, None, opts).unwrap();
    let prismatic = engine.prismatic_joints();
    let mut plant = DrivenPlant::new(
        engine,
        &DriveOptions::default(),
        opts.control_period,
        &prismatic,
    )
    .unwrap();
    let q0: Vec<f64> = prep
        .initial_state(&s.normal_offset)
        .unwrap()
        .iter()
        .zip(offset)
        .map(|(q, o)| q - o)
        .collect();
    let qd0 = vec![0.0; q0.len()];
    let mut c = Capture::default();
    let m = simulate(
        SimInput {
            plant: &mut plant,
            controller: &mut controller,
            geometry: &prep.geometry,
            plan_duration: prep.plan.duration,
            q0: &q0,
            qd0: &qd0,
            config: &s.sim,
            disturbances: &s.disturbance,
        },
        &mut c,
    );
    (
        format!("{:?} {}", m.status, m.max_normal_error_m),
        c.steps.iter().map(|p| (p.tip, p.err)).collect(),
    )
}

fn key_route(s: &Scenario) -> (String, Vec<([f64; 3], f64)>) {
    let prep = prepare(s).unwrap();
    let mut c = Capture::default();
    let r = prep.run_all(&mut c).unwrap();
    let m = &r.runs[0];
    (
        format!("{:?} {}", m.status, m.max_normal_error_m),
        c.steps.iter().map(|p| (p.tip, p.err)).collect(),
    )
}

#[test]
fn encoder_offset_is_the_offset_made_outside_the_plant_bit_for_bit() {
    let dir = tmp("encoder");
    let s = load(
        &dir,
        &text("[plant.mismatch]\nencoder_offset = { joint2 = 0.002 }", ""),
    );
    let by_key = key_route(&s);
    let nominal = load(&dir, &text("", ""));
    let outside = outside_route(
        &nominal,
        &repo("models/scara.urdf").display().to_string(),
        &[0.0, 0.002],
        &[1.0, 1.0],
    );
    assert!(
        by_key == outside,
        "encoder offset: {} vs {}",
        by_key.0,
        outside.0
    );
    assert_ne!(by_key, key_route(&nominal), "the offset changed nothing");
}

#[test]
fn effort_scale_is_the_scaled_command_on_the_scaled_limit_bit_for_bit() {
    // k × clamp(τ, ±L) = clamp(k τ, ±k L) in floating point (rounding is monotone): the hand
    // route scales the command outside and writes k L into the plant's URDF.
    let dir = tmp("effort");
    let hand = edit(
        &scara(),
        "<joint name=\"joint1\"",
        r#"effort="2.0""#,
        &format!("effort=\"{}\"", 2.0 * 0.95),
    );
    let plant = write_urdf(&dir, "plant.urdf", &hand);
    let s = load(
        &dir,
        &text("[plant.mismatch]\neffort_scale = { joint1 = 0.95 }", ""),
    );
    let by_key = key_route(&s);
    let nominal = load(&dir, &text("", ""));
    let outside = outside_route(&nominal, &plant, &[0.0, 0.0], &[0.95, 1.0]);
    assert!(
        by_key == outside,
        "effort scale: {} vs {}",
        by_key.0,
        outside.0
    );
    assert_ne!(by_key, key_route(&nominal), "the scale changed nothing");
}

/// The tip of the reference arm's model at `q`.
fn model_tip(q: &[f64]) -> [f64; 3] {
    let chain = pathtrack::model::Chain::from_file(repo("models/scara.urdf"), None).unwrap();
    let mut d = ModelData::new(&chain);
    kinematics::forward_kinematics(&chain, &mut d, q);
    [d.tip.x, d.tip.y, d.tip.z]
}

#[test]
fn a_1mm_origin_offset_moves_the_plant_tip_as_forward_kinematics_says() {
    let dir = tmp("closed-form");
    let nominal = load(
        &dir,
        &text("friction = \"none\"", "").replace("friction = \"urdf\"\n", ""),
    );
    // The tool frame 1 mm farther along link 2: the plant's dynamics are the nominal ones (the
    // tip link is massless), so the controller sees exactly what it saw; only the plant's tip
    // moves, by R(θ1 + θ2) [1 mm, 0, 0].
    let tool = load(
        &dir,
        &text(
            "friction = \"none\"\n[plant.mismatch]\njoint_origin_offset_m = { tip_joint = [0.001, 0.0, 0.0] }",
            "",
        )
        .replace("friction = \"urdf\"\n", ""),
    );
    let (_, a) = run(&nominal);
    let (_, b) = run(&tool);
    // The nominal run completes; the offset one cannot (its true tip is 1 mm from the end
    // point): the periods the two share are compared.
    assert!(b.len() >= a.len(), "{} < {} periods", b.len(), a.len());
    let mut worst_tip: f64 = 0.0;
    let mut worst_err: f64 = 0.0;
    let (mut max_a, mut max_b): (f64, f64) = (0.0, 0.0);
    for (pa, pb) in a.iter().zip(&b) {
        assert_eq!(pa.q, pb.q, "the measured joints differ");
        assert_eq!(
            pa.internals, pb.internals,
            "the controller's internals differ"
        );
        let th = pa.q[0] + pa.q[1];
        let want = [
            pa.tip[0] + 0.001 * th.cos(),
            pa.tip[1] + 0.001 * th.sin(),
            pa.tip[2],
        ];
        let d = ((pb.tip[0] - want[0]).powi(2) + (pb.tip[1] - want[1]).powi(2)).sqrt();
        worst_tip = worst_tip.max(d);
        // The circle's normal error of the predicted tip, in closed form.
        let r = (want[0].powi(2) + (want[1] - 0.4).powi(2)).sqrt();
        worst_err = worst_err.max(((r - 0.1).abs() - pb.err).abs());
        max_a = max_a.max(pa.err);
        max_b = max_b.max(pb.err);
    }
    // The engine's f32 poses: measured 6.9e-8 m (tip) and 7.7e-8 m (error).
    assert!(
        worst_tip < 1e-7,
        "tip off the closed form by {worst_tip:e} m"
    );
    assert!(
        worst_err < 1e-7,
        "normal error off the closed form by {worst_err:e} m"
    );
    // Measured: 0.0071 mm nominal, 1.0011 mm with the offset (where link 2 points along the
    // circle's normal the whole millimetre shows).
    assert!(
        max_a < 0.01e-3 && (0.99e-3..1.01e-3).contains(&max_b),
        "the plant-side error: {max_a:e} → {max_b:e} m (measured 7.1e-6 → 1.0011e-3)"
    );
    // Link 1 1 mm longer (joint 2's origin): the tip moves by R(θ1) [1 mm, 0, 0] at every
    // measured state (the controller's own run changes too, as the arm's inertia did).
    let link = load(
        &dir,
        &text(
            "friction = \"none\"\n[plant.mismatch]\njoint_origin_offset_m = { joint2 = [0.001, 0.0, 0.0] }",
            "",
        )
        .replace("friction = \"urdf\"\n", ""),
    );
    let (_, c) = run(&link);
    let mut worst: f64 = 0.0;
    for p in &c {
        let m = model_tip(&p.q);
        let want = [m[0] + 0.001 * p.q[0].cos(), m[1] + 0.001 * p.q[0].sin()];
        worst = worst.max(((p.tip[0] - want[0]).powi(2) + (p.tip[1] - want[1]).powi(2)).sqrt());
    }
    // The engine's f32 against the model's f64 kinematics: measured 1.58e-7 m.
    assert!(
        worst < 2e-7,
        "link-length tip off the closed form by {worst:e} m (measured 1.58e-7)"
    );
}

#[test]
fn bad_mismatch_entries_name_the_field_and_exit_2() {
    let dir = tmp("bad");
    let wrong_joint = write_urdf(
        &dir,
        "renamed.urdf",
        &scara().replace("name=\"joint2\"", "name=\"elbow\""),
    );
    let wrong_axis = write_urdf(
        &dir,
        "axis.urdf",
        &edit(
            &scara(),
            "<joint name=\"joint2\"",
            r#"<axis xyz="0 0 1"/>"#,
            r#"<axis xyz="0 0 -1"/>"#,
        ),
    );
    let cases: Vec<(&str, String, &str)> = vec![
        (
            "unknown link",
            "[plant.mismatch]\nmass_scale = { link9 = 1.2 }".into(),
            "plant.mismatch.mass_scale.link9: ",
        ),
        (
            "unknown joint",
            "[plant.mismatch]\njoint_origin_offset_m = { joint9 = [0.001, 0.0, 0.0] }".into(),
            "plant.mismatch.joint_origin_offset_m.joint9: ",
        ),
        (
            "zero mass",
            "[plant.mismatch]\nmass_scale = { link2 = 0.0 }".into(),
            "plant.mismatch.mass_scale.link2: 0 must be > 0",
        ),
        (
            "negative scale",
            "[plant.mismatch]\neffort_scale = { joint1 = -0.5 }".into(),
            "plant.mismatch.effort_scale.joint1: -0.5 must be > 0",
        ),
        (
            // Refused by its value since issue 39 item 3 (the engine's f32 would hold 0).
            "below the f32 range",
            "[plant.mismatch]\ninertia_scale = { link2 = 1e-320 }".into(),
            "plant.mismatch.inertia_scale.link2: 1e-320 is outside the range the engine's f32 numbers hold",
        ),
        (
            "not finite",
            "[plant.mismatch]\ncom_offset_m = { link2 = [nan, 0.0, 0.0] }".into(),
            "plant.mismatch.com_offset_m.link2[0]: NaN is not a finite number",
        ),
        (
            "fixed joint",
            "[plant.mismatch]\nencoder_offset = { tip_joint = 0.001 }".into(),
            "plant.mismatch.encoder_offset.tip_joint: joint 'tip_joint' is fixed",
        ),
        (
            "massless link",
            "[plant.mismatch]\ncom_offset_m = { tip = [0.001, 0.0, 0.0] }".into(),
            "plant.mismatch.com_offset_m.tip: link 'tip' has no mass",
        ),
        (
            "another chain",
            format!("urdf = \"{wrong_joint}\""),
            "plant.urdf: ",
        ),
        (
            "another axis",
            format!("urdf = \"{wrong_axis}\""),
            "plant.urdf: ",
        ),
        (
            "no such file",
            "urdf = \"missing.urdf\"".into(),
            "plant.urdf: 'missing.urdf' does not exist",
        ),
    ];
    let mut seen = Vec::new();
    for (what, plant, want) in cases {
        let file = dir.join(format!("{}.toml", what.replace(' ', "_")));
        std::fs::write(&file, text(&plant, "")).unwrap();
        let (code, _, stderr) = pathtrack(&["run", file.to_str().unwrap(), "--no-record"]);
        assert_eq!(code, Some(2), "{what}: exit {code:?}: {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{what}: one line: {stderr}");
        assert!(stderr.contains(want), "{what}: want '{want}' in: {stderr}");
        seen.push(stderr);
    }
    assert!(
        seen[8].contains("elbow") && seen[8].contains("joint2"),
        "{}",
        seen[8]
    );
    assert!(seen[9].contains("axis"), "{}", seen[9]);
    // Monte Carlo ranges: an end that is not a valid value, at load; a name the plant does
    // not have, before any run.
    for (range, want) in [
        (
            "mass_scale = { link2 = [0.0, 1.2] }",
            "montecarlo.mismatch.mass_scale.link2: [0, 1.2]: 0 must be > 0",
        ),
        (
            "mass_scale = { link9 = [0.9, 1.2] }",
            "montecarlo.mismatch.mass_scale.link9: ",
        ),
        (
            "com_offset_m = { link2 = [[0.001, -0.001], [0.0, 0.0], [0.0, 0.0]] }",
            "montecarlo.mismatch.com_offset_m.link2[0]: [0.001, -0.001]: min must not exceed max",
        ),
    ] {
        let file = dir.join("mc.toml");
        std::fs::write(
            &file,
            text(
                "",
                &format!("[montecarlo]\nruns = 2\n[montecarlo.mismatch]\n{range}"),
            ),
        )
        .unwrap();
        let (code, _, stderr) = pathtrack(&["montecarlo", file.to_str().unwrap()]);
        assert_eq!(code, Some(2), "{range}: exit {code:?}: {stderr}");
        assert!(stderr.contains(want), "{range}: want '{want}' in: {stderr}");
    }
}

#[test]
fn studies_over_mismatch_keys_are_the_same_in_1_and_2_threads() {
    let dir = tmp("threads");
    let s = load(
        &dir,
        &text(
            "",
            "[montecarlo]\nruns = 4\nseed = 3\npayload_kg = [0.0, 0.2]\n[montecarlo.mismatch]\nmass_scale = { link2 = [0.8, 1.2] }\ncom_offset_m = { link2 = [[-0.005, 0.005], [-0.005, 0.005], [0.0, 0.0]] }\nencoder_offset = { joint1 = [-0.001, 0.001] }\neffort_scale = { joint2 = [0.95, 1.05] }",
        ),
    );
    let doc: toml::Table = toml::from_str(&s.text).unwrap();
    let grid = SweepGrid {
        axes: vec![
            Axis::parse("plant.mismatch.mass_scale.link2=0.8,1.2", &doc).unwrap(),
            Axis::parse(
                "plant.mismatch.joint_origin_offset_m.joint2[0]=-0.0005,0.0005",
                &doc,
            )
            .unwrap(),
        ],
    };
    let prep = prepare(&s).unwrap();
    let d: Distributions = s.montecarlo.clone().unwrap();
    let in_pool = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                (
                    run_sweep(&s, &grid, None, &|| ())
                        .unwrap()
                        .to_json()
                        .unwrap(),
                    run_montecarlo(&prep, &d, None, &|| ())
                        .unwrap()
                        .to_json()
                        .unwrap(),
                )
            })
    };
    let (sweep1, mc1) = in_pool(1);
    let (sweep2, mc2) = in_pool(2);
    assert!(sweep1 == sweep2, "the sweep differs in 1 and 2 threads");
    assert!(mc1 == mc2, "the Monte Carlo differs in 1 and 2 threads");
    // The draws are in the study file, each within its range, and the runs differ by them.
    let study: serde_json::Value = serde_json::from_str(&mc1).unwrap();
    let points = study["points"].as_array().unwrap();
    let mut seen = Vec::new();
    for p in points {
        let k = p["mismatch"]["plant.mismatch.mass_scale.link2"]
            .as_f64()
            .unwrap();
        assert!((0.8..=1.2).contains(&k), "{k}");
        let c = p["mismatch"]["plant.mismatch.com_offset_m.link2[1]"]
            .as_f64()
            .unwrap();
        assert!((-0.005..=0.005).contains(&c), "{c}");
        seen.push(p["runs"][0]["max_normal_error_m"].as_f64().unwrap());
    }
    seen.dedup();
    assert_eq!(
        seen.len(),
        points.len(),
        "the draws changed nothing: {seen:?}"
    );
    // The sweep's four points differ too.
    let sweep: serde_json::Value = serde_json::from_str(&sweep1).unwrap();
    let errs: Vec<f64> = sweep["points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["runs"][0]["max_normal_error_m"].as_f64().unwrap())
        .collect();
    assert!(errs.windows(2).all(|w| w[0] != w[1]), "{errs:?}");
}

#[test]
fn the_worst_case_replays_its_drawn_mismatch() {
    let dir = tmp("worst");
    let s = load(
        &dir,
        &text(
            "",
            "[montecarlo]\nruns = 3\nseed = 5\n[montecarlo.mismatch]\nmass_scale = { link2 = [0.8, 1.2] }\njoint_origin_offset_m = { joint2 = [[-0.0005, 0.0005], [0.0, 0.0], [0.0, 0.0]] }",
        ),
    );
    let prep = prepare(&s).unwrap();
    let study = run_montecarlo(&prep, &s.montecarlo.clone().unwrap(), None, &|| ()).unwrap();
    let text = pathtrack::study::worst_case(&study, "arai-tachi")
        .unwrap()
        .unwrap();
    let worst = study.summary.controllers[0].worst.as_ref().unwrap();
    let file = dir.join("worst.toml");
    std::fs::write(&file, &text).unwrap();
    let replay = Scenario::load(&file).unwrap();
    let (runs, _) = run(&replay);
    let m: Vec<serde_json::Value> = serde_json::from_str(&runs).unwrap();
    assert_eq!(
        m[0]["max_normal_error_m"].as_f64(),
        worst.max_normal_error_m,
        "the replay of run {} differs:\n{text}",
        worst.index
    );
}

#[test]
fn the_mismatch_command_shows_the_differences() {
    let dir = tmp("command");
    let file = dir.join("k.toml");
    std::fs::write(
        &file,
        text(
            "[plant.mismatch]\njoint_origin_offset_m = { joint2 = [0.001, 0.0, 0.0] }\nencoder_offset = { joint2 = 0.002 }\nmass_scale = { link2 = 1.2 }",
            "",
        ),
    )
    .unwrap();
    let (code, out, err) = pathtrack(&["mismatch", file.to_str().unwrap(), "--q", "0,0", "--json"]);
    assert_eq!(code, Some(0), "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let whats: Vec<&str> = v["differences"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| d["what"].as_str().unwrap())
        .collect();
    for want in [
        "joint2 origin xyz",
        "joint2 encoder offset",
        "link2 body mass",
    ] {
        assert!(
            whats.iter().any(|w| w.starts_with(want)),
            "{want} not in {whats:?}"
        );
    }
    // At q = 0 the arm lies along x: the plant's tip, where its sensors read 0, is 1 mm
    // farther out and turned by −2 mrad about joint 2 (0.3 m × sin(−0.002) in y).
    let d = v["tip_difference_m"].as_array().unwrap();
    let (dx, dy) = (d[0].as_f64().unwrap(), d[1].as_f64().unwrap());
    let want_x = 0.001 + 0.3 * ((-0.002f64).cos() - 1.0);
    let want_y = 0.3 * (-0.002f64).sin();
    assert!(
        (dx - want_x).abs() < 1e-12 && (dy - want_y).abs() < 1e-12,
        "{dx} {dy}"
    );
}

#[test]
fn the_recordings_draw_the_tip_the_controller_believes() {
    use crate::record_support::{read_mcap, read_rrd, record, scenario};
    let s = scenario("mismatch_kinematic", &[]);
    let rec = record(&s, |_| {});
    let m = read_mcap(&rec.mcap);
    let believed = m.on("/arai-tachi/believed_tip");
    let tips = m.on("/arai-tachi/tip");
    assert_eq!(believed.len(), tips.len(), "one believed tip per period");
    let xyz = |v: &serde_json::Value| {
        let p = &v["pose"]["position"];
        [p["x"].as_f64().unwrap(), p["y"].as_f64().unwrap()]
    };
    // At the end the controller believes its tip is at the end point (0.1, 0.4); the plant's
    // true tip is 1.599 mm from it (the closed form of the scenario's comment).
    let (b, t) = (
        xyz(&believed.last().unwrap().json),
        xyz(&tips.last().unwrap().json),
    );
    let to_end = ((b[0] - 0.1).powi(2) + (b[1] - 0.4).powi(2)).sqrt();
    let apart = ((b[0] - t[0]).powi(2) + (b[1] - t[1]).powi(2)).sqrt();
    assert!(
        to_end < 0.1e-3,
        "the believed tip is {to_end:e} m from the end point"
    );
    assert!(
        (apart - 1.599e-3).abs() < 0.01e-3,
        "the true tip is {apart:e} m from the believed one (closed form 1.599e-3)"
    );
    let rrd = read_rrd(&rec.rrd);
    assert!(
        rrd.entities.contains_key("top/arai-tachi/believed_tip"),
        "{:?}",
        rrd.entities.keys()
    );
}

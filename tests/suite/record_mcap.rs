//! The MCAP recording of `paper_friction`, read back with the mcap crate: every channel has a
//! JSON schema and every message validates against it, messages are in time order, there is
//! one message per control period, values round-trip, and the metadata holds the scenario.

use crate::record_support;

use std::collections::BTreeMap;
use std::sync::OnceLock;

use pathtrack::sim::{Metrics, Status};
use record_support::{read_mcap, record, scenario, McapData, Recording};

const PER_PERIOD: [&str; 5] = ["joint_states", "torque", "tip", "path", "internals"];

fn recorded() -> &'static (Recording, McapData) {
    static R: OnceLock<(Recording, McapData)> = OnceLock::new();
    R.get_or_init(|| {
        let r = record(&scenario("paper_friction", &[]), |_| {});
        let data = read_mcap(&r.mcap);
        (r, data)
    })
}

/// The metrics message of each controller, with the recorded period count.
fn metrics(data: &McapData) -> BTreeMap<String, (Metrics, usize)> {
    data.messages
        .iter()
        .filter(|m| m.topic.ends_with("/metrics"))
        .map(|m| {
            let metrics: Metrics = serde_json::from_value(m.json.clone()).unwrap();
            let recorded = m.json["recorded_periods"].as_u64().unwrap() as usize;
            (metrics.controller.clone(), (metrics, recorded))
        })
        .collect()
}

#[test]
fn every_channel_has_a_json_schema_and_every_message_matches_it() {
    let (r, data) = recorded();
    assert!(data.has_summary, "the file is finished (summary section)");
    let controllers: Vec<&str> = r
        .result
        .runs
        .iter()
        .map(|m| m.controller.as_str())
        .collect();
    assert_eq!(
        controllers,
        ["arai-tachi", "computed-torque", "time-scaling"]
    );
    let mut expected = vec!["/scene".to_string(), "/plan".to_string()];
    for c in &controllers {
        for leaf in PER_PERIOD.iter().chain(&["transforms", "scene", "metrics"]) {
            expected.push(format!("/{c}/{leaf}"));
        }
    }
    for topic in &expected {
        let (name, encoding, schema, msg_encoding) = data
            .channels
            .get(topic)
            .unwrap_or_else(|| panic!("no channel {topic}"));
        assert_eq!(encoding, "jsonschema", "{topic}");
        assert_eq!(msg_encoding, "json", "{topic}");
        assert_eq!(schema["title"], name.as_str(), "{topic}");
        assert_eq!(schema["type"], "object", "{topic}");
    }
    assert_eq!(
        data.channels.len(),
        expected.len(),
        "{:?}",
        data.channels.keys()
    );
    let foxglove = |leaf: &str| &data.channels[&format!("/arai-tachi/{leaf}")].0;
    assert_eq!(foxglove("transforms"), "foxglove.FrameTransforms");
    assert_eq!(foxglove("scene"), "foxglove.SceneUpdate");
    assert_eq!(foxglove("tip"), "foxglove.PoseInFrame");
    assert_eq!(foxglove("joint_states"), "sensor_msgs/msg/JointState");
    for m in &data.messages {
        let schema = &data.channels[&m.topic].2;
        if let Err(e) = record_support::validate(schema, &m.json, &m.topic) {
            panic!(
                "{} at {} ns does not match {}: {e}",
                m.topic, m.log_time, m.schema
            );
        }
    }
}

#[test]
fn messages_are_in_simulated_time_order_on_every_channel() {
    let (_, data) = recorded();
    let mut last: BTreeMap<&str, (u64, u32)> = BTreeMap::new();
    for m in &data.messages {
        if let Some((t, seq)) = last.get(m.topic.as_str()) {
            assert!(m.log_time >= *t, "{}: {} after {}", m.topic, m.log_time, t);
            assert!(
                m.sequence > *seq || m.topic.ends_with("/metrics"),
                "{}",
                m.topic
            );
        }
        last.insert(&m.topic, (m.log_time, m.sequence));
    }
    // Simulated time: a control period of 1 ms apart on the per-period channels.
    let tips = data.on("/arai-tachi/tip");
    assert_eq!(tips[0].log_time, 0);
    assert_eq!(tips[1].log_time, 1_000_000);
    let stamp = &tips[1].json["timestamp"];
    assert_eq!(
        (stamp["sec"].as_u64(), stamp["nsec"].as_u64()),
        (Some(0), Some(1_000_000))
    );
}

#[test]
fn one_message_per_control_period() {
    let (r, data) = recorded();
    let metrics = metrics(data);
    assert_eq!(metrics.len(), 3);
    for run in &r.result.runs {
        let (m, recorded) = &metrics[&run.controller];
        assert_eq!(m, run, "the metrics message is the run's metrics");
        let steps = &r
            .steps
            .iter()
            .find(|(c, _)| *c == run.controller)
            .unwrap()
            .1;
        assert_eq!(*recorded, steps.len(), "{}", run.controller);
        let end_ns = (run.sim_time_s * 1e9).round() as u64;
        for leaf in PER_PERIOD {
            let msgs = data.on(&format!("/{}/{leaf}", run.controller));
            assert_eq!(msgs.len(), *recorded, "{} {leaf}", run.controller);
            // `Metrics::periods` counts the periods until the run ended; for a completed
            // run the settle window after the arm came to rest is recorded too.
            let within = msgs.iter().filter(|m| m.log_time < end_ns).count();
            assert_eq!(within, run.periods, "{} {leaf}", run.controller);
        }
        if run.status == Status::Completed {
            assert!(*recorded > run.periods && *recorded <= run.periods + 60);
        } else {
            assert_eq!(*recorded, run.periods);
        }
        // Link transforms every 10 ms.
        let tf = data.on(&format!("/{}/transforms", run.controller));
        let expect = recorded.div_ceil(10);
        assert!(tf.len().abs_diff(expect) <= 1, "{} vs {expect}", tf.len());
        let links = tf[0].json["transforms"].as_array().unwrap();
        assert_eq!(links.len(), 4, "base_link, link1, link2, tip");
        assert_eq!(
            links[3]["child_frame_id"],
            format!("{}/tip", run.controller)
        );
    }
}

#[test]
fn torques_and_errors_round_trip_exactly() {
    let (r, data) = recorded();
    for (controller, steps) in &r.steps {
        let torque = data.on(&format!("/{controller}/torque"));
        let joints = data.on(&format!("/{controller}/joint_states"));
        let path = data.on(&format!("/{controller}/path"));
        assert_eq!(torque.len(), steps.len());
        for (k, s) in steps.iter().enumerate() {
            let read = |v: &serde_json::Value| -> Vec<f64> {
                v.as_array()
                    .unwrap()
                    .iter()
                    .map(|x| x.as_f64().unwrap())
                    .collect()
            };
            assert_eq!(
                read(&torque[k].json["applied"]),
                s.tau_applied,
                "{controller} {k}"
            );
            assert_eq!(
                read(&torque[k].json["commanded"]),
                s.tau_cmd,
                "{controller} {k}"
            );
            assert_eq!(read(&joints[k].json["effort"]), s.tau_applied);
            assert_eq!(
                path[k].json["normal_error_m"].as_f64().unwrap(),
                s.normal_error
            );
            assert_eq!(torque[k].log_time, (s.t * 1e9).round() as u64);
        }
        // Saturated flags agree with the applied torque at the limit.
        let limits = read_limits(&torque[0].json);
        for m in &torque {
            let applied: Vec<f64> = m.json["applied"]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect();
            for (j, sat) in m.json["saturated"].as_array().unwrap().iter().enumerate() {
                let at_limit = applied[j].abs() >= limits[j] * (1.0 - 1e-6);
                assert_eq!(sat.as_bool().unwrap(), at_limit);
            }
        }
    }
}

fn read_limits(v: &serde_json::Value) -> Vec<f64> {
    v["limit"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
fn metadata_holds_the_scenario_the_version_and_how_each_run_ended() {
    let (r, data) = recorded();
    let text = std::fs::read_to_string(record_support::scenario_file("paper_friction")).unwrap();
    let s = data.meta("scenario").expect("a scenario metadata record");
    assert_eq!(s["name"], "paper_friction");
    assert_eq!(s["toml"], text);
    assert_eq!(s["bench_version"], env!("CARGO_PKG_VERSION"));
    assert!(s["urdf"].ends_with("scara.urdf"));
    let plan = data.meta("plan").unwrap();
    assert_eq!(
        plan["duration_s"].parse::<f64>().unwrap(),
        r.result.plan.duration_s
    );
    for run in &r.result.runs {
        let m = data.meta(&format!("run {}", run.controller)).unwrap();
        assert_eq!(m["status"], run.status.as_str());
        assert_eq!(m["reason"], run.reason);
        let parsed: Metrics = serde_json::from_str(&m["metrics"]).unwrap();
        assert_eq!(&parsed, run);
    }
    let result = data.meta("result").unwrap();
    let parsed: pathtrack::sim::ScenarioResult = serde_json::from_str(&result["json"]).unwrap();
    assert_eq!(parsed, r.result);
}

#[test]
fn the_scene_has_the_desired_circle_the_arm_and_the_tip_trail() {
    let (_, data) = recorded();
    let scene = data.on("/scene");
    assert_eq!(scene.len(), 1);
    let entity = &scene[0].json["entities"][0];
    assert_eq!(entity["id"], "desired_path");
    let points = entity["lines"][0]["points"].as_array().unwrap();
    for p in points {
        let (x, y) = (p["x"].as_f64().unwrap(), p["y"].as_f64().unwrap());
        let r = (x * x + (y - 0.4) * (y - 0.4)).sqrt();
        assert!(
            (r - 0.1).abs() < 1e-9,
            "a point of the circle r = 0.1 m about (0, 0.4)"
        );
    }
    let arm = data.on("/arai-tachi/scene");
    let first = &arm[0].json["entities"];
    let ids: Vec<&str> = first
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["id"].as_str().unwrap())
        .collect();
    assert_eq!(
        ids,
        [
            "arai-tachi/base_link",
            "arai-tachi/link1",
            "arai-tachi/link2",
            "arai-tachi/tip"
        ]
    );
    assert_eq!(first[1]["frame_locked"], true);
    assert_eq!(first[1]["cubes"][0]["size"]["x"].as_f64(), Some(0.3));
    // The trail comes in pieces `<c>/tip_trail/<k>`, each only the points since the last
    // piece (so the file grows linearly), each starting where the previous one ended.
    let pieces = &arm[1..];
    assert!(pieces.len() > 10);
    let mut total = 0;
    let mut prev_end: Option<serde_json::Value> = None;
    for (k, piece) in pieces.iter().enumerate() {
        let e = &piece.json["entities"][0];
        assert_eq!(e["id"], format!("arai-tachi/tip_trail/{k}"));
        let points = e["lines"][0]["points"].as_array().unwrap();
        assert!(
            (2..=7).contains(&points.len()),
            "piece {k}: {} points",
            points.len()
        );
        if let Some(end) = &prev_end {
            assert_eq!(&points[0], end, "piece {k} starts where the last ended");
        }
        prev_end = points.last().cloned();
        total += points.len() - 1;
    }
    assert!(total > 100, "{total} trail points");
}

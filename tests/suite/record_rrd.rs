//! The Rerun recording of `paper_friction`, decoded with rerun's own decoder: the entities of
//! every view are there, on the simulated-time timeline, with one row per control period for
//! the series, the values that were logged, and a blueprint that is activated.

use crate::record_support;

use std::sync::OnceLock;

use record_support::{read_rrd, record, scenario, Recording, RrdData};

fn recorded() -> &'static (Recording, RrdData) {
    static R: OnceLock<(Recording, RrdData)> = OnceLock::new();
    R.get_or_init(|| {
        let r = record(&scenario("paper_friction", &[]), |_| {});
        let data = read_rrd(&r.rrd);
        (r, data)
    })
}

#[test]
fn the_rrd_has_every_view_s_entities_on_the_sim_time_timeline() {
    let (r, d) = recorded();
    assert!(d.timelines.contains("sim_time"), "{:?}", d.timelines);
    assert!(!d.timelines.contains("log_time") && !d.timelines.contains("log_tick"));
    let mut expected = vec![
        "top/desired_path".to_string(),
        "phase/mvc".into(),
        "phase/plan".into(),
        "phase/axes/lines".into(),
        "summary".into(),
        "scenario".into(),
    ];
    for run in &r.result.runs {
        let c = &run.controller;
        for e in [
            "top/{c}/arm",
            "top/{c}/arm/discs",
            "top/{c}/tip",
            "top/{c}/path",
            "torque/{c}/applied",
            "torque/{c}/limits",
            "torque/{c}/saturated/joint1",
            "error/{c}",
            "phase/{c}/trace",
            "phase/{c}/now",
            "log/{c}",
        ] {
            expected.push(e.replace("{c}", c));
        }
    }
    for e in [
        "accel/arai-tachi/u_prime",
        "accel/arai-tachi/sdd_interval",
        "accel/arai-tachi/wanted",
        "accel/arai-tachi/realised",
        "accel/arai-tachi/axes/lines",
        "xdd/arai-tachi/u_prime",
        "xdd/arai-tachi/xdd_c",
        "xdd/arai-tachi/xdd_a",
        "xdd/arai-tachi/projected",
    ] {
        expected.push(e.into());
    }
    for e in &expected {
        assert!(
            d.entities.contains_key(e),
            "no entity {e}; have {:?}",
            d.entities.keys()
        );
    }
    // Only Arai–Tachi reports Ũ'.
    assert!(!d.entities.contains_key("accel/computed-torque/u_prime"));
    for e in [
        "top/desired_path",
        "phase/mvc",
        "top/arai-tachi/path",
        "summary",
        "scenario",
    ] {
        assert!(d.static_entities.contains(e), "{e} is static");
    }
    assert!(d.components["top/arai-tachi/arm"].contains("LineStrips2D:strips"));
    assert!(d.components["torque/arai-tachi/applied"].contains("Scalars:scalars"));
    assert!(d.components["torque/arai-tachi/applied"].contains("SeriesLines:names"));
}

#[test]
fn series_hold_every_control_period_and_the_logged_values() {
    let (r, d) = recorded();
    for (c, steps) in &r.steps {
        // One style row (static) plus one row per control period.
        assert_eq!(d.entities[&format!("error/{c}")], steps.len() + 1, "{c}");
        let applied = &d.scalars[&format!("torque/{c}/applied")];
        let expected: Vec<f64> = steps.iter().flat_map(|s| s.tau_applied.clone()).collect();
        assert_eq!(
            applied, &expected,
            "{c}: the torques logged are the torques applied"
        );
        let error = &d.scalars[&format!("error/{c}")];
        let expected: Vec<f64> = steps.iter().map(|s| s.normal_error * 1e3).collect();
        assert_eq!(error, &expected, "{c}: the normal error, mm");
        // ± limit lines, 2 N·m and 1 N·m, from the first to the last period.
        assert_eq!(
            d.scalars[&format!("torque/{c}/limits")],
            [2.0, -2.0, 1.0, -1.0, 2.0, -2.0, 1.0, -1.0]
        );
        // Saturated markers: one per saturated period of joint 1.
        let saturated = steps
            .iter()
            .filter(|s| s.tau_applied[0].abs() >= 2.0 * (1.0 - 1e-6))
            .count();
        let markers = d
            .scalars
            .get(&format!("torque/{c}/saturated/joint1"))
            .map_or(0, Vec::len);
        assert_eq!(markers, saturated, "{c}");
    }
}

#[test]
fn the_blueprint_is_sent_and_each_run_says_how_it_ended() {
    let (r, d) = recorded();
    assert!(d.blueprint_activated, "a blueprint activation command");
    assert!(d.blueprint_entities.iter().any(|e| e.starts_with("view/")));
    assert!(d
        .blueprint_entities
        .iter()
        .any(|e| e.starts_with("container/")));
    assert!(d.blueprint_entities.contains("viewport"));
    for run in &r.result.runs {
        let log = &d.texts[&format!("log/{}", run.controller)];
        assert_eq!(log.len(), 1);
        assert!(
            log[0].contains(run.status.as_str()) && log[0].contains(&run.reason),
            "{}",
            log[0]
        );
    }
    let summary = d.texts["summary"].last().unwrap();
    for run in &r.result.runs {
        assert!(summary.contains(&format!("| {} | {} |", run.controller, run.status.as_str())));
    }
    let scenario = &d.texts["scenario"][0];
    assert!(scenario.contains("name = \"paper_friction\""));
}

//! Issue 27 (trust, round 2): metrics that can fail and bounds refused when they cannot, the
//! torque check measured by the loop on the unclamped command, and the controller-side model
//! without a path to its URDF.

use crate::common::{self, pathtrack, repo};

use pathtrack::bench::prepare;
use pathtrack::control::torque_excess;
use pathtrack::model::UrdfSource;
use pathtrack::record::{NullRecorder, Recorder, StepRecord};
use pathtrack::scenario::Scenario;
use pathtrack::sim::Metrics;

fn by_name<'a>(runs: &'a [Metrics], name: &str) -> &'a Metrics {
    runs.iter()
        .find(|m| m.controller == name)
        .unwrap_or_else(|| panic!("no run {name}"))
}

#[test]
fn a_bound_its_metric_already_meets_is_refused_naming_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let anchor = "settle_time_s = 0.18 ";
    let cases: [(&str, &str, &[&str]); 6] = [
        (
            "settled_max_normal_error_m = 0.1e-3\n",
            "expect.arai-tachi.settled_max_normal_error_m",
            &[
                "can never fail",
                "sim.settle_threshold_m = 0.0001",
                "tail_max_normal_error_m",
            ],
        ),
        (
            "settled_max_normal_error_m = { max = 0.5 }\n",
            "expect.arai-tachi.settled_max_normal_error_m",
            &["can never fail", "0.5"],
        ),
        (
            "saturation_fraction = 1.0\n",
            "expect.arai-tachi.saturation_fraction",
            &["can never fail", "a fraction"],
        ),
        (
            "projection_fraction = { max = 2.0 }\n",
            "expect.arai-tachi.projection_fraction",
            &["can never fail", "a fraction"],
        ),
        (
            "rms_normal_error_m = { min = 0.0 }\n",
            "expect.arai-tachi.rms_normal_error_m",
            &["can never fail", "≥ 0 by its definition"],
        ),
        (
            "p95_peak_excess_m = { min = -1.0, max = 1.0 }\n",
            "expect.arai-tachi.p95_peak_excess_m",
            &["can never fail"],
        ),
    ];
    for (i, (line, field, words)) in cases.iter().enumerate() {
        let f =
            common::scenario_variant(dir.path(), "paper_initial_error", &format!("u{i}"), |s| {
                s.replacen(anchor, &format!("{line}{anchor}"), 1)
            });
        let (code, _, err) = pathtrack(&["check", &f]);
        assert_eq!(code, Some(2), "{line}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{line}: {err}");
        assert!(err.contains(&format!("u{i}.toml")), "{line}: {err}");
        assert!(err.contains(field), "{line}: '{field}' not in {err}");
        for w in *words {
            assert!(err.contains(w), "{line}: '{w}' not in {err}");
        }
    }
    // Below the threshold the bound can fail, and does: measured 0.0987 mm.
    let f = common::scenario_variant(dir.path(), "paper_initial_error", "below", |s| {
        s.replacen(
            anchor,
            &format!("settled_max_normal_error_m = 0.09e-3\n{anchor}"),
            1,
        )
    });
    let (code, out, err) = pathtrack(&["check", &f]);
    assert_eq!(code, Some(1), "{out}{err}");
    assert!(
        out.contains("FAIL")
            && out.contains("settled_max_normal_error_m")
            && out.contains("9.870469e-5"),
        "{out}"
    );
    // sim.tail_s: > 0 and within the run.
    for (bad, words) in [
        ("-0.1", "must be > 0"),
        ("5.0", "must be ≤ sim.max_time = 3 s"),
    ] {
        let f = common::scenario_variant(dir.path(), "paper_initial_error", "tail", |s| {
            s.replacen(
                "max_time = 3.0",
                &format!("max_time = 3.0\ntail_s = {bad}"),
                1,
            )
        });
        let (code, _, err) = pathtrack(&["run", &f, "--no-record"]);
        assert_eq!(code, Some(2), "{err}");
        assert!(err.contains("sim.tail_s") && err.contains(words), "{err}");
    }
}

#[test]
fn peak_excess_and_the_tail_error_are_measured_and_can_fail() {
    let s = Scenario::load(repo("scenarios/paper_initial_error.toml")).unwrap();
    let runs = prepare(&s)
        .unwrap()
        .run_all(&mut NullRecorder)
        .unwrap()
        .runs;
    let at = by_name(&runs, "arai-tachi");
    let ct = by_name(&runs, "computed-torque-w60");
    println!(
        "arai-tachi: peak excess {:e} m, tail max {:e} m; computed-torque-w60: peak excess {:e} m, max {:e} m",
        at.peak_excess_m, at.tail_max_normal_error_m, ct.peak_excess_m, ct.max_normal_error_m
    );
    // The proposed method only brings the 15 mm start down: measured 0.
    assert_eq!(at.peak_excess_m, 0.0, "measured 0");
    // Computed torque at ω = 60 makes it larger: 46.14 mm from the 15.00 mm start.
    assert!(
        (ct.peak_excess_m - 0.03114139288663864).abs() < 1e-9,
        "{} (measured 31.141 mm)",
        ct.peak_excess_m
    );
    assert!(ct.peak_excess_m < ct.max_normal_error_m);
    // Over the last 0.2 s the proposed method tracks within 0.00525 mm (measured).
    assert!(
        (at.tail_max_normal_error_m - 5.252659320831299e-6).abs() < 1e-12,
        "{} (measured 5.2527e-6 m)",
        at.tail_max_normal_error_m
    );
    // A tail as long as the run is the whole run's largest error; a shorter one no more.
    let mut whole = s.clone();
    whole.sim.tail_s = whole.sim.max_time;
    let long = prepare(&whole)
        .unwrap()
        .run_all(&mut NullRecorder)
        .unwrap()
        .runs;
    for m in &runs {
        let l = by_name(&long, &m.controller);
        assert_eq!(
            l.tail_max_normal_error_m, m.max_normal_error_m,
            "{}",
            m.controller
        );
        assert!(
            m.tail_max_normal_error_m <= m.max_normal_error_m,
            "{}",
            m.controller
        );
    }
    // The shipped bounds on them bite when tightened below the measurements.
    let dir = tempfile::tempdir().unwrap();
    let f = common::scenario_variant(dir.path(), "paper_initial_error", "tight", |s| {
        s.replace(
            "tail_max_normal_error_m = 6.0e-6",
            "tail_max_normal_error_m = 5.0e-6",
        )
        .replace(
            "max_normal_error_m = { min = 0.04 }",
            "max_normal_error_m = { min = 0.04 }\npeak_excess_m = 0.03",
        )
    });
    let (code, out, _) = pathtrack(&["check", &f]);
    assert_eq!(code, Some(1), "{out}");
    for m in [
        "arai-tachi             tail_max_normal_error_m",
        "computed-torque-w60    peak_excess_m",
    ] {
        assert!(
            out.lines().any(|l| l.starts_with("FAIL") && l.contains(m)),
            "'{m}' not failed: {out}"
        );
    }
}

/// Every period's command as the loop sent it, the applied torque, the limits and the loop's
/// excess of the controller's command.
/// One period: the command, the applied torque, the limits, the loop's excess.
type Period = (Vec<f64>, Vec<f64>, Vec<f64>, f64);

#[derive(Default)]
struct Torques {
    rows: Vec<Period>,
    metrics: Vec<Metrics>,
}

impl Recorder for Torques {
    fn begin_run(&mut self, _controller: &str, _kind: &str) {
        self.rows.clear();
    }
    fn step(&mut self, r: &StepRecord) {
        self.rows.push((
            r.tau_cmd.to_vec(),
            r.tau_applied.to_vec(),
            r.limits.to_vec(),
            r.eq17_excess,
        ));
    }
    fn end_run(&mut self, m: &Metrics) {
        self.metrics.push(m.clone());
    }
}

#[test]
fn controllers_return_their_command_unclamped_and_the_loop_measures_its_excess() {
    // time-scaling on paper_friction asks for far more than the limits (measured 795.7 times
    // the limit beyond it); arai-tachi stays within them up to rounding (6.9e-15).
    let s = Scenario::load(repo("scenarios/paper_friction.toml")).unwrap();
    let prep = prepare(&s).unwrap();
    for (name, measured) in [
        ("time-scaling", 795.7146842986778),
        ("arai-tachi", 6.8833827526759706e-15),
    ] {
        let spec = &s.controllers.iter().find(|(n, _)| n == name).unwrap().1;
        let mut rec = Torques::default();
        let m = prep
            .run_one(
                name,
                spec,
                &s.plant,
                &s.normal_offset,
                &s.disturbance,
                &mut rec,
            )
            .unwrap();
        let mut worst: f64 = 0.0;
        let mut beyond = 0usize;
        for (cmd, applied, limits, excess) in &rec.rows {
            let e = torque_excess(cmd, limits);
            assert_eq!(e, *excess);
            worst = worst.max(e);
            beyond += (e > 0.0) as usize;
            for i in 0..cmd.len() {
                // The actuator (no drive effects here) is the clamp, bit for bit.
                assert_eq!(applied[i], cmd[i].clamp(-limits[i], limits[i]), "{name}");
            }
        }
        println!(
            "{name}: max_eq17_excess {:e}, max_command_excess {:e}, {beyond} of {} periods beyond a limit",
            m.max_eq17_excess,
            m.max_command_excess,
            rec.rows.len()
        );
        assert_eq!(m.max_eq17_excess, worst, "{name}");
        // No torque noise: what the loop sent is what the controller returned.
        assert_eq!(m.max_command_excess, worst, "{name}");
        assert_eq!(m.max_eq17_excess, measured, "{name}: measured {measured:e}");
    }
}

#[test]
fn the_controller_side_model_names_its_urdf_but_does_not_lead_to_it() {
    let s = Scenario::load(repo("scenarios/paper_friction.toml")).unwrap();
    let prep = prepare(&s).unwrap();
    let ctx = prep.context();
    assert_eq!(ctx.model.source, "scara.urdf");
    let shown = format!("{:?}", ctx.model);
    assert!(!shown.contains("models/"), "{shown}");
    // From the bench's folder the name is no path to the file.
    assert!(UrdfSource::load(&ctx.model.source).is_err());
    // The model's errors still name the URDF's file.
    let e = pathtrack::model::Chain::from_file(repo("tests/fixtures/spinner.urdf"), Some("nope"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("spinner.urdf"), "{e}");
}

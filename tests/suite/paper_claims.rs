//! The paper's claims (method.md §5), measured on the Rapier plant by running the shipped
//! scenarios: nominal tracking, unmodelled friction, an initial error, and the gain study.

use crate::common::repo;
use pathtrack::bench::prepare;
use pathtrack::record::{NullRecorder, Recorder, StepRecord};
use pathtrack::scenario::Scenario;
use pathtrack::sim::ScenarioResult;
use pathtrack::sim::{Metrics, Status};

fn run(file: &str) -> ScenarioResult {
    let s = Scenario::load(repo(file)).unwrap();
    prepare(&s).unwrap().run_all(&mut NullRecorder).unwrap()
}

fn by_name<'a>(r: &'a ScenarioResult, name: &str) -> &'a Metrics {
    r.runs
        .iter()
        .find(|m| m.controller == name)
        .unwrap_or_else(|| panic!("no run {name}"))
}

fn show(r: &ScenarioResult) {
    for m in &r.runs {
        println!(
            "{:<22} {:<10} max {:>8.4} mm  rms {:>8.4} mm  done {:>6}  sat {:.3}  proj {:.3}  {}",
            m.controller,
            m.status.as_str(),
            m.max_normal_error_m * 1e3,
            m.rms_normal_error_m * 1e3,
            m.completion_time_s
                .map_or("-".into(), |t| format!("{t:.3}")),
            m.saturation_fraction,
            m.projection_fraction,
            m.reason
        );
    }
}

#[test]
fn nominal_tracking_is_exact_with_a_planning_margin() {
    let r = run("scenarios/paper_nominal.toml");
    show(&r);
    let at = by_name(&r, "arai-tachi");
    assert_eq!(at.status, Status::Completed, "{}", at.reason);
    // The claim: ≤ 0.05 mm, completion within 1 % of the plan. Measured 0.0075 mm, +0.06 %.
    assert!(
        at.max_normal_error_m <= 8.5e-6,
        "max normal error {} (measured 7.5e-6 m)",
        at.max_normal_error_m
    );
    let t = at.completion_time_s.unwrap();
    let ratio = t / at.plan_duration_s;
    assert!(
        ratio > 1.0 && ratio < 1.002,
        "completion {t} vs plan {} (measured ratio 1.0006)",
        at.plan_duration_s
    );
    // Eq. 17 keeps the torque within the limits by construction (measured 2e-16).
    assert!(at.max_eq17_excess < 1e-9, "{}", at.max_eq17_excess);
    // Every controller ends with a status.
    assert!(r.runs.iter().all(|m| !m.reason.is_empty()));
}

#[test]
fn without_a_margin_the_zero_inertia_points_cost_millimetres() {
    // With margin 1.0 the plan rides the velocity curve at the zero-inertia points of joint 1;
    // the smallest excursion above it makes ẍ_c infeasible and the command is projected.
    let r = run("scenarios/paper_nominal_margin1.toml");
    show(&r);
    let at = by_name(&r, "arai-tachi");
    let with_margin =
        by_name(&run("scenarios/paper_nominal.toml"), "arai-tachi").max_normal_error_m;
    assert_eq!(at.status, Status::Completed, "{}", at.reason);
    assert!(
        (at.projection_fraction - 0.167).abs() < 0.01,
        "projected in {} of the periods (measured 0.167)",
        at.projection_fraction
    );
    assert!(
        (at.max_normal_error_m - 9.50e-3).abs() < 0.3e-3
            && at.max_normal_error_m > 1000.0 * with_margin,
        "{} vs {with_margin} with the margin (measured 9.50 mm vs 0.0075 mm)",
        at.max_normal_error_m
    );
    // Even there the projection keeps eq. 17's torque within the limits (measured 1.6e-14).
    assert!(at.max_eq17_excess < 1e-9, "{}", at.max_eq17_excess);
}

#[test]
fn friction_leaves_the_proposed_method_on_the_path_and_computed_torque_off_it() {
    let r = run("scenarios/paper_friction.toml");
    show(&r);
    let at = by_name(&r, "arai-tachi");
    let ct = by_name(&r, "computed-torque");
    assert_eq!(at.status, Status::Completed, "{}", at.reason);
    // The claim: ≤ 1 mm, computed torque ≥ 20× worse. Measured 0.459 mm vs 37.97 mm (83×).
    assert!(
        at.max_normal_error_m <= 0.5e-3,
        "proposed {} (measured 0.459 mm)",
        at.max_normal_error_m
    );
    assert!(
        ct.max_normal_error_m >= 75.0 * at.max_normal_error_m,
        "computed torque {} vs {} (measured 83×)",
        ct.max_normal_error_m,
        at.max_normal_error_m
    );
    // Slower than the plan (the time axis stretches), with a joint saturated most of the time.
    let ratio = at.completion_time_s.unwrap() / at.plan_duration_s;
    assert!(
        ratio > 1.2 && ratio < 1.26,
        "time / plan {ratio} (measured 1.238)"
    );
    assert!(
        at.saturation_fraction > 0.5,
        "saturated {} (measured 0.525)",
        at.saturation_fraction
    );
    assert!(at.max_eq17_excess < 1e-9, "{}", at.max_eq17_excess);
    // The time-scaling baseline runs on the same scenario and ends with a status.
    let ts = by_name(&r, "time-scaling");
    assert!(!ts.reason.is_empty());
}

/// Records the plant-side normal error and the controller's s, ṡ over time.
#[derive(Default)]
struct Trace {
    current: String,
    rows: Vec<(String, f64, f64, f64, f64)>,
}

impl Recorder for Trace {
    fn begin_run(&mut self, controller: &str, _kind: &str) {
        self.current = controller.to_string();
    }
    fn step(&mut self, r: &StepRecord) {
        self.rows.push((
            self.current.clone(),
            r.t,
            r.normal_error,
            r.internals.s,
            r.internals.sdot,
        ));
    }
    fn end_run(&mut self, _m: &Metrics) {}
}

#[test]
fn an_initial_error_converges_early_and_then_the_plan_is_tracked() {
    let s = Scenario::load(repo("scenarios/paper_initial_error.toml")).unwrap();
    let prep = prepare(&s).unwrap();
    let mut trace = Trace::default();
    let r = prep.run_all(&mut trace).unwrap();
    show(&r);
    let at: Vec<_> = trace
        .rows
        .iter()
        .filter(|row| row.0 == "arai-tachi")
        .collect();
    assert!((at[0].2 - 0.015).abs() < 1e-4, "starts {} m off", at[0].2);
    let last_above = at
        .iter()
        .filter(|row| row.2 >= 0.1e-3)
        .map(|row| row.1)
        .fold(0.0, f64::max);
    println!("proposed: last time above 0.1 mm: {last_above:.3} s");
    // The claim: below 0.1 mm within 0.3 s and stays. Measured 0.166 s.
    assert!(
        last_above < 0.18,
        "still above 0.1 mm at {last_above} s (measured 0.166 s)"
    );
    let m = by_name(&r, "arai-tachi");
    assert_eq!(m.status, Status::Completed);
    // The bench's own metric says the same as the trace.
    assert_eq!(m.settle_time_s, Some(last_above), "settle time vs trace");
    // After convergence the motion is the time-optimal plan shifted in time: ṡ(s) = ṡ_n(s).
    let mut worst: f64 = 0.0;
    for row in at
        .iter()
        .filter(|row| row.1 > 0.4 && row.3 > 3.0 && row.3 < 6.0)
    {
        let n = prep.plan.sdot(row.3);
        worst = worst.max((row.4 - n).abs() / n);
    }
    println!(
        "proposed: after convergence ṡ differs from ṡ_n(s) by at most {:.2} %",
        worst * 100.0
    );
    assert!(
        worst < 0.008,
        "ṡ off the plan by {:.3} % (measured 0.65 %)",
        worst * 100.0
    );
    // Computed torque at the highest gain forces the error down while saturated: it grows.
    // Both gains complete here, so this is the paper's gain claim on finished runs.
    let (w30, w60) = (
        by_name(&r, "computed-torque-w30"),
        by_name(&r, "computed-torque-w60"),
    );
    assert_eq!(
        (w30.status, w60.status),
        (Status::Completed, Status::Completed)
    );
    assert!(
        w60.max_normal_error_m > 0.04 && w30.max_normal_error_m < 0.01501,
        "computed torque at ω = 60: {} (measured 46.1 mm), at ω = 30: {} (15.0 mm)",
        w60.max_normal_error_m,
        w30.max_normal_error_m
    );
}

#[test]
fn higher_gains_help_the_proposed_method_and_hurt_computed_torque() {
    let r = run("scenarios/paper_gains.toml");
    show(&r);
    let e = |n: &str| by_name(&r, n).max_normal_error_m;
    assert!(e("arai-tachi-w15") > e("arai-tachi-w30") && e("arai-tachi-w30") > e("arai-tachi-w60"));
    for n in ["arai-tachi-w15", "arai-tachi-w30", "arai-tachi-w60"] {
        assert_eq!(by_name(&r, n).status, Status::Completed, "{n}");
    }
    // Computed torque stops short of the end under Coulomb friction at every gain, so its
    // errors (32.0 / 24.0 / 38.0 mm) compare unfinished runs: the gain claim on finished runs
    // is in `an_initial_error_converges_early_and_then_the_plan_is_tracked`. Here: stalled.
    for n in [
        "computed-torque-w15",
        "computed-torque-w30",
        "computed-torque-w60",
    ] {
        assert_eq!(by_name(&r, n).status, Status::Stalled, "{n}");
    }
    // The conventional method's commanded and real torque part further as the gains rise.
    let c = |n: &str| by_name(&r, n).max_command_excess;
    assert!(
        c("computed-torque-w15") < c("computed-torque-w30")
            && c("computed-torque-w30") < c("computed-torque-w60")
    );
    // The proposed method never commands beyond the limits, before any clamp, but by rounding
    // (measured 2.2e-15, 9.1e-15, 6.9e-15); without torque noise the loop sends what it returned.
    for n in ["arai-tachi-w15", "arai-tachi-w30", "arai-tachi-w60"] {
        assert!(c(n) < 1e-13, "{n}: {}", c(n));
        assert_eq!(c(n), by_name(&r, n).max_eq17_excess, "{n}");
    }
    for m in &r.runs {
        assert!(
            !m.reason.is_empty(),
            "{} has no status reason",
            m.controller
        );
    }
}

#[test]
fn the_same_scenario_gives_bit_identical_metrics() {
    let a = serde_json::to_string(&run("scenarios/paper_friction.toml")).unwrap();
    let b = serde_json::to_string(&run("scenarios/paper_friction.toml")).unwrap();
    assert_eq!(a, b);
}

#[test]
fn three_joint_arm_tracks_the_cylinder_path() {
    // n = 3: the normal direction is 2-D and Ũ' a polygon.
    let r = run("scenarios/rrp_cylinder.toml");
    show(&r);
    let at = by_name(&r, "arai-tachi");
    assert_eq!(at.status, Status::Completed, "{}", at.reason);
    assert!(
        at.projection_fraction > 0.0,
        "the polygon projection was never exercised"
    );
    assert!(
        at.max_normal_error_m < 7.08e-3,
        "max {} (the start: 7.071 mm)",
        at.max_normal_error_m
    );
    assert!(
        at.rms_normal_error_m < 1.25e-3,
        "rms {} (measured 1.135 mm)",
        at.rms_normal_error_m
    );
    assert!(at.max_eq17_excess < 1e-9, "{}", at.max_eq17_excess);
}

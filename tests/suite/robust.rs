//! `arai-tachi-robust` (issue 15): its momentum observer against the friction torque the Rapier
//! plant really applies (the test reads the plant and the URDF's `<dynamics>`; the controller
//! sees only q, q̇, its model and its own commands), and its reserved controllable sets.

use std::sync::Arc;

use crate::common::repo;
use pathtrack::control::{
    AraiTachiRobust, Controller, ControllerContext, Internals, PayloadEstimate, RobustOptions,
};
use pathtrack::model::{Chain, UrdfSource};
use pathtrack::path::{Circle, PathMap};
use pathtrack::plan::{plan, ControllableSets, PlanOptions};
use pathtrack::plant::{Friction, Plant, PlantOptions, RapierPlant};

/// The URDF's joint friction of the reference SCARA: (viscous N·m·s/rad, Coulomb N·m).
const DYNAMICS: [(f64, f64); 2] = [(0.4, 0.2), (0.2, 0.1)];

struct Run {
    /// (t, q̇, estimate) per period.
    rows: Vec<(f64, [f64; 2], [f64; 2])>,
    /// The identified change of the tip body per period (None with `identify` off).
    payload: Vec<Option<PayloadEstimate>>,
    /// The largest distance of the believed tip from the circle, m.
    max_error: f64,
    /// The model doubt per period (see `RobustOptions::reserve_min`).
    doubt: Vec<f64>,
}

fn run(scale: f64, opts: RobustOptions, margin: f64) -> Run {
    run_with(scale, 0.0, opts, margin)
}

fn run_with(scale: f64, payload_kg: f64, opts: RobustOptions, margin: f64) -> Run {
    let urdf = UrdfSource::load(repo("models/scara.urdf")).unwrap();
    let chain = Chain::from_urdf(&urdf, None).unwrap();
    let path: Arc<dyn PathMap> = Arc::new(Circle::new([0.0, 0.4], 0.1, 0.0, true, 1.0));
    let mut o = PlanOptions::default();
    o.torque_margin = margin;
    let p = Arc::new(plan(&chain, path.as_ref(), &[0.0, 1.5], &o).unwrap());
    let ctx = ControllerContext {
        model: &chain,
        path: path.clone(),
        plan: p.clone(),
        control_period: 1e-3,
    };
    let mut c = AraiTachiRobust::new("r", &ctx, opts).unwrap();
    let friction = if scale > 0.0 {
        Friction::Urdf { scale }
    } else {
        Friction::None
    };
    let mut plant = RapierPlant::new(&urdf, None, {
        let mut o = PlantOptions::default();
        o.friction = friction;
        o.payload_kg = payload_kg;
        o
    })
    .unwrap();
    plant.reset(&p.theta[0][..2], &[0.0, 0.0]).unwrap();
    c.reset();
    let mut tau = [0.0; 2];
    let mut internals = Internals::default();
    let mut rows = Vec::new();
    let mut payload = Vec::new();
    let mut max_error = 0.0f64;
    let mut doubt = Vec::new();
    for k in 0..1500 {
        let t = k as f64 * 1e-3;
        let (q, qd) = ([plant.q()[0], plant.q()[1]], [plant.qd()[0], plant.qd()[1]]);
        c.step(t, &q, &qd, &mut tau, &mut internals).unwrap();
        let est = c.disturbance_estimate();
        rows.push((t, qd, [est[0], est[1]]));
        payload.push(c.payload_estimate());
        doubt.push(c.model_doubt());
        max_error = max_error.max(internals.normal[0].abs());
        plant.step(&tau);
    }
    Run {
        rows,
        payload,
        max_error,
        doubt,
    }
}

#[test]
fn the_observer_estimates_the_plants_joint_friction() {
    for (scale, with_channel) in [(1.0, true), (1.0, false), (1.5, true), (0.5, true)] {
        let mut opts = RobustOptions::from_omega(60.0);
        opts.friction_model = with_channel;
        let r = run(scale, opts, 1.0);
        // Compare where every joint moves (|q̇| > 0.3 rad/s: the Coulomb term is at its level,
        // F sgn q̇) and the observer has had 0.1 s to settle; the true torque is
        // −(D q̇ + F sgn q̇) with the URDF's values times `scale`.
        let (mut worst, mut sum, mut count) = ([0.0f64; 2], [0.0f64; 2], 0usize);
        for (t, qd, est) in &r.rows {
            if *t < 0.1 || qd.iter().any(|v| v.abs() < 0.3) {
                continue;
            }
            count += 1;
            for i in 0..2 {
                let (d, f) = DYNAMICS[i];
                let truth = -scale * (d * qd[i] + f * qd[i].signum());
                let err = (est[i] - truth).abs();
                worst[i] = worst[i].max(err);
                sum[i] += err;
            }
        }
        assert!(count > 300, "too few moving samples: {count}");
        let mean = [sum[0] / count as f64, sum[1] / count as f64];
        println!(
            "friction × {scale}, channel {with_channel}: |estimate − true| mean {:.4} / {:.4} N·m, \
             max {:.4} / {:.4} N·m (Coulomb {:.2} / {:.2}) over {count} periods",
            mean[0],
            mean[1],
            worst[0],
            worst[1],
            scale * DYNAMICS[0].1,
            scale * DYNAMICS[1].1
        );
        // Measured (× 1): with the identified friction (issue 28) 0.0009 / 0.0005 N·m (0.5 % of
        // the Coulomb level; the adapted channel of round 2 0.0034 / 0.0017), without it
        // 0.026 / 0.020 N·m (the 1/K_O lag behind the viscous term).
        let bound = if with_channel { 0.01 } else { 0.3 };
        for i in 0..2 {
            let level = scale * DYNAMICS[i].1;
            assert!(
                mean[i] < bound * level,
                "joint {i}, × {scale}: mean error {} ≥ {bound} of the Coulomb level {level}",
                mean[i]
            );
        }
    }
    // Without friction the estimate stays near zero (only the engine's small model error).
    let r = run(0.0, RobustOptions::from_omega(60.0), 1.0);
    let worst = r
        .rows
        .iter()
        .filter(|row| row.0 > 0.1)
        .flat_map(|row| row.2)
        .fold(0.0f64, |m, v| m.max(v.abs()));
    println!("no friction: |estimate| ≤ {worst:.4} N·m");
    assert!(worst < 0.05, "estimate {worst} N·m without friction");
}

/// Issue 28: the payload no model has, identified online from the controller's own commands
/// and the measured state, on the Rapier plant with the URDF's friction (paper_friction's arm,
/// 0.5 kg at the tip frame, a sphere of 1 cm radius: the tip body gains 0.5 kg
/// and the first moment 0.5 kg × the tip offset, 0.3 m along the link).
#[test]
fn the_robust_controller_identifies_an_unknown_payload() {
    let opts = RobustOptions::from_omega(60.0);
    let r = run_with(1.0, 0.5, opts, 0.9);
    let last = r.payload.last().unwrap().expect("identification on");
    let settle = r
        .payload
        .iter()
        .rposition(|e| (e.unwrap().mass - 0.5).abs() > 0.02 * 0.5)
        .map_or(0.0, |k| (k + 1) as f64 * 1e-3);
    println!(
        "payload 0.5 kg: estimate {:.5} kg, first moment x {:.5} kg·m (0.15), within 2 % from \
         {settle:.3} s; the believed tip's largest error {:.4} mm",
        last.mass,
        last.first_moment.x,
        r.max_error * 1e3
    );
    // Measured: 0.50378 kg (+0.76 %), first moment 0.15006 kg·m (+0.04 %), within 2 % from
    // 0.039 s; the error 0.0791 mm (the believed tip; the plant's: beyond_payload.toml).
    assert!(
        (last.mass - 0.5).abs() < 0.01 * 0.5,
        "estimated payload {} kg against 0.5 (measured 0.50378)",
        last.mass
    );
    assert!(
        (last.first_moment.x - 0.15).abs() < 0.002 * 0.15,
        "first moment {} kg·m against 0.15 (measured 0.15006)",
        last.first_moment.x
    );
    assert!(
        settle < 0.05,
        "within 2 % only from {settle} s (measured 0.039 s)"
    );
    assert!(
        r.max_error < 0.09e-3,
        "error {} m (measured 0.0791 mm)",
        r.max_error
    );
    // Without the identification the same run leaves the circle by centimetres.
    let mut off = opts;
    off.identify = false;
    let r = run_with(1.0, 0.5, off, 0.9);
    println!("without identification: {:.3} mm", r.max_error * 1e3);
    assert!(r.payload.iter().all(Option::is_none));
    assert!(
        r.max_error > 0.02,
        "{} m without identification (measured 24 mm)",
        r.max_error
    );
}

#[test]
fn reserved_sets_lie_inside_the_nominal_ones() {
    let chain = Chain::from_file(repo("models/scara.urdf"), None).unwrap();
    let circle = Circle::new([0.0, 0.4], 0.1, 0.0, true, 1.0);
    let p = plan(&chain, &circle, &[0.0, 1.5], &PlanOptions::default()).unwrap();
    let limits = [2.0, 1.0];
    let nominal =
        ControllableSets::compute(&chain, &circle, &p.s, &p.theta[0][..2], &limits, 0.0).unwrap();
    let ctx = ControllerContext {
        model: &chain,
        path: Arc::new(circle),
        plan: Arc::new(p),
        control_period: 1e-3,
    };
    let c = AraiTachiRobust::new("r", &ctx, RobustOptions::from_omega(60.0)).unwrap();
    let reserved = c.sets().unwrap();
    let t_star = nominal.greedy_duration(&limits);
    println!(
        "greedy pass: nominal sets {t_star:.4} s, reserved (δ = 0.5, ε = 0.01) {:.4} s ({:+.2} %)",
        reserved.greedy_duration(&limits),
        100.0 * (reserved.greedy_duration(&limits) / t_star - 1.0)
    );
    for (delta, eps) in [(0.1, 0.0), (0.2, 0.0), (0.0, 0.01), (0.0, 0.03), (1.0, 0.0)] {
        let mut o = RobustOptions::from_omega(60.0);
        o.reserve_accel = Some(delta);
        o.sampling_reserve = false;
        o.mvc_margin = eps;
        let c = AraiTachiRobust::new("x", &ctx, o).unwrap();
        let d = c.sets().unwrap().greedy_duration(&limits);
        println!(
            "greedy pass δ = {delta}, ε = {eps}: {d:.4} s ({:+.2} %)",
            100.0 * (d / t_star - 1.0)
        );
    }
    for (k, (r, n)) in reserved.upper.iter().zip(&nominal.upper).enumerate() {
        assert!(
            *r <= n + 1e-9,
            "node {k}: reserved K⁺ {r} above nominal {n}"
        );
        assert!(
            reserved.lower[k] <= reserved.upper[k] + 1e-12,
            "empty at {k}"
        );
    }
    // The reserve costs far less than a uniform one: +2.36 % at δ = 0.5 (a uniform reserve
    // of δ = 0.3 costs +2.5 %, issue 15); the MVC margin alone costs nothing measurable.
    let greedy = reserved.greedy_duration(&limits);
    assert!(
        greedy > t_star && greedy < 1.03 * t_star,
        "{greedy} vs {t_star}"
    );
    // No margin and the limits at each interval's first node alone: the same sets.
    let plain = AraiTachiRobust::new("p", &ctx, {
        let mut o = RobustOptions::from_omega(60.0);
        o.reserve_accel = Some(0.0);
        o.sampling_reserve = false;
        o.mvc_margin = 0.0;
        o.interval_ends = false;
        o
    })
    .unwrap();
    assert_eq!(plain.sets().unwrap().upper, nominal.upper);
}

#[test]
fn sets_with_both_interval_ends_hold_the_time_optimal_profile() {
    // The reference circle at the full limits. The node-only sets (Pham & Pham's collocation)
    // take each node's braking for the whole interval after it: their greedy pass is faster
    // than the replayed optimum and their K⁺ lies above its last braking arc, so a tracker
    // aiming at it arrives at the end too fast. With both ends the sets are inside the optimum.
    let chain = Chain::from_file(repo("models/scara.urdf"), None).unwrap();
    let circle = Circle::new([0.0, 0.4], 0.1, 0.0, true, 1.0);
    let mut po = PlanOptions::default();
    po.torque_margin = 1.0;
    po.resolution = Some(500);
    let p = plan(&chain, &circle, &[0.0, 1.5], &po).unwrap();
    let limits = chain.effort_limits();
    let th = &p.theta[0][..2];
    let node_only = ControllableSets::compute(&chain, &circle, &p.s, th, &limits, 0.0).unwrap();
    let both = ControllableSets::compute_reserved(
        &chain,
        &circle,
        &p.s,
        th,
        &limits,
        0.0,
        &[],
        0.0,
        true,
        &[],
    )
    .unwrap();
    let len = p.s.len();
    let last_arc = |k: &ControllableSets| {
        (len - 21..len - 1)
            .map(|i| k.upper[i] / p.x[i])
            .fold(0.0, f64::max)
    };
    let (t_node, t_both) = (
        node_only.greedy_duration(&limits) / p.duration,
        both.greedy_duration(&limits) / p.duration,
    );
    let (r_node, r_both) = (last_arc(&node_only), last_arc(&both));
    println!(
        "greedy / plan: node-only {t_node:.6}, both ends {t_both:.6}; K⁺ / plan ṡ² on the last \
         20 nodes at most: node-only {r_node:.5}, both ends {r_both:.5}"
    );
    assert!(
        t_node < 0.998,
        "node-only greedy {t_node} of the plan (measured 0.99773)"
    );
    assert!(
        (1.0..1.0005).contains(&t_both),
        "both-end greedy {t_both} of the plan (measured 1.00021)"
    );
    assert!(
        r_node > 1.025,
        "node-only K⁺/ṡ² {r_node} (measured 1.03023)"
    );
    assert!(r_both < 0.985, "both-end K⁺/ṡ² {r_both} (measured 0.98260)");
    for k in 0..len {
        assert!(
            both.upper[k] <= node_only.upper[k] + 1e-9 && both.lower[k] <= both.upper[k],
            "node {k}: [{}, {}] against node-only K⁺ {}",
            both.lower[k],
            both.upper[k],
            node_only.upper[k]
        );
    }
}

#[test]
fn bad_keys_are_named() {
    use pathtrack::control::ControllerSpec;
    let base = std::path::Path::new(".");
    for (text, key) in [
        ("omega = 60\nobserver = 1", "observer"),
        ("omega = 60\nfeasibility = \"yes\"", "feasibility"),
        ("omega = 60\nreserve_accel = -1", "reserve_accel"),
        ("omega = 60\nmvc_margin = 1.0", "mvc_margin"),
        ("omega = 60\nset_margin = -0.1", "set_margin"),
        ("omega = 60\nobserver_gain = 0", "observer_gain"),
        ("omega = 60\nfriction_gain = -2", "friction_gain"),
        ("omega = 60\nrefresh_nodes = 2.5", "refresh_nodes"),
        ("omega = 60\nonline_sets = 3", "online_sets"),
        ("omega = 60\nobserver_gian = 3", "observer_gian"),
        ("omega = 60\nidentify = \"on\"", "identify"),
        ("omega = 60\nrest_band_m = -1e-5", "rest_band_m"),
        ("omega = 60\nrest_band_m = 0.01", "rest_band_m"),
        ("omega = 60\nreserve_min = -0.1", "reserve_min"),
        ("omega = 60\nreserve_fraction = 1.0", "reserve_fraction"),
        ("omega = 60\nreserve_fraction = -0.1", "reserve_fraction"),
        ("omega = 60\nsampling_reserve = 1", "sampling_reserve"),
        (
            "omega = 60\nreserve_accel = 0.2\nreserve_min = 0.3",
            "reserve_min",
        ),
        ("omega = 60\nreserve_doubt = 0", "reserve_doubt"),
        ("omega = 60\nreserve_hold = -1", "reserve_hold"),
        ("omega = 60\ninterval_ends = 1", "interval_ends"),
        ("omega = 60\nintegral_preset = \"no\"", "integral_preset"),
        ("observer = true", "omega"),
    ] {
        let table: toml::Table = toml::from_str(text).unwrap();
        let e = ControllerSpec::parse(
            "r",
            &{
                let mut t = table;
                t.insert(
                    "kind".into(),
                    toml::Value::String("arai-tachi-robust".into()),
                );
                t
            },
            base,
        )
        .unwrap_err();
        assert_eq!(e.key, key, "{text}: {e}");
    }
    let ok: toml::Table = toml::from_str(
        "kind = \"arai-tachi-robust\"\nomega = 60\nobserver = false\nreserve_accel = 0\nrefresh_nodes = 4\n\
         identify = false\nrest_band_m = 5e-5",
    )
    .unwrap();
    let spec = ControllerSpec::parse("r", &ok, base).unwrap();
    let o = spec.config::<RobustOptions>().unwrap();
    assert!(!o.observer && o.reserve_accel == Some(0.0) && o.refresh_nodes == Some(4));
    assert!(!o.identify && o.rest_band_m == 5e-5);
    // Without its own key the smaller reserve is derived when the controller is built.
    assert_eq!(o.reserve_min, None);
    let ok: toml::Table = toml::from_str(
        "kind = \"arai-tachi-robust\"\nomega = 60\nreserve_min = 0.5\nreserve_doubt = 0.1\n\
         reserve_hold = 0.2\ninterval_ends = false\nintegral_preset = false",
    )
    .unwrap();
    let spec = ControllerSpec::parse("r", &ok, base).unwrap();
    let o = spec.config::<RobustOptions>().unwrap();
    assert!(
        o.reserve_min == Some(0.5) && o.reserve_doubt == Some(0.1) && o.reserve_hold == Some(0.2)
    );
    assert!(!o.interval_ends && !o.integral_preset);
}

#[test]
fn the_reserve_follows_the_doubt_in_the_model() {
    // The doubt starts at 1 (the full reserve) and falls where the identified model explains
    // the arm: the URDF's own arm with and without its friction; a 0.5 kg payload the model
    // does not have keeps it at 1.
    let opts = RobustOptions::from_omega(60.0);
    // Over the lap (to 0.9 s; the plans take 0.93 s and more), from `t`.
    let after = |r: &Run, t: f64| {
        let band = &r.doubt[(t / 1e-3) as usize..900];
        for (k, v) in band.iter().enumerate().step_by(50) {
            print!("{:.2}:{v:.3} ", t + k as f64 * 1e-3);
        }
        println!();
        (
            band.iter().fold(0.0f64, |a, v| a.max(*v)),
            band.iter().sum::<f64>() / band.len() as f64,
        )
    };
    let nominal = run_with(0.0, 0.0, opts, 1.0);
    let friction = run_with(1.0, 0.0, opts, 1.0);
    let payload = run_with(1.0, 0.5, opts, 0.9);
    let ((n, _), (_, f), p) = (
        after(&nominal, 0.15),
        after(&friction, 0.15),
        payload.doubt[100..900]
            .iter()
            .fold(1.0f64, |a, v| a.min(*v)),
    );
    println!(
        "doubt over 0.15-0.9 s: nominal at most {n:.4}, friction on average {f:.4}; payload \
         from 0.1 s at least {p:.4}; start {}",
        nominal.doubt[0]
    );
    assert!(nominal.doubt[0] > 0.9, "starts at {}", nominal.doubt[0]);
    assert!(n < 0.08, "nominal doubt at most {n} (measured 0.0710)");
    // With friction the joints' reversals raise it for a while (measured peaks 1).
    assert!(f < 0.31, "friction doubt on average {f} (measured 0.2974)");
    assert!(p >= 0.999, "payload doubt at least {p} (measured 1)");
}

#[test]
fn a_curvature_break_keeps_the_full_reserve() {
    use pathtrack::bench::run_scenario;
    use pathtrack::scenario::Scenario;
    use pathtrack::sim::Status;
    // A user's closed polyline on the heavier arm (its URDF friction), at full limits: the
    // period that crosses each blend's first break applies the line's torque on the arc, and
    // the PID corrects the normal velocity that leaves (a 34 mm blend at 0.8 m/s: 1.2 m/s² of
    // command). With the doubt's reserve there (0.05 m/s²) the arm arrived at the second corner
    // above its velocity curve and left the path by 101.8 mm at t = 0.932 s; with the full
    // reserve at the breaks' nodes it completes, 0.0424 mm at most, at rest from 1.109 s
    // (measured; 0.0501 mm and 1.101 s before issue 38 derived its sizes; the plan at a margin
    // of 0.9 takes 1.144 s).
    let text = r#"
name = "break_reserve"
[robot]
urdf = "../models/scara_heavy.urdf"
ik_seed = [0.0, 1.5]
[path]
type = "polyline"
points = [[0.0998, 0.3343], [-0.0392, 0.3663], [-0.0742, 0.2962], [-0.2668, 0.21], [-0.2918, 0.1152]]
blend_radius = 0.0342
closed = true
[plan]
torque_margin = 0.9
[controller.arai-tachi-robust]
omega = 60.0
[controller.arai-tachi]
omega = 60.0
ks = 20.0
"#;
    let file = repo("scenarios/break_reserve_tmp.toml");
    let sc = Scenario::from_str(text, &file, &repo("scenarios"), &[]).unwrap();
    let r = run_scenario(&sc).unwrap();
    for run in &r.runs {
        println!(
            "{}: {:?}, max {:.4} mm, completion {:?}",
            run.controller,
            run.status,
            run.max_normal_error_m * 1e3,
            run.completion_time_s
        );
    }
    let robust = &r.runs[0];
    assert_eq!(robust.status, Status::Completed, "{}", robust.reason);
    assert!(
        robust.max_normal_error_m < 6e-5,
        "{:.4e} (measured 4.24e-5)",
        robust.max_normal_error_m
    );
    let t = robust.completion_time_s.unwrap();
    assert!((t - 1.109).abs() < 0.005, "{t} (measured 1.109 s)");
    // The paper's controller, at the plan's margin, completes here too (0.283 mm).
    assert_eq!(r.runs[1].status, Status::Completed, "{}", r.runs[1].reason);
}

#[test]
fn a_long_path_without_max_time_runs_as_long_as_its_plan_needs() {
    use pathtrack::bench::{prepare, run_scenario};
    use pathtrack::scenario::Scenario;
    use pathtrack::sim::Status;
    // A user's closed 3-D spline on the RRP arm whose plan takes 3.179 s (measured): with the
    // old fixed default of 3 s every run was cut off ("not finished within max_time = 3 s",
    // λ = 0.82 for arai-tachi-robust). Without `sim.max_time` the run may last 2.5 × the plan:
    // it completes at 3.605 s (measured; 3.632 s before issue 38). With the key given, the key
    // holds.
    let text = |max_time: &str| {
        format!(
            r#"
name = "long_path"
[robot]
urdf = "../models/scara_rrp.urdf"
ik_seed = [0.0, 1.5, 0.0]
[path]
type = "spline"
points = [[0.4126, 0.1922, 0.0177], [0.3764, 0.2578, -0.0077], [0.2975, 0.2188, -0.0318], [0.1959, 0.2576, 0.0317], [0.1997, 0.4518, 0.0052], [0.0812, 0.3323, -0.0175], [-0.4332, 0.222, -0.0029]]
closed = true
[plan]
torque_margin = 0.9
{max_time}
[controller.arai-tachi-robust]
omega = 60.0
"#
        )
    };
    let file = repo("scenarios/long_path_tmp.toml");
    let sc = Scenario::from_str(&text(""), &file, &repo("scenarios"), &[]).unwrap();
    let prep = prepare(&sc).unwrap();
    let d = prep.plan.duration;
    assert!((d - 3.1788).abs() < 1e-3, "plan {d} s (measured 3.1788 s)");
    assert_eq!(prep.scenario.sim.max_time.to_bits(), (2.5 * d).to_bits());
    let r = run_scenario(&sc).unwrap();
    let run = &r.runs[0];
    assert_eq!(run.status, Status::Completed, "{}", run.reason);
    let t = run.completion_time_s.unwrap();
    assert!((t - 3.605).abs() < 0.01, "{t} s (measured 3.605 s)");

    let sc = Scenario::from_str(
        &text("[sim]\nmax_time = 3.0"),
        &file,
        &repo("scenarios"),
        &[],
    )
    .unwrap();
    let r = run_scenario(&sc).unwrap();
    assert_eq!(r.runs[0].status, Status::Stalled, "{}", r.runs[0].reason);
    assert!(
        r.runs[0].reason.contains("max_time = 3 s"),
        "{}",
        r.runs[0].reason
    );
}

/// A user's path of the kind the bench meets: a blended polyline (random blend radius) or a
/// cubic spline, open or closed, through 4–7 random points of the arm's workspace in the order
/// of their angle (a 3-D spline on the RRP arm), as scenario text at the defaults with the
/// arm's URDF friction.
fn random_users_scenario(rng: &mut crate::common::Rng, arm: usize) -> String {
    let (robot, dim, (rmin, rmax)) = [
        (
            "urdf = \"../models/scara.urdf\"\nik_seed = [0.0, 1.5]",
            2,
            (0.22, 0.52),
        ),
        (
            "urdf = \"../models/scara_heavy.urdf\"\nik_seed = [0.0, 1.5]",
            2,
            (0.22, 0.52),
        ),
        (
            "urdf = \"../models/scara4.urdf\"\ntip = \"tool0\"\nik_seed = [0.0, 1.5]\nlocked_joints = { joint3 = 0.05, joint4 = 0.5 }\npackage_paths = { scara4_description = \"../models/scara4_description\" }",
            2,
            (0.2, 0.4),
        ),
        (
            "urdf = \"../models/scara_rrp.urdf\"\nik_seed = [0.0, 1.5, 0.0]",
            3,
            (0.22, 0.52),
        ),
    ][arm];
    let polyline = dim == 2 && rng.uniform(0.0, 1.0) < 0.5;
    let closed = rng.uniform(0.0, 1.0) < 0.4;
    let k = 4 + (rng.uniform(0.0, 4.0) as usize).min(3);
    let mut angles: Vec<f64> = (0..k)
        .map(|_| rng.uniform(0.3, std::f64::consts::PI - 0.3))
        .collect();
    angles.sort_by(f64::total_cmp);
    let points: Vec<String> = angles
        .iter()
        .map(|a| {
            let r = rng.uniform(rmin, rmax);
            let (x, y) = (r * a.cos(), r * a.sin());
            if dim == 3 {
                format!("[{x:.4}, {y:.4}, {:.4}]", rng.uniform(-0.04, 0.04))
            } else {
                format!("[{x:.4}, {y:.4}]")
            }
        })
        .collect();
    let path = if polyline {
        format!(
            "type = \"polyline\"\npoints = [{}]\nblend_radius = {:.4}\nclosed = {closed}",
            points.join(", "),
            rng.uniform(0.005, 0.06)
        )
    } else {
        format!(
            "type = \"spline\"\npoints = [{}]\nclosed = {closed}",
            points.join(", ")
        )
    };
    format!(
        "name = \"random_users_path\"\n[robot]\n{robot}\n[path]\n{path}\n[plan]\ntorque_margin = 0.9\n[controller.arai-tachi-robust]\nomega = 60.0\n"
    )
}

#[test]
fn random_users_paths_on_four_arms_complete() {
    use pathtrack::bench::run_scenario;
    use pathtrack::scenario::Scenario;
    use pathtrack::sim::Status;
    // docs/beyond.md, part 7a: the bench's own controller at full limits on random paths of a
    // users' kind, on the reference arm, the heavier one, the CAD arm with two joints locked
    // and the RRP arm, with their URDF friction. Paths the bench refuses (a blend that does not
    // fit, a closed spline that crosses itself, a joint out of its limits) are counted, not
    // run. Before the full reserve at curvature breaks and the plan-long default run, a
    // polyline on the heavier arm left the path (101.8 mm) and a 3.18 s plan was cut off at
    // 3 s; before the sets took the viscous friction by its chord (part 7b), a closed
    // polyline on the reference arm stopped at a corner, and the terminal regulator, handed the
    // rest of the lap, finished it 9.52 mm off. Measured: 23 of 40 planned, every one
    // completed, at most 0.2923 mm, completion at most 1.153 × the plan (at a margin of 0.9);
    // then each again with a 0.3 kg payload in the plant (below).
    let mut rng = crate::common::Rng(0x5eed_2026_1222);
    let (mut planned, mut worst, mut slowest) = (0, 0.0f64, 0.0f64);
    let mut loaded_errors = Vec::new();
    let mut failures = Vec::new();
    for case in 0..40 {
        let text = random_users_scenario(&mut rng, case % 4);
        let file = repo("scenarios/random_users_path_tmp.toml");
        let Ok(sc) = Scenario::from_str(&text, &file, &repo("scenarios"), &[]) else {
            continue;
        };
        let Ok(r) = run_scenario(&sc) else {
            continue;
        };
        planned += 1;
        let run = &r.runs[0];
        if run.status != Status::Completed {
            failures.push(format!("{:?}: {}\n{text}", run.status, run.reason));
            continue;
        }
        if run.max_normal_error_m > 1e-3 {
            println!(
                "case {case}: {:.4} mm\n{text}",
                run.max_normal_error_m * 1e3
            );
        }
        worst = worst.max(run.max_normal_error_m);
        slowest = slowest.max(run.completion_time_s.unwrap() / run.plan_duration_s);
        // The same path with a payload in the plant that the controller does not know.
        let loaded = text.replace("[plan]", "[plant]\npayload_kg = 0.3\n[plan]");
        let sc = Scenario::from_str(&loaded, &file, &repo("scenarios"), &[]).unwrap();
        let r = run_scenario(&sc).unwrap();
        let run = &r.runs[0];
        if run.status != Status::Completed {
            failures.push(format!("0.3 kg: {:?}: {}\n{text}", run.status, run.reason));
            continue;
        }
        loaded_errors.push((case % 4 == 1, run.max_normal_error_m));
    }
    let mut all: Vec<f64> = loaded_errors.iter().map(|(_, e)| *e).collect();
    all.sort_by(f64::total_cmp);
    let median = all[all.len() / 2];
    let top = |heavy: bool| {
        loaded_errors
            .iter()
            .filter(|(h, _)| *h == heavy)
            .fold(0.0f64, |m, (_, e)| m.max(*e))
    };
    let (light, heavy) = (top(false), top(true));
    println!(
        "with an unknown 0.3 kg: every one completed; median {:.4} mm, at most {:.4} mm on the three lighter arms, {:.4} mm on the heavier one",
        median * 1e3,
        light * 1e3,
        heavy * 1e3
    );
    println!(
        "{planned} of 40 planned; max {:.4} mm; completion at most {slowest:.3} × the plan",
        worst * 1e3
    );
    assert!(failures.is_empty(), "{failures:#?}");
    assert!(planned >= 20, "{planned} planned (measured 23)");
    assert!(
        worst < 1.0e-4,
        "{worst:.4e} (measured 8.96e-5; 2.923e-4 before issue 38)"
    );
    assert!(slowest < 1.2, "{slowest:.3} (measured 1.140)");
    // With the unknown payload the first, saturated acceleration runs before the identification
    // has seen the mass. Measured: median 0.1058 mm, at most 2.349 mm on the other arms, 2.320
    // mm on the heavier one (limits 3 / 0.8 N·m). Before issue 38 sized the priors by the arm
    // (the viscous prior by the plan's duration) one path on the heavier arm ended 61 mm off
    // (docs/beyond.md, part 7a): median 0.1374 mm, 2.806 mm, 60.99 mm.
    assert!(median < 1.2e-4, "{median:.4e} (measured 1.058e-4)");
    assert!(light < 2.6e-3, "{light:.4e} (measured 2.349e-3)");
    assert!(heavy < 2.6e-3, "{heavy:.4e} (measured 2.320e-3)");
}

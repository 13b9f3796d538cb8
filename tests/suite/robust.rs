//! `arai-tachi-robust` (issue 15): its momentum observer against the friction torque the Rapier
//! plant really applies (the test reads the plant and the URDF's `<dynamics>`; the controller
//! sees only q, q̇, its model and its own commands), and its reserved controllable sets.

use std::sync::Arc;

use crate::common::repo;
use pathtrack::control::{
    AraiTachiRobust, Controller, ControllerContext, Internals, RobustOptions,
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
}

fn run(scale: f64, opts: RobustOptions, margin: f64) -> Run {
    let urdf = UrdfSource::load(repo("models/scara.urdf")).unwrap();
    let chain = Chain::from_urdf(&urdf, None).unwrap();
    let path: Arc<dyn PathMap> = Arc::new(Circle::new([0.0, 0.4], 0.1, 0.0, true, 1.0));
    let o = PlanOptions {
        torque_margin: margin,
        ..Default::default()
    };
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
        o
    })
    .unwrap();
    plant.reset(&p.theta[0][..2], &[0.0, 0.0]).unwrap();
    c.reset();
    let mut tau = [0.0; 2];
    let mut internals = Internals::default();
    let mut rows = Vec::new();
    for k in 0..1500 {
        let t = k as f64 * 1e-3;
        let (q, qd) = ([plant.q()[0], plant.q()[1]], [plant.qd()[0], plant.qd()[1]]);
        c.step(t, &q, &qd, &mut tau, &mut internals).unwrap();
        let est = c.disturbance_estimate();
        rows.push((t, qd, [est[0], est[1]]));
        plant.step(&tau);
    }
    Run { rows }
}

#[test]
fn the_observer_estimates_the_plants_joint_friction() {
    for (scale, with_channel) in [(1.0, true), (1.0, false), (1.5, true), (0.5, true)] {
        let opts = RobustOptions {
            friction_model: with_channel,
            ..RobustOptions::from_omega(60.0)
        };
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
        // Measured (× 1): with the channel 0.0034 / 0.0017 N·m (under 2 % of the Coulomb
        // level), without it 0.026 / 0.020 N·m (the 1/K_O lag behind the viscous term).
        let bound = if with_channel { 0.05 } else { 0.3 };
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
        let o = RobustOptions {
            reserve_accel: delta,
            mvc_margin: eps,
            ..RobustOptions::from_omega(60.0)
        };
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
    // No margin: the same sets.
    let plain = AraiTachiRobust::new(
        "p",
        &ctx,
        RobustOptions {
            reserve_accel: 0.0,
            mvc_margin: 0.0,
            ..RobustOptions::from_omega(60.0)
        },
    )
    .unwrap();
    assert_eq!(plain.sets().unwrap().upper, nominal.upper);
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
        "kind = \"arai-tachi-robust\"\nomega = 60\nobserver = false\nreserve_accel = 0\nrefresh_nodes = 4",
    )
    .unwrap();
    let spec = ControllerSpec::parse("r", &ok, base).unwrap();
    let o = spec.config::<RobustOptions>().unwrap();
    assert!(!o.observer && o.reserve_accel == 0.0 && o.refresh_nodes == 4);
}

//! The planner: convergence in its resolution, optimality against an independent
//! reachability analysis, the paper's Fig. 4 (one joint at its limit everywhere, never above
//! the velocity curve), the exact bang-bang time of a double integrator, and bad paths.

use crate::common::repo;
use pathtrack::model::{Chain, UrdfSource};
use pathtrack::path::{Circle, PathMap, Segment};
use pathtrack::plan::sampler::Sampler;
use pathtrack::plan::{plan, Plan, PlanError, PlanOptions};

use crate::common::topp;

fn scara() -> Chain {
    Chain::from_file(repo("models/scara.urdf"), None).unwrap()
}

fn paper_circle() -> Circle {
    Circle::new([0.0, 0.4], 0.1, 0.0, true, 1.0)
}

const SEED: [f64; 2] = [0.0, 1.5];

fn plan_with(chain: &Chain, path: &dyn PathMap, seed: &[f64], resolution: usize) -> Plan {
    let mut o = PlanOptions::default();
    o.resolution = Some(resolution);
    plan(chain, path, seed, &o).unwrap()
}

#[test]
fn paper_lap_duration_is_resolution_independent() {
    let chain = scara();
    let default = pathtrack::plan::DEFAULT_RESOLUTION;
    let t = plan_with(&chain, &paper_circle(), &SEED, default).duration;
    for res in [default / 2, default * 2] {
        let other = plan_with(&chain, &paper_circle(), &SEED, res).duration;
        let change = (other - t).abs() / t;
        println!(
            "resolution {res}: {other:.7} s vs {t:.7} s at {default}: {:.2e} relative",
            change
        );
        assert!(change < 5e-4, "resolution {res}: {other} vs {t}");
    }
    // The reference figure: the lap is near 0.93 s (method.md §7); measured 0.9292976 s at the
    // default resolution (the planner is deterministic: any change of it shows here).
    assert!(
        (t - 0.9292976).abs() < 1e-6,
        "lap {t} s, measured 0.9292976 s"
    );
}

#[test]
fn paper_lap_is_optimal_against_reachability_analysis() {
    let chain = scara();
    let circle = paper_circle();
    let ours = plan_with(&chain, &circle, &SEED, 500).duration;
    let reference = topp::duration(&chain, &circle, &SEED, &[2.0, 1.0], 20_000);
    let rel = (ours - reference).abs() / reference;
    println!("paper circle: planner {ours:.6} s, reachability on 20000 intervals {reference:.6} s ({rel:.2e})");
    // Measured 4.8e-5.
    assert!(
        rel < 1e-4,
        "planner {ours} vs reachability {reference}: {rel:.2e} (measured 4.8e-5)"
    );
}

#[test]
fn other_paths_are_optimal_against_reachability_analysis() {
    let chain = scara();
    let segment = Segment::new([0.15, 0.3], [-0.1, 0.45]);
    let ours = plan_with(&chain, &segment, &SEED, 500).duration;
    let reference = topp::duration(&chain, &segment, &SEED, &[2.0, 1.0], 20_000);
    let rel = (ours - reference).abs() / reference;
    println!("segment: planner {ours:.6} s, reachability {reference:.6} s ({rel:.2e})");
    assert!(
        rel < 1.4e-5,
        "segment: planner {ours} vs reachability {reference}: {rel:.2e} (measured 1.25e-5)"
    );
    let circle = Circle::new([0.1, 0.35], 0.08, 1.0, false, 1.0);
    let ours = plan_with(&chain, &circle, &SEED, 500).duration;
    let reference = topp::duration(&chain, &circle, &SEED, &[2.0, 1.0], 20_000);
    let rel = (ours - reference).abs() / reference;
    println!("clockwise circle: planner {ours:.6} s, reachability {reference:.6} s ({rel:.2e})");
    assert!(
        rel < 1.4e-5,
        "circle: planner {ours} vs reachability {reference}: {rel:.2e} (measured 1.24e-5)"
    );
}

#[test]
fn one_joint_is_at_its_limit_everywhere_and_the_profile_stays_under_the_velocity_curve() {
    // The paper's Fig. 4. Between nodes the path acceleration is linear, so where the limiting
    // joint changes inside an interval the profile cuts the corner by O(h): within the
    // resolution means 2 % at 500 intervals and 0.5 % at 2000.
    for (resolution, floor) in [(500, 0.98), (2000, 0.995)] {
        fig4(resolution, floor);
    }
}

fn fig4(resolution: usize, floor: f64) {
    let chain = scara();
    let circle = paper_circle();
    let p = plan_with(&chain, &circle, &SEED, resolution);
    // Measured 0.027 % at 500 intervals.
    assert!(
        p.max_torque_excess < 1e-3,
        "replay excess {:.4} % (measured 0.027 % at 500)",
        p.max_torque_excess * 100.0
    );
    for k in 0..p.s.len() {
        assert!(
            p.x[k] <= p.mvc[k] * (1.0 + 1e-9),
            "above the velocity curve at s = {}",
            p.s[k]
        );
    }
    let mut sampler = Sampler::new(&chain, &circle).unwrap();
    let switches: Vec<f64> = p.switching_points.iter().map(|w| w.s).collect();
    let mut seed = p.theta[0];
    let mut lowest: f64 = f64::INFINITY;
    for k in 0..p.s.len() - 1 {
        let h = p.s[k + 1] - p.s[k];
        // Within the resolution: skip the intervals that hold a switch (the acceleration
        // passes from one bound to the other inside them).
        if switches
            .iter()
            .any(|w| *w >= p.s[k] - 1e-12 && *w <= p.s[k + 1] + 1e-12)
        {
            continue;
        }
        for j in 1..5 {
            let s = p.s[k] + h * j as f64 / 5.0;
            let smp = sampler.sample(s, &seed).unwrap();
            seed = smp.theta;
            let (x, u) = p.state(s);
            let peak = (0..2)
                .map(|i| smp.coef.torque(i, x, u).abs() / p.limits[i])
                .fold(0.0, f64::max);
            lowest = lowest.min(peak);
        }
    }
    println!("resolution {resolution}: lowest peak |τ_i|/limit along the plan {lowest:.5}");
    assert!(
        lowest > floor,
        "a stretch with no joint at its limit: {lowest}"
    );
}

#[test]
fn zero_inertia_point_of_joint_1_is_where_the_profile_touches_the_curve() {
    let p = plan_with(&scara(), &paper_circle(), &SEED, 500);
    let touching: Vec<_> = p.singular_points.iter().filter(|z| z.touches_mvc).collect();
    assert!(!touching.is_empty());
    let first = touching[0];
    assert_eq!(first.joint_name, "joint1");
    // "a little before α = 2.8 rad" (method.md §7).
    assert!(first.s > 2.7 && first.s < 2.8, "{}", first.s);
}

#[test]
fn double_integrator_reproduces_the_bang_bang_time() {
    // The x-y gantry: M = diag(m_x + m_y, m_y) = diag(2.5, 0.5), force limits 4 N and 1 N, no
    // velocity terms. Along a segment of length L with unit direction t, s̈ ≤ a = min_i F_i /
    // (m_i |t_i|), and the rest-to-rest time is 2 √(L / a).
    let chain = Chain::from_file(repo("tests/fixtures/xy_gantry.urdf"), None).unwrap();
    for (start, end) in [
        ([0.0, 0.0], [0.5, 0.0]),
        ([-0.2, 0.1], [0.3, 0.4]),
        ([0.1, 0.3], [0.1, -0.2]),
    ] {
        let seg = Segment::new(start, end);
        let l = seg.length();
        let t = [(end[0] - start[0]) / l, (end[1] - start[1]) / l];
        let mut a = f64::INFINITY;
        for (i, (f, m)) in [(4.0, 2.5), (1.0, 0.5)].into_iter().enumerate() {
            if t[i].abs() > 1e-12 {
                a = a.min(f / (m * t[i].abs()));
            }
        }
        let exact = 2.0 * (l / a).sqrt();
        let p = plan(&chain, &seg, &[start[0], start[1]], &PlanOptions::default()).unwrap();
        let rel = (p.duration - exact).abs() / exact;
        assert!(rel < 1e-9, "{start:?} → {end:?}: {} vs {exact}", p.duration);
        // One switch from full acceleration to full deceleration, at the middle.
        let mid = p
            .switching_points
            .iter()
            .find(|w| (w.s - l / 2.0).abs() < 1e-6 * l);
        assert!(mid.is_some(), "{:?}", p.switching_points);
    }
}

#[test]
fn time_parameterisation_is_consistent() {
    let p = plan_with(&scara(), &paper_circle(), &SEED, 500);
    let (s0, sf) = p.s_range();
    assert_eq!(p.at_time(0.0).0, s0);
    assert_eq!(p.at_time(p.duration), (sf, 0.0, 0.0));
    let mut prev = s0;
    let dt = p.duration / 2000.0;
    for k in 1..2000 {
        let t = k as f64 * dt;
        let (s, sd, _) = p.at_time(t);
        assert!(s >= prev - 1e-12, "s(t) not monotonic at {t}");
        // ṡ(t) agrees with the profile ṡ_n(s) at the same s.
        assert!(
            (sd - p.sdot(s)).abs() < 0.02 * (1.0 + sd),
            "t {t}: ṡ {sd} vs ṡ_n(s) {}",
            p.sdot(s)
        );
        prev = s;
    }
}

#[test]
fn planning_margin_scales_the_limits() {
    let chain = scara();
    let full = plan_with(&chain, &paper_circle(), &SEED, 500);
    let mut o = PlanOptions::default();
    o.torque_margin = 0.9;
    o.resolution = Some(500);
    let reduced = plan(&chain, &paper_circle(), &SEED, &o).unwrap();
    // Torque scales everything at rest-to-rest without gravity: time scales by 1/√margin.
    let expected = full.duration / 0.9f64.sqrt();
    assert!(
        (reduced.duration - expected).abs() / expected < 1e-6,
        "{} vs {expected}",
        reduced.duration
    );
    assert_eq!(reduced.limits, vec![1.8, 0.9]);
    for bad in [0.0, -0.5, 1.5, f64::NAN] {
        let mut o = PlanOptions::default();
        o.torque_margin = bad;
        assert!(
            matches!(
                plan(&chain, &paper_circle(), &SEED, &o),
                Err(PlanError::Option { .. })
            ),
            "margin {bad}"
        );
    }
}

#[test]
fn bad_paths_fail_with_the_s_where_they_fail() {
    let chain = scara();
    let o = PlanOptions::default();
    // Out of reach: |tip| ≤ 0.6 m.
    let far = Circle::new([0.0, 0.4], 0.3, 0.0, true, 1.0);
    match plan(&chain, &far, &SEED, &o) {
        Err(e @ (PlanError::Workspace { .. } | PlanError::Singularity { .. })) => {
            let msg = e.to_string();
            assert!(msg.contains("s = "), "{msg}");
        }
        other => panic!("out-of-reach circle: {other:?}"),
    }
    // Through full extension (θ2 = 0, det J2 = 0) at (0, 0.6).
    let stretched = Circle::new([0.0, 0.5], 0.1, 0.0, true, 1.0);
    let e = plan(&chain, &stretched, &SEED, &o).unwrap_err();
    assert!(
        matches!(
            e,
            PlanError::Singularity { .. } | PlanError::Workspace { .. }
        ),
        "{e}"
    );
    // A gravity arm whose quill cannot hold itself: joint3 limited to 2 N against 4.9 N.
    let text = std::fs::read_to_string(repo("models/scara_rrp.urdf"))
        .unwrap()
        .replace("effort=\"20.0\"", "effort=\"2.0\"");
    let weak = Chain::from_urdf(&UrdfSource::from_str(&text, "weak.urdf").unwrap(), None).unwrap();
    let cyl = pathtrack::path::Cylinder::new([0.0, 0.4], 0.1, 0.0, 0.0, true, 1.0);
    match plan(&weak, &cyl, &[0.0, 1.5, 0.0], &o) {
        Err(PlanError::HoldAtRest {
            joint,
            needed,
            limit,
            ..
        }) => {
            assert_eq!(joint, "joint3");
            assert!(
                (needed - 0.5 * 9.81).abs() < 1e-9 && limit == 2.0,
                "{needed} {limit}"
            );
        }
        other => panic!("weak quill: {other:?}"),
    }
    // A path with the wrong number of coordinates for the arm.
    assert!(matches!(
        plan(&chain, &cyl, &[0.0, 1.5], &o),
        Err(PlanError::Dimension { .. })
    ));
}

#[test]
fn cylinder_path_plans_for_the_rrp_arm() {
    let chain = Chain::from_file(repo("models/scara_rrp.urdf"), None).unwrap();
    let cyl = pathtrack::path::Cylinder::new([0.0, 0.4], 0.1, 0.02, 0.0, true, 1.0);
    let p = plan(&chain, &cyl, &[0.0, 1.5, 0.0], &PlanOptions::default()).unwrap();
    assert!(
        p.max_torque_excess < 1e-3,
        "replay excess {:.4} % (measured 0.024 %)",
        p.max_torque_excess * 100.0
    );
    // Gravity on the quill is held: the z joint's torque includes m g.
    let flat = plan_with(&scara(), &paper_circle(), &SEED, 1000).duration;
    assert!(
        p.duration > flat,
        "the quill's mass makes the lap slower: {} vs {flat}",
        p.duration
    );
}

/// The largest joint speeds of a plan, `|θ'_i| ṡ` at its nodes (θ' by central differences of
/// the nodes' θ).
fn peak_joint_speeds(p: &Plan) -> Vec<f64> {
    let m = p.s.len();
    let mut peak = vec![0.0f64; p.n];
    for k in 1..m - 1 {
        let ds = p.s[k + 1] - p.s[k - 1];
        if ds <= 1e-9 {
            continue;
        }
        for i in 0..p.n {
            let d = (p.theta[k + 1][i] - p.theta[k - 1][i]) / ds;
            peak[i] = peak[i].max(d.abs() * p.x[k].sqrt());
        }
    }
    peak
}

#[test]
fn velocity_limits_bound_the_plan_as_reachability_analysis_does() {
    let chain = scara();
    let circle = paper_circle();
    let free = plan_with(&chain, &circle, &SEED, 500);
    let peak = peak_joint_speeds(&free);
    // Limits at 60 % of the torque-only plan's peak speeds: they bind.
    let mut limited = chain.clone();
    let vlimits: Vec<f64> = peak.iter().map(|p| 0.6 * p).collect();
    for (j, v) in limited.joints.iter_mut().zip(&vlimits) {
        j.velocity = *v;
    }
    let ours = plan_with(&limited, &circle, &SEED, 500);
    let reference =
        topp::duration_with_velocity(&limited, &circle, &SEED, &[2.0, 1.0], &vlimits, 20_000);
    let rel = (ours.duration - reference).abs() / reference;
    println!(
        "peak speeds {peak:.4?} rad/s; limits {vlimits:.4?}: planner {:.6} s (torque only {:.6} s), reachability with velocity rows on 20000 intervals {reference:.6} s ({rel:.2e}); replay speed excess {:.2e}, segments {:?}",
        ours.duration, free.duration, ours.max_velocity_excess, ours.velocity_segments
    );
    assert!(ours.duration > 1.2 * free.duration, "the limits bind");
    assert!(
        rel < 1e-4,
        "planner {} vs reachability {reference}: {rel:.2e} (measured 2.78e-5)",
        ours.duration
    );
    // The replay (exact θ', ten points per interval) finds no joint beyond its limit but for
    // the chords of the velocity curve between nodes: measured 1.09e-4 of the limit.
    assert!(
        ours.max_velocity_excess < 2e-4,
        "speed excess {:.3e} (measured 1.09e-4)",
        ours.max_velocity_excess
    );
    assert!(!ours.velocity_segments.is_empty());
    assert!(ours
        .active_bounds
        .iter()
        .any(|b| b.bound == pathtrack::plan::Bound::Velocity && b.joint.is_some()));
    assert!(ours
        .switching_points
        .iter()
        .any(|p| p.kind == pathtrack::plan::SwitchKind::VelocityEnter));
}

#[test]
fn without_velocity_limits_the_plan_is_the_torque_only_one_bit_for_bit() {
    // On an arm whose limits bind, `velocity_limits = false` plans the paper's torque-only
    // problem: the plan of the same arm with no <limit velocity> at all, to the bit; and on the
    // reference arm, whose 30 rad/s never bind, the limits change no bit.
    let circle = paper_circle();
    let mut limited = scara();
    for j in &mut limited.joints {
        j.velocity = 1.0;
    }
    let mut unlimited = scara();
    for j in &mut unlimited.joints {
        j.velocity = 0.0;
    }
    let mut off = PlanOptions::default();
    off.resolution = Some(500);
    off.velocity_limits = false;
    let a = plan(&limited, &circle, &SEED, &off).unwrap();
    let b = plan_with(&unlimited, &circle, &SEED, 500);
    let c = plan_with(&scara(), &circle, &SEED, 500);
    for (p, what) in [(&b, "no <limit velocity>"), (&c, "30 rad/s")] {
        assert_eq!(a.s.len(), p.s.len(), "{what}");
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&a.s), bits(&p.s), "{what}");
        assert_eq!(bits(&a.x), bits(&p.x), "{what}");
        assert_eq!(bits(&a.u_start), bits(&p.u_start), "{what}");
        assert_eq!(bits(&a.u_end), bits(&p.u_end), "{what}");
        assert_eq!(bits(&a.t), bits(&p.t), "{what}");
        assert_eq!(a.duration.to_bits(), p.duration.to_bits(), "{what}");
        assert_eq!(bits(&a.mvc), bits(&p.mvc), "{what}");
    }
    assert!(a.velocity_segments.is_empty() && c.velocity_segments.is_empty());
    // With the limits on, 1 rad/s binds.
    let on = plan_with(&limited, &circle, &SEED, 500);
    assert!(on.duration > a.duration);
}

//! The drive and its sensors, the hard stops and the timed events against closed forms: a
//! delay shifts the applied torque by whole periods, encoder positions are whole counts,
//! differenced and filtered velocities converge to the true speed, the actuator lag follows its
//! step response, a joint driven into its stop stays there, a push delivers its impulse.

use std::process::Command;

use crate::common::repo;
use pathtrack::model::{kinematics, Chain, ModelData, UrdfSource};
use pathtrack::plant::{
    DriveOptions, DrivenPlant, EventKind, Friction, Plant, PlantError, PlantEvent, PlantEvents,
    PlantOptions, RapierPlant,
};

fn scara() -> UrdfSource {
    UrdfSource::load(repo("models/scara.urdf")).unwrap()
}

fn frictionless() -> PlantOptions {
    let mut o = PlantOptions::default();
    o.friction = Friction::None;
    o
}

fn driven(opts: PlantOptions) -> DrivenPlant<RapierPlant> {
    let engine = RapierPlant::new(&scara(), None, opts).unwrap();
    let prismatic = engine.prismatic_joints();
    DrivenPlant::new(engine, &opts.drive, opts.control_period, &prismatic).unwrap()
}

/// A torque sequence that varies every period, within the limits (2 and 1 N·m).
fn torque(k: usize) -> [f64; 2] {
    let t = k as f64 * 1e-3;
    [
        1.5 * (7.0 * t).sin() + 0.3 * (31.0 * t).cos(),
        0.6 * (11.0 * t).cos() - 0.2 * (3.0 * t).sin(),
    ]
}

const Q0: [f64; 2] = [0.2, 1.4];

#[test]
fn the_delay_shifts_the_applied_torque_by_exactly_k_periods() {
    for k in [1usize, 2, 5] {
        let mut opts = frictionless();
        opts.drive.delay_periods = k;
        let mut late = driven(opts);
        let mut now = driven(frictionless());
        late.reset(&Q0, &[0.0, 0.0]).unwrap();
        now.reset(&Q0, &[0.0, 0.0]).unwrap();
        // `now` gets the same commands k periods later (zeros first): the same plant exactly.
        let mut worst = 0.0f64;
        for p in 0..600 {
            late.step(&torque(p));
            let shifted = if p >= k { torque(p - k) } else { [0.0; 2] };
            now.step(&shifted);
            assert_eq!(late.applied_torque(), now.applied_torque(), "period {p}");
            assert_eq!(late.commanded_torque(), &torque(p), "period {p}");
            for i in 0..2 {
                worst = worst.max((late.q()[i] - now.q()[i]).abs());
            }
        }
        assert_eq!(
            worst, 0.0,
            "delay {k}: trajectories differ by {worst:e} rad"
        );
    }
}

#[test]
fn encoder_positions_are_whole_counts_within_half_a_count() {
    for counts in [4096u64, 65536, 1 << 20] {
        let mut opts = frictionless();
        opts.drive.encoder_counts_per_rev = counts;
        let mut p = driven(opts);
        p.reset(&Q0, &[0.0, 0.0]).unwrap();
        let step = 2.0 * std::f64::consts::PI / counts as f64;
        let mut worst = 0.0f64;
        for k in 0..1000 {
            p.step(&torque(k));
            for i in 0..2 {
                let c = p.q()[i] / step;
                assert!(
                    (c - c.round()).abs() < 1e-6,
                    "{counts} counts: joint {i} at {c} counts"
                );
                worst = worst.max((p.q()[i] - p.inner().q()[i]).abs() / step);
            }
        }
        println!("{counts} counts/rev: largest quantisation error {worst:.4} counts");
        assert!(worst <= 0.5 + 1e-6, "{counts} counts: {worst} counts off");
        assert!(
            worst > 0.45,
            "{counts} counts: at most {worst} counts off: not quantised?"
        );
    }
}

/// A joint turning at a constant speed exactly (the sensors' input without any dynamics).
struct Spinner {
    names: Vec<String>,
    limits: Vec<f64>,
    speed: f64,
    t: f64,
    q: Vec<f64>,
    qd: Vec<f64>,
    zero: Vec<f64>,
}

impl Spinner {
    fn new(speed: f64) -> Self {
        Spinner {
            names: vec!["j".into()],
            limits: vec![1.0],
            speed,
            t: 0.0,
            q: vec![0.1],
            qd: vec![speed],
            zero: vec![0.0],
        }
    }
}

impl Plant for Spinner {
    fn dof(&self) -> usize {
        1
    }
    fn joint_names(&self) -> &[String] {
        &self.names
    }
    fn effort_limits(&self) -> &[f64] {
        &self.limits
    }
    fn reset(&mut self, q: &[f64], qd: &[f64]) -> Result<(), PlantError> {
        self.t = 0.0;
        self.q[0] = q[0];
        self.qd[0] = qd[0];
        Ok(())
    }
    fn step(&mut self, _tau: &[f64]) {
        self.t += 1e-3;
        self.q[0] = 0.1 + self.speed * self.t;
        self.qd[0] = self.speed;
    }
    fn time(&self) -> f64 {
        self.t
    }
    fn q(&self) -> &[f64] {
        &self.q
    }
    fn qd(&self) -> &[f64] {
        &self.qd
    }
    fn commanded_torque(&self) -> &[f64] {
        &self.zero
    }
    fn applied_torque(&self) -> &[f64] {
        &self.zero
    }
    fn tip_position(&self) -> [f64; 3] {
        [0.0; 3]
    }
    fn link_poses(&self, out: &mut Vec<([f64; 3], [f64; 4])>) {
        out.clear();
    }
}

#[test]
fn differenced_and_filtered_velocity_of_a_constant_speed_joint_converges_to_the_speed() {
    let speed = 2.345; // rad/s: 1.53 counts per period at 4096 counts/rev and 1 kHz
    let counts = 4096u64;
    let lsb = 2.0 * std::f64::consts::PI / counts as f64 / 1e-3; // rad/s per count per period
                                                                 // Unfiltered: each difference is a whole number of counts per period, and they average
                                                                 // to the speed (the sum telescopes).
    let mut opts = DriveOptions::default();
    opts.encoder_counts_per_rev = counts;
    let mut raw = DrivenPlant::new(Spinner::new(speed), &opts, 1e-3, &[false]).unwrap();
    raw.reset(&[0.1], &[speed]).unwrap();
    let mut sum = 0.0;
    for _ in 0..2000 {
        raw.step(&[0.0]);
        let v = raw.qd()[0] / lsb;
        assert!((v - v.round()).abs() < 1e-6, "{v} counts per period");
        sum += raw.qd()[0];
    }
    let mean = sum / 2000.0;
    println!("unfiltered: mean {mean:.6} rad/s for {speed} rad/s");
    assert!((mean - speed).abs() < lsb / 2000.0 * 1.01, "mean {mean}");
    // Filtered at 20 Hz (time constant 8 ms): within a fraction of a count per period after
    // 0.5 s, and its mean over the last second is the speed.
    opts.velocity_filter_hz = 20.0;
    let mut f = DrivenPlant::new(Spinner::new(speed), &opts, 1e-3, &[false]).unwrap();
    f.reset(&[0.1], &[0.0]).unwrap();
    let (mut worst, mut sum) = (0.0f64, 0.0);
    for k in 0..1500 {
        f.step(&[0.0]);
        if k >= 500 {
            worst = worst.max((f.qd()[0] - speed).abs());
            sum += f.qd()[0];
        }
    }
    let mean = sum / 1000.0;
    println!(
        "filtered 20 Hz: ripple {worst:.4} rad/s ({:.3} counts/period), mean {mean:.6} rad/s",
        worst / lsb
    );
    // Measured: ripple 0.065 counts per period, mean 2.6e-5 off.
    assert!(worst < 0.08 * lsb, "ripple {worst} rad/s");
    assert!((mean - speed).abs() < 1e-4 * speed, "mean {mean}");
    // Without an encoder the filter sees the exact speed: it converges as e^{−2π f t}.
    let mut opts = DriveOptions::default();
    opts.velocity_filter_hz = 20.0;
    let mut exact = DrivenPlant::new(Spinner::new(speed), &opts, 1e-3, &[false]).unwrap();
    exact.reset(&[0.1], &[0.0]).unwrap();
    for k in 1..=100 {
        exact.step(&[0.0]);
        let want = speed * (1.0 - (-2.0 * std::f64::consts::PI * 20.0 * k as f64 * 1e-3).exp());
        assert!(
            (exact.qd()[0] - want).abs() < 1e-12,
            "period {k}: {} vs {want}",
            exact.qd()[0]
        );
    }
}

#[test]
fn the_actuator_lag_follows_its_step_response_in_the_plant() {
    let f = 40.0;
    let mut opts = frictionless();
    opts.drive.actuator_bandwidth_hz = f;
    let mut p = driven(opts);
    p.reset(&Q0, &[0.0, 0.0]).unwrap();
    let (a, t) = (2.0 * std::f64::consts::PI * f, 1e-3);
    let mut worst = 0.0f64;
    for k in 0..100 {
        p.step(&[1.0, -0.5]);
        let s = 1.0 - (-a * k as f64 * t).exp() * (1.0 - (-a * t).exp()) / (a * t);
        worst = worst
            .max((p.applied_torque()[0] - s).abs())
            .max((p.applied_torque()[1] + 0.5 * s).abs());
    }
    assert!(
        worst < 1e-12,
        "applied torque off the closed form by {worst:e}"
    );
    // A command beyond the limit: the lag approaches the limit, never passes it.
    let mut p = driven(opts);
    p.reset(&Q0, &[0.0, 0.0]).unwrap();
    for _ in 0..200 {
        p.step(&[5.0, -5.0]);
        assert!(p.applied_torque()[0] <= 2.0 && p.applied_torque()[1] >= -1.0);
    }
    assert!(p.applied_torque()[0] > 2.0 * (1.0 - 1e-12));
}

#[test]
fn the_slew_rate_limits_the_applied_torque() {
    let mut opts = frictionless();
    opts.drive.torque_slew_rate = 50.0; // N·m/s: 0.05 N·m per period
    let mut p = driven(opts);
    p.reset(&Q0, &[0.0, 0.0]).unwrap();
    let mut prev = [0.0; 2];
    for k in 0..300 {
        let cmd = if k < 150 { [2.0, -1.0] } else { [-2.0, 1.0] };
        p.step(&cmd);
        for i in 0..2 {
            let d = p.applied_torque()[i] - prev[i];
            assert!(d.abs() <= 0.05 + 1e-12, "period {k} joint {i}: Δτ = {d}");
            prev[i] = p.applied_torque()[i];
        }
    }
    // 2 N·m reached after 40 periods, then −2 N·m 80 periods after the reversal.
    assert_eq!(prev, [-2.0, 1.0]);
}

#[test]
fn a_joint_driven_into_its_stop_stops_there() {
    // Joint 2 (stops at ±2.9 rad) pushed up with 0.5 N·m from 2.5 rad, no friction.
    let mut p = RapierPlant::new(&scara(), None, frictionless()).unwrap();
    p.reset(&[0.0, 2.5], &[0.0, 0.0]).unwrap();
    let mut first = None;
    let mut beyond = 0.0f64;
    for k in 0..2000 {
        p.step(&[0.0, 0.5]);
        if p.q()[1] >= 2.9 && first.is_none() {
            first = Some((k + 1) as f64 * 1e-3);
        }
        if first.is_some() {
            beyond = beyond.max(p.q()[1] - 2.9);
        }
    }
    let first = first.expect("joint 2 reaches its stop");
    println!(
        "joint 2 at its stop from t = {first:.3} s; at most {beyond:.2e} rad beyond it; at 2 s: q2 = {:.6} rad, q̇2 = {:.2e} rad/s",
        p.q()[1],
        p.qd()[1]
    );
    // Measured: 3.3e-7 rad past it at most, q2 = 2.900000, q̇2 = 2.3e-3 rad/s at 2 s.
    assert!(
        beyond < 4e-7,
        "joint 2 went {beyond} rad past its stop (measured 3.34e-7)"
    );
    assert!((p.q()[1] - 2.9).abs() < 1e-5, "q2 = {}", p.q()[1]);
    assert!(p.qd()[1].abs() < 5e-3, "q̇2 = {}", p.qd()[1]);
    // With the trip on, the plant reports the stop, the joint and the time.
    let mut opts = frictionless();
    opts.hard_stop_fault = true;
    let mut p = RapierPlant::new(&scara(), None, opts).unwrap();
    p.reset(&[0.0, 2.5], &[0.0, 0.0]).unwrap();
    let mut at = None;
    for k in 0..2000 {
        p.step(&[0.0, 0.5]);
        if p.fault().is_some() {
            at = Some((k + 1) as f64 * 1e-3);
            break;
        }
    }
    let msg = p.fault().unwrap().to_string();
    println!("{msg}");
    assert_eq!(at, Some(first));
    assert!(
        msg.contains("joint2")
            && msg.contains("upper stop")
            && msg.contains(&format!("{first:.3}")),
        "{msg}"
    );
}

#[test]
fn an_overspeed_trips_the_plant() {
    let text = std::fs::read_to_string(repo("models/scara.urdf"))
        .unwrap()
        .replace("velocity=\"30.0\"", "velocity=\"2.0\"");
    let src = UrdfSource::from_str(&text, "slow.urdf").unwrap();
    let mut opts = frictionless();
    opts.overspeed_fault = true;
    let mut p = RapierPlant::new(&src, None, opts).unwrap();
    p.reset(&Q0, &[0.0, 0.0]).unwrap();
    let mut fast = None;
    for k in 0..1000 {
        p.step(&[2.0, 0.0]);
        if let Some(msg) = p.fault() {
            fast = Some((k, msg.to_string(), p.qd().to_vec()));
            break;
        }
    }
    let (k, msg, qd) = fast.expect("the arm passes 2 rad/s");
    println!("period {k}: {msg}");
    assert!(qd.iter().any(|v| v.abs() > 2.0), "{qd:?}");
    assert!(
        msg.contains("limit velocity") && msg.contains("2 rad/s"),
        "{msg}"
    );
}

#[test]
fn a_payload_event_at_zero_is_the_payload_option() {
    let mut with = frictionless();
    with.payload_kg = 0.4;
    let mut picked = frictionless();
    picked.events = PlantEvents::new(&[PlantEvent {
        time: 0.0,
        kind: EventKind::Payload { kg: 0.4 },
    }])
    .unwrap();
    let mut dropped = with;
    dropped.events = PlantEvents::new(&[PlantEvent {
        time: 0.0,
        kind: EventKind::Payload { kg: 0.0 },
    }])
    .unwrap();
    let run = |o: PlantOptions| {
        let mut p = RapierPlant::new(&scara(), None, o).unwrap();
        p.reset(&Q0, &[0.0, 0.0]).unwrap();
        (0..500)
            .map(|k| {
                p.step(&torque(k));
                p.q().to_vec()
            })
            .collect::<Vec<_>>()
    };
    let (a, b) = (run(with), run(picked));
    let (c, d) = (run(dropped), run(frictionless()));
    let dev = |x: &[Vec<f64>], y: &[Vec<f64>]| {
        x.iter()
            .zip(y)
            .flat_map(|(u, v)| u.iter().zip(v).map(|(p, q)| (p - q).abs()))
            .fold(0.0f64, f64::max)
    };
    let (picked_dev, dropped_dev, payload_effect) = (dev(&a, &b), dev(&c, &d), dev(&a, &d));
    println!("picked up at 0 vs option: {picked_dev:e} rad; dropped at 0 vs none: {dropped_dev:e} rad; the payload itself: {payload_effect:.3e} rad");
    assert!(
        payload_effect > 1e-2,
        "the payload changes nothing: {payload_effect}"
    );
    assert!(picked_dev < 1e-5, "picked up at 0 differs by {picked_dev}");
    assert!(dropped_dev < 1e-5, "dropped at 0 differs by {dropped_dev}");
}

#[test]
fn a_push_at_the_tip_delivers_its_impulse_through_the_jacobian() {
    // From rest, torque-free and frictionless, a short push F for d gives
    // q̇ ≈ M⁻¹ J2ᵀ F d (the arm barely moves meanwhile).
    let src = scara();
    let chain = Chain::from_urdf(&src, None).unwrap();
    let (force, d) = ([3.0, -4.0, 0.0], 0.005);
    let mut opts = frictionless();
    opts.events = PlantEvents::new(&[PlantEvent {
        time: 0.01,
        kind: EventKind::Push { force, duration: d },
    }])
    .unwrap();
    let mut p = RapierPlant::new(&src, None, opts).unwrap();
    p.reset(&Q0, &[0.0, 0.0]).unwrap();
    for _ in 0..10 {
        p.step(&[0.0, 0.0]);
    }
    // (At rest to the engine's f32 round-off.)
    assert!(
        p.qd().iter().all(|v| v.abs() < 1e-5),
        "moved before the push: {:?}",
        p.qd()
    );
    for _ in 0..5 {
        p.step(&[0.0, 0.0]);
    }
    let mut data = ModelData::new(&chain);
    data.update(&chain, &Q0, &[0.0, 0.0]);
    kinematics::tip_and_jacobian(&chain, &mut data, &Q0);
    let f = nalgebra::Vector3::from(force);
    let gen = data.jacobian.transpose() * f * d;
    let want = data.mass.clone().lu().solve(&gen).unwrap();
    let mut worst = 0.0f64;
    for i in 0..2 {
        worst = worst.max((p.qd()[i] - want[i]).abs() / want.amax());
    }
    println!(
        "after the push: q̇ = {:?}, M⁻¹ J2ᵀ F d = {:?}: {:.2} % apart",
        p.qd(),
        want.as_slice(),
        worst * 100.0
    );
    // Measured 0.051 %: the arm moves a little during the 5 ms.
    assert!(
        worst < 0.0006,
        "{:.4} % from the impulse (measured 0.051 %)",
        worst * 100.0
    );
    // And it stops: the velocity stays (no torque, no friction) after the pulse.
    let before = p.qd().to_vec();
    p.step(&[0.0, 0.0]);
    assert!((p.qd()[0] - before[0]).abs() < 0.05 * before[0].abs().max(1e-3));
}

fn pathtrack(args: &[&str]) -> (Option<i32>, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_pathtrack"))
        .args(args)
        .current_dir(repo(""))
        .output()
        .unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn bad_drive_keys_get_one_line_naming_the_field_and_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let base = std::fs::read_to_string(repo("scenarios/paper_nominal.toml"))
        .unwrap()
        .replace(
            "\"../models/scara.urdf\"",
            &format!("\"{}\"", repo("models/scara.urdf").display()),
        );
    let cases: &[(&str, &str, &[&str])] = &[
        ("delay_periods = -1", "", &["plant.delay_periods", "-1"]),
        ("delay_periods = 1.5", "", &["plant.delay_periods", "1.5"]),
        (
            "actuator_bandwidth_hz = nan",
            "",
            &["plant.actuator_bandwidth_hz", "NaN"],
        ),
        (
            "encoder_counts_per_rev = 2",
            "",
            &["plant.encoder_counts_per_rev", "2"],
        ),
        (
            "velocity_filter_hz = -3.0",
            "",
            &["plant.velocity_filter_hz", "-3"],
        ),
        (
            "torque_slew_rate = inf",
            "",
            &["plant.torque_slew_rate", "inf"],
        ),
        (
            "",
            "[[plant.events]]\ntime = 0.5\nforce = [5.0, 0.0]\nduration = 0.02\n",
            &["plant.events[0].force", "3 finite numbers"],
        ),
        (
            "",
            "[[plant.events]]\ntime = 0.5\nforce = [5.0, 0.0, 0.0]\n",
            &["plant.events[0].duration", "needs a duration"],
        ),
        (
            "",
            "[[plant.events]]\ntime = -0.5\npayload_kg = 0.2\n",
            &["plant.events[0].time", "-0.5"],
        ),
        (
            "",
            "[montecarlo]\nruns = 4\ndelay_periods = [0, -2]\n",
            &["montecarlo.delay_periods[1]", "-2"],
        ),
        (
            "",
            "[montecarlo]\nruns = 4\nencoder_counts_per_rev = [4096.5, 65536]\n",
            &["montecarlo.encoder_counts_per_rev[0]", "4096.5"],
        ),
    ];
    for (i, (key, tail, words)) in cases.iter().enumerate() {
        let text = base.replace("[plant]", &format!("[plant]\n{key}")) + "\n" + tail;
        let file = dir.path().join(format!("bad_{i}.toml"));
        std::fs::write(&file, text).unwrap();
        let f = file.to_string_lossy().into_owned();
        let (code, _, err) = pathtrack(&["run", &f, "--no-record"]);
        assert_eq!(code, Some(2), "case {key}{tail}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "case {key}{tail}: {err}");
        assert!(err.contains(&format!("bad_{i}.toml")), "{err}");
        for w in *words {
            assert!(err.contains(w), "case {key}{tail}: '{w}' not in {err}");
        }
    }
    // A sweep value gets the same rule as a single value.
    let f = dir.path().join("bad_0.toml");
    let good = base.clone();
    std::fs::write(&f, good).unwrap();
    let f = f.to_string_lossy().into_owned();
    let (code, _, err) = pathtrack(&["sweep", &f, "--set", "plant.delay_periods=0,-1"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("plant.delay_periods") && err.contains("-1"),
        "{err}"
    );
}

mod study {
    use crate::common::repo;
    use pathtrack::bench::{prepare, run_scenario};
    use pathtrack::scenario::{DriveRanges, Scenario};
    use pathtrack::sim::Status;
    use pathtrack::study::{run_montecarlo, run_sweep, worst_case, Axis, StudyFile, SweepGrid};

    fn error(study: &StudyFile, values: [f64; 2], controller: &str) -> (f64, Status) {
        let p = study.points.iter().find(|p| p.values == values).unwrap();
        let m = p.runs.iter().find(|m| m.controller == controller).unwrap();
        (m.max_normal_error_m, m.status)
    }

    #[test]
    fn the_drive_study_shows_each_controller_degrading() {
        let base = Scenario::load(repo("scenarios/drive_effects.toml")).unwrap();
        let doc: toml::Table = toml::from_str(&base.text).unwrap();
        let grid = SweepGrid {
            axes: vec![
                Axis::parse("plant.delay_periods=0,1,2", &doc).unwrap(),
                Axis::parse("plant.encoder_counts_per_rev=0,4096,1048576", &doc).unwrap(),
            ],
        };
        let study = run_sweep(&base, &grid, None, &|| ()).unwrap();
        // The ideal point is the paper's friction case, to the bit.
        let friction =
            run_scenario(&Scenario::load(repo("scenarios/paper_friction.toml")).unwrap()).unwrap();
        let ideal = study
            .points
            .iter()
            .find(|p| p.values == [0.0, 0.0])
            .unwrap();
        for (a, b) in ideal.runs.iter().zip(&friction.runs) {
            assert_eq!(
                a.max_normal_error_m.to_bits(),
                b.max_normal_error_m.to_bits()
            );
            assert_eq!(a.periods, b.periods);
        }
        let at = |d: f64, c: f64| error(&study, [d, c], "arai-tachi");
        let ct = |d: f64, c: f64| error(&study, [d, c], "computed-torque");
        // Measured (mm): arai-tachi 0.459 / 0.541 / 0.676 at delay 0 / 1 / 2; 2^20 counts 0.493;
        // 2^12 counts: stalled at 5.68.
        let (d0, d1, d2) = (at(0.0, 0.0).0, at(1.0, 0.0).0, at(2.0, 0.0).0);
        println!("arai-tachi: delay 0/1/2: {d0:.4e} {d1:.4e} {d2:.4e} m");
        assert!(d0 < d1 && d1 < d2, "{d0} {d1} {d2}");
        assert!((d2 - 0.6759e-3).abs() < 0.02e-3, "{d2}");
        let fine = at(0.0, 1048576.0).0;
        assert!(
            fine > d0 && fine < 1.15 * d0,
            "2^20 counts: {fine} vs ideal {d0}"
        );
        let coarse = at(0.0, 4096.0);
        assert!(coarse.0 > 10.0 * d0, "2^12 counts: {:?}", coarse);
        assert_eq!(coarse.1, Status::Stalled, "2^12 counts: {:?}", coarse);
        // The conventional method is the worse one at every point.
        for d in [0.0, 1.0, 2.0] {
            for c in [0.0, 4096.0, 1048576.0] {
                assert!(ct(d, c).0 > 5.0 * at(d, c).0, "delay {d}, {c} counts");
            }
        }
        // Seeded and deterministic: the same study again is the same document.
        let again = run_sweep(&base, &grid, None, &|| ()).unwrap();
        assert_eq!(study.to_json().unwrap(), again.to_json().unwrap());
    }

    #[test]
    fn monte_carlo_draws_whole_delays_and_counts_and_replays_them() {
        let s = Scenario::load(repo("scenarios/drive_effects.toml")).unwrap();
        let prep = prepare(&s).unwrap();
        let d = pathtrack::study::Distributions {
            runs: 6,
            seed: 11,
            drive: Box::new(DriveRanges {
                delay_periods: Some([0.0, 2.0]),
                encoder_counts_per_rev: Some([65536.0, 1048576.0]),
                actuator_bandwidth_hz: Some([200.0, 400.0]),
                ..Default::default()
            }),
            ..Default::default()
        };
        let study = run_montecarlo(&prep, &d, None, &|| ()).unwrap();
        let mut delays = Vec::new();
        for p in &study.points {
            let dr = p.sample.unwrap().drive;
            let (k, c, f) = (
                dr.delay_periods.unwrap(),
                dr.encoder_counts_per_rev.unwrap(),
                dr.actuator_bandwidth_hz.unwrap(),
            );
            assert!(k.fract() == 0.0 && (0.0..=2.0).contains(&k), "{k}");
            assert!(
                c.fract() == 0.0 && (65536.0..=1048576.0).contains(&c),
                "{c}"
            );
            assert!((200.0..=400.0).contains(&f), "{f}");
            delays.push(k);
        }
        assert!(delays.iter().any(|k| *k != delays[0]), "{delays:?}");
        // The worst run, replayed from its scenario file, gives the same metrics.
        let text = worst_case(&study, "arai-tachi").unwrap().unwrap();
        let file = repo("scenarios/worst_drive_tmp.toml");
        let replay = Scenario::from_str(&text, &file, &repo("scenarios"), &[]).unwrap();
        let r = run_scenario(&replay).unwrap();
        let worst = study.summary.controllers[0].worst.as_ref().unwrap();
        let p = study
            .points
            .iter()
            .find(|p| p.index == worst.index)
            .unwrap();
        assert_eq!(
            r.runs[0].max_normal_error_m.to_bits(),
            p.runs[0].max_normal_error_m.to_bits()
        );
    }
}

#[test]
fn a_run_that_reaches_a_hard_stop_ends_fault_naming_the_joint_and_time() {
    use pathtrack::bench::{prepare, run_scenario};
    use pathtrack::scenario::Scenario;
    use pathtrack::sim::Status;
    // The friction lap's plan keeps joint 1 within [q1min, q1max] (the planner rejects a path
    // outside the limits). A copy of the arm whose joint 1 stops 0.02 rad outside that range:
    // computed torque leaves the circle by centimetres (joint 1 from q1min − 0.055 to q1max +
    // 0.035 rad) and runs into the upper stop at t = 0.382 s (measured); arai-tachi and
    // time-scaling stay within 1e-3 rad of the plan, unchanged.
    let friction = Scenario::load(repo("scenarios/paper_friction.toml")).unwrap();
    let prep = prepare(&friction).unwrap();
    let q1 = prep.plan.theta.iter().map(|t| t[0]);
    let (lo, hi) = (
        q1.clone().fold(f64::MAX, f64::min) - 0.02,
        q1.fold(f64::MIN, f64::max) + 0.02,
    );
    let dir = tempfile::tempdir().unwrap();
    let urdf = std::fs::read_to_string(repo("models/scara.urdf"))
        .unwrap()
        .replace(
            "lower=\"-3.14159265\" upper=\"3.14159265\"",
            &format!("lower=\"{lo}\" upper=\"{hi}\""),
        );
    let urdf_file = dir.path().join("short.urdf");
    std::fs::write(&urdf_file, urdf).unwrap();
    let text = std::fs::read_to_string(repo("scenarios/paper_friction.toml"))
        .unwrap()
        .replace(
            "\"../models/scara.urdf\"",
            &format!("\"{}\"", urdf_file.display()),
        );
    let run = |text: &str| {
        let s = Scenario::from_str(text, &dir.path().join("s.toml"), dir.path(), &[]).unwrap();
        run_scenario(&s).unwrap()
    };
    let held = run(&text);
    let tripped = run(&text.replace("[plant]", "[plant]\nhard_stop_fault = true"));
    for (h, t) in held.runs.iter().zip(&tripped.runs) {
        println!(
            "{}: without the trip {} ({:.2} mm); with it: {}: {}",
            h.controller,
            h.status.as_str(),
            h.max_normal_error_m * 1e3,
            t.status.as_str(),
            t.reason
        );
    }
    let (h, t) = (&held.runs[1], &tripped.runs[1]);
    assert_eq!(t.status, Status::Fault, "{}", t.reason);
    assert!(
        t.reason.contains("joint1 hit its upper stop") && t.reason.contains(" at t = 0.382 s"),
        "{}",
        t.reason
    );
    assert_ne!(h.status, Status::Fault, "{}", h.reason);
    // The others never reach a stop: the trip changes nothing for them (arai-tachi completes;
    // time-scaling stops 0.34 mm short of the end under friction, stalled, with or without it).
    assert_eq!(
        tripped.runs[0].status,
        Status::Completed,
        "{}",
        tripped.runs[0].reason
    );
    for c in [0, 2] {
        assert_ne!(
            tripped.runs[c].status,
            Status::Fault,
            "{}",
            tripped.runs[c].reason
        );
        assert_eq!(tripped.runs[c], held.runs[c]);
    }
}

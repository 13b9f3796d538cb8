//! The Rapier plant against the analytic model: same open-loop torques, same trajectories,
//! with the difference shrinking at the first order of the engine's symplectic-Euler substeps;
//! joint friction, saturation and resets as the URDF says.

use crate::common::repo;
use pathtrack::model::{kinematics, rnea, Chain, ModelData, UrdfSource};
use pathtrack::plant::{AnalyticPlant, Friction, Plant, PlantOptions, RapierPlant};

/// A bounded joint trajectory for the reference arm and the torque that drives the analytic
/// model along it, sampled at the start of each 1 ms period (held constant within it). The
/// torques vary over the whole of the limits' range but stay within them.
fn open_loop_torque(chain: &Chain, t: f64) -> Vec<f64> {
    let mut d = ModelData::new(chain);
    let (a1, w1, a2, w2) = (0.4, 3.0, 0.3, 5.0);
    let q = [
        0.2 + a1 * (1.0 - (w1 * t).cos()),
        1.4 + a2 * (1.0 - (w2 * t).cos()) - 0.3 * (2.5 * t).sin(),
    ];
    let qd = [
        a1 * w1 * (w1 * t).sin(),
        a2 * w2 * (w2 * t).sin() - 0.75 * (2.5 * t).cos(),
    ];
    let qdd = [
        a1 * w1 * w1 * (w1 * t).cos(),
        a2 * w2 * w2 * (w2 * t).cos() + 1.875 * (2.5 * t).sin(),
    ];
    kinematics::forward_kinematics(chain, &mut d, &q);
    rnea::inverse_dynamics(chain, &mut d, &qd, &qdd, true);
    d.tau.iter().copied().collect()
}

const Q0: [f64; 2] = [0.2, 1.4];
const QD0: [f64; 2] = [0.0, -0.75];
const SECONDS: f64 = 3.0;

struct Deviation {
    joint: f64,
    tip: f64,
}

fn deviation(
    src: &UrdfSource,
    chain: &Chain,
    reference: &[(Vec<f64>, [f64; 3])],
    opts: PlantOptions,
) -> Deviation {
    let mut plant = RapierPlant::new(src, None, opts).unwrap();
    plant.reset(&Q0, &QD0).unwrap();
    let mut dev = Deviation {
        joint: 0.0,
        tip: 0.0,
    };
    for (k, (q_ref, tip_ref)) in reference.iter().enumerate() {
        plant.step(&open_loop_torque(chain, k as f64 * 1e-3));
        for i in 0..2 {
            dev.joint = dev.joint.max((plant.q()[i] - q_ref[i]).abs());
        }
        let tip = plant.tip_position();
        let d = ((tip[0] - tip_ref[0]).powi(2)
            + (tip[1] - tip_ref[1]).powi(2)
            + (tip[2] - tip_ref[2]).powi(2))
        .sqrt();
        dev.tip = dev.tip.max(d);
    }
    dev
}

#[test]
fn plant_follows_the_analytic_model_and_converges_at_first_order() {
    let src = UrdfSource::load(repo("models/scara.urdf")).unwrap();
    let chain = Chain::from_urdf(&src, None).unwrap();
    // The profile uses the limits' range without exceeding them.
    let steps = (SECONDS / 1e-3) as usize;
    let mut peak = [0.0f64; 2];
    for k in 0..steps {
        let tau = open_loop_torque(&chain, k as f64 * 1e-3);
        for i in 0..2 {
            peak[i] = peak[i].max(tau[i].abs());
        }
    }
    assert!(
        peak[0] < 2.0 && peak[1] < 1.0 && peak[0] > 0.5 && peak[1] > 0.3,
        "torque peaks {peak:?}"
    );
    // Reference: RK4 on the analytic model, 10 substeps per period (its error is negligible).
    let mut reference = AnalyticPlant::new(chain.clone(), 1e-3, 10);
    reference.reset(&Q0, &QD0).unwrap();
    let traj: Vec<(Vec<f64>, [f64; 3])> = (0..steps)
        .map(|k| {
            reference.step(&open_loop_torque(&chain, k as f64 * 1e-3));
            (reference.q().to_vec(), reference.tip_position())
        })
        .collect();
    let mut devs = Vec::new();
    for substeps in [1, 2, 4, 8] {
        let mut opts = PlantOptions::default();
        opts.substeps = substeps;
        opts.friction = Friction::None;
        let d = deviation(&src, &chain, &traj, opts);
        println!(
            "engine step h = {:.3e} s: max joint deviation {:.3e} rad, max tip deviation {:.3e} m",
            1e-3 / substeps as f64,
            d.joint,
            d.tip
        );
        devs.push(d);
    }
    // First order: halving the engine step halves the deviation (a modelling error would not
    // shrink at all).
    for w in devs.windows(2) {
        let ratio = w[0].joint / w[1].joint;
        assert!((1.7..2.3).contains(&ratio), "joint deviation ratio {ratio}");
        let ratio = w[0].tip / w[1].tip;
        assert!((1.7..2.3).contains(&ratio), "tip deviation ratio {ratio}");
    }
    // At the default (1 ms steps, 8 substeps: h = 125 µs) the tip stays within 0.1 mm of the
    // model over 3 s of open-loop motion (measured 0.076 mm).
    assert!(devs[3].tip < 1e-4, "tip deviation {}", devs[3].tip);
}

#[test]
fn engine_mass_matrix_matches_the_model() {
    let src = UrdfSource::load(repo("models/scara.urdf")).unwrap();
    let chain = Chain::from_urdf(&src, None).unwrap();
    let mut plant = RapierPlant::new(&src, None, {
        let mut o = PlantOptions::default();
        o.friction = Friction::None;
        o
    })
    .unwrap();
    let mut data = ModelData::new(&chain);
    for q in [[0.0, 0.5], [0.7, 1.9], [-1.2, 2.5]] {
        plant.reset(&q, &[0.0, 0.0]).unwrap();
        plant.step(&[0.0, 0.0]);
        data.update(&chain, plant.q(), &[0.0, 0.0]);
        let inv = data.mass.clone().try_inverse().unwrap();
        let engine = plant.engine_inverse_mass_matrix();
        for r in 0..2 {
            for c in 0..2 {
                let rel = (engine[r][c] - inv[(r, c)]).abs() / inv.amax();
                assert!(
                    rel < 1e-4,
                    "M⁻¹[{r}{c}] engine {} model {} at {q:?}",
                    engine[r][c],
                    inv[(r, c)]
                );
            }
        }
    }
}

#[test]
fn rotated_inertial_frames_and_prismatic_joints_are_restored_in_the_engine() {
    // The general test chain has rotated <inertial> frames (which rapier3d-urdf alone ignores),
    // a tilted axis, a prismatic joint and gravity: the plant at rest under the model's gravity
    // torque must stay at rest, and a short open-loop motion must follow the model.
    let src = UrdfSource::load(repo("tests/fixtures/general_chain.urdf")).unwrap();
    let chain = Chain::from_urdf(&src, None).unwrap();
    let q0 = [0.3, -0.4, 0.05];
    let mut data = ModelData::new(&chain);
    data.update(&chain, &q0, &[0.0; 3]);
    let hold: Vec<f64> = data.bias.iter().copied().collect();
    let mut opts = PlantOptions::default();
    opts.friction = Friction::None;
    let mut plant = RapierPlant::new(&src, None, opts).unwrap();
    plant.reset(&q0, &[0.0; 3]).unwrap();
    for _ in 0..200 {
        plant.step(&hold);
    }
    for i in 0..3 {
        assert!(
            (plant.q()[i] - q0[i]).abs() < 2e-4,
            "joint {i} drifted to {} under the gravity torque",
            plant.q()[i]
        );
    }
    // Zero torque: it falls, like the model.
    let mut reference = AnalyticPlant::new(chain.clone(), 1e-3, 10);
    reference.reset(&q0, &[0.0; 3]).unwrap();
    plant.reset(&q0, &[0.0; 3]).unwrap();
    let tau = [0.5, -0.2, 0.0];
    for _ in 0..300 {
        plant.step(&tau);
        reference.step(&tau);
    }
    let moved = (0..3)
        .map(|i| (reference.q()[i] - q0[i]).abs())
        .fold(0.0, f64::max);
    let err = (0..3)
        .map(|i| (plant.q()[i] - reference.q()[i]).abs())
        .fold(0.0, f64::max);
    assert!(moved > 0.05, "the test motion is too small ({moved})");
    assert!(
        err < 0.02 * moved,
        "engine {:?} vs model {:?}",
        plant.q(),
        reference.q()
    );
}

#[test]
fn coulomb_friction_holds_a_joint_below_its_level() {
    let src = UrdfSource::load(repo("models/scara.urdf")).unwrap();
    let mut plant = RapierPlant::new(&src, None, PlantOptions::default()).unwrap();
    // Joint 1's Coulomb level is 0.2 N·m, joint 2's 0.1 N·m; below them nothing moves.
    plant.reset(&[0.3, 1.2], &[0.0, 0.0]).unwrap();
    for _ in 0..500 {
        plant.step(&[0.15, 0.0]);
    }
    assert!(
        (plant.q()[0] - 0.3).abs() < 1e-4 && (plant.q()[1] - 1.2).abs() < 1e-4,
        "moved to {:?}",
        plant.q()
    );
    // Above them it moves.
    plant.reset(&[0.3, 1.2], &[0.0, 0.0]).unwrap();
    for _ in 0..500 {
        plant.step(&[0.6, 0.0]);
    }
    assert!(
        (plant.q()[0] - 0.3).abs() > 0.01,
        "did not move: {:?}",
        plant.q()
    );
    // Without friction even a small torque moves it.
    let mut free = RapierPlant::new(&src, None, {
        let mut o = PlantOptions::default();
        o.friction = Friction::None;
        o
    })
    .unwrap();
    free.reset(&[0.3, 1.2], &[0.0, 0.0]).unwrap();
    for _ in 0..500 {
        free.step(&[0.15, 0.0]);
    }
    assert!((free.q()[0] - 0.3).abs() > 0.01);
}

#[test]
fn a_spinning_joint_decays_at_the_viscous_rate() {
    // θ̈ = −(d θ̇ + c sgn θ̇)/I  ⇒  θ̇(t) = (θ̇0 + c/d) e^(−d t / I) − c/d  while θ̇ > 0.
    let src = UrdfSource::load(repo("tests/fixtures/spinner.urdf")).unwrap();
    let inertia = 0.002 + 0.5 * 0.1 * 0.1;
    for scale in [1.0, 2.0] {
        let (d, c) = (0.05 * scale, 0.01 * scale);
        let mut plant = RapierPlant::new(&src, None, {
            let mut o = PlantOptions::default();
            o.friction = Friction::Urdf { scale };
            o
        })
        .unwrap();
        let w0 = 5.0;
        plant.reset(&[0.0], &[w0]).unwrap();
        let mut worst: f64 = 0.0;
        for k in 1..=100 {
            plant.step(&[0.0]);
            let t = k as f64 * 1e-3;
            let expected = (w0 + c / d) * (-d * t / inertia).exp() - c / d;
            worst = worst.max((plant.qd()[0] - expected).abs() / w0);
        }
        assert!(
            worst < 2e-3,
            "scale {scale}: velocity off the closed form by {worst} of θ̇0"
        );
    }
}

#[test]
fn torque_above_the_limit_is_applied_at_the_limit_and_reported() {
    let src = UrdfSource::load(repo("models/scara.urdf")).unwrap();
    let chain = Chain::from_urdf(&src, None).unwrap();
    let mut opts = PlantOptions::default();
    opts.friction = Friction::None;
    let mut plant = RapierPlant::new(&src, None, opts).unwrap();
    let mut at_limit = RapierPlant::new(&src, None, opts).unwrap();
    plant.reset(&[0.3, 1.2], &[0.0, 0.0]).unwrap();
    at_limit.reset(&[0.3, 1.2], &[0.0, 0.0]).unwrap();
    for _ in 0..100 {
        plant.step(&[5.0, -3.0]);
        at_limit.step(&[2.0, -1.0]);
    }
    assert_eq!(plant.commanded_torque(), &[5.0, -3.0]);
    assert_eq!(plant.applied_torque(), &[2.0, -1.0]);
    assert_eq!(plant.q(), at_limit.q(), "the clamped torque is what acts");
    assert_eq!(plant.effort_limits(), chain.effort_limits().as_slice());
    // Non-finite commands apply nothing.
    plant.step(&[f64::NAN, f64::INFINITY]);
    assert_eq!(plant.applied_torque(), &[0.0, 0.0]);
}

#[test]
fn reset_places_the_arm_and_runs_are_bit_identical() {
    let src = UrdfSource::load(repo("models/scara.urdf")).unwrap();
    let chain = Chain::from_urdf(&src, None).unwrap();
    let mut plant = RapierPlant::new(&src, None, PlantOptions::default()).unwrap();
    let run = |plant: &mut RapierPlant| {
        plant.reset(&[0.4, 1.1], &[0.5, -0.3]).unwrap();
        let q0 = plant.q().to_vec();
        let qd0 = plant.qd().to_vec();
        let mut tips = Vec::new();
        for k in 0..300 {
            plant.step(&open_loop_torque(&chain, k as f64 * 1e-3));
            tips.push(plant.tip_position());
        }
        (q0, qd0, tips, plant.q().to_vec())
    };
    let a = run(&mut plant);
    let b = run(&mut plant);
    assert!(
        (a.0[0] - 0.4).abs() < 1e-6 && (a.0[1] - 1.1).abs() < 1e-6,
        "{:?}",
        a.0
    );
    assert!(
        (a.1[0] - 0.5).abs() < 1e-6 && (a.1[1] + 0.3).abs() < 1e-6,
        "{:?}",
        a.1
    );
    assert_eq!(a.2, b.2);
    assert_eq!(a.3, b.3);
    // The tip from the engine's link pose agrees with the model's forward kinematics.
    let mut data = ModelData::new(&chain);
    kinematics::forward_kinematics(&chain, &mut data, &a.3);
    let tip = a.2.last().unwrap();
    assert!((data.tip.x - tip[0]).abs() < 1e-6 && (data.tip.y - tip[1]).abs() < 1e-6);
    // Bad resets are errors.
    assert!(plant.reset(&[0.0], &[0.0, 0.0]).is_err());
    assert!(plant.reset(&[f64::NAN, 0.0], &[0.0, 0.0]).is_err());
}

#[test]
fn payload_adds_inertia_only_in_the_plant() {
    let src = UrdfSource::load(repo("models/scara.urdf")).unwrap();
    let chain = Chain::from_urdf(&src, None).unwrap();
    let mut opts = PlantOptions::default();
    opts.friction = Friction::None;
    opts.payload_kg = 0.5;
    let mut plant = RapierPlant::new(&src, None, opts).unwrap();
    plant.reset(&[0.0, 1.0], &[0.0, 0.0]).unwrap();
    plant.step(&[0.0, 0.0]);
    // The model with a 0.5 kg point mass at the tip (plus the plant's 1 cm sphere inertia).
    let mut data = ModelData::new(&chain);
    data.update(&chain, plant.q(), &[0.0, 0.0]);
    let j = data.jacobian.clone();
    let extra = 0.4 * 0.5 * 0.01 * 0.01;
    let mut m = data.mass.clone() + j.transpose() * &j * 0.5;
    for r in 0..2 {
        for c in 0..2 {
            m[(r, c)] += extra;
        }
    }
    let inv = m.try_inverse().unwrap();
    let engine = plant.engine_inverse_mass_matrix();
    for r in 0..2 {
        for c in 0..2 {
            assert!(
                (engine[r][c] - inv[(r, c)]).abs() / inv.amax() < 1e-4,
                "{engine:?} vs {inv}"
            );
        }
    }
}

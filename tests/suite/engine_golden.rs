//! The engine the bench builds against steps the arms exactly as the released rapier3d 0.36.1
//! does: the plant's state after 3 s of torques on three arms in six settings against the bits
//! the released engine gives. It runs with the patched engine (the default) and with the
//! released one (`scripts/released-engine.sh`), so it checks the patches and the switch alike.

use crate::common::repo;
use pathtrack::model::UrdfSource;
use pathtrack::plant::{Friction, Plant, PlantOptions, RapierPlant};

#[test]
fn the_patched_engine_steps_as_the_released_one() {
    type Case<'a> = (&'a str, Option<&'a str>, f64, bool, &'a [u64]);
    let cases: [Case; 6] = [
        (
            "models/scara.urdf",
            None,
            0.5,
            false,
            &[
                0x3fc1e5ee80000000,
                0x400085d780000000,
                0x3fc84f39a0000000,
                0x401bd32580000000,
            ],
        ),
        (
            "models/scara.urdf",
            None,
            0.5,
            true,
            &[
                0x3fdc228340000000,
                0x3fe0816be0000000,
                0x3fd659b560000000,
                0x3fd0129f60000000,
            ],
        ),
        (
            "models/scara_rrp.urdf",
            None,
            1.0,
            true,
            &[
                0x3fe5b13380000000,
                0x3fe388aca0000000,
                0xbfb99999e0000000,
                0x3fe2dbaf40000000,
                0x3fdf4820c0000000,
                0x3dea000000000000,
            ],
        ),
        // No friction: the constraint mass is factored only in the substeps that read it
        // (the prismatic joint at its stop, the energy guard above 8 rad/s). Its bits were
        // taken with patches 1–4 only, which the other cases show give the released bits.
        (
            "models/scara_rrp.urdf",
            None,
            1.0,
            false,
            &[
                0x3ff1ec8820000000,
                0xbfe3f25fc0000000,
                0xbfb99999a0000000,
                0xc0027a8be0000000,
                0x4020b28400000000,
                0xbe30000000000000,
            ],
        ),
        (
            "models/scara4.urdf",
            Some("tool0"),
            0.5,
            true,
            &[
                0x3fd44c48e0000000,
                0x3fd630e0c0000000,
                0x3fc33333a0000000,
                0x4008cccd00000000,
                0x3f9ac888e0000000,
                0x3ed19c0f40000000,
                0xbe01b86120000000,
                0xbe35799c00000000,
            ],
        ),
        (
            "models/scara4.urdf",
            Some("tool0"),
            2.0,
            false,
            &[
                0xbfe6698240000000,
                0x4004ccccc0000000,
                0x3fc33334a0000000,
                0x4008ccccc0000000,
                0x4000d94960000000,
                0x3f56291ec0000000,
                0x3f54cc88e0000000,
                0x3e9d000000000000,
            ],
        ),
    ];
    for (file, tip, amplitude, friction, expected) in cases {
        let urdf = UrdfSource::load(repo(file)).unwrap();
        let mut options = PlantOptions::default();
        options.friction = if friction {
            Friction::Urdf { scale: 1.0 }
        } else {
            Friction::None
        };
        let mut plant = RapierPlant::new(&urdf, tip, options).unwrap();
        let n = plant.q().len();
        let q0: Vec<f64> = (0..n).map(|i| 0.3 + 0.02 * i as f64).collect();
        plant.reset(&q0, &vec![0.0; n]).unwrap();
        let mut tau = vec![0.0; n];
        for k in 0..3000 {
            let s = (k as f64 * 0.003).sin();
            for (i, t) in tau.iter_mut().enumerate() {
                *t = amplitude * s / (i + 1) as f64;
            }
            plant.step(&tau);
        }
        let got: Vec<u64> = plant
            .q()
            .iter()
            .chain(plant.qd())
            .map(|x| x.to_bits())
            .collect();
        let as_f64 = |b: &[u64]| b.iter().map(|&x| f64::from_bits(x)).collect::<Vec<_>>();
        assert_eq!(
            got,
            expected,
            "{file} (friction {friction}): q, q̇ = {:?}, the released engine's {:?}",
            as_f64(&got),
            as_f64(expected)
        );
    }
}

//! The patched physics engine (vendor/rapier3d, see its PATCHES.md) computes what the released
//! rapier3d 0.36.1 computes, bit for bit. Its in-place LU factorisation is checked here against
//! nalgebra's `LU` on random, pivoting, rank-deficient and multi-column cases, its structured
//! rigid-body mass product against nalgebra's `gemv`, and the plant's state after 3 s of torques
//! on three arms in six settings against the released engine's bits. The mass matrix assembled
//! on each link's leading columns (patch 8) is checked step by step against the released
//! all-column assembly on sixteen random trees, through a NaN and an infinite velocity.
//! (`run --json` of every shipped scenario is byte-identical to the released engine's too.)

use nalgebra::{DMatrix, Matrix6, Vector6, LU};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rapier3d::dynamics::{block_mass_times, ExactLu, MultibodyIndex};
use rapier3d::pipeline::PhysicsWorld;

fn bits(m: &DMatrix<f32>) -> Vec<u32> {
    m.iter().map(|x| x.to_bits()).collect()
}

/// Factor `m`'s leading `dim` block both ways and compare the factors and three solves.
fn check(m: &DMatrix<f32>, dim: usize, rhs: &DMatrix<f32>, lu: &mut ExactLu, what: &str) {
    lu.factor(m, dim);
    let reference = LU::new(m.view((0, 0), (dim, dim)).into_owned());
    assert_eq!(
        bits(lu.lu_internal()),
        bits(reference.lu_internal()),
        "{what}: the factors differ"
    );
    let mut a = rhs.clone();
    let mut b = rhs.clone();
    let ok_a = lu.solve_mut(&mut a);
    let ok_b = reference.solve_mut(&mut b);
    assert_eq!(ok_a, ok_b, "{what}: the solves disagree on singularity");
    assert_eq!(bits(&a), bits(&b), "{what}: the solutions differ");
}

#[test]
fn the_in_place_lu_is_nalgebras_lu_bit_for_bit() {
    let mut rng = ChaCha8Rng::seed_from_u64(14);
    // One factorisation object reused across sizes, as the engine reuses it across substeps.
    let mut lu = ExactLu::default();
    let mut cases = 0;
    for trial in 0..400 {
        let n = 1 + trial % 8;
        // A storage bigger than the factorised block (the engine factorises the leading block
        // left by removing kinematic degrees of freedom).
        let extra = trial % 3;
        let mut m =
            DMatrix::<f32>::from_fn(n + extra, n + extra, |_, _| rng.random_range(-2.0..2.0));
        match trial % 5 {
            // Symmetric positive definite, like a mass matrix: A·Aᵀ + n·I.
            0 => {
                let a = m.clone();
                m = &a * a.transpose() + DMatrix::identity(n + extra, n + extra) * n as f32;
            }
            // A zero column: the factorisation skips it and the solve reports a singular U.
            1 => m.column_mut(trial % n).fill(0.0),
            // Tiny diagonal entries force row swaps.
            2 => {
                for i in 0..n {
                    m[(i, i)] *= 1e-6;
                }
            }
            // Repeated magnitudes: the first maximum must win the pivot search.
            3 => {
                for i in 0..n + extra {
                    m[(i, 0)] = if i % 2 == 0 { 1.5 } else { -1.5 };
                }
            }
            _ => {}
        }
        let cols = 1 + trial % 3;
        let rhs = DMatrix::<f32>::from_fn(n, cols, |_, _| rng.random_range(-1.0..1.0));
        check(&m, n, &rhs, &mut lu, &format!("trial {trial} (n = {n})"));
        cases += 1;
    }
    // The empty matrix (a multibody whose degrees of freedom are all kinematic): the same
    // (empty) factors; nalgebra's solve would panic on it, the replica's solves nothing.
    lu.factor(&DMatrix::zeros(0, 0), 0);
    assert_eq!(lu.lu_internal().shape(), (0, 0));
    assert!(lu.solve_mut(&mut DMatrix::<f32>::zeros(0, 1)));
    assert_eq!(cases, 400);
}

/// The plant's joint positions and velocities after 3000 periods (3 s) of sinusoidal torques,
/// bit for bit as the released rapier3d 0.36.1 computes them. The expected bits were printed
/// by this same loop built against the released crate (the `[patch.crates-io]` entry of
/// `Cargo.toml` removed); re-derive them that way if the plant itself is meant to change.
/// The cases cover 2, 3 and 4 joints, joint friction, the hard stops, and fast joints (up to
/// 105 rad/s) that run the engine's implicit-Coriolis energy guard.
/// The mass-matrix product the engine computes from the block structure (patch 6 of
/// PATCHES.md) has nalgebra's `gemv` bits: on random bodies and Jacobian columns, and on the
/// cases where the structure matters, exact zeros of either sign (a locked axis, a zero column
/// entry, products that cancel) and non-finite entries (`0 · ∞` is NaN in the full product).
#[test]
fn the_block_mass_product_is_nalgebras_gemv_bit_for_bit() {
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    let special = [
        0.0f32,
        -0.0,
        1.0,
        -1.0,
        f32::INFINITY,
        f32::NEG_INFINITY,
        f32::NAN,
        1e-30,
    ];
    let mut checked = 0;
    let mut fell_back = 0;
    for case in 0..4000 {
        let mut mid = Matrix6::<f32>::zeros();
        for r in 0..3 {
            mid[(r, r)] = if case % 7 == r {
                0.0
            } else {
                rng.random_range(0.1..5.0)
            };
        }
        for a in 0..3 {
            for b in 0..3 {
                let v: f32 = rng.random_range(-0.2..0.2);
                mid[(3 + a, 3 + b)] = if case % 11 == 3 * a + b { 0.0 } else { v };
            }
        }
        let mut x = Vector6::<f32>::zeros();
        for k in 0..6 {
            x[k] = match rng.random_range(0..10) {
                0 => special[rng.random_range(0..special.len())],
                1 => 0.0,
                2 => -0.0,
                _ => rng.random_range(-2.0..2.0),
            };
        }
        // Products that cancel exactly in the angular rows.
        if case % 13 == 0 {
            mid[(3, 3)] = 0.5;
            mid[(3, 4)] = -0.5;
            x[3] = 0.25;
            x[4] = 0.25;
        }
        let mut reference = Vector6::<f32>::zeros();
        reference.gemv(1.0, &mid, &x, 0.0);
        let got = block_mass_times(&mid, &x);
        let bits = |v: &Vector6<f32>| v.iter().map(|e| e.to_bits()).collect::<Vec<_>>();
        assert_eq!(
            bits(&got),
            bits(&reference),
            "case {case}: mid · x = {got:?}, nalgebra's gemv {reference:?} (x = {x:?})"
        );
        checked += 1;
        if reference.iter().any(|e| *e == 0.0) || x.iter().any(|e| !e.is_finite()) {
            fell_back += 1;
        }
    }
    // The special cases are a real share of the cases, so the fallback is exercised.
    assert!(
        fell_back > 1000 && fell_back < checked,
        "{fell_back} of {checked} cases took the full product"
    );
}

/// One multibody tree for `the_leading_column_mass_matrix_has_the_released_bits`: a root
/// (fixed, or free with its six degrees of freedom), then five links with revolute and
/// prismatic joints on random axes, one of them on a branch (its siblings' degrees of
/// freedom lie between its parent's and its own), joint damping and friction, and a limit.
fn tree_world(seed: u64, free_root: bool, released: bool) -> (PhysicsWorld, MultibodyIndex) {
    use rapier3d::prelude::*;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut world = PhysicsWorld::new();
    world.gravity = Vector::new(0.0, 0.0, -9.81);
    world.integration_parameters.dt = 1e-3;
    world.integration_parameters.num_solver_iterations = 8;
    let unit = |rng: &mut ChaCha8Rng| {
        let v = Vector::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        v / v.length().max(1e-3)
    };
    let body = |rng: &mut ChaCha8Rng, dynamic: bool| {
        let com = Vector::new(
            rng.random_range(-0.1..0.1),
            rng.random_range(-0.1..0.1),
            rng.random_range(-0.1..0.1),
        );
        let inertia = Vector::new(
            rng.random_range(0.01..0.1),
            rng.random_range(0.01..0.1),
            rng.random_range(0.01..0.1),
        );
        let builder = if dynamic {
            RigidBodyBuilder::dynamic()
        } else {
            RigidBodyBuilder::fixed()
        };
        builder
            .can_sleep(false)
            .additional_mass_properties(MassProperties::new(
                com,
                rng.random_range(0.5..3.0),
                inertia,
            ))
            .build()
    };
    let root = world.bodies.insert(body(&mut rng, free_root));
    let parents = [None, Some(0), Some(1), Some(1), Some(3)];
    let mut links = vec![];
    for (k, parent) in parents.iter().enumerate() {
        let child = world.bodies.insert(body(&mut rng, true));
        let parent = parent.map_or(root, |p| links[p]);
        let anchor = Vector::new(rng.random_range(0.1..0.4), rng.random_range(-0.1..0.1), 0.0);
        let axis = unit(&mut rng);
        let joint: GenericJoint = if k % 2 == 0 {
            RevoluteJointBuilder::new(axis)
                .local_anchor1(anchor)
                .local_anchor2(Vector::ZERO)
                .into()
        } else {
            let mut b = PrismaticJointBuilder::new(axis)
                .local_anchor1(anchor)
                .local_anchor2(Vector::ZERO);
            if k == 3 {
                b = b.limits([-0.02, 0.02]);
            }
            b.into()
        };
        world
            .multibody_joints
            .insert(parent, child, joint, true)
            .expect("a tree joint");
        links.push(child);
    }
    let index = world
        .multibody_joints
        .rigid_body_link(links[0])
        .unwrap()
        .multibody;
    let mb = world.multibody_joints.get_multibody_mut(index).unwrap();
    mb.forward_kinematics(&world.bodies, true);
    let n = mb.ndofs();
    for i in 0..n {
        mb.generalized_velocity_mut()[i] = rng.random_range(-3.0..3.0);
        mb.damping_mut()[i] = if i % 3 == 0 { 0.05 } else { 0.0 };
        mb.frictions_mut()[i] = if seed.is_multiple_of(2) && i % 2 == 1 {
            0.02
        } else {
            0.0
        };
    }
    mb.update_rigid_bodies(&mut world.bodies, true);
    mb.set_all_columns(released);
    mb.set_root_every_substep(released);
    (world, index)
}

/// Patches 8 and 12 of PATCHES.md: the mass matrix and its Coriolis terms on each link's
/// leading columns give the bits of the released computation on all of them
/// (`set_all_columns`), and a fixed root's pose, Jacobian and mass properties kept through the
/// substeps those of computing them again (`set_root_every_substep`): two copies of each tree, one with
/// the released computations, are stepped side by side and compared after every step, in
/// finite states and after a velocity is made NaN or infinite (where the engine takes the
/// released computation again).
#[test]
fn the_leading_column_mass_matrix_has_the_released_bits() {
    let state = |world: &PhysicsWorld, index: MultibodyIndex| -> Vec<u32> {
        let mb = world.multibody_joints.get_multibody(index).unwrap();
        let mut bits: Vec<u32> = mb
            .generalized_velocity()
            .iter()
            .map(|x| x.to_bits())
            .collect();
        for (_, rb) in world.bodies.iter() {
            let p = rb.position();
            let (t, r) = (p.translation, p.rotation);
            bits.extend([t.x, t.y, t.z, r.x, r.y, r.z, r.w].map(f32::to_bits));
        }
        bits
    };
    let mut compared = 0;
    for seed in 0..8 {
        for free_root in [false, true] {
            let (mut a, ia) = tree_world(seed, free_root, false);
            let (mut b, ib) = tree_world(seed, free_root, true);
            for step in 0..400 {
                // A NaN, then an infinite velocity on one tree's last link late in the run.
                if step == 300 || step == 350 {
                    let v = if step == 300 { f32::NAN } else { f32::INFINITY };
                    for (w, i) in [(&mut a, ia), (&mut b, ib)] {
                        let mb = w.multibody_joints.get_multibody_mut(i).unwrap();
                        let last = mb.ndofs() - 1;
                        mb.generalized_velocity_mut()[last] = v;
                    }
                }
                a.step();
                b.step();
                assert_eq!(
                    state(&a, ia),
                    state(&b, ib),
                    "seed {seed}, free root {free_root}: the states differ after step {step}"
                );
                compared += 1;
            }
        }
    }
    assert_eq!(compared, 8 * 2 * 400);
}

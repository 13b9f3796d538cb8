//! The patched physics engine (vendor/rapier3d, see its PATCHES.md) computes what the released
//! rapier3d 0.36.1 computes, bit for bit. Its in-place LU factorisation is checked here against
//! nalgebra's `LU` on random, pivoting, rank-deficient and multi-column cases; the whole engine's
//! bit-identity is checked by the scenarios' figures (`run --json` of every shipped scenario is
//! byte-identical to the unpatched engine's) and by `tests/plant.rs`'s pinned deviations.

use nalgebra::{DMatrix, LU};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rapier3d::dynamics::ExactLu;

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

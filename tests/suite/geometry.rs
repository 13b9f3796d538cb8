//! The plant-side metric's fast distance (`PathGeometry::distance_near`, seeded by a segment
//! near the tip) gives the full search's value (`PathGeometry::distance`) to the bit, whatever
//! the hint: near the path, far from it, where laps overlap, and with a hint on the far side.

use std::sync::Arc;

use pathtrack::path::curve::{ArcLength, CubicSpline};
use pathtrack::path::{Circle, PathMap, TubeMap};
use pathtrack::sim::PathGeometry;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn check(path: &dyn PathMap, what: &str) {
    let geometry = PathGeometry::new(path, 0.2);
    let points = geometry.points();
    let segments = points.len() - 1;
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut segment = 0;
    let mut checked = 0;
    for i in 0..4000 {
        // A point near a random vertex, 0–50 mm off the path in x, y and z.
        let v = points[rng.random_range(0..points.len())];
        let reach = [1e-5, 1e-3, 5e-2][i % 3];
        let p = [
            v[0] + rng.random_range(-reach..reach),
            v[1] + rng.random_range(-reach..reach),
            v[2] + rng.random_range(-reach..reach),
        ];
        let full = geometry.distance(p);
        // The hint the loop gives (the progress search's segment), and an arbitrary one.
        geometry.progress(p, &mut segment);
        for hint in [segment, rng.random_range(0..segments)] {
            let near = geometry.distance_near(p, hint);
            assert_eq!(
                near.to_bits(),
                full.to_bits(),
                "{what}: at {p:?} with hint {hint}: {near} against the full search's {full}"
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 8000);
}

#[test]
fn the_seeded_distance_is_the_full_searchs() {
    // 1.5 laps: the second half-lap lies on the first.
    check(
        &Circle::new([0.3, 0.0], 0.1, 0.0, true, 1.5),
        "a circle of 1.5 laps",
    );
    let pts = [
        [0.35, 0.05],
        [0.42, 0.12],
        [0.38, 0.22],
        [0.27, 0.25],
        [0.2, 0.16],
        [0.24, 0.06],
    ];
    let spline = CubicSpline::new(&pts, true).unwrap();
    let tube = TubeMap::new(Arc::new(ArcLength::new(spline)), 1.0);
    check(&tube, "a closed spline");
}

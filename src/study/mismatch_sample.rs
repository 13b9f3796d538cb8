//! The drawn model mismatch of a Monte Carlo run (`[montecarlo.mismatch]`): one uniform per
//! ranged value from a generator of its own keyed by `(seed, run index)`, so that adding
//! mismatch ranges changes none of the other parameters a study draws, and any run can be
//! reproduced alone. The draws are kept by their scenario key
//! (`plant.mismatch.mass_scale.link2`, `plant.mismatch.com_offset_m.link2[0]`): the study file
//! carries them and the worst-case replay writes them in.

use indexmap::IndexMap;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::plant::{key_name, Mismatch, MismatchRanges};

/// Mixed into the study's seed for the mismatch generator ("mismatch" in ASCII).
const MISMATCH_SEED: u64 = 0x6d69_736d_6174_6368;

/// The drawn values of run `index`, in [`MismatchRanges::ranges`] order, by scenario key.
pub fn draw_mismatch(ranges: &MismatchRanges, seed: u64, index: usize) -> IndexMap<String, f64> {
    let mut out = IndexMap::new();
    let all = ranges.ranges();
    if all.is_empty() {
        return out;
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ MISMATCH_SEED);
    rng.set_stream(index as u64);
    for (kind, name, component, [lo, hi]) in all {
        let u: f64 = rng.random();
        out.insert(
            format!("plant.mismatch.{kind}.{}", key_name(name, component)),
            lo + (hi - lo) * u,
        );
    }
    out
}

/// `base` with the drawn values of [`draw_mismatch`] in place of its own.
pub fn with_draws(base: &Mismatch, draws: &IndexMap<String, f64>) -> Mismatch {
    let mut m = base.clone();
    for (key, v) in draws {
        let Some((kind, name, component)) = split_key(key) else {
            continue;
        };
        // Every key was made by `draw_mismatch` from a checked range: it sets.
        let _ = m.set(kind, name, component, *v);
    }
    m
}

/// `plant.mismatch.<kind>.<name>[i]` → `(kind, name, Some(i))`.
pub fn split_key(key: &str) -> Option<(&str, &str, Option<usize>)> {
    let rest = key.strip_prefix("plant.mismatch.")?;
    let (kind, name) = rest.split_once('.')?;
    match name.strip_suffix(']').and_then(|n| n.rsplit_once('[')) {
        Some((n, i)) => Some((kind, n, Some(i.parse().ok()?))),
        None => Some((kind, name, None)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_are_within_their_ranges_and_depend_on_seed_and_index_only() {
        let mut r = MismatchRanges::default();
        r.mass_scale.insert("link2".into(), [0.8, 1.2]);
        r.com_offset_m.insert(
            "link2".into(),
            [[-0.005, 0.005], [0.0, 0.0], [0.001, 0.002]],
        );
        let a = draw_mismatch(&r, 3, 5);
        assert_eq!(a, draw_mismatch(&r, 3, 5));
        assert_ne!(a, draw_mismatch(&r, 3, 6));
        let keys: Vec<&str> = a.keys().map(String::as_str).collect();
        assert_eq!(
            keys,
            [
                "plant.mismatch.mass_scale.link2",
                "plant.mismatch.com_offset_m.link2[0]",
                "plant.mismatch.com_offset_m.link2[1]",
                "plant.mismatch.com_offset_m.link2[2]"
            ]
        );
        let k = a["plant.mismatch.mass_scale.link2"];
        assert!((0.8..=1.2).contains(&k), "{k}");
        assert_eq!(a["plant.mismatch.com_offset_m.link2[1]"], 0.0);
        let m = with_draws(&Mismatch::default(), &a);
        assert_eq!(m.mass_scale["link2"], k);
        assert_eq!(m.com_offset_m["link2"][1], 0.0);
        assert_eq!(
            split_key("plant.mismatch.joint_origin_offset_m.joint2[0]"),
            Some(("joint_origin_offset_m", "joint2", Some(0)))
        );
    }
}

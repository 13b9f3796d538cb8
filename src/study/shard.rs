//! `--shard K/N`: a deterministic slice of a study, so a batch engine (a Slurm job array, a CI
//! matrix) can spread it over machines.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use super::StudyError;

/// Shard `k` of `n` (1-based): the study points with index `i` where `i % n == k − 1`.
///
/// Interleaving (rather than contiguous blocks) keeps the shards balanced when the cost of a
/// point grows along a sweep axis (e.g. high gains that stall until `max_time`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// 1 ≤ k ≤ n.
    pub k: usize,
    pub n: usize,
}

impl Shard {
    /// Whether point `i` belongs to this shard.
    pub fn contains(&self, i: usize) -> bool {
        i % self.n == self.k - 1
    }

    /// The indices of this shard among `0..total`, ascending.
    pub fn indices(&self, total: usize) -> Vec<usize> {
        (self.k - 1..total).step_by(self.n).collect()
    }
}

/// The indices of an optional shard among `0..total`.
pub fn shard_indices(shard: Option<Shard>, total: usize) -> Vec<usize> {
    shard.map_or_else(|| (0..total).collect(), |s| s.indices(total))
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.k, self.n)
    }
}

impl FromStr for Shard {
    type Err = StudyError;

    fn from_str(s: &str) -> Result<Self, StudyError> {
        let err = |message: String| StudyError::Shard {
            arg: s.to_string(),
            message,
        };
        let (k, n) = s
            .split_once('/')
            .ok_or_else(|| err("must be K/N, e.g. 1/4".into()))?;
        let parse = |v: &str, what: &str| {
            v.trim()
                .parse::<usize>()
                .map_err(|_| err(format!("{what} '{v}' is not a whole number")))
        };
        let (k, n) = (parse(k, "K")?, parse(n, "N")?);
        if n == 0 || n > 1_000_000 {
            return Err(err(format!("N = {n} must be between 1 and 1000000")));
        }
        if k == 0 || k > n {
            return Err(err(format!("K = {k} must be between 1 and N = {n}")));
        }
        Ok(Shard { k, n })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_the_indices() {
        let total = 23;
        let mut all: Vec<usize> = (1..=4)
            .flat_map(|k| Shard { k, n: 4 }.indices(total))
            .collect();
        all.sort();
        assert_eq!(all, (0..total).collect::<Vec<_>>());
        assert!(Shard { k: 2, n: 4 }.contains(5));
    }

    #[test]
    fn bad_shards_are_rejected() {
        for s in ["3/2", "0/2", "1/0", "a/2", "2", "1/2/3"] {
            assert!(s.parse::<Shard>().is_err(), "{s}");
        }
        assert_eq!("2/3".parse::<Shard>().unwrap(), Shard { k: 2, n: 3 });
    }
}

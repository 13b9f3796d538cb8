//! The value checks every section shares: a field's number is finite, positive, ≥ 0, a pair,
//! a `[min, max]` range; each error names the file, the field and the value.

use std::ops::RangeInclusive;
use std::path::Path;

use super::{Range, ScenarioError};

/// Whole numbers of an integer range checked one by one from each end (a larger range: its
/// middle is taken as valid where both these runs are, the rules of integer keys being
/// intervals with exceptions near their ends only, as `encoder_counts_per_rev`'s 1–3).
pub const DRAWS_CHECKED_PER_END: u64 = 100_000;

/// That every value a uniform `[min, max]` range of a Monte Carlo study can draw passes
/// `valid` (the rule of a single value of the key), so that no run gets a value the scenario
/// refuses: a real range at its ends (the rules of real keys are intervals), an integer range
/// (which draws each whole number of `[min, max]`) at each whole number, up to
/// [`DRAWS_CHECKED_PER_END`] from each end. The error names a value the range can draw and
/// why it is refused. Reusable for any key: give its single-value rule.
pub fn every_draw_valid(
    range: Range,
    integer: bool,
    valid: impl Fn(f64) -> Result<(), String>,
) -> Result<(), String> {
    let [lo, hi] = range;
    let refused = |v: f64| {
        valid(v)
            .map_err(|why| format!("[{lo}, {hi}] can draw {v}, which a single run refuses: {why}"))
    };
    refused(lo)?;
    refused(hi)?;
    if integer && hi > lo {
        let (a, b) = (lo.ceil(), hi.floor());
        let count = (b - a) as u64;
        let steps = count.min(2 * DRAWS_CHECKED_PER_END);
        for k in 0..=steps {
            let v = if k <= steps / 2 || count <= 2 * DRAWS_CHECKED_PER_END {
                a + k as f64
            } else {
                b - (steps - k) as f64
            };
            refused(v)?;
        }
    }
    Ok(())
}

/// The file a section is read from, for its errors.
pub(super) struct Check<'a> {
    pub file: &'a Path,
}

impl Check<'_> {
    pub fn err(&self, field: &str, message: impl Into<String>) -> ScenarioError {
        ScenarioError::new(self.file, field, message)
    }
    pub fn finite(&self, field: &str, v: f64) -> Result<f64, ScenarioError> {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(self.err(field, format!("{v} is not a finite number")))
        }
    }
    pub fn positive(&self, field: &str, v: f64) -> Result<f64, ScenarioError> {
        self.finite(field, v)?;
        if v > 0.0 {
            Ok(v)
        } else {
            Err(self.err(field, format!("{v} must be > 0")))
        }
    }
    pub fn non_negative(&self, field: &str, v: f64) -> Result<f64, ScenarioError> {
        self.finite(field, v)?;
        if v >= 0.0 {
            Ok(v)
        } else {
            Err(self.err(field, format!("{v} must be ≥ 0")))
        }
    }
    /// A number that must be in `[0, i64::MAX]` (a TOML integer): a seed.
    pub fn seed(&self, field: &str, v: Option<i64>) -> Result<u64, ScenarioError> {
        match v {
            Some(s) if s < 0 => Err(self.err(field, format!("{s} must be ≥ 0"))),
            Some(s) => Ok(s as u64),
            None => Ok(0),
        }
    }
    /// A whole number in `range` (a count the planner, the plant or a study bounds).
    pub fn count(
        &self,
        field: &str,
        v: i128,
        range: &RangeInclusive<usize>,
    ) -> Result<usize, ScenarioError> {
        let (lo, hi) = (*range.start(), *range.end());
        if (lo as i128..=hi as i128).contains(&v) {
            Ok(v as usize)
        } else {
            Err(self.err(field, format!("{v} must be between {lo} and {hi}")))
        }
    }
    pub fn pair(&self, field: &str, v: &[f64]) -> Result<[f64; 2], ScenarioError> {
        if v.len() != 2 {
            return Err(self.err(field, format!("{v:?} must have 2 numbers")));
        }
        for (i, x) in v.iter().enumerate() {
            self.finite(&format!("{field}[{i}]"), *x)?;
        }
        Ok([v[0], v[1]])
    }
    /// A required pair.
    pub fn need_pair(&self, field: &str, v: &Option<Vec<f64>>) -> Result<[f64; 2], ScenarioError> {
        let v = v.as_deref().ok_or_else(|| self.err(field, "is required"))?;
        self.pair(field, v)
    }
    pub fn range(&self, field: &str, v: &Option<Vec<f64>>) -> Result<Option<Range>, ScenarioError> {
        let Some(v) = v else { return Ok(None) };
        let r = self.pair(field, v)?;
        if r[0] > r[1] {
            return Err(self.err(field, format!("{v:?}: min must not exceed max")));
        }
        Ok(Some(r))
    }
    /// A range that must not go below 0.
    pub fn nonneg_range(
        &self,
        field: &str,
        v: &Option<Vec<f64>>,
    ) -> Result<Option<Range>, ScenarioError> {
        let r = self.range(field, v)?;
        if let Some(r) = r {
            if r[0] < 0.0 {
                return Err(self.err(field, format!("{r:?} must not go below 0")));
            }
        }
        Ok(r)
    }
}

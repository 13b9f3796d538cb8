//! Errors of studies: bad sweep axes, shards, run counts, shard files that do not fit
//! together, and files that could not be written.

use std::path::PathBuf;

use crate::scenario::ScenarioError;

/// A study that cannot run, merge or be written.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// The scenario (or one combination of overrides) is invalid.
    #[error("{0}")]
    Scenario(#[from] ScenarioError),
    /// A `--set KEY=V1,V2,..` axis that does not parse or names no scenario key.
    #[error("--set {arg}: {message}")]
    Axis { arg: String, message: String },
    /// A `--shard K/N` that is not `1 ≤ K ≤ N`.
    #[error("--shard {arg}: {message}")]
    Shard { arg: String, message: String },
    /// A run count out of range, or another bad study option.
    #[error("{option}: {message}")]
    Option {
        option: &'static str,
        message: String,
    },
    /// Shard files that are not slices of one study, or do not cover it.
    #[error("merge: {file}: {message}")]
    Merge { file: String, message: String },
    /// A study file that cannot be read or parsed.
    #[error("{}: {message}", path.display())]
    Read { path: PathBuf, message: String },
    /// An output (JSON, CSV, report, plot) that cannot be written.
    #[error("{}: cannot write: {message}", path.display())]
    Write { path: PathBuf, message: String },
}

impl StudyError {
    /// Whether the error is the user's input (exit code 2) rather than an internal failure.
    pub fn is_bad_input(&self) -> bool {
        !matches!(self, StudyError::Write { .. })
    }

    pub(crate) fn write(path: impl Into<PathBuf>, e: impl std::fmt::Display) -> Self {
        StudyError::Write {
            path: path.into(),
            message: e.to_string(),
        }
    }
}

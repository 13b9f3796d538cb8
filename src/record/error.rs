//! Errors of the recorders. Every variant names the file (or the viewer) it concerns.

use std::path::PathBuf;

/// Why a recording could not be written.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    #[error("cannot create the recording directory {dir}: {source}")]
    CreateDir {
        dir: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot create {file}: {source}")]
    Create {
        file: PathBuf,
        source: std::io::Error,
    },
    #[error("writing {file}: {source}")]
    Io {
        file: PathBuf,
        source: std::io::Error,
    },
    #[error("writing {file}: {source}{}", causes(source))]
    Mcap {
        file: PathBuf,
        source: mcap::McapError,
    },
    #[error("encoding a message for {file}: {source}")]
    Json {
        file: PathBuf,
        source: serde_json::Error,
    },
    #[error("writing {file}: {message}")]
    Rerun { file: PathBuf, message: String },
    #[error(
        "cannot start a Rerun viewer: {message}\n\
         (install the matching viewer with `pip install rerun-sdk=={version}`, which puts \
         `rerun` on PATH)"
    )]
    Spawn {
        message: String,
        version: &'static str,
    },
    /// Both files failed: every error, one per line.
    #[error("{}", .0.iter().map(|e| e.to_string()).collect::<Vec<_>>().join("\n"))]
    Several(Vec<RecordError>),
    #[error("the Foxglove schema {name} is unavailable: {message}")]
    Schema { name: String, message: String },
}

impl RecordError {
    pub(crate) fn mcap(file: &std::path::Path, source: mcap::McapError) -> Self {
        RecordError::Mcap {
            file: file.to_path_buf(),
            source,
        }
    }
    pub(crate) fn rerun(file: &std::path::Path, e: impl std::fmt::Display) -> Self {
        RecordError::Rerun {
            file: file.to_path_buf(),
            message: e.to_string(),
        }
    }
}

/// The causes of an error (its `source` chain) as `: cause: cause`, so that e.g. "File too
/// large" under the MCAP writer's "I/O error" reaches the message.
fn causes(e: &dyn std::error::Error) -> String {
    let mut out = String::new();
    let mut cur = e.source();
    while let Some(c) = cur {
        out.push_str(": ");
        out.push_str(&c.to_string());
        cur = c.source();
    }
    out
}

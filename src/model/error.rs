//! Errors of the URDF → chain conversion.

use std::path::PathBuf;

/// Everything that can be wrong with a robot description, each naming what is wrong.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    /// The file could not be read.
    #[error("{file}: cannot read URDF: {source}")]
    Io {
        file: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The file could not be read as text within the size limit (or is not a file).
    #[error("{file}: {message}")]
    Read { file: PathBuf, message: String },
    /// The XML does not parse as URDF.
    #[error("{file}: malformed URDF: {message}")]
    Parse { file: PathBuf, message: String },
    /// A structural or numerical problem with a named element.
    #[error("{file}: {element}: {message}")]
    Invalid {
        file: PathBuf,
        /// The element at fault, e.g. `joint 'joint1' <axis xyz>`.
        element: String,
        message: String,
    },
}

impl ModelError {
    pub(crate) fn invalid(
        file: &std::path::Path,
        element: impl Into<String>,
        message: impl Into<String>,
    ) -> Self {
        ModelError::Invalid {
            file: file.to_path_buf(),
            element: element.into(),
            message: message.into(),
        }
    }
}

//! Errors of the plant.

use std::path::PathBuf;

/// Why a plant could not be built or reset.
#[derive(Debug, thiserror::Error)]
pub enum PlantError {
    #[error(transparent)]
    Model(#[from] crate::model::ModelError),
    #[error("{file}: the physics engine could not load the URDF: {message}")]
    Engine { file: PathBuf, message: String },
    #[error("plant option {field} = {value}: {reason}")]
    Option {
        field: &'static str,
        value: String,
        reason: String,
    },
    #[error("reset state has {got} values, the arm has {dof} joints")]
    StateSize { got: usize, dof: usize },
    #[error("reset state is not finite: {0:?}")]
    NotFinite(Vec<f64>),
}

//! Errors of path maps.

/// A task point where a path map has no inverse.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PathError {
    #[error("the point ({x:.6}, {y:.6}) is at the centre of the path map, where s is undefined")]
    AtCentre { x: f64, y: f64 },
    #[error("the point is not finite")]
    NotFinite,
}

//! Errors of path maps.

/// A task point where a path map has no inverse.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PathError {
    #[error("the point ({x:.6}, {y:.6}) is at the centre of the path map, where s is undefined")]
    AtCentre { x: f64, y: f64 },
    #[error("the point is not finite")]
    NotFinite,
    #[error("the point is {offset:.6} m off the path at s = {s:.6}, outside the tube of radius 1/κ = {radius:.6} m where path coordinates are defined")]
    OutsideTube { s: f64, offset: f64, radius: f64 },
    #[error("no foot of the normal found on the path near s = {s:.6}")]
    NoFoot { s: f64 },
}

//! The closed loop, disturbances, metrics and run status.

mod closed_loop;
mod geometry;
mod metrics;

pub use closed_loop::{simulate, Disturbances, SimConfig};
pub use geometry::PathGeometry;
pub use metrics::{Metrics, Status};

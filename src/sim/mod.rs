//! The closed loop, disturbances, metrics and run status.

mod closed_loop;
mod geometry;
mod metrics;
mod output;

pub use closed_loop::{simulate, Disturbances, SimConfig};
pub use geometry::PathGeometry;
pub use metrics::{Metrics, Status};
pub use output::{NullRecorder, Recorder, ScenarioInfo, ScenarioResult, StepRecord};

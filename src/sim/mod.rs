//! The closed loop, disturbances, metrics (and their percentile over runs) and run status.

mod closed_loop;
mod geometry;
mod metrics;
mod output;

pub use closed_loop::{simulate, Disturbances, SimConfig, SimInput};
pub use geometry::PathGeometry;
pub use metrics::{percentile, Metrics, Status};
pub use output::{NullRecorder, Recorder, ScenarioInfo, ScenarioResult, StepRecord};

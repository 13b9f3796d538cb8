//! The closed loop, disturbances, metrics (and their percentile over runs) and run status.

mod closed_loop;
mod geometry;
mod metrics;
pub(crate) mod output;

pub use closed_loop::{simulate, Disturbances, SimConfig, SimInput};
pub use geometry::PathGeometry;
pub use metrics::{percentile, Metrics, Status};
pub use output::ScenarioResult;
// The recorder trait and its record types are public at `crate::record` (their one path); the
// loop names them here.
pub(crate) use output::{NullRecorder, Recorder, ScenarioInfo, StepRecord};

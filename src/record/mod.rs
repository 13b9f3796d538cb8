//! Recording of runs: the loop's output port ([`Recorder`], fed by [`crate::sim::simulate`]
//! with a [`StepRecord`] every control period) and its writers, so both formats get the same
//! data.
//!
//! [`FileRecorder`] fans every call out to an [`McapRecorder`] (`<scenario>.mcap`, JSON
//! messages with JSON schemas for Foxglove and MCAP tools) and a [`RerunRecorder`]
//! (`<scenario>.rrd` with a blueprint, or a live viewer). `docs/recordings.md` lists the
//! channels and entities.

pub(crate) mod atomic_file;
mod error;
mod file_recorder;
pub(crate) mod foxglove_json;
pub(crate) mod foxglove_schema;
mod mcap_writer;
pub(crate) mod messages;
mod rerun;
pub(crate) mod visuals;

pub use self::rerun::RerunRecorder;
pub(crate) use atomic_file::{write_file, AtomicFile};
pub use error::RecordError;
pub use file_recorder::{FileRecorder, RecordOptions};
pub use mcap_writer::McapRecorder;

pub use crate::sim::output::{NullRecorder, Recorder, ScenarioInfo, StepRecord};

/// The colour of the `index`-th controller of a scenario (RGBA in [0, 1]), the same in both
/// formats.
pub(crate) fn controller_colour(index: usize) -> [f32; 4] {
    const PALETTE: [[f32; 4]; 6] = [
        [0.12, 0.47, 0.71, 1.0], // blue
        [0.84, 0.15, 0.16, 1.0], // red
        [0.17, 0.63, 0.17, 1.0], // green
        [0.58, 0.40, 0.74, 1.0], // purple
        [0.55, 0.34, 0.29, 1.0], // brown
        [0.09, 0.75, 0.81, 1.0], // cyan
    ];
    PALETTE[index % PALETTE.len()]
}

/// Simulated time in integer nanoseconds (negative or non-finite times give 0).
pub(crate) fn nanos(t: f64) -> u64 {
    if t.is_finite() && t > 0.0 {
        (t * 1e9).round() as u64
    } else {
        0
    }
}

//! Evidence at scale: gain sweeps and seeded Monte Carlo studies of a scenario, run in
//! parallel (rayon), summarised (percentiles per controller, counts per status, the worst
//! run), reported (Markdown and SVG), and sliced into shards that a batch engine runs on
//! several machines and `merge` puts back together.
//!
//! The data flow: a scenario and a design ([`SweepGrid`] or [`Distributions`]) → points
//! (one per combination or run, each with one run per controller) → [`StudyFile`] (points in
//! index order and their [`Summary`]) → tables and [`write_report`].
//!
//! Determinism: a Monte Carlo run's parameters depend on `(seed, index)` only
//! ([`Sample::draw`]), each run is a fresh plant on one thread, and results are collected by
//! index, so a study gives the same bytes in any thread count and from any set of shards.

mod axis;
mod check;
mod error;
mod mismatch_sample;
mod plot;
mod report;
mod runner;
mod sample;
mod shard;
mod study_file;
mod summary;
pub(crate) mod table;
mod worst_case;

pub use axis::{Axis, SweepGrid};
pub use check::check_prepared;
pub use error::StudyError;
pub use report::write_report;
pub use runner::{run_montecarlo, run_sweep, sweep_scenarios, Progress};
pub use sample::{Distributions, DriveSample, Sample};
pub use shard::Shard;
pub use study_file::{scenario_hash, Design, Point, StudyFile, BENCH_VERSION, FORMAT};
pub use summary::{ControllerSummary, MetricStats, StatusCounts, Summary, Worst};
pub use worst_case::worst_case;

// The command line's and the report's helpers.
pub(crate) use axis::{parse_values, toml_number};
pub(crate) use check::{check_recorded, check_study, Checked};
pub(crate) use plot::{figure_svg, palette, Figure, Layer};
pub(crate) use runner::run_count;
pub(crate) use shard::shard_indices;

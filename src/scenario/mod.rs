//! TOML scenarios: raw serde structs that mirror the file (`raw.rs`), converted into validated
//! types one section at a time, each section's module the one owner of its rules: `robot`,
//! `path`, `plan`, `plant` (with `drive_keys`: the drive, sensor, trip and event keys), `sim`,
//! `initial`, `disturbance`, `controllers`, `expect`, `montecarlo`; `overrides` applies dotted
//! keys to the document first, and `scenario` puts the sections together. Unknown keys and bad
//! values are errors naming the file and the field.

mod check;
mod controllers;
mod disturbance;
mod drive_keys;
mod error;
mod expect;
mod initial;
mod mismatch_keys;
mod montecarlo;
mod overrides;
mod path;
mod plan;
mod plant;
mod raw;
mod robot;
#[allow(clippy::module_inception)]
mod scenario;
mod sim;

pub(crate) use controllers::ControllerSpec;
pub use drive_keys::DriveRanges;
pub use error::ScenarioError;
pub use expect::{Bound, Expectation};
pub use montecarlo::{MonteCarloSpec, Range};
pub use path::PathSpec;
pub(crate) use scenario::MAX_NAME_BYTES;
pub use scenario::{Scenario, UrdfInput};
pub use sim::longest_run;

// The validation's limits and helpers the study and the command line share.
pub(crate) use expect::percentile_of;
pub(crate) use overrides::set_dotted;
pub(crate) use robot::valid_package_name;

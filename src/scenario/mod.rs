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
mod keys;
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
pub use keys::keys;
// The loader's limits, for the documented table (`cli::limits`).
pub(crate) use controllers::MAX_CONTROLLER_NAME_BYTES;
pub(crate) use montecarlo::MAX_MONTECARLO_RUNS;
pub use montecarlo::{MonteCarloSpec, Range};
pub use path::{PathSpec, YawSpec};
pub(crate) use path::{MAX_CURVE_POINTS, MAX_LAPS, MAX_POINTS_FILE, MIN_SEGMENT_M};
pub(crate) use scenario::MAX_NAME_BYTES;
pub use scenario::{Scenario, UrdfInput};
pub use sim::longest_run;
pub(crate) use sim::{MAX_CONTROL_PERIODS, MAX_PHYSICS_SUBSTEPS, MAX_TIME};

// The validation's limits and helpers the study and the command line share.
pub(crate) use expect::percentile_of;
pub(crate) use overrides::set_dotted;
pub(crate) use robot::valid_package_name;

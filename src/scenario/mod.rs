//! TOML scenarios: raw serde structs that mirror the file, converted into validated types.
//! Unknown keys and bad values are errors naming the file and the field.

mod drive_keys;
mod error;
mod raw;
#[allow(clippy::module_inception)]
mod scenario;

pub use drive_keys::DriveRanges;
pub use error::ScenarioError;
pub use scenario::{
    percentile_of, set_dotted, valid_package_name, Bound, ControllerSpec, Expectation,
    MonteCarloSpec, PathSpec, Range, Scenario, UrdfInput, MAX_CONTROL_PERIODS, MAX_MONTECARLO_RUNS,
    MAX_PHYSICS_SUBSTEPS,
};

//! The bench's test hook, for its own tests only (`tests/suite/broken_controllers.rs`):
//! substitute controllers (deliberately broken variants, [`crate::control::testing`]) for a
//! scenario's own. Hidden from the documentation and not part of the API; no scenario key and
//! no command reaches it.

pub use super::prepare::ControllerHook;
use super::Prepared;

/// Builds controllers through `hook` in place of the scenario's own (`None`: the scenario's),
/// in this scenario's runs and in the Monte Carlo runs of its study.
pub fn substitute(prep: &mut Prepared, hook: Option<ControllerHook>) {
    prep.substitute = hook;
}

//! The scenario runner and its bounds, at the edge beside `scenario` and `cli`: a validated
//! scenario prepared once ([`prepare`]: URDF → model, path, plan), its controllers run through
//! the closed loop on fresh plants ([`Prepared`]), and the run metrics held to the scenario's
//! `[expect]` bounds ([`check::evaluate`]).
//!
//! The bench depends downward only (model, path, plan, control, plant, sim, scenario). A study
//! is built on it: bounds that hold over Monte Carlo runs are checked by
//! [`crate::study::check_prepared`], which runs the study and calls [`check::evaluate`].

pub mod check;
mod prepare;
#[cfg(feature = "sabotage")]
#[doc(hidden)]
pub mod testing;

pub(crate) use prepare::{plant_and_model, PlantAndModel};
pub use prepare::{prepare, run_scenario, Prepared};

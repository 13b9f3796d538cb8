//! # pathtrack
//!
//! A test bench that puts robot path-tracking controllers in the loop with an independent
//! physics engine. The data flow reads like the folders:
//!
//! `model` (URDF → analytic chain) → `path` (path-coordinate maps) → `plan` (time-optimal
//! profile) → `control` (controllers) → `plant` (Rapier multibody) → `sim` (closed loop and
//! metrics) → `record` (MCAP and Rerun), with `scenario` (TOML input), `bench` (a scenario
//! prepared and run, and its `[expect]` bounds), `study` (sweeps and Monte Carlo on the bench)
//! and `cli` at the edges.
//!
//! Equations cited as "method §N" refer to `docs/method.md`.
//!
//! ## The bench as a library: bring your own controller
//!
//! Load a scenario, prepare it once ([`bench::prepare`]: URDF, path, plan), run any
//! [`control::Controller`] through the same closed loop, plant, metrics and recorders as the
//! built-in ones ([`bench::Prepared::run_controller`]), check the scenario's `[expect]` bounds
//! ([`bench::check::evaluate`]; [`study::check_prepared`] is `pathtrack check`, a Monte Carlo
//! study included), all as values. A controller sees the time, the measured joint state, its
//! own analytic model, the path and the plan — nothing of the plant (see the
//! [`control::Controller`] docs).
//!
//! ```
//! use pathtrack::bench::prepare;
//! use pathtrack::control::{AraiTachi, AraiTachiGains};
//! use pathtrack::record::NullRecorder;
//! use pathtrack::scenario::Scenario;
//!
//! let scenario = Scenario::load("scenarios/paper_friction.toml")?;
//! let prep = prepare(&scenario)?; // URDF → model, path, plan: once
//! let mine = AraiTachi::new("mine", &prep.context(), AraiTachiGains::from_omega(45.0, 20.0))?;
//! let m = prep.run_controller(Box::new(mine), &mut NullRecorder)?; // any Box<dyn Controller>
//! assert!(m.max_normal_error_m < 1e-3);
//! // The scenario's own controllers and bounds: `pathtrack check` as a call.
//! let outcomes = pathtrack::study::check_prepared(&prep, None)?;
//! assert!(outcomes.iter().all(|o| o.pass));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! To name a controller from scenario files (`kind = "my-kind"` with its own gain keys, in
//! `run`, `check`, `sweep`, `montecarlo`), implement [`control::ControllerKind`], register it
//! with [`control::register`] and call [`cli::main`] from your binary
//! (`examples/custom_controller.rs`). A controller in another process, in any language, is
//! `kind = "process"` ([`control::ProcessController`], `docs/controller-protocol.md`). More:
//! `docs/custom-controllers.md`; the user guide: `docs/guide/`.
//!
//! ## The public surface: where each thing is
//!
//! Every item has one public path. The modules a user of the bench reads:
//!
//! | Module | What a user finds there |
//! |---|---|
//! | [`scenario`] | [`scenario::Scenario`] (a TOML scenario, loaded and validated), its sections' types ([`scenario::PathSpec`], [`scenario::UrdfInput`], [`scenario::Expectation`], [`scenario::MonteCarloSpec`]), [`scenario::ScenarioError`], and the keys the loader accepts ([`scenario::keys`]) |
//! | [`bench`](mod@bench) | [`bench::prepare`] → [`bench::Prepared`] (model, path, plan: once), [`bench::Prepared::run_controller`], [`bench::run_scenario`], and [`bench::check`] (the `[expect]` bounds: [`bench::check::evaluate`], [`bench::check::check_run`]) |
//! | [`study`] | [`study::check_prepared`] (`pathtrack check` as a call), sweeps and Monte Carlo studies ([`study::run_sweep`], [`study::run_montecarlo`], [`study::StudyFile`]) |
//! | [`control`] | the [`control::Controller`] trait, its [`control::ControllerContext`] and [`control::Internals`]; the built-in controllers and their gains ([`control::AraiTachi`], [`control::AraiTachiRobust`], [`control::ComputedTorque`], [`control::TimeScaling`]); a kind of your own ([`control::ControllerKind`], [`control::register`]); a controller in another process ([`control::ProcessController`]) |
//! | [`model`], [`path`], [`plan`] | what a controller computes with: the analytic chain ([`model::Chain`], [`model::ModelData`] and the algorithms [`model::kinematics`], [`model::rnea`], [`model::crba`], [`model::ik`]), the path maps ([`path::PathMap`], [`path::PathDynamics`]) and the time-optimal plan ([`plan::Plan`], [`plan::plan`]) |
//! | [`sim`] | the closed loop ([`sim::simulate`], [`sim::SimConfig`]) and its results: [`sim::Metrics`], [`sim::Status`], [`sim::ScenarioResult`] |
//! | [`record`] | the [`record::Recorder`] trait and what it is given ([`record::StepRecord`], [`record::ScenarioInfo`]), [`record::NullRecorder`], and the file writers ([`record::FileRecorder`]: MCAP and Rerun) |
//! | [`plant`] | the physics side: [`plant::Plant`], [`plant::RapierPlant`], [`plant::AnalyticPlant`], [`plant::DrivenPlant`] and [`plant::PlantOptions`] |
//! | [`cli`] | [`cli::main`]: every `pathtrack` command, for a binary of your own; [`cli::limits`], the limits on one invocation's work |
//!
//! The option structs a user fills in ([`plant::PlantOptions`], [`plant::DriveOptions`],
//! [`sim::SimConfig`], [`sim::Disturbances`], [`record::RecordOptions`], the gains) are
//! `#[non_exhaustive]`: start from `Default::default()` (or the gains' `from_omega`) and set
//! fields, so that a new option does not break your code:
//!
//! ```
//! let mut options = pathtrack::plant::PlantOptions::default();
//! options.payload_kg = 0.2;
//! options.friction = pathtrack::plant::Friction::Urdf { scale: 1.5 };
//! let mut gains = pathtrack::control::AraiTachiGains::from_omega(60.0, 20.0);
//! gains.terminal_time = 0.1;
//! ```
//!
//! Everything else (the command line's parts, the report writers, the scenario file's raw
//! structs, the loop's and the writers' helpers) is private to the crate. The hidden
//! `control::testing` and `bench::testing` are the bench's own sabotage switches for its tests,
//! not part of the API: they exist only with the non-default `sabotage` feature, which the
//! bench's own test suite turns on (a dev-dependency of the package on itself); a build
//! without it has no fault branch in any controller.

pub mod bench;
pub mod cli;
pub mod control;
pub(crate) mod input;
pub(crate) mod interrupt;
pub mod model;
pub mod path;
pub mod plan;
pub mod plant;
pub mod record;
pub(crate) mod report;
pub mod scenario;
pub mod sim;
pub mod study;

/// Stopping the runs in progress from a front end that receives SIGINT itself (the Python
/// package, `python/`): not part of the documented surface.
#[doc(hidden)]
pub use interrupt::{clear_stop, request_stop};

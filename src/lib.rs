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
//! Equations cited as "method §N" refer to `shared/spec/method.md`.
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
//! `kind = "process"` ([`control::process`], `docs/controller-protocol.md`). More:
//! `docs/custom-controllers.md`.

pub mod bench;
pub mod cli;
pub mod control;
pub mod input;
pub mod interrupt;
pub mod model;
pub mod path;
pub mod plan;
pub mod plant;
pub mod record;
pub mod report;
pub mod scenario;
pub mod sim;
pub mod study;

//! # pathtrack
//!
//! A test bench that puts robot path-tracking controllers in the loop with an independent
//! physics engine. The data flow reads like the folders:
//!
//! `model` (URDF → analytic chain) → `path` (path-coordinate maps) → `plan` (time-optimal
//! profile) → `control` (controllers) → `plant` (Rapier multibody) → `sim` (closed loop and
//! metrics) → `record` (MCAP and Rerun), with `scenario` (TOML input) and `cli` at the edges.
//!
//! Equations cited as "method §N" refer to `shared/spec/method.md`.

pub mod bench;
pub mod check;
pub mod cli;
pub mod control;
pub mod input;
pub mod interrupt;
pub mod model;
pub mod path;
pub mod plan;
pub mod plant;
pub mod record;
pub mod scenario;
pub mod sim;
pub mod study;

//! The integration tests, one binary: every file beside this one is a module of it, so a change
//! to the bench links one test executable rather than one per file (issue 30).

mod common;
mod record_support;

mod broken_controllers;
mod check_scenarios;
mod ci_gate;
mod controllable;
mod custom_controllers;
mod docs_consistency;
mod drive;
mod engine_golden;
// Patch-only items of the engine (its LU, its mass product, its released-computation switches).
#[cfg(feature = "engine-patches")]
mod engine_patch;
mod gate;
mod geometry;
mod golden_figures;
mod identify;
mod layering;
mod locked_joints;
mod mismatch;
mod model;
mod model_errors;
mod no_alloc;
mod paper_claims;
mod paths;
mod plan;
mod plan_default;
mod plan_refine;
mod plant;
mod probe_faults;
mod probe_round3;
mod properties;
mod public_surface;
mod push;
mod real_arms;
mod record_arm;
mod record_failure;
mod record_mcap;
mod record_rrd;
mod record_three_joints;
mod repro_bad_input;
mod robust;
mod robust_untuned;
mod scara4;
mod scenario_errors;
mod study_cli;
mod study_montecarlo;
mod study_shard;
mod study_sweep;
mod trust_checks;

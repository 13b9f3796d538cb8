//! `[sim]`: the loop's settings, and the bound on the work of one run (control periods and
//! physics substeps). The longest control period is the plant's ([`MAX_CONTROL_PERIOD`]).

use super::check::Check;
use super::raw::RawSim;
use super::ScenarioError;
use crate::plant::{PlantOptions, MAX_CONTROL_PERIOD};
use crate::sim::SimConfig;

/// Most control periods one run may take (`sim.max_time / sim.control_period`): 2 million,
/// e.g. 600 s at 0.3 ms. Bounds the work and the recording of a run.
pub const MAX_CONTROL_PERIODS: u64 = 2_000_000;
/// Most physics substeps one run may take (`sim.max_time / plant.physics_dt ×
/// plant.substeps`): 50 million, e.g. 600 s at 0.1 ms with 8 substeps is 48 million.
pub const MAX_PHYSICS_SUBSTEPS: u64 = 50_000_000;

/// The longest run, s (`sim.max_time`).
pub(crate) const MAX_TIME: f64 = 600.0;

/// Reads `[sim]` (absent keys: the loop's defaults).
pub(super) fn read(c: &Check, raw: &RawSim) -> Result<SimConfig, ScenarioError> {
    let mut sim = SimConfig::default();
    if let Some(t) = raw.control_period {
        c.positive("sim.control_period", t)?;
        if t > MAX_CONTROL_PERIOD {
            return Err(c.err(
                "sim.control_period",
                format!("{t} s must be ≤ {MAX_CONTROL_PERIOD} s"),
            ));
        }
        sim.control_period = t;
    }
    if let Some(t) = raw.max_time {
        c.positive("sim.max_time", t)?;
        if t > MAX_TIME {
            return Err(c.err("sim.max_time", format!("{t} s must be ≤ {MAX_TIME} s")));
        }
        sim.max_time = t;
        sim.max_time_per_plan = 0.0;
    }
    if let Some(t) = raw.end_tolerance_m {
        c.positive("sim.end_tolerance_m", t)?;
        if t > 0.01 {
            return Err(c.err("sim.end_tolerance_m", format!("{t} m must be ≤ 0.01 m")));
        }
        sim.end_tolerance_m = t;
    }
    if let Some(t) = raw.settle_threshold_m {
        c.positive("sim.settle_threshold_m", t)?;
        if t > sim.diverge_distance_m {
            return Err(c.err(
                "sim.settle_threshold_m",
                format!(
                    "{t} m must be ≤ the divergence distance {} m",
                    sim.diverge_distance_m
                ),
            ));
        }
        sim.settle_threshold_m = t;
    }
    if let Some(t) = raw.tail_s {
        c.positive("sim.tail_s", t)?;
        if t > sim.max_time {
            return Err(c.err(
                "sim.tail_s",
                format!("{t} s must be ≤ sim.max_time = {} s", sim.max_time),
            ));
        }
        sim.tail_s = t;
    }
    Ok(sim)
}

/// The longest run the bounds on one run's work allow (`sim.max_time` at most 600 s, and
/// within the bounds of 2 million control periods and 50 million physics substeps), s.
pub fn longest_run(sim: &SimConfig, plant: &PlantOptions) -> f64 {
    MAX_TIME
        .min(MAX_CONTROL_PERIODS as f64 * sim.control_period)
        .min(MAX_PHYSICS_SUBSTEPS as f64 * plant.physics_dt / plant.substeps.max(1) as f64)
}

/// Bounded work: the number of control periods and of physics substeps of one run (checked
/// once both `[sim]` and `[plant]` are read).
pub(super) fn bound_work(
    c: &Check,
    sim: &SimConfig,
    plant: &PlantOptions,
) -> Result<(), ScenarioError> {
    let periods = sim.max_time / sim.control_period;
    if periods > MAX_CONTROL_PERIODS as f64 {
        return Err(c.err(
            "sim.control_period",
            format!(
                "{:?} s with sim.max_time = {:?} s is {periods:.3e} control periods, more than the limit of {MAX_CONTROL_PERIODS} per run",
                sim.control_period, sim.max_time
            ),
        ));
    }
    let substeps = sim.max_time / plant.physics_dt * plant.substeps as f64;
    if substeps > MAX_PHYSICS_SUBSTEPS as f64 {
        return Err(c.err(
            "plant.physics_dt",
            format!(
                "{:?} s with {} substeps and sim.max_time = {:?} s is {substeps:.3e} physics substeps, more than the limit of {MAX_PHYSICS_SUBSTEPS} per run",
                plant.physics_dt, plant.substeps, sim.max_time
            ),
        ));
    }
    Ok(())
}

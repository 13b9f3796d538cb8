//! `[montecarlo]`: the run count, the seed and the uniform ranges of a Monte Carlo study, and
//! the rules a study checks them by against the scenario they vary (also after `--runs` or a
//! spec built in code).

use std::ops::RangeInclusive;

use serde::{Deserialize, Serialize};

use super::check::Check;
use super::drive_keys::DriveRanges;
use super::raw::RawMonteCarlo;
use super::{Scenario, ScenarioError};
use crate::plant::{DriveOptions, Friction, DRIVE_KEYS, MAX_PAYLOAD_KG};

/// Most runs of a Monte Carlo study (`montecarlo.runs`): the one owner of the rule.
pub const MAX_MONTECARLO_RUNS: usize = 1_000_000;

/// Runs when `montecarlo.runs` is absent.
const DEFAULT_RUNS: usize = 100;

/// A uniform range `[min, max]` of a Monte Carlo parameter.
pub type Range = [f64; 2];

/// The distributions of a Monte Carlo study: uniform `[min, max]` ranges; an absent range
/// keeps the scenario's value.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct MonteCarloSpec {
    pub runs: usize,
    pub seed: u64,
    /// Scale of the URDF joint friction (1: as written).
    pub friction_scale: Option<Range>,
    /// Point mass at the tip the controllers do not know, kg.
    pub payload_kg: Option<Range>,
    /// Normal offset of the start point from the path (the radial one for a cylinder), m.
    pub normal_offset_m: Option<Range>,
    /// Std of the white noise on each commanded torque, N·m.
    pub torque_noise_std: Option<Range>,
    /// Std of the noise on the measured joint positions (rad) and velocities (rad/s).
    pub sensor_noise_q_std: Option<Range>,
    pub sensor_noise_qd_std: Option<Range>,
    /// Ranges of the drive and sensor options (`delay_periods`, ...).
    /// (Boxed: it is the larger part of the spec.)
    #[serde(flatten, default)]
    pub drive: Box<DriveRanges>,
    /// `[montecarlo.mismatch]`: ranges of the plant's named perturbations (checked against
    /// the plant before any run: `Prepared::check_mismatch_ranges`). (Boxed, like `drive`.)
    #[serde(default, skip_serializing_if = "no_mismatch_ranges")]
    pub mismatch: Box<crate::plant::MismatchRanges>,
}

/// Whether a spec has no `[montecarlo.mismatch]` range (its study file then has no key for it).
fn no_mismatch_ranges(m: &impl AsRef<crate::plant::MismatchRanges>) -> bool {
    m.as_ref().is_empty()
}

/// `montecarlo.runs`, of the file or the command line.
const RUNS: RangeInclusive<usize> = 1..=MAX_MONTECARLO_RUNS;

/// Reads `[montecarlo]`, if present: each range's own rules (both ends finite, min ≤ max, not
/// below 0 where the value cannot be, a drive key's ends valid values of it). What a range
/// must meet against the rest of the scenario is [`MonteCarloSpec::check`]'s.
pub(super) fn read(
    c: &Check,
    raw: Option<&RawMonteCarlo>,
) -> Result<Option<MonteCarloSpec>, ScenarioError> {
    let Some(mc) = raw else { return Ok(None) };
    Ok(Some(MonteCarloSpec {
        runs: match mc.runs {
            None => DEFAULT_RUNS,
            Some(r) => c.count("montecarlo.runs", r.into(), &RUNS)?,
        },
        seed: c.seed("montecarlo.seed", mc.seed)?,
        friction_scale: c.nonneg_range("montecarlo.friction_scale", &mc.friction_scale)?,
        payload_kg: c.nonneg_range("montecarlo.payload_kg", &mc.payload_kg)?,
        normal_offset_m: c.range("montecarlo.normal_offset_m", &mc.normal_offset_m)?,
        torque_noise_std: c.nonneg_range("montecarlo.torque_noise_std", &mc.torque_noise_std)?,
        sensor_noise_q_std: c
            .nonneg_range("montecarlo.sensor_noise_q_std", &mc.sensor_noise_q_std)?,
        sensor_noise_qd_std: c
            .nonneg_range("montecarlo.sensor_noise_qd_std", &mc.sensor_noise_qd_std)?,
        drive: Box::new(super::drive_keys::read_ranges(c.file, mc)?),
        mismatch: Box::new(super::mismatch_keys::read_ranges(c, mc)?),
    }))
}

impl MonteCarloSpec {
    /// Checks the spec against the scenario it varies: the whole range must be a valid
    /// scenario value, so no run fails for an input the file allowed. (A study checks it
    /// before any run, with the run count and seed of its command line.)
    pub fn check(&self, s: &Scenario) -> Result<(), ScenarioError> {
        let c = Check { file: &s.file };
        c.count("montecarlo.runs", self.runs as i128, &RUNS)?;
        for (key, integer) in DRIVE_KEYS {
            if let Some(r) = self.drive.get(key) {
                super::check::every_draw_valid(r, integer, |v| DriveOptions::check(key, v))
                    .map_err(|m| c.err(&format!("montecarlo.{key}"), m))?;
            }
        }
        if self.friction_scale.is_some() && s.plant.friction == Friction::None {
            return Err(c.err(
                "montecarlo.friction_scale",
                "varies nothing with plant.friction = \"none\"",
            ));
        }
        if let Some([_, hi]) = self.payload_kg {
            if hi > MAX_PAYLOAD_KG {
                return Err(c.err(
                    "montecarlo.payload_kg",
                    format!("{hi} kg must be ≤ {MAX_PAYLOAD_KG}"),
                ));
            }
        }
        if let Some([lo, hi]) = self.normal_offset_m {
            // A circle's low end; a curve's inward side may be either end.
            for v in [lo, hi] {
                let mut start = s.normal_offset.clone();
                if let Some(first) = start.first_mut() {
                    *first = v;
                }
                if super::initial::inside_out(&s.path, &start) {
                    return Err(c.err(
                        "montecarlo.normal_offset_m",
                        format!(
                            "[{lo}, {hi}] can draw {v}, which {}",
                            super::initial::inside_out_message(&s.path)
                        ),
                    ));
                }
            }
        }
        Ok(())
    }
}

//! `pathtrack sweep`: the cartesian product of scenario keys, every combination with every
//! controller, in parallel.

use std::path::PathBuf;

use clap::Args;

use super::study_out::{run_study, shard, OutputArgs, SliceArgs, MAX_STUDY_POINTS};
use super::CliError;
use crate::scenario::Scenario;
use crate::study::{run_count, run_sweep, Axis, SweepGrid};

/// Most combinations a sweep may have in all (before `--shard`), checked before anything is
/// allocated for them.
pub(crate) const MAX_SWEEP_COMBINATIONS: usize = 1_000_000_000;

#[derive(Args, Debug)]
pub(crate) struct SweepArgs {
    /// The scenario file.
    pub(crate) scenario: PathBuf,
    /// A numeric scenario key by its dotted path and its values, KEY=V1,V2,.. (repeat for the
    /// cartesian product). A `*` stands for every table at that level:
    /// `controller.*.omega=15,30,60` sets the ω of every controller.
    #[arg(
        long = "set",
        value_name = "KEY=V1,V2,..",
        required = true,
        allow_hyphen_values = true
    )]
    pub(crate) set: Vec<String>,
    #[command(flatten)]
    pub(crate) output: OutputArgs,
    #[command(flatten)]
    pub(crate) slice: SliceArgs,
}

pub(crate) fn run(a: SweepArgs) -> Result<u8, CliError> {
    let shard = shard(a.slice.shard.as_deref())?;
    super::refuse_same_files(
        &[a.scenario.as_path()],
        &[
            ("--json", a.output.json.as_deref()),
            ("--csv", a.output.csv.as_deref()),
        ],
    )?;
    let base = Scenario::load(&a.scenario).map_err(CliError::bad_input)?;
    let doc: toml::Table = toml::from_str(&base.text).map_err(CliError::bad_input)?;
    let axes = a
        .set
        .iter()
        .map(|s| Axis::parse(s, &doc))
        .collect::<Result<Vec<_>, _>>()?;
    for (i, ax) in axes.iter().enumerate() {
        if let Some(other) = axes[..i]
            .iter()
            .find(|o| o.keys.iter().any(|k| ax.keys.contains(k)))
        {
            return Err(CliError::bad_input(format!(
                "--set {}: sets a key that --set {} sets too",
                ax.key, other.key
            )));
        }
    }
    // The size of the product, before anything is allocated for it.
    let total = axes
        .iter()
        .try_fold(1usize, |n, a| n.checked_mul(a.values.len()))
        .filter(|n| *n <= MAX_SWEEP_COMBINATIONS)
        .ok_or_else(|| CliError::bad_input("--set: the sweep has more than 1e9 combinations"))?;
    let points = match shard {
        Some(s) => (total + s.n - s.k) / s.n,
        None => total,
    };
    if points > MAX_STUDY_POINTS {
        return Err(CliError::bad_input(format!(
            "--set: {points} combinations in one invocation, more than the limit of {MAX_STUDY_POINTS}: split the sweep with --shard K/N"
        )));
    }
    let grid = SweepGrid { axes };
    let runs = run_count(&base, points);
    run_study("sweep", runs, points, a.slice.threads, &a.output, |p| {
        run_sweep(&base, &grid, shard, p)
    })
}

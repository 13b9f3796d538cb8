//! `pathtrack montecarlo`: seeded random draws from a scenario's `[montecarlo]`
//! distributions, every controller on every draw, in parallel and reproducibly.

use std::path::PathBuf;
use std::time::Instant;

use clap::Args;

use super::study_out::{emit, progress, shard, throughput, with_threads, Outputs};
use super::CliError;
use crate::bench::prepare;
use crate::scenario::Scenario;
use crate::study::{run_count, run_montecarlo, shard_indices, Distributions};

#[derive(Args, Debug)]
pub struct MonteCarloArgs {
    /// The scenario file (with a [montecarlo] table of uniform ranges).
    pub scenario: PathBuf,
    /// Number of runs (default: montecarlo.runs).
    #[arg(long, value_name = "N")]
    pub runs: Option<usize>,
    /// Seed (default: montecarlo.seed). Run i depends on (seed, i) only.
    #[arg(long, value_name = "S")]
    pub seed: Option<u64>,
    /// Write the study as JSON (`-`: stdout).
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
    /// Write one CSV row per run (`-`: stdout).
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    /// Write a Markdown summary, SVG charts and the worst runs as scenario files into DIR.
    #[arg(long, value_name = "DIR")]
    pub report: Option<PathBuf>,
    /// Run only shard K of N (the runs i with i % N = K − 1); merge with `pathtrack merge`.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// Worker threads (default: one per core). The results do not depend on it.
    #[arg(long, value_name = "T")]
    pub threads: Option<usize>,
}

pub fn run(a: MonteCarloArgs) -> Result<u8, CliError> {
    let shard = shard(a.shard.as_deref())?;
    if a.runs == Some(0) {
        return Err(CliError::bad_input("--runs 0: needs at least one run"));
    }
    let scenario = Scenario::load(&a.scenario).map_err(CliError::bad_input)?;
    let Some(spec) = &scenario.montecarlo else {
        return Err(CliError::bad_input(format!(
            "{}: montecarlo: the scenario has no [montecarlo] table of distributions",
            a.scenario.display()
        )));
    };
    let mut dist = Distributions::from(spec);
    if let Some(n) = a.runs {
        dist.runs = n;
    }
    if let Some(s) = a.seed {
        if s > i64::MAX as u64 {
            return Err(CliError::bad_input(format!("--seed {s}: must be < 2^63")));
        }
        dist.seed = s;
    }
    dist.check(&scenario).map_err(|e| {
        CliError::bad_input(
            e.to_string()
                .replace("montecarlo.runs", "--runs / montecarlo.runs"),
        )
    })?;
    let prep = prepare(&scenario).map_err(CliError::bad_input)?;
    let points = shard_indices(shard, dist.runs).len();
    let runs = run_count(&scenario, points);
    let bar = progress(runs, "montecarlo");
    let start = Instant::now();
    let (study, threads) = with_threads(a.threads, || {
        run_montecarlo(&prep, &dist, shard, &|| bar.inc(1))
    })?;
    bar.finish_and_clear();
    let study = study?;
    throughput(runs, points, start, threads);
    emit(
        &study,
        &Outputs {
            json: a.json.as_deref(),
            csv: a.csv.as_deref(),
            report: a.report.as_deref(),
        },
    )?;
    Ok(0)
}

//! `pathtrack montecarlo`: seeded random draws from a scenario's `[montecarlo]`
//! distributions, every controller on every draw, in parallel and reproducibly.

use std::path::PathBuf;

use clap::Args;

use super::study_out::{run_study, shard, OutputArgs, SliceArgs};
use super::CliError;
use crate::bench::prepare;
use crate::report::Gate;
use crate::scenario::Scenario;
use crate::study::{check_study, run_count, run_montecarlo};

#[derive(Args, Debug)]
pub(crate) struct MonteCarloArgs {
    /// The scenario file (with a [montecarlo] table of uniform ranges).
    pub(crate) scenario: PathBuf,
    /// Number of runs (default: montecarlo.runs).
    #[arg(long, value_name = "N")]
    pub(crate) runs: Option<usize>,
    /// Seed (default: montecarlo.seed). Run i depends on (seed, i) only.
    #[arg(long, value_name = "S")]
    pub(crate) seed: Option<u64>,
    /// Write the scenario's [expect] bounds over the study's runs as JUnit XML (the exit code
    /// stays 0: `check` is the gate).
    #[arg(long, value_name = "FILE")]
    pub(crate) junit: Option<PathBuf>,
    #[command(flatten)]
    pub(crate) output: OutputArgs,
    #[command(flatten)]
    pub(crate) slice: SliceArgs,
}

pub(crate) fn run(mut a: MonteCarloArgs) -> Result<u8, CliError> {
    let shard = shard(a.slice.shard.as_deref())?;
    if a.junit.is_some() && shard.is_some() {
        return Err(CliError::bad_input(
            "--junit with --shard: the bounds hold over the whole study, not one shard (run it unsharded)",
        ));
    }
    super::refuse_same_files(
        &[a.scenario.as_path()],
        &[
            ("--junit", a.junit.as_deref()),
            ("--json", a.output.json.as_deref()),
            ("--csv", a.output.csv.as_deref()),
        ],
    )?;
    let stdout = |p: &Option<PathBuf>| p.as_deref() == Some(std::path::Path::new("-"));
    if stdout(&a.junit) && (stdout(&a.output.json) || stdout(&a.output.csv)) {
        return Err(CliError::bad_input(
            "--junit - with --json - or --csv -: two outputs to stdout; write one to a file",
        ));
    }
    a.output.stdout_taken = stdout(&a.junit);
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
    let mut dist = spec.clone();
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
    super::study_out::check_threads(a.slice.threads)?;
    let points = match shard {
        Some(s) => (dist.runs + s.n - s.k) / s.n,
        None => dist.runs,
    };
    if points > super::study_out::MAX_STUDY_POINTS {
        return Err(CliError::bad_input(format!(
            "--runs {}: {points} runs in one invocation, more than the limit of {}: split the study with --shard K/N",
            dist.runs,
            super::study_out::MAX_STUDY_POINTS
        )));
    }
    let prep = prepare(&scenario).map_err(CliError::bad_input)?;
    let runs = run_count(&scenario, points);
    let start = std::time::Instant::now();
    let mut checked = None;
    let code = run_study(
        "montecarlo",
        runs,
        points,
        a.slice.threads,
        &a.output,
        |p| {
            let study = run_montecarlo(&prep, &dist, shard, p)?;
            if a.junit.is_some() {
                checked = Some(check_study(&prep, &study, &dist));
            }
            Ok(study)
        },
    )?;
    if let Some(checked) = checked {
        let mut gate = Gate::new("pathtrack montecarlo", a.junit, None);
        gate.checked(&scenario, &checked, start.elapsed(), &[], &[]);
        for line in gate.finish().map_err(CliError::internal)? {
            eprintln!("{line}");
        }
    }
    Ok(code)
}

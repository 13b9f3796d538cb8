//! `pathtrack check`: run scenarios and hold their metrics to their `[expect]` bounds.

use std::path::PathBuf;

use clap::Args;

use super::{CliError, EXIT_VIOLATION};
use crate::bench::prepare;
use crate::scenario::Scenario;
use crate::study::{check_prepared, over_montecarlo};

#[derive(Args, Debug)]
pub struct CheckArgs {
    /// Scenario files (default: every .toml file in scenarios/).
    pub scenarios: Vec<PathBuf>,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
    /// Where `package://NAME/...` mesh files of the URDF are (repeatable); meshes that cannot
    /// be found are reported as warnings.
    #[arg(long = "package-path", value_name = "NAME=DIR")]
    pub package_path: Vec<String>,
}

fn default_files() -> Result<Vec<PathBuf>, CliError> {
    let dir = PathBuf::from("scenarios");
    let entries = std::fs::read_dir(&dir).map_err(|e| {
        CliError::bad_input(format!("{}: cannot list scenarios: {e}", dir.display()))
    })?;
    let mut files: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    if files.is_empty() {
        return Err(CliError::bad_input(format!(
            "{}: no .toml scenario files",
            dir.display()
        )));
    }
    Ok(files)
}

pub fn run(a: CheckArgs) -> Result<u8, CliError> {
    let files = if a.scenarios.is_empty() {
        default_files()?
    } else {
        a.scenarios
    };
    let mut scenarios: Vec<Scenario> = files
        .iter()
        .map(|f| Scenario::load(f).map_err(CliError::bad_input))
        .collect::<Result<_, _>>()?;
    super::apply_package_paths(&a.package_path, &mut scenarios)?;
    let mut outcomes = Vec::new();
    for s in &scenarios {
        let prep = prepare(s).map_err(CliError::bad_input)?;
        // Mesh visuals that a recording could not draw (it would draw link lines instead).
        let visuals = crate::record::visuals::LinkVisuals::load(&prep.urdf, Some(&s.package_paths));
        for w in &visuals.warnings {
            eprintln!("warning: {}: {w}", s.name);
        }
        let start = std::time::Instant::now();
        outcomes.extend(check_prepared(&prep, None)?);
        if let (Some(mc), true) = (&s.montecarlo, over_montecarlo(s)) {
            // Percentile and completed-fraction bounds hold over the Monte Carlo runs; the
            // other bounds then hold in every run.
            eprintln!(
                "{}: Monte Carlo of {} runs (seed {}) in {:.1} s",
                s.name,
                mc.runs,
                mc.seed,
                start.elapsed().as_secs_f64()
            );
        }
    }
    let failed = outcomes.iter().filter(|o| !o.pass).count();
    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&outcomes).map_err(CliError::internal)?
        );
    } else {
        for o in &outcomes {
            println!(
                "{:<5} {:<22} {:<22} {:<26} {} (bound {})",
                if o.pass { "ok" } else { "FAIL" },
                o.scenario,
                o.controller,
                o.metric,
                o.value,
                o.bound
            );
        }
        println!(
            "{} bounds checked in {} scenario(s): {} passed, {failed} violated",
            outcomes.len(),
            scenarios.len(),
            outcomes.len() - failed
        );
    }
    Ok(if failed > 0 { EXIT_VIOLATION } else { 0 })
}

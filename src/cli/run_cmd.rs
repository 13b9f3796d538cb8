//! `pathtrack run`: run scenarios and print the controllers side by side.

use std::path::PathBuf;

use clap::Args;

use super::{load_scenarios, table, CliError};
use crate::bench::prepare;
use crate::record::NullRecorder;

#[derive(Args, Debug, Default)]
pub struct RunArgs {
    /// Scenario files (default: the built-in paper friction case).
    pub scenarios: Vec<PathBuf>,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Directory for the recordings (<scenario>.mcap and <scenario>.rrd).
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Do not record.
    #[arg(long)]
    pub no_record: bool,
    /// Open a Rerun viewer (`rerun` on PATH) on the recording.
    #[arg(long)]
    pub spawn: bool,
}

pub fn run(a: RunArgs) -> Result<u8, CliError> {
    let scenarios = load_scenarios(&a.scenarios)?;
    let mut results = Vec::new();
    for s in &scenarios {
        let prep = prepare(s).map_err(CliError::bad_input)?;
        let result = prep
            .run_all(&mut NullRecorder)
            .map_err(CliError::bad_input)?;
        if !a.json {
            table::print(&result, &prep.path.describe());
            println!();
        }
        results.push(result);
    }
    if a.json {
        let text = if results.len() == 1 {
            serde_json::to_string_pretty(&results[0])
        } else {
            serde_json::to_string_pretty(&results)
        };
        println!("{}", text.map_err(CliError::internal)?);
    }
    Ok(0)
}

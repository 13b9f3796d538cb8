//! `pathtrack merge`: the shards of a sweep or Monte Carlo study (the JSON of `--shard K/N`
//! runs) back into the whole study, identical to an unsharded run.

use std::path::PathBuf;

use clap::Args;

use super::study_out::{emit, Outputs};
use super::CliError;
use crate::study::StudyFile;

#[derive(Args, Debug)]
pub struct MergeArgs {
    /// The shard files (every shard of one study, in any order).
    #[arg(required = true, value_name = "SHARD.json")]
    pub shards: Vec<PathBuf>,
    /// Write the merged study as JSON (`-`: stdout).
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
    /// Write one CSV row per run (`-`: stdout).
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    /// Write a Markdown summary and SVG charts into this directory.
    #[arg(long, value_name = "DIR")]
    pub report: Option<PathBuf>,
}

pub fn run(a: MergeArgs) -> Result<u8, CliError> {
    let files = a
        .shards
        .iter()
        .map(|p| Ok((p.display().to_string(), StudyFile::read(p)?)))
        .collect::<Result<Vec<_>, CliError>>()?;
    let study = StudyFile::merge(files)?;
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

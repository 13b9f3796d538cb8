//! `pathtrack merge`: the shards of a sweep or Monte Carlo study (the JSON of `--shard K/N`
//! runs) back into the whole study, identical to an unsharded run.

use std::path::PathBuf;

use clap::Args;

use super::study_out::{emit, OutputArgs};
use super::CliError;
use crate::study::StudyFile;

#[derive(Args, Debug)]
pub(crate) struct MergeArgs {
    /// The shard files (every shard of one study, in any order).
    #[arg(required = true, value_name = "SHARD.json")]
    pub(crate) shards: Vec<PathBuf>,
    #[command(flatten)]
    pub(crate) output: OutputArgs,
}

pub(crate) fn run(a: MergeArgs) -> Result<u8, CliError> {
    let inputs: Vec<&std::path::Path> = a.shards.iter().map(|p| p.as_path()).collect();
    super::refuse_same_files(
        &inputs,
        &[
            ("--json", a.output.json.as_deref()),
            ("--csv", a.output.csv.as_deref()),
        ],
    )?;
    let files = a
        .shards
        .iter()
        .map(|p| Ok((p.display().to_string(), StudyFile::read(p)?)))
        .collect::<Result<Vec<_>, CliError>>()?;
    let study = StudyFile::merge(files)?;
    emit(&study, &a.output.outputs())?;
    Ok(0)
}

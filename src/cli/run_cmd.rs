//! `pathtrack run`: run scenarios, print the controllers side by side, and record every run
//! to `<out>/<scenario>.mcap` and `<out>/<scenario>.rrd`.

use std::path::PathBuf;

use clap::Args;

use super::{load_scenarios, table, CliError};
use crate::bench::check::evaluate;
use crate::bench::prepare;
use crate::record::{FileRecorder, NullRecorder, RecordError, RecordOptions, Recorder};
use crate::report::{Gate, Tee};

#[derive(Args, Debug, Default)]
pub(crate) struct RunArgs {
    /// Scenario files (default: the built-in paper friction case).
    pub(crate) scenarios: Vec<PathBuf>,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub(crate) json: bool,
    /// Directory for the recordings (<scenario>.mcap and <scenario>.rrd).
    #[arg(long, default_value = "out")]
    pub(crate) out: PathBuf,
    /// Do not record.
    #[arg(long, conflicts_with = "spawn")]
    pub(crate) no_record: bool,
    /// Open a Rerun viewer (`rerun` on PATH) on the recording.
    #[arg(long)]
    pub(crate) spawn: bool,
    /// Where `package://NAME/...` mesh files of the URDF are, for drawing the arm
    /// (repeatable; before the scenario's `robot.package_paths`).
    #[arg(long = "package-path", value_name = "NAME=DIR")]
    pub(crate) package_path: Vec<String>,
    /// Write a static HTML report (DIR/index.html: SVG figures, the [expect] bounds, links to
    /// the recordings).
    #[arg(long, value_name = "DIR")]
    pub(crate) report: Option<PathBuf>,
}

/// Runs every controller of `prep` into `recorder`, and into the report's recorder too when
/// a report is wanted.
fn run_all(
    prep: &crate::bench::Prepared,
    recorder: &mut dyn Recorder,
    gate: &mut Gate,
) -> Result<crate::sim::ScenarioResult, crate::scenario::ScenarioError> {
    match gate.collector() {
        Some(second) => prep.run_all(&mut Tee {
            first: recorder,
            second,
        }),
        None => prep.run_all(recorder),
    }
}

pub(crate) fn run(a: RunArgs) -> Result<u8, CliError> {
    let mut scenarios = load_scenarios(&a.scenarios)?;
    super::apply_package_paths(&a.package_path, &mut scenarios)?;
    let out = if a.out.as_os_str().is_empty() {
        PathBuf::from("out")
    } else {
        a.out.clone()
    };
    // Two scenarios that would write the same files: an error before any run.
    if !a.no_record {
        let mut seen: Vec<(PathBuf, &std::path::Path)> = Vec::new();
        for s in &scenarios {
            let (mcap, _) = FileRecorder::paths(&out, &s.name);
            if let Some((_, other)) = seen.iter().find(|(m, _)| *m == mcap) {
                return Err(CliError::bad_input(format!(
                    "{}: name: '{}' records to {} like {}: give the scenarios distinct names",
                    s.file.display(),
                    s.name.escape_debug(),
                    mcap.display(),
                    other.display()
                )));
            }
            seen.push((mcap, &s.file));
        }
    }
    let options = RecordOptions { spawn: a.spawn };
    let mut gate = Gate::new("pathtrack run", None, a.report.clone());
    let mut results = Vec::new();
    // Recording failures do not stop the runs: they are reported after them (exit code 3).
    let mut record_errors: Vec<RecordError> = Vec::new();
    for s in &scenarios {
        // A signal while loading or planning ends the process at once (no run started, no
        // recording open: nothing to finish).
        let prep = prepare(s).map_err(CliError::bad_input)?;
        // Interrupted while planning: no run started, so nothing replaces a recording.
        if crate::interrupt::requested().is_some() {
            break;
        }
        let mut recordings = Vec::new();
        // While the runs go, SIGINT / SIGTERM end the run in progress and finish the
        // recordings with the runs so far, beside any complete one (exit 130 / 143).
        let _graceful = crate::interrupt::Graceful::begin();
        let result = if a.no_record {
            run_all(&prep, &mut NullRecorder, &mut gate)
        } else {
            match FileRecorder::create(&out, &s.name, options) {
                Ok(mut recorder) => {
                    let result = run_all(&prep, &mut recorder, &mut gate);
                    match recorder.finish() {
                        Ok(()) => {
                            let files: Vec<String> = recorder
                                .files()
                                .iter()
                                .map(|f| f.display().to_string())
                                .collect();
                            eprintln!("recorded {}", files.join(" and "));
                            recordings = recorder.files().to_vec();
                        }
                        Err(e) => record_errors.push(e),
                    }
                    result
                }
                // Without a viewer there is nothing to show: stop before running.
                Err(e @ RecordError::Spawn { .. }) => return Err(CliError::internal(e)),
                Err(e) => {
                    record_errors.push(e);
                    run_all(&prep, &mut NullRecorder, &mut gate)
                }
            }
        }
        .map_err(CliError::bad_input)?;
        if gate.reports() {
            gate.ran(s, &evaluate(&s.name, &s.expect, &[&result]), &recordings);
        }
        if !a.json {
            table::print(&result, &prep.path.describe());
            println!();
        }
        results.push(result);
        if crate::interrupt::requested().is_some() {
            break;
        }
    }
    if a.json {
        let text = if results.len() == 1 {
            serde_json::to_string_pretty(&results[0])
        } else {
            serde_json::to_string_pretty(&results)
        };
        println!("{}", text.map_err(CliError::internal)?);
    }
    let mut errors: Vec<String> = record_errors.iter().map(|e| e.to_string()).collect();
    if gate.reports() {
        match gate.finish() {
            Ok(lines) => lines.iter().for_each(|l| eprintln!("{l}")),
            Err(e) => errors.push(e),
        }
    }
    if let Some(sig) = crate::interrupt::requested() {
        for e in &errors {
            eprintln!("error: {e}");
        }
        eprintln!(
            "interrupted by {}: the runs so far are recorded; exit code {}",
            sig.name(),
            sig.exit_code()
        );
        return Ok(sig.exit_code());
    }
    if errors.is_empty() {
        Ok(0)
    } else {
        Err(CliError::internal(errors.join("\n")))
    }
}

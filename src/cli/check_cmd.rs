//! `pathtrack check`: run scenarios and hold their metrics to their `[expect]` bounds.

use std::path::PathBuf;

use clap::Args;

use super::{CliError, EXIT_VIOLATION};
use crate::bench::prepare;
use crate::report::Gate;
use crate::scenario::Scenario;
use crate::sim::Recorder;
use crate::study::check_recorded;

#[derive(Args, Debug)]
pub(crate) struct CheckArgs {
    /// Scenario files (default: every .toml file in scenarios/).
    pub(crate) scenarios: Vec<PathBuf>,
    /// Print JSON.
    #[arg(long)]
    pub(crate) json: bool,
    /// Where `package://NAME/...` mesh files of the URDF are (repeatable); meshes that cannot
    /// be found are reported as warnings.
    #[arg(long = "package-path", value_name = "NAME=DIR")]
    pub(crate) package_path: Vec<String>,
    /// Write the bounds as JUnit XML (one test suite per scenario, one test case per bound).
    #[arg(long, value_name = "FILE")]
    pub(crate) junit: Option<PathBuf>,
    /// Write a static HTML report (DIR/index.html, SVG figures) and the runs' recordings
    /// (DIR/recordings/).
    #[arg(long, value_name = "DIR")]
    pub(crate) report: Option<PathBuf>,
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

/// Writes the JUnit file and the report (if asked for) and ends with `result`; a file that
/// cannot be written is exit 3 unless `result` is an error already.
fn finish(gate: &Gate, result: Result<u8, CliError>) -> Result<u8, CliError> {
    match gate.finish() {
        Ok(lines) => {
            for l in lines {
                eprintln!("{l}");
            }
        }
        Err(e) if result.is_ok() => return Err(CliError::internal(e)),
        Err(e) => eprintln!("error: {e}"),
    }
    if result.is_ok() {
        match gate.record_errors.len() {
            0 => {}
            1 => return Err(CliError::internal(&gate.record_errors[0])),
            _ => {
                return Err(CliError::internal(
                    gate.record_errors
                        .iter()
                        .map(|e| e.to_string())
                        .collect::<Vec<_>>()
                        .join("\n"),
                ))
            }
        }
    }
    result
}

pub(crate) fn run(a: CheckArgs) -> Result<u8, CliError> {
    let files = if a.scenarios.is_empty() {
        default_files()?
    } else {
        a.scenarios
    };
    let inputs: Vec<&std::path::Path> = files.iter().map(|f| f.as_path()).collect();
    let index = a.report.as_ref().map(|d| d.join("index.html"));
    super::refuse_same_files(
        &inputs,
        &[
            ("--junit", a.junit.as_deref()),
            ("--report", index.as_deref()),
        ],
    )?;
    let junit_stdout = a.junit.as_deref() == Some(std::path::Path::new("-"));
    if junit_stdout && a.json {
        return Err(CliError::bad_input(
            "--junit - with --json: both would go to stdout; write the JUnit XML to a file",
        ));
    }
    let mut gate = Gate::new("pathtrack check", a.junit, a.report);
    let mut scenarios = Vec::new();
    let mut unreadable = None;
    for f in &files {
        match Scenario::load(f) {
            Ok(s) => scenarios.push(s),
            Err(e) => {
                gate.unreadable(f, &e.to_string());
                unreadable.get_or_insert(e);
            }
        }
    }
    if let Some(e) = unreadable {
        return finish(&gate, Err(CliError::bad_input(e)));
    }
    super::apply_package_paths(&a.package_path, &mut scenarios)?;
    gate.check_names(&scenarios).map_err(CliError::bad_input)?;
    let mut outcomes = Vec::new();
    for s in &scenarios {
        let prep = match prepare(s) {
            Ok(p) => p,
            Err(e) => {
                gate.unprepared(s, &e.to_string());
                return finish(&gate, Err(CliError::bad_input(e)));
            }
        };
        // Mesh visuals that a recording could not draw (it would draw link lines instead).
        let visuals = crate::record::visuals::LinkVisuals::load(&prep.urdf, Some(&s.package_paths));
        for w in &visuals.warnings {
            eprintln!("warning: {}: {w}", s.name);
        }
        let start = std::time::Instant::now();
        // While the recordings of `--report` are open (issue 39 item 9), SIGINT / SIGTERM
        // end the run in progress and the recordings are finished as `run` finishes them
        // (beside any complete one: `NAME.interrupted.mcap`), so no temporary file is left;
        // then the process exits with 130 / 143 (no JUnit file, no report). Without a report
        // a signal ends the process at once, as before.
        let graceful = gate.reports().then(crate::interrupt::Graceful::begin);
        let mut recorder = gate.recorder(s);
        let checked = check_recorded(
            &prep,
            None,
            recorder.as_mut().map(|r| r as &mut dyn Recorder),
        );
        let recordings = recorder.map(|r| r.finish()).unwrap_or_default();
        drop(graceful);
        if let Some(sig) = crate::interrupt::requested() {
            for r in &recordings {
                eprintln!("recorded {}", r.display());
            }
            eprintln!(
                "interrupted by {}: stopped; exit code {}",
                sig.name(),
                sig.exit_code()
            );
            return Ok(sig.exit_code());
        }
        let checked = match checked {
            Ok(c) => c,
            Err(e) => {
                gate.unprepared(s, &e.to_string());
                return finish(&gate, Err(e.into()));
            }
        };
        if let Some((runs, seed)) = checked.montecarlo {
            // Percentile and completed-fraction bounds hold over the Monte Carlo runs; the
            // other bounds then hold in every run.
            eprintln!(
                "{}: Monte Carlo of {runs} runs (seed {seed}) in {:.1} s",
                s.name,
                start.elapsed().as_secs_f64()
            );
        }
        gate.checked(s, &checked, start.elapsed(), &visuals.warnings, &recordings);
        outcomes.extend(checked.outcomes);
    }
    let failed = outcomes.iter().filter(|o| !o.pass).count();
    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&outcomes).map_err(CliError::internal)?
        );
    } else {
        // With `--junit -` the XML is stdout: the table goes to stderr.
        let mut table = String::new();
        for o in &outcomes {
            table.push_str(&format!(
                "{:<5} {:<22} {:<22} {:<26} {} (bound {})\n",
                if o.pass { "ok" } else { "FAIL" },
                o.scenario,
                o.controller,
                o.metric,
                o.value_text(),
                o.bound_text()
            ));
        }
        table.push_str(&format!(
            "{} bounds checked in {} scenario(s): {} passed, {failed} violated\n",
            outcomes.len(),
            scenarios.len(),
            outcomes.len() - failed
        ));
        if junit_stdout {
            eprint!("{table}");
        } else {
            print!("{table}");
        }
    }
    finish(&gate, Ok(if failed > 0 { EXIT_VIOLATION } else { 0 }))
}

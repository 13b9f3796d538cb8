//! What `check`, `run` and `montecarlo` hand to a CI system besides their exit code: the JUnit
//! file (`--junit FILE`) and the HTML report (`--report DIR`, with `check`'s recordings in
//! `DIR/recordings/`). The commands feed it scenario by scenario; [`Gate::finish`] writes the
//! files, also when the command ends with an error (a scenario that could not be read or
//! prepared), so the CI job has something to show.

use std::path::{Component, Path, PathBuf};
use std::time::Duration;

use super::html::{HtmlReport, Link, SectionText};
use super::junit::{self, Suite};
use super::series::{ReportRecorder, ScenarioSeries, Tee};
use crate::bench::check::Outcome;
use crate::record::{FileRecorder, NullRecorder, RecordError, RecordOptions, Recorder};
use crate::scenario::Scenario;
use crate::sim::{Metrics, ScenarioInfo, ScenarioResult, StepRecord};
use crate::study::{scenario_hash, Checked};

/// The JUnit file and the HTML report of one command.
pub(crate) struct Gate {
    name: String,
    junit: Option<(PathBuf, Vec<Suite>)>,
    report: Option<(PathBuf, HtmlReport)>,
    collector: ReportRecorder,
    /// Recordings that could not be written (exit 3 after the runs, as `run` does).
    pub(crate) record_errors: Vec<RecordError>,
}

/// The recorder of one scenario of `check --report`: its recording files in
/// `DIR/recordings/` and the report's series.
pub(crate) struct ScenarioRecorder<'a> {
    files: Option<FileRecorder>,
    null: NullRecorder,
    collector: &'a mut ReportRecorder,
    errors: &'a mut Vec<RecordError>,
}

impl Recorder for ScenarioRecorder<'_> {
    fn begin_scenario(&mut self, info: &ScenarioInfo) {
        self.tee().begin_scenario(info)
    }
    fn end_scenario(&mut self, result: &ScenarioResult) {
        self.tee().end_scenario(result)
    }
    fn begin_run(&mut self, controller: &str, kind: &str) {
        self.tee().begin_run(controller, kind)
    }
    fn wants_steps(&self) -> bool {
        true
    }
    fn step(&mut self, record: &StepRecord) {
        self.tee().step(record)
    }
    fn end_run(&mut self, metrics: &Metrics) {
        self.tee().end_run(metrics)
    }
    fn interrupted(&mut self, signal: &str) {
        self.tee().interrupted(signal)
    }
}

impl ScenarioRecorder<'_> {
    /// Finishes the recording files; returns them (none if they could not be written: the
    /// error is kept for the exit code).
    pub(crate) fn finish(self) -> Vec<PathBuf> {
        let Some(mut f) = self.files else {
            return Vec::new();
        };
        match f.finish() {
            Ok(()) => f.files().to_vec(),
            Err(e) => {
                self.errors.push(e);
                Vec::new()
            }
        }
    }

    fn tee(&mut self) -> Tee<'_> {
        let first: &mut dyn Recorder = match self.files.as_mut() {
            Some(f) => f,
            None => &mut self.null,
        };
        Tee {
            first,
            second: &mut *self.collector,
        }
    }
}

/// `path` relative to `base` (both as given, made absolute against the working directory),
/// with `/` separators: a link that keeps working when the two move together (a CI
/// artifact).
pub(crate) fn relative(path: &Path, base: &Path) -> String {
    let abs = |p: &Path| -> Vec<String> {
        let p = std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
        let mut out: Vec<String> = Vec::new();
        for c in p.components() {
            match c {
                Component::ParentDir => {
                    out.pop();
                }
                Component::Normal(s) => out.push(s.to_string_lossy().into_owned()),
                _ => {}
            }
        }
        out
    };
    let (p, b) = (abs(path), abs(base));
    let common = p.iter().zip(&b).take_while(|(x, y)| x == y).count();
    let mut parts: Vec<String> = vec!["..".to_string(); b.len() - common];
    parts.extend(p[common..].iter().cloned());
    parts.join("/")
}

impl Gate {
    /// `name`: the command (the JUnit `<testsuites name>` and the report's title).
    pub(crate) fn new(name: &str, junit: Option<PathBuf>, report: Option<PathBuf>) -> Self {
        Gate {
            name: name.to_string(),
            junit: junit.map(|p| (p, Vec::new())),
            report: report.map(|d| (d, HtmlReport::new(name))),
            collector: ReportRecorder::new(),
            record_errors: Vec::new(),
        }
    }

    /// Whether the report is wanted (and with it the runs' series).
    pub(crate) fn reports(&self) -> bool {
        self.report.is_some()
    }

    /// Two scenarios of one report whose recordings would have the same file name: an error
    /// naming both files (`DIR/recordings/<name>.mcap`).
    pub(crate) fn check_names(&self, scenarios: &[Scenario]) -> Result<(), String> {
        let Some((dir, _)) = &self.report else {
            return Ok(());
        };
        let dir = dir.join("recordings");
        let mut seen: Vec<(PathBuf, &Path)> = Vec::new();
        for s in scenarios {
            let (mcap, _) = FileRecorder::paths(&dir, &s.name);
            if let Some((_, other)) = seen.iter().find(|(m, _)| *m == mcap) {
                return Err(format!(
                    "{}: name: '{}' records to {} like {}: give the scenarios distinct names",
                    s.file.display(),
                    s.name.escape_debug(),
                    mcap.display(),
                    other.display()
                ));
            }
            seen.push((mcap, &s.file));
        }
        Ok(())
    }

    /// A scenario file that could not be read.
    pub(crate) fn unreadable(&mut self, file: &Path, message: &str) {
        let name = file
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| file.display().to_string());
        if let Some((_, suites)) = self.junit.as_mut() {
            suites.push(Suite::error(&name, file, None, "load", message));
        }
        if let Some((_, html)) = self.report.as_mut() {
            html.add_error(&name, file, message);
        }
    }

    /// A scenario that could not be prepared (its URDF, path or plan refused) or run.
    pub(crate) fn unprepared(&mut self, scenario: &Scenario, message: &str) {
        if let Some((_, suites)) = self.junit.as_mut() {
            suites.push(Suite::error(
                &scenario.name,
                &scenario.file,
                Some(&scenario.text),
                "prepare",
                message,
            ));
        }
        if let Some((_, html)) = self.report.as_mut() {
            html.add_error(&scenario.name, &scenario.file, message);
        }
    }

    /// The recorder of a scenario for `check`: with a report, its recordings
    /// (`DIR/recordings/`) and the report's series; without, none.
    pub(crate) fn recorder(&mut self, scenario: &Scenario) -> Option<ScenarioRecorder<'_>> {
        let (dir, _) = self.report.as_ref()?;
        let files = match FileRecorder::create(
            &dir.join("recordings"),
            &scenario.name,
            RecordOptions { spawn: false },
        ) {
            Ok(f) => Some(f),
            Err(e) => {
                self.record_errors.push(e);
                None
            }
        };
        Some(ScenarioRecorder {
            files,
            null: NullRecorder,
            collector: &mut self.collector,
            errors: &mut self.record_errors,
        })
    }

    /// The report's recorder alone (for `run`, which records on its own), if a report is
    /// wanted.
    pub(crate) fn collector(&mut self) -> Option<&mut ReportRecorder> {
        self.report.as_ref()?;
        Some(&mut self.collector)
    }

    /// A scenario's bounds checked (`check`, `montecarlo`): its JUnit suite and its report
    /// section (figures from the runs recorded since the last call, links to `recordings`).
    pub(crate) fn checked(
        &mut self,
        scenario: &Scenario,
        checked: &Checked,
        time: Duration,
        warnings: &[String],
        recordings: &[PathBuf],
    ) {
        if let Some((_, suites)) = self.junit.as_mut() {
            suites.push(Suite::checked(
                scenario,
                &checked.outcomes,
                &checked.results,
                checked.montecarlo,
                time.as_secs_f64(),
                warnings,
            ));
        }
        let mut notes = Vec::new();
        if let Some((runs, seed)) = checked.montecarlo {
            notes.push(format!(
                "The bounds hold over a Monte Carlo study of {runs} runs (seed {seed}); the figures, metrics and recordings are of the scenario's own runs."
            ));
        }
        self.section(scenario, &checked.outcomes, notes, warnings, recordings);
    }

    /// A scenario run (`run`): its report section, with its bounds evaluated for the table
    /// (the exit code of `run` does not depend on them).
    pub(crate) fn ran(
        &mut self,
        scenario: &Scenario,
        outcomes: &[Outcome],
        recordings: &[PathBuf],
    ) {
        self.section(scenario, outcomes, Vec::new(), &[], recordings);
    }

    fn section(
        &mut self,
        scenario: &Scenario,
        outcomes: &[Outcome],
        mut notes: Vec<String>,
        warnings: &[String],
        recordings: &[PathBuf],
    ) {
        let series = self.collector.take();
        let Some((dir, html)) = self.report.as_mut() else {
            return;
        };
        let series = series.unwrap_or_else(|| ScenarioSeries {
            name: scenario.name.clone(),
            ..ScenarioSeries::default()
        });
        if let Some(r) = &series.result {
            notes.insert(
                0,
                format!(
                    "Plan: {:.4} s at torque margin {} ({} nodes).",
                    r.plan.duration_s, r.plan.torque_margin, r.plan.nodes
                ),
            );
        }
        let links: Vec<Link> = recordings
            .iter()
            .map(|p| Link {
                label: p
                    .file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_default(),
                href: relative(p, dir),
            })
            .collect();
        html.add_scenario(
            &series,
            &SectionText {
                file: &scenario.file,
                description: &scenario.description,
                scenario_hash: &scenario_hash(&scenario.text),
                notes,
                warnings,
                recordings: &links,
            },
            outcomes,
        );
    }

    /// Writes the JUnit file and the report; returns what was written, one line each.
    pub(crate) fn finish(&self) -> Result<Vec<String>, String> {
        let mut written = Vec::new();
        if let Some((path, suites)) = &self.junit {
            junit::write(path, &self.name, suites)
                .map_err(|e| format!("writing {}: {e}", path.display()))?;
            let failures: usize = suites.iter().map(Suite::failures).sum();
            let errors: usize = suites.iter().map(Suite::errors).sum();
            written.push(format!(
                "wrote JUnit {} ({} tests, {failures} failures, {errors} errors)",
                if path == Path::new("-") {
                    "to stdout".to_string()
                } else {
                    path.display().to_string()
                },
                suites.iter().map(|s| s.cases.len()).sum::<usize>()
            ));
        }
        if let Some((dir, html)) = &self.report {
            let path = html
                .write(dir)
                .map_err(|e| format!("writing {}: {e}", dir.join("index.html").display()))?;
            let size = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
            written.push(format!(
                "wrote the report {} ({:.1} kB)",
                path.display(),
                size as f64 / 1e3
            ));
        }
        Ok(written)
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn links_are_relative_to_the_report() {
        use std::path::Path;
        assert_eq!(
            super::relative(Path::new("/a/out/x.rrd"), Path::new("/a/b/report")),
            "../../out/x.rrd"
        );
        assert_eq!(
            super::relative(Path::new("r/recordings/x.mcap"), Path::new("r")),
            "recordings/x.mcap"
        );
    }
}

//! The recorder the CLI uses: one scenario into `<dir>/<scenario>.mcap` and
//! `<dir>/<scenario>.rrd`, fed the same calls so both formats hold the same runs.
//!
//! A recording never panics and never stops the runs: the first error of each format is
//! kept, that format stops writing, and [`FileRecorder::finish`] reports it. Both files are
//! finished explicitly by `finish`, and by `Drop` as a safety net, so that a run that
//! stalls, diverges or panics (caught by the bench) still leaves two readable files that say
//! how each run ended.

use std::path::{Path, PathBuf};

use super::{McapRecorder, RecordError, Recorder, RerunRecorder, ScenarioInfo, StepRecord};
use crate::sim::Metrics;
use crate::sim::ScenarioResult;

/// How to record.
///
/// `#[non_exhaustive]`: outside the crate, start from `RecordOptions::default()` and set the
/// fields you need.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
#[non_exhaustive]
pub struct RecordOptions {
    /// Also stream the Rerun recording to a `rerun` viewer started from PATH.
    pub spawn: bool,
}

/// Records a scenario to MCAP and to Rerun.
pub struct FileRecorder {
    mcap: Option<McapRecorder>,
    rerun: Option<RerunRecorder>,
    files: Vec<PathBuf>,
    finished: bool,
}

/// A file name made of the scenario name (scenario names are validated file-name-safe;
/// anything else is replaced by `_`).
fn file_stem(name: &str) -> String {
    let s: String = name
        .chars()
        .map(|c| {
            if c.is_alphanumeric() || "-_.".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect();
    if s.is_empty() || s.starts_with('.') {
        format!("scenario{s}")
    } else {
        s
    }
}

impl FileRecorder {
    /// The two files of scenario `name` in `dir`.
    pub fn paths(dir: &Path, name: &str) -> (PathBuf, PathBuf) {
        let stem = file_stem(name);
        (
            dir.join(format!("{stem}.mcap")),
            dir.join(format!("{stem}.rrd")),
        )
    }

    /// Creates `dir` if needed and opens both files (and the viewer with `spawn`).
    pub fn create(dir: &Path, name: &str, options: RecordOptions) -> Result<Self, RecordError> {
        std::fs::create_dir_all(dir).map_err(|source| RecordError::CreateDir {
            dir: dir.to_path_buf(),
            source,
        })?;
        let (mcap_file, rrd_file) = Self::paths(dir, name);
        let rerun = RerunRecorder::create(&rrd_file, name, options.spawn)?;
        let mcap = McapRecorder::create(&mcap_file)?;
        Ok(FileRecorder {
            mcap: Some(mcap),
            rerun: Some(rerun),
            files: vec![mcap_file, rrd_file],
            finished: false,
        })
    }

    /// The name an interrupted recording of `file` takes, beside it: `NAME.interrupted.EXT`.
    pub fn interrupted_path(file: &Path) -> PathBuf {
        let stem = file.file_stem().unwrap_or_default().to_string_lossy();
        let ext = file.extension().unwrap_or_default().to_string_lossy();
        file.with_file_name(format!("{stem}.interrupted.{ext}"))
    }

    /// The files written (after an interrupt, the `.interrupted.` ones).
    pub fn files(&self) -> &[PathBuf] {
        &self.files
    }

    /// Finishes both files (summary, footer, blueprint, flush). The error of each format
    /// that failed is returned (both, if both failed); the other file is finished regardless.
    pub fn finish(&mut self) -> Result<(), RecordError> {
        if self.finished {
            return Ok(());
        }
        self.finished = true;
        let a = self.mcap.as_mut().map(|m| m.finish()).unwrap_or(Ok(()));
        let b = self.rerun.as_mut().map(|r| r.finish()).unwrap_or(Ok(()));
        match (a, b) {
            (Ok(()), Ok(())) => Ok(()),
            (Err(e), Ok(())) | (Ok(()), Err(e)) => Err(e),
            (Err(a), Err(b)) => Err(RecordError::Several(vec![a, b])),
        }
    }

    fn each(&mut self, mut f: impl FnMut(&mut dyn Recorder)) {
        if self.finished {
            return;
        }
        if let Some(m) = self.mcap.as_mut() {
            f(m);
        }
        if let Some(r) = self.rerun.as_mut() {
            f(r);
        }
    }
}

impl Recorder for FileRecorder {
    fn begin_scenario(&mut self, info: &ScenarioInfo) {
        self.each(|r| r.begin_scenario(info));
    }
    fn end_scenario(&mut self, result: &ScenarioResult) {
        self.each(|r| r.end_scenario(result));
    }
    fn begin_run(&mut self, controller: &str, kind: &str) {
        self.each(|r| r.begin_run(controller, kind));
    }
    fn wants_steps(&self) -> bool {
        !self.finished
    }
    fn step(&mut self, record: &StepRecord) {
        self.each(|r| r.step(record));
    }
    fn end_run(&mut self, metrics: &Metrics) {
        self.each(|r| r.end_run(metrics));
    }
    /// Records the interrupt, and sends both files beside the complete recordings of the
    /// name (`NAME.interrupted.mcap` / `.rrd`) so that a partial recording never replaces one.
    fn interrupted(&mut self, signal: &str) {
        self.each(|r| r.interrupted(signal));
        if self.finished {
            return;
        }
        for f in &mut self.files {
            *f = Self::interrupted_path(f);
        }
        if let Some(m) = self.mcap.as_mut() {
            m.retarget(&self.files[0]);
        }
        if let Some(r) = self.rerun.as_mut() {
            r.retarget(&self.files[1]);
        }
    }
}

impl Drop for FileRecorder {
    /// A safety net: the normal path calls [`FileRecorder::finish`] and reports its errors.
    fn drop(&mut self) {
        if !self.finished {
            if let Err(e) = self.finish() {
                eprintln!("warning: {e}");
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_names_come_from_the_scenario_name() {
        let (m, r) = FileRecorder::paths(Path::new("out"), "paper_friction");
        assert_eq!(m, Path::new("out/paper_friction.mcap"));
        assert_eq!(r, Path::new("out/paper_friction.rrd"));
        assert_eq!(file_stem("a b/c"), "a_b_c");
        assert_eq!(file_stem(".."), "scenario..");
    }
}

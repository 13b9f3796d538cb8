//! What `sweep`, `montecarlo` and `merge` share: the thread pool, the progress bar, the
//! throughput line, and writing a study's JSON, CSV and report.

use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use super::CliError;
use crate::study::{table, write_report, Design, Shard, StudyError, StudyFile};

impl From<StudyError> for CliError {
    fn from(e: StudyError) -> Self {
        if e.is_bad_input() {
            CliError::bad_input(e)
        } else {
            CliError::internal(e)
        }
    }
}

/// Where a study's results go (`sweep`, `montecarlo`, `merge`).
#[derive(Args, Debug)]
pub(crate) struct OutputArgs {
    /// Write the study as JSON (`-`: stdout).
    #[arg(long, value_name = "FILE")]
    pub(crate) json: Option<PathBuf>,
    /// Write one CSV row per run (`-`: stdout).
    #[arg(long, value_name = "FILE")]
    pub(crate) csv: Option<PathBuf>,
    /// Write a Markdown summary and SVG charts into DIR (for a Monte Carlo also the worst
    /// run of each controller as a scenario file).
    #[arg(long, value_name = "DIR")]
    pub(crate) report: Option<PathBuf>,
    /// Another output (`montecarlo --junit -`) is stdout: the tables go to stderr.
    #[arg(skip)]
    pub(crate) stdout_taken: bool,
}

impl OutputArgs {
    pub(crate) fn outputs(&self) -> Outputs<'_> {
        Outputs {
            json: self.json.as_deref(),
            csv: self.csv.as_deref(),
            report: self.report.as_deref(),
            stdout_taken: self.stdout_taken,
        }
    }
}

/// How a study is spread (`sweep`, `montecarlo`).
#[derive(Args, Debug)]
pub(crate) struct SliceArgs {
    /// Run only shard K of N (the points i with i % N = K − 1); merge with `pathtrack merge`.
    #[arg(long, value_name = "K/N")]
    pub(crate) shard: Option<String>,
    /// Worker threads (default: one per core). The results do not depend on it.
    #[arg(long, value_name = "T")]
    pub(crate) threads: Option<usize>,
}

/// Runs a study of `runs` controller runs over `points` points on `threads` threads with a
/// progress bar, prints the throughput, and writes the outputs.
pub(crate) fn run_study(
    what: &str,
    runs: usize,
    points: usize,
    threads: Option<usize>,
    output: &OutputArgs,
    study: impl FnOnce(crate::study::Progress) -> Result<StudyFile, StudyError> + Send,
) -> Result<u8, CliError> {
    check_threads(threads)?;
    if points > MAX_STUDY_POINTS {
        return Err(CliError::bad_input(format!(
            "{what}: {points} points in one invocation, more than the limit of {MAX_STUDY_POINTS}: split the study with --shard K/N"
        )));
    }
    // No more threads than runs: a 4-run study needs no 64-thread pool.
    let threads = threads.map(|t| t.min(runs.max(1)));
    let bar = progress(runs, what);
    let start = Instant::now();
    let (result, threads) = with_threads(threads, || study(&|| bar.inc(1)))?;
    bar.finish_and_clear();
    let result = result?;
    throughput(runs, points, start, threads);
    emit(&result, &output.outputs())?;
    Ok(0)
}

/// The most worker threads `--threads` may ask for.
pub(crate) const MAX_THREADS: usize = 256;
/// The most points (sweep combinations, Monte Carlo runs) one `sweep` or `montecarlo`
/// invocation runs; a larger study runs as shards (`--shard K/N`) and `merge`.
pub(crate) const MAX_STUDY_POINTS: usize = 100_000;

/// `--threads T`: at least 1, at most [`MAX_THREADS`].
pub(crate) fn check_threads(threads: Option<usize>) -> Result<(), CliError> {
    match threads {
        Some(0) => Err(CliError::bad_input(
            "--threads 0: needs at least one thread",
        )),
        Some(t) if t > MAX_THREADS => Err(CliError::bad_input(format!(
            "--threads {t}: more than the limit of {MAX_THREADS}"
        ))),
        _ => Ok(()),
    }
}

/// Parses `--shard K/N`.
pub(crate) fn shard(arg: Option<&str>) -> Result<Option<Shard>, CliError> {
    arg.map(|s| s.parse::<Shard>())
        .transpose()
        .map_err(CliError::from)
}

/// Runs `f` on a pool of `threads` threads (`None`: rayon's global pool, one thread per
/// core unless `RAYON_NUM_THREADS` says otherwise); returns its result and the thread count.
pub(crate) fn with_threads<T: Send>(
    threads: Option<usize>,
    f: impl FnOnce() -> T + Send,
) -> Result<(T, usize), CliError> {
    match threads {
        None => Ok((f(), rayon::current_num_threads())),
        Some(0) => Err(CliError::bad_input(
            "--threads 0: needs at least one thread",
        )),
        Some(t) => {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(t)
                .build()
                .map_err(CliError::internal)?;
            Ok((pool.install(f), t))
        }
    }
}

/// A progress bar of `total` controller runs on stderr (hidden when stderr is not a
/// terminal).
pub(crate) fn progress(total: usize, what: &str) -> ProgressBar {
    let bar = ProgressBar::with_draw_target(Some(total as u64), ProgressDrawTarget::stderr());
    bar.set_style(
        ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} runs, {per_sec}, eta {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    bar.set_message(what.to_string());
    bar
}

/// The throughput line on stderr.
pub(crate) fn throughput(runs: usize, points: usize, start: Instant, threads: usize) {
    let s = start.elapsed().as_secs_f64();
    eprintln!(
        "{runs} controller runs ({points} points) in {s:.2} s: {:.1} runs/s on {threads} thread(s)",
        runs as f64 / s.max(1e-9)
    );
}

/// The tables of a study, as text.
pub(crate) fn tables(study: &StudyFile) -> String {
    match study.design {
        Design::Sweep { .. } => table::sweep_table(study).text(),
        Design::MonteCarlo { .. } => format!(
            "{}\n{}",
            table::status_table(study).text(),
            table::percentile_table(study).text()
        ),
    }
}

/// Where the outputs of a study go.
pub(crate) struct Outputs<'a> {
    pub(crate) json: Option<&'a Path>,
    pub(crate) csv: Option<&'a Path>,
    pub(crate) report: Option<&'a Path>,
    pub(crate) stdout_taken: bool,
}

fn is_stdout(p: Option<&Path>) -> bool {
    p.is_some_and(|p| p == Path::new("-"))
}

/// Prints the tables (to stderr when the JSON or CSV goes to stdout) and writes the outputs.
pub(crate) fn emit(study: &StudyFile, out: &Outputs) -> Result<(), CliError> {
    let header = format!(
        "{} of {} ({} of {} points{}):",
        match study.design {
            Design::Sweep { .. } => "sweep",
            Design::MonteCarlo { .. } => "Monte Carlo",
        },
        study.scenario,
        study.points.len(),
        study.total_points,
        study
            .shard
            .map_or(String::new(), |s| format!(", shard {s}"))
    );
    let text = format!("{header}\n{}", tables(study));
    if is_stdout(out.json) || is_stdout(out.csv) || out.stdout_taken {
        eprint!("{text}");
    } else {
        print!("{text}");
    }
    let write = |path: &Path, what: &str, body: String| -> Result<(), CliError> {
        if path == Path::new("-") {
            print!("{body}");
        } else {
            write_atomic(path, body.as_bytes())
                .map_err(|e| CliError::from(StudyError::write(path, e)))?;
            eprintln!("wrote {what} {}", path.display());
        }
        Ok(())
    };
    if let Some(p) = out.json {
        write(p, "JSON", study.to_json()?)?;
    }
    if let Some(p) = out.csv {
        write(p, "CSV", table::csv(study))?;
    }
    if let Some(dir) = out.report {
        let files: Vec<PathBuf> = write_report(study, dir)?;
        eprintln!(
            "wrote the report {} ({} files)",
            dir.join("summary.md").display(),
            files.len()
        );
    }
    Ok(())
}

/// Writes `bytes` to `path` through a temporary file renamed into place: a reader (or a
/// `merge`) never sees a half-written study file.
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    crate::record::write_file(path, bytes)
}

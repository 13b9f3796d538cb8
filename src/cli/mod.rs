//! The command line: parse, run, map errors to exit codes (0 ok, 1 a bound violated,
//! 2 bad input, 3 an internal failure such as a recording that could not be written).
//!
//! Public: [`main`], every `pathtrack` command for a binary of your own (register your
//! controller kinds first, `examples/custom_controller.rs`). The commands' parts are private.

mod check_cmd;
mod merge_cmd;
mod mismatch_cmd;
mod model_cmd;
mod montecarlo_cmd;
mod plan_cmd;
mod run_cmd;
mod study_out;
mod sweep_cmd;
mod table;

mod limits;

pub use limits::{limits, limits_table, Limit};
// The limits of the study commands, for the documented limits ([`limits`]).
pub(crate) use study_out::{MAX_STUDY_POINTS, MAX_THREADS};
pub(crate) use sweep_cmd::MAX_SWEEP_COMBINATIONS;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Exit code for a violated bound.
pub(crate) const EXIT_VIOLATION: u8 = 1;
/// Exit code for bad input (URDF, scenario, command line).
pub(crate) const EXIT_BAD_INPUT: u8 = 2;
/// Exit code for an internal failure.
pub(crate) const EXIT_INTERNAL: u8 = 3;

/// A failure of a command, with the exit code it maps to.
#[derive(Debug)]
pub(crate) struct CliError {
    pub(crate) code: u8,
    pub(crate) message: String,
}

impl CliError {
    pub(crate) fn bad_input(e: impl std::fmt::Display) -> Self {
        CliError {
            code: EXIT_BAD_INPUT,
            message: e.to_string(),
        }
    }
    pub(crate) fn internal(e: impl std::fmt::Display) -> Self {
        CliError {
            code: EXIT_INTERNAL,
            message: e.to_string(),
        }
    }
}

/// The command line's arguments: public only for `tests/suite/ci_gate.rs`, which parses the CI
/// recipes' command lines with it; not part of the documented surface ([`main`] is).
#[doc(hidden)]
#[derive(Parser, Debug)]
#[command(
    name = "pathtrack",
    version,
    about = "Path-tracking controllers under torque saturation (Arai & Tachi) against a Rapier physics plant"
)]
pub struct Cli {
    #[command(subcommand)]
    pub(crate) command: Option<Command>,
}

#[derive(Subcommand, Debug)]
pub(crate) enum Command {
    /// Print a URDF's chain and, at a state, the tip, M, b and J2.
    Model(model_cmd::ModelArgs),
    /// Print a scenario's plant (its own URDF with [plant.mismatch]) beside the controllers'
    /// model, with their differences and the two tips at a state.
    Mismatch(mismatch_cmd::MismatchArgs),
    /// Plan the minimum-time profile of a scenario's path.
    Plan(plan_cmd::PlanArgs),
    /// Run scenarios (default: the built-in paper friction case) and print the metrics.
    Run(run_cmd::RunArgs),
    /// Run scenarios (default: every file in scenarios/) and check their `[expect]` bounds.
    Check(check_cmd::CheckArgs),
    /// Sweep numeric scenario keys (cartesian product), every combination in parallel.
    Sweep(sweep_cmd::SweepArgs),
    /// Seeded Monte Carlo over a scenario's `[montecarlo]` distributions, in parallel.
    Montecarlo(montecarlo_cmd::MonteCarloArgs),
    /// Merge the shard files of a sweep or Monte Carlo study into the whole study.
    Merge(merge_cmd::MergeArgs),
}

/// Runs the command line; returns the process exit code.
pub fn main() -> ExitCode {
    quiet_broken_pipe();
    // `ulimit -f`: a write beyond the limit fails (exit 3 naming the file) instead of killing.
    crate::interrupt::ignore_file_size_signal();
    // SIGINT / SIGTERM: exit 130 / 143, with no controller process left (see the module).
    crate::interrupt::install();
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) if e.use_stderr() => {
            eprintln!("error: {}", one_line_usage_error(&e.render().to_string()));
            return ExitCode::from(EXIT_BAD_INPUT);
        }
        Err(e) => {
            let _ = e.print();
            return ExitCode::from(0);
        }
    };
    let result = match cli.command {
        None => run_cmd::run(run_cmd::RunArgs::default()),
        Some(Command::Model(a)) => model_cmd::run(a),
        Some(Command::Mismatch(a)) => mismatch_cmd::run(a),
        Some(Command::Plan(a)) => plan_cmd::run(a),
        Some(Command::Run(a)) => run_cmd::run(a),
        Some(Command::Check(a)) => check_cmd::run(a),
        Some(Command::Sweep(a)) => sweep_cmd::run(a),
        Some(Command::Montecarlo(a)) => montecarlo_cmd::run(a),
        Some(Command::Merge(a)) => merge_cmd::run(a),
    };
    match result {
        Ok(code) => ExitCode::from(code),
        Err(e) => {
            // One line per error (several recording errors are one each).
            for line in e.message.lines().filter(|l| !l.trim().is_empty()) {
                eprintln!("error: {}", tidy_message(line));
            }
            ExitCode::from(e.code)
        }
    }
}

/// A command-line error of clap (the error, a tip, the usage) as one line: the error, then the
/// usage and the pointer to `--help` in brackets.
fn one_line_usage_error(rendered: &str) -> String {
    let mut lines = rendered.lines().map(str::trim).filter(|l| !l.is_empty());
    let first = lines
        .next()
        .unwrap_or("bad command line")
        .trim_start_matches("error:")
        .trim();
    let rest: Vec<&str> = lines
        .filter(|l| l.starts_with("Usage:") || l.starts_with("tip:"))
        .collect();
    let mut out = tidy_message(first);
    if !rest.is_empty() {
        out.push_str(&format!(
            " ({}; see --help)",
            tidy_message(&rest.join("; "))
        ));
    }
    out
}

/// Longest line of an error message shown, characters (a hostile input's 16 MB line is cut).
pub(crate) const MAX_MESSAGE_CHARS: usize = 2000;

/// An error message made fit for a terminal and a log: control characters (a raw CR, an escape
/// sequence) shown escaped, every number of more than 20 digits (an f64 printed in full, such
/// as 1e300) in scientific notation, and the line cut at `MAX_MESSAGE_CHARS`. Public (hidden)
/// for the Python package (`python/`), whose errors are the command line's word for word.
#[doc(hidden)]
pub fn tidy_message(message: &str) -> String {
    let chars: Vec<char> = message.chars().collect();
    let mut out = String::with_capacity(message.len().min(4 * MAX_MESSAGE_CHARS));
    let mut i = 0;
    let mut shown = 0usize;
    while i < chars.len() {
        if shown >= MAX_MESSAGE_CHARS {
            out.push_str(&format!("… ({} more characters)", chars.len() - i));
            break;
        }
        let c = chars[i];
        if c.is_ascii_digit() && (i == 0 || !chars[i - 1].is_alphanumeric()) {
            let end = (i..chars.len())
                .find(|&k| !(chars[k].is_ascii_digit() || chars[k] == '.'))
                .unwrap_or(chars.len());
            let token: String = chars[i..end].iter().collect();
            let token = token.trim_end_matches('.');
            let digits = token.chars().filter(char::is_ascii_digit).count();
            match token.parse::<f64>() {
                Ok(v) if digits > 20 => out.push_str(&format!("{v:e}")),
                _ => out.push_str(token),
            }
            shown += token.chars().count();
            i += token.chars().count();
            continue;
        }
        if c.is_control() {
            out.extend(c.escape_debug());
        } else {
            out.push(c);
        }
        shown += 1;
        i += 1;
    }
    out
}

/// A closed stdout (`pathtrack model .. | head -1`) ends the process quietly with exit 0
/// instead of the standard library's "failed printing to stdout" panic. Everything written
/// before (recordings, study files) is complete: files are renamed into place when finished.
fn quiet_broken_pipe() {
    let default = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let payload = info.payload();
        let msg = payload
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| payload.downcast_ref::<&str>().copied())
            .unwrap_or("");
        if msg.starts_with("failed printing to stdout") && msg.contains("Broken pipe") {
            std::process::exit(0);
        }
        default(info)
    }));
}

/// Loads scenario files; an empty list gives the built-in default.
pub(crate) fn load_scenarios(
    files: &[PathBuf],
) -> Result<Vec<crate::scenario::Scenario>, CliError> {
    if files.is_empty() {
        return Ok(vec![crate::scenario::Scenario::builtin_default()]);
    }
    files
        .iter()
        .map(|f| crate::scenario::Scenario::load(f).map_err(CliError::bad_input))
        .collect()
}

/// Parses `--package-path NAME=DIR` values (where `package://NAME/...` mesh files are) and puts
/// them before each scenario's own `robot.package_paths`, so that the command line wins.
pub(crate) fn apply_package_paths(
    values: &[String],
    scenarios: &mut [crate::scenario::Scenario],
) -> Result<(), CliError> {
    let mut parsed = Vec::new();
    for v in values {
        let Some((name, dir)) = v.split_once('=') else {
            return Err(CliError::bad_input(format!(
                "--package-path '{}': expected NAME=DIR (e.g. --package-path my_robot=./my_robot_description)",
                v.escape_debug()
            )));
        };
        if !crate::scenario::valid_package_name(name) {
            return Err(CliError::bad_input(format!(
                "--package-path '{}': '{}' is not a package name (not empty, no '/', '\\', '=' or spaces)",
                v.escape_debug(),
                name.escape_debug()
            )));
        }
        if dir.is_empty() {
            return Err(CliError::bad_input(format!(
                "--package-path '{}': the directory is empty",
                v.escape_debug()
            )));
        }
        parsed.push((name.to_string(), PathBuf::from(dir)));
    }
    if !parsed.is_empty() {
        for s in scenarios {
            let mut paths = parsed.clone();
            paths.append(&mut s.package_paths);
            s.package_paths = paths;
        }
    }
    Ok(())
}

/// Parses a comma-separated list of finite numbers.
pub(crate) fn parse_list(s: &str) -> Result<Vec<f64>, String> {
    crate::study::parse_values(s)
}

/// Refuses an output that is one of the inputs, or another output (issue 39 item 12): the same
/// file after resolving links (the same device and inode), such as `check self.toml --junit
/// self.toml` or `merge a.json b.json --json a.json`. `-` (stdout) and outputs that do not
/// exist yet are never the same file as anything. `outputs` are `(flag, path)`.
pub(crate) fn refuse_same_files(
    inputs: &[&std::path::Path],
    outputs: &[(&str, Option<&std::path::Path>)],
) -> Result<(), CliError> {
    use std::os::unix::fs::MetadataExt;
    let id = |p: &std::path::Path| {
        std::fs::metadata(p)
            .ok()
            .filter(|m| m.is_file())
            .map(|m| (m.dev(), m.ino()))
    };
    let mut seen: Vec<(&str, &std::path::Path, (u64, u64))> = Vec::new();
    for (flag, out) in outputs {
        let Some(out) = out.filter(|p| *p != std::path::Path::new("-")) else {
            continue;
        };
        let Some(o) = id(out) else { continue };
        for input in inputs {
            if id(input) == Some(o) {
                return Err(CliError::bad_input(format!(
                    "{flag} {}: is the input {} (the same file): it would be overwritten; write the output elsewhere",
                    out.display(),
                    input.display()
                )));
            }
        }
        if let Some((other, p, _)) = seen.iter().find(|(_, _, i)| *i == o) {
            return Err(CliError::bad_input(format!(
                "{flag} {}: is the file of {other} {} too: give each output its own file",
                out.display(),
                p.display()
            )));
        }
        seen.push((flag, out, o));
    }
    Ok(())
}

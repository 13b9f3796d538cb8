//! `--junit FILE`: the bounds of `check` (and of `montecarlo`) as JUnit XML, the format that
//! GitHub Actions, GitLab, Jenkins and Azure show as test results. The document follows the
//! schema of Jenkins' xUnit plugin (`junit-10.xsd`, kept in `tests/fixtures/`):
//!
//! - `<testsuites>` with the totals, then one `<testsuite>` per scenario: `name` the scenario's
//!   name, `file` its file, `time` its wall time (s, three decimals), `<properties>` with the
//!   bench version, the scenario hash and the runs the bounds hold over;
//! - one `<testcase>` per bound, `classname` the scenario, `name` `<controller>.<metric>`
//!   (`arai-tachi.max_normal_error_m`, `arai-tachi.p95_settle_time_s`);
//! - a violated bound has a `<failure message="…">` naming the measured value, the bound and
//!   why (by how much, or why the metric is undefined); a bound of a controller whose run
//!   faulted has an `<error type="fault">` instead; a scenario that could not be read or
//!   prepared is a suite with one `<error>` test case (`load` or `prepare`).

use std::io::Write as _;
use std::path::{Path, PathBuf};

use quick_xml::events::BytesText;
use quick_xml::Writer;

use crate::bench::check::Outcome;
use crate::scenario::Scenario;
use crate::sim::{ScenarioResult, Status};
use crate::study::{scenario_hash, BENCH_VERSION};

/// How one test case ended.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum CaseResult {
    Passed,
    /// A violated bound.
    Failure {
        message: String,
    },
    /// The run it is about faulted, or the scenario could not be run at all.
    Error {
        kind: String,
        message: String,
    },
}

/// One `<testcase>`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Case {
    /// `<controller>.<metric>` (or `load`, `prepare`).
    pub(crate) name: String,
    pub(crate) result: CaseResult,
}

/// One `<testsuite>`: a scenario.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Suite {
    pub(crate) name: String,
    pub(crate) file: PathBuf,
    /// Wall time, s.
    pub(crate) time_s: f64,
    /// `(name, value)` of `<properties>`.
    pub(crate) properties: Vec<(String, String)>,
    pub(crate) cases: Vec<Case>,
    /// Warnings (meshes that could not be drawn), as `<system-err>`.
    pub(crate) warnings: Vec<String>,
}

impl Suite {
    /// The suite of a scenario whose bounds were checked: `outcomes` (one per `[expect]`
    /// bound, in order) against `results` (the runs they hold over), in `time_s` of wall
    /// time. `montecarlo`: the runs and seed when the bounds hold over a Monte Carlo study.
    pub(crate) fn checked(
        scenario: &Scenario,
        outcomes: &[Outcome],
        results: &[ScenarioResult],
        montecarlo: Option<(usize, u64)>,
        time_s: f64,
        warnings: &[String],
    ) -> Suite {
        let mut properties = vec![
            ("bench_version".to_string(), BENCH_VERSION.to_string()),
            ("scenario_hash".to_string(), scenario_hash(&scenario.text)),
        ];
        match montecarlo {
            Some((runs, seed)) => {
                properties.push(("montecarlo_runs".into(), runs.to_string()));
                properties.push(("montecarlo_seed".into(), seed.to_string()));
            }
            None => properties.push(("runs_per_controller".into(), "1".into())),
        }
        let cases = outcomes
            .iter()
            .map(|o| {
                let name = format!("{}.{}", o.controller, o.metric);
                if o.pass {
                    return Case {
                        name,
                        result: CaseResult::Passed,
                    };
                }
                let text = format!(
                    "{name}: measured {} against bound {}: {}",
                    o.value_text(),
                    o.bound_text(),
                    o.why()
                );
                let runs: Vec<_> = results
                    .iter()
                    .flat_map(|r| r.runs.iter())
                    .filter(|m| m.controller == o.controller)
                    .collect();
                let faulted: Vec<_> = runs.iter().filter(|m| m.status == Status::Fault).collect();
                let result = match faulted.first() {
                    Some(m) => CaseResult::Error {
                        kind: "fault".into(),
                        message: if runs.len() == 1 {
                            format!("the run of {} faulted: {}; {text}", o.controller, m.reason)
                        } else {
                            format!(
                                "{} of {} runs of {} faulted (e.g. {}); {text}",
                                faulted.len(),
                                runs.len(),
                                o.controller,
                                m.reason
                            )
                        },
                    },
                    None => CaseResult::Failure { message: text },
                };
                Case { name, result }
            })
            .collect();
        Suite {
            name: scenario.name.clone(),
            file: scenario.file.clone(),
            time_s,
            properties,
            cases,
            warnings: warnings.to_vec(),
        }
    }

    /// A scenario that could not be read (`case` = `load`) or prepared (`prepare`: its URDF,
    /// path or plan refused): one test case with an `<error>`.
    pub(crate) fn error(
        name: &str,
        file: &Path,
        text: Option<&str>,
        case: &str,
        message: &str,
    ) -> Suite {
        let mut properties = vec![("bench_version".to_string(), BENCH_VERSION.to_string())];
        if let Some(t) = text {
            properties.push(("scenario_hash".into(), scenario_hash(t)));
        }
        Suite {
            name: name.to_string(),
            file: file.to_path_buf(),
            time_s: 0.0,
            properties,
            cases: vec![Case {
                name: case.to_string(),
                result: CaseResult::Error {
                    kind: if case == "load" {
                        "unreadable scenario".into()
                    } else {
                        "scenario not prepared".into()
                    },
                    message: message.to_string(),
                },
            }],
            warnings: Vec::new(),
        }
    }

    pub(crate) fn failures(&self) -> usize {
        self.cases
            .iter()
            .filter(|c| matches!(c.result, CaseResult::Failure { .. }))
            .count()
    }

    pub(crate) fn errors(&self) -> usize {
        self.cases
            .iter()
            .filter(|c| matches!(c.result, CaseResult::Error { .. }))
            .count()
    }
}

/// Text that XML 1.0 can hold: characters it forbids (control characters other than tab,
/// newline and carriage return, U+FFFE, U+FFFF), which a controller process's reply quoted in
/// a reason may contain, become U+FFFD.
fn clean(s: &str) -> String {
    s.chars()
        .map(|c| match c {
            '\t' | '\n' | '\r' => c,
            c if (c as u32) < 0x20 || c == '\u{FFFE}' || c == '\u{FFFF}' => '\u{FFFD}',
            c => c,
        })
        .collect()
}

/// Seconds with three decimals (the schema's `SUREFIRE_TIME`).
fn seconds(t: f64) -> String {
    format!("{:.3}", if t.is_finite() { t.max(0.0) } else { 0.0 })
}

/// The JUnit XML document of `suites` under `<testsuites name="…">`.
pub(crate) fn to_xml(name: &str, suites: &[Suite]) -> String {
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    // Writing into a Vec cannot fail.
    let written = write_document(&mut w, name, suites);
    debug_assert!(written.is_ok());
    String::from_utf8(w.into_inner()).unwrap_or_default()
}

fn write_document(w: &mut Writer<Vec<u8>>, name: &str, suites: &[Suite]) -> std::io::Result<()> {
    let tests: usize = suites.iter().map(|s| s.cases.len()).sum();
    let failures: usize = suites.iter().map(Suite::failures).sum();
    let errors: usize = suites.iter().map(Suite::errors).sum();
    let time: f64 = suites.iter().map(|s| s.time_s).sum();
    w.get_mut()
        .write_all(b"<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n")?;
    w.create_element("testsuites")
        .with_attribute(("name", clean(name).as_str()))
        .with_attribute(("tests", tests.to_string().as_str()))
        .with_attribute(("failures", failures.to_string().as_str()))
        .with_attribute(("errors", errors.to_string().as_str()))
        .with_attribute(("time", seconds(time).as_str()))
        .write_inner_content(|w| {
            for s in suites {
                write_suite(w, s)?;
            }
            Ok(())
        })?;
    w.get_mut().write_all(b"\n")
}

fn write_suite(w: &mut Writer<Vec<u8>>, s: &Suite) -> std::io::Result<()> {
    let name = clean(&s.name);
    w.create_element("testsuite")
        .with_attribute(("name", name.as_str()))
        .with_attribute(("tests", s.cases.len().to_string().as_str()))
        .with_attribute(("failures", s.failures().to_string().as_str()))
        .with_attribute(("errors", s.errors().to_string().as_str()))
        .with_attribute(("skipped", "0"))
        .with_attribute(("time", seconds(s.time_s).as_str()))
        .with_attribute(("file", clean(&s.file.display().to_string()).as_str()))
        .write_inner_content(|w| {
            w.create_element("properties").write_inner_content(|w| {
                for (k, v) in &s.properties {
                    w.create_element("property")
                        .with_attribute(("name", clean(k).as_str()))
                        .with_attribute(("value", clean(v).as_str()))
                        .write_empty()?;
                }
                Ok(())
            })?;
            for c in &s.cases {
                let case = w
                    .create_element("testcase")
                    .with_attribute(("classname", name.as_str()))
                    .with_attribute(("name", clean(&c.name).as_str()));
                match &c.result {
                    CaseResult::Passed => {
                        case.write_empty()?;
                    }
                    CaseResult::Failure { message } => {
                        let m = clean(message);
                        case.write_inner_content(|w| {
                            w.create_element("failure")
                                .with_attribute(("type", "bound violated"))
                                .with_attribute(("message", m.as_str()))
                                .write_text_content(BytesText::new(&m))?;
                            Ok(())
                        })?;
                    }
                    CaseResult::Error { kind, message } => {
                        let m = clean(message);
                        case.write_inner_content(|w| {
                            w.create_element("error")
                                .with_attribute(("type", clean(kind).as_str()))
                                .with_attribute(("message", m.as_str()))
                                .write_text_content(BytesText::new(&m))?;
                            Ok(())
                        })?;
                    }
                }
            }
            if !s.warnings.is_empty() {
                let text = clean(&s.warnings.join("\n"));
                w.create_element("system-err")
                    .write_text_content(BytesText::new(&text))?;
            }
            Ok(())
        })?;
    Ok(())
}

/// Writes the document to `path` atomically (a temporary file beside it renamed into place:
/// a CI step reading it sees the previous complete file or the new one).
/// `-` is stdout (as for the study commands' `--json -`).
pub(crate) fn write(path: &Path, name: &str, suites: &[Suite]) -> std::io::Result<()> {
    if path == Path::new("-") {
        let mut out = std::io::stdout().lock();
        out.write_all(to_xml(name, suites).as_bytes())?;
        return out.flush();
    }
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)?;
    }
    crate::record::write_file(path, to_xml(name, suites).as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn characters_xml_cannot_hold_are_replaced() {
        assert_eq!(clean("a\u{1}b\tc\nd\u{FFFF}"), "a\u{FFFD}b\tc\nd\u{FFFD}");
    }

    #[test]
    fn times_have_three_decimals_and_are_never_negative() {
        assert_eq!(seconds(1.23456), "1.235");
        assert_eq!(seconds(-1.0), "0.000");
        assert_eq!(seconds(f64::NAN), "0.000");
    }

    #[test]
    fn an_unreadable_scenario_is_one_error_case_and_the_totals_count_it() {
        let s = Suite::error(
            "x",
            Path::new("x.toml"),
            None,
            "load",
            "x.toml: <bad> & \"worse\"",
        );
        assert_eq!((s.failures(), s.errors()), (0, 1));
        let xml = to_xml("pathtrack check", &[s]);
        assert!(
            xml.contains("tests=\"1\" failures=\"0\" errors=\"1\""),
            "{xml}"
        );
        assert!(
            xml.contains("x.toml: &lt;bad&gt; &amp; &quot;worse&quot;"),
            "{xml}"
        );
    }
}

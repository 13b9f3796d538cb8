//! The CI gate's outputs (issue 29): `--junit FILE` (valid against Jenkins' xUnit
//! `junit-10.xsd`, one failure per violated bound naming the measured value and the bound,
//! `<error>` for a faulted run or an unreadable scenario), `--report DIR` (a static page with
//! inline SVG, no script, nothing fetched, links that resolve), and the CI recipes of
//! `docs/ci/` (every `pathtrack` command line in them accepted by the command line's parser).

use std::path::Path;
use std::process::Command;

use clap::Parser;
use quick_xml::events::Event;

use crate::common::{pathtrack, repo, scenario_variant};

/// One `<testcase>` of a JUnit file: its suite, classname, name, and its `<failure>` or
/// `<error>` (element, type, message).
#[derive(Debug)]
struct Case {
    suite: String,
    classname: String,
    name: String,
    outcome: Option<(String, String, String)>,
}

fn attr(e: &quick_xml::events::BytesStart, key: &str) -> String {
    e.try_get_attribute(key)
        .unwrap()
        .map(|a| a.unescape_value().unwrap().into_owned())
        .unwrap_or_default()
}

/// The test cases of a JUnit document.
fn cases(xml: &str) -> Vec<Case> {
    let mut reader = quick_xml::Reader::from_str(xml);
    let mut suite = String::new();
    let mut out: Vec<Case> = Vec::new();
    loop {
        match reader.read_event().unwrap() {
            Event::Start(e) | Event::Empty(e) => match e.name().as_ref() {
                b"testsuite" => suite = attr(&e, "name"),
                b"testcase" => out.push(Case {
                    suite: suite.clone(),
                    classname: attr(&e, "classname"),
                    name: attr(&e, "name"),
                    outcome: None,
                }),
                b"failure" | b"error" => {
                    let kind = String::from_utf8_lossy(e.name().as_ref()).into_owned();
                    out.last_mut().unwrap().outcome =
                        Some((kind, attr(&e, "type"), attr(&e, "message")));
                }
                _ => {}
            },
            Event::Eof => break,
            _ => {}
        }
    }
    out
}

/// Validates `file` against the xUnit plugin's schema with xmllint (libxml2-utils; `.ci/run`
/// installs it where it is missing).
fn validate(file: &Path) {
    let schema = repo("tests/fixtures/junit-10.xsd");
    let out = Command::new("xmllint")
        .arg("--noout")
        .arg("--schema")
        .arg(&schema)
        .arg(file)
        .output()
        .expect("xmllint not found: install libxml2-utils (.ci/run does)");
    assert!(
        out.status.success(),
        "{} is not valid against junit-10.xsd: {}{}",
        file.display(),
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// paper_friction with four bounds it violates: two measured beyond the bound (arai-tachi's
/// 0.459 mm against 0.3 mm, its 0.525 saturated fraction against a minimum of 0.6), an
/// undefined metric (the stalled computed-torque run's time ratio) and a status.
fn failing(dir: &Path) -> String {
    scenario_variant(dir, "paper_friction", "failing", |s| {
        s.replace(
            "max_normal_error_m = 0.5e-3 ",
            "max_normal_error_m = 0.3e-3 ",
        )
        .replace(
            "saturation_fraction = { min = 0.5 }",
            "saturation_fraction = { min = 0.6 }",
        )
        .replace(
            "[expect.computed-torque]\n",
            "[expect.computed-torque]\ntime_ratio = { max = 2.0 }\nstatus = \"completed\"\n",
        )
    })
}

#[test]
fn the_junit_file_of_a_failing_check_validates_and_has_one_failure_per_violated_bound() {
    let dir = tempfile::tempdir().unwrap();
    let f = failing(dir.path());
    let junit = dir.path().join("out/junit.xml");
    let (code, stdout, stderr) =
        pathtrack(&["check", &f, "--json", "--junit", junit.to_str().unwrap()]);
    // Exit codes unchanged: 1 for a violated bound.
    assert_eq!(code, Some(1), "{stdout}{stderr}");
    let outcomes: Vec<serde_json::Value> = serde_json::from_str(&stdout).unwrap();
    let violated: Vec<&serde_json::Value> =
        outcomes.iter().filter(|o| o["pass"] == false).collect();
    assert_eq!(violated.len(), 4, "{stdout}");
    validate(&junit);
    let xml = std::fs::read_to_string(&junit).unwrap();
    let cases = cases(&xml);
    assert_eq!(
        cases.len(),
        outcomes.len(),
        "one test case per bound: {xml}"
    );
    let failures: Vec<&Case> = cases
        .iter()
        .filter(|c| c.outcome.as_ref().is_some_and(|o| o.0 == "failure"))
        .collect();
    assert_eq!(failures.len(), violated.len(), "{xml}");
    assert!(
        cases
            .iter()
            .all(|c| c.outcome.as_ref().is_none_or(|o| o.0 == "failure")),
        "{xml}"
    );
    for o in &violated {
        let name = format!(
            "{}.{}",
            o["controller"].as_str().unwrap(),
            o["metric"].as_str().unwrap()
        );
        let case = failures
            .iter()
            .find(|c| c.name == name)
            .unwrap_or_else(|| panic!("{name}: {xml}"));
        // The scenario's `name` (the copy keeps paper_friction's).
        assert_eq!(case.classname, "paper_friction");
        assert_eq!(case.suite, "paper_friction");
        let message = &case.outcome.as_ref().unwrap().2;
        let (value, bound) = (o["value"].as_str().unwrap(), o["bound"].as_str().unwrap());
        assert!(
            message.contains(&format!("measured {value} against bound {bound}")),
            "{name}: {message}"
        );
    }
    let message = |name: &str| {
        failures
            .iter()
            .find(|c| c.name == name)
            .unwrap()
            .outcome
            .as_ref()
            .unwrap()
            .2
            .clone()
    };
    assert!(
        message("arai-tachi.max_normal_error_m").contains("above the maximum 0.0003 by"),
        "{xml}"
    );
    assert!(
        message("arai-tachi.saturation_fraction").contains("below the minimum 0.6 by"),
        "{xml}"
    );
    let undefined = message("computed-torque.time_ratio");
    assert!(
        undefined.contains("an undefined metric fails every bound on it")
            && undefined.contains("did not complete"),
        "{undefined}"
    );
    assert!(
        message("computed-torque.status").contains("the run did not end completed"),
        "{xml}"
    );
    // The suite's properties: the bench version and the scenario hash.
    let text = std::fs::read_to_string(&f).unwrap();
    assert!(
        xml.contains(&format!(
            "name=\"scenario_hash\" value=\"{}\"",
            pathtrack::study::scenario_hash(&text)
        )),
        "{xml}"
    );
    assert!(
        xml.contains(&format!(
            "name=\"bench_version\" value=\"{}\"",
            pathtrack::study::BENCH_VERSION
        )),
        "{xml}"
    );
    // The table and the exit code do not depend on --junit.
    let (code2, stdout2, _) = pathtrack(&["check", &f, "--json"]);
    assert_eq!((code2, stdout2), (code, stdout));
}

#[test]
fn a_faulted_run_is_a_junit_error_and_a_passing_check_has_no_failure() {
    let dir = tempfile::tempdir().unwrap();
    let faulty = repo("tests/fixtures/controllers/faulty.py");
    let f = scenario_variant(dir.path(), "paper_friction", "faulted", |s| {
        format!(
            "{s}\n[controller.crash]\nkind = \"process\"\ncommand = [\"python3\", \"{}\", \"crash\", \"300\"]\n\n[expect.crash]\nstatus = \"completed\"\ntime_ratio = {{ max = 2.0 }}\n",
            faulty.display()
        )
    });
    let junit = dir.path().join("junit.xml");
    let (code, stdout, stderr) = pathtrack(&["check", &f, "--junit", junit.to_str().unwrap()]);
    assert_eq!(code, Some(1), "{stdout}{stderr}");
    validate(&junit);
    let xml = std::fs::read_to_string(&junit).unwrap();
    let cases = cases(&xml);
    let errors: Vec<&Case> = cases
        .iter()
        .filter(|c| c.outcome.as_ref().is_some_and(|o| o.0 == "error"))
        .collect();
    assert_eq!(errors.len(), 2, "both bounds of the faulted run: {xml}");
    for c in &errors {
        let (_, kind, message) = c.outcome.as_ref().unwrap();
        assert!(c.name.starts_with("crash."), "{xml}");
        assert_eq!(kind, "fault");
        assert!(message.contains("the run of crash faulted"), "{message}");
    }
    // Every other bound (paper_friction's own) passes.
    assert!(
        cases
            .iter()
            .filter(|c| !c.name.starts_with("crash."))
            .all(|c| c.outcome.is_none()),
        "{xml}"
    );
    assert!(xml.contains("failures=\"0\" errors=\"2\""), "{xml}");
}

#[test]
fn an_unreadable_scenario_is_a_junit_error_and_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let good = scenario_variant(dir.path(), "paper_nominal", "good", |s| s);
    let bad = dir.path().join("broken.toml");
    std::fs::write(&bad, "name = \"broken\"\n[path\n").unwrap();
    let junit = dir.path().join("junit.xml");
    let report = dir.path().join("report");
    let (code, stdout, stderr) = pathtrack(&[
        "check",
        &good,
        bad.to_str().unwrap(),
        "--junit",
        junit.to_str().unwrap(),
        "--report",
        report.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(2), "{stdout}{stderr}");
    assert!(stderr.contains("broken.toml"), "{stderr}");
    validate(&junit);
    let xml = std::fs::read_to_string(&junit).unwrap();
    let cases = cases(&xml);
    assert_eq!(cases.len(), 1, "{xml}");
    let c = &cases[0];
    assert_eq!((c.suite.as_str(), c.name.as_str()), ("broken", "load"));
    let (element, kind, message) = c.outcome.as_ref().unwrap();
    assert_eq!(
        (element.as_str(), kind.as_str()),
        ("error", "unreadable scenario")
    );
    assert!(message.contains("broken.toml"), "{message}");
    assert!(
        xml.contains(&format!("file=\"{}\"", bad.display())),
        "{xml}"
    );
    let html = std::fs::read_to_string(report.join("index.html")).unwrap();
    assert!(
        html.contains("broken.toml") && html.contains("error"),
        "{html}"
    );
}

#[test]
fn montecarlo_writes_its_bounds_over_the_runs_as_junit() {
    let dir = tempfile::tempdir().unwrap();
    let junit = dir.path().join("mc.xml");
    let (code, stdout, stderr) = pathtrack(&[
        "montecarlo",
        "scenarios/mc_friction.toml",
        "--runs",
        "6",
        "--junit",
        junit.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(0), "{stdout}{stderr}");
    validate(&junit);
    let xml = std::fs::read_to_string(&junit).unwrap();
    let cases = cases(&xml);
    let names: Vec<&str> = cases.iter().map(|c| c.name.as_str()).collect();
    for n in [
        "arai-tachi.p50_settle_time_s",
        "time-scaling.completed_fraction",
        "arai-tachi.status",
    ] {
        assert!(names.contains(&n), "{n}: {xml}");
    }
    assert!(
        xml.contains("name=\"montecarlo_runs\" value=\"6\""),
        "{xml}"
    );
    // A shard's percentiles are not the study's.
    let (code, _, stderr) = pathtrack(&[
        "montecarlo",
        "scenarios/mc_friction.toml",
        "--runs",
        "6",
        "--shard",
        "1/2",
        "--junit",
        junit.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(
        stderr.contains("--junit") && stderr.contains("--shard"),
        "{stderr}"
    );
}

/// The `href` values of `<a>` elements.
fn hrefs(html: &str) -> Vec<String> {
    html.split("<a href=\"")
        .skip(1)
        .map(|r| r[..r.find('"').unwrap()].to_string())
        .collect()
}

fn assert_static(html: &str) {
    for banned in [
        "<script", "<link", "<img", "<iframe", "url(", "@import", "src=",
    ] {
        assert!(!html.contains(banned), "the report contains {banned}");
    }
    // The only addresses are the SVG namespace (a name, never fetched).
    let mut rest = html;
    while let Some(i) = rest.find("http") {
        assert!(
            rest[i..].starts_with("http://www.w3.org/2000/svg"),
            "an address in the report: {}",
            &rest[i..(i + 60).min(rest.len())]
        );
        rest = &rest[i + 4..];
    }
}

#[test]
fn the_check_report_is_static_with_figures_highlighted_failures_and_working_links() {
    let dir = tempfile::tempdir().unwrap();
    let f = failing(dir.path());
    let report = dir.path().join("report");
    let (code, stdout, stderr) = pathtrack(&["check", &f, "--report", report.to_str().unwrap()]);
    assert_eq!(code, Some(1), "{stdout}{stderr}");
    let html = std::fs::read_to_string(report.join("index.html")).unwrap();
    assert_static(&html);
    // Three figures of the scenario and one torque figure per controller.
    assert_eq!(
        html.matches("<svg").count(),
        6,
        "{}",
        &html[..2000.min(html.len())]
    );
    for title in [
        "Top view: desired path, tip paths, arm at the start",
        "Normal error",
        "Phase plane ṡ(s): MVC, plan, runs",
        "Joint torques of arai-tachi",
        "a joint at its limit",
        "arm at the start",
        "MVC ṡ_max(s)",
    ] {
        assert!(html.contains(title), "{title}");
    }
    assert_eq!(
        html.matches("<tr class=\"fail\">").count(),
        4,
        "the violated bounds highlighted"
    );
    let links = hrefs(&html);
    let files: Vec<&String> = links.iter().filter(|l| !l.starts_with('#')).collect();
    assert_eq!(files.len(), 2, "{links:?}");
    for l in files {
        let p = report.join(l);
        assert!(
            p.is_file() && std::fs::metadata(&p).unwrap().len() > 1000,
            "{}",
            p.display()
        );
    }
}

#[test]
fn the_run_report_links_the_recordings_of_out() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("rec");
    let report = dir.path().join("pages/report");
    let (code, stdout, stderr) = pathtrack(&[
        "run",
        "scenarios/paper_nominal.toml",
        "--out",
        out.to_str().unwrap(),
        "--report",
        report.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(0), "{stdout}{stderr}");
    let html = std::fs::read_to_string(report.join("index.html")).unwrap();
    assert_static(&html);
    assert_eq!(html.matches("<svg").count(), 6);
    let links: Vec<String> = hrefs(&html)
        .into_iter()
        .filter(|l| !l.starts_with('#'))
        .collect();
    assert_eq!(
        links,
        [
            "../../rec/paper_nominal.mcap",
            "../../rec/paper_nominal.rrd"
        ]
    );
    for l in &links {
        assert!(report.join(l).is_file(), "{l}");
    }
    assert!(
        !html.contains("<tr class=\"fail\">"),
        "paper_nominal meets its bounds"
    );
}

/// Every command line of a shell script that starts with `pathtrack`, continuations joined.
fn pathtrack_lines(script: &str) -> Vec<String> {
    let joined = script.replace("\\\n", " ");
    joined
        .lines()
        .map(str::trim)
        .filter(|l| l.starts_with("pathtrack "))
        .map(String::from)
        .collect()
}

fn strings(y: &yaml_rust2::Yaml, out: &mut Vec<String>) {
    use yaml_rust2::Yaml;
    match y {
        Yaml::String(s) => out.push(s.clone()),
        Yaml::Array(a) => a.iter().for_each(|v| strings(v, out)),
        Yaml::Hash(h) => h.iter().for_each(|(k, v)| {
            strings(k, out);
            strings(v, out)
        }),
        _ => {}
    }
}

#[test]
fn every_pathtrack_command_of_the_ci_recipes_parses() {
    let mut total = 0;
    for file in ["docs/ci/github-actions.yml", "docs/ci/gitlab-ci.yml"] {
        let text = std::fs::read_to_string(repo(file)).unwrap();
        let docs = yaml_rust2::YamlLoader::load_from_str(&text)
            .unwrap_or_else(|e| panic!("{file}: not YAML: {e}"));
        let mut all = Vec::new();
        for d in &docs {
            strings(d, &mut all);
        }
        let lines: Vec<String> = all.iter().flat_map(|s| pathtrack_lines(s)).collect();
        assert!(
            lines
                .iter()
                .any(|l| l.contains("check") && l.contains("--junit") && l.contains("--report")),
            "{file}: no `pathtrack check --junit … --report …`: {lines:?}"
        );
        assert!(text.contains("cargo install --locked --path ."), "{file}");
        for l in &lines {
            let words = shlex::split(l).unwrap_or_else(|| panic!("{file}: {l}: not shell words"));
            if let Err(e) = pathtrack::cli::Cli::try_parse_from(&words) {
                panic!("{file}: `{l}` is refused by the command line: {e}");
            }
            total += 1;
        }
        // The documentation shows the files as they are.
        let doc = std::fs::read_to_string(repo("docs/ci.md")).unwrap();
        assert!(
            doc.contains(file.trim_start_matches("docs/")),
            "docs/ci.md does not name {file}"
        );
    }
    assert!(total >= 3, "{total} command lines");
}

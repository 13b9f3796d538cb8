//! Bad input to `sweep`, `montecarlo` and `merge`: one clear error line, exit code 2, no
//! panic.

use std::path::Path;
use std::process::Command;

fn scenario(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join(name)
        .display()
        .to_string()
}

fn assert_bad_input(args: &[&str], mentions: &str) {
    let out = Command::new(env!("CARGO_BIN_EXE_pathtrack"))
        .args(args)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
    assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    let lines: Vec<&str> = stderr.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "{args:?}: one error line, got {stderr}");
    assert!(lines[0].starts_with("error: "), "{args:?}: {stderr}");
    assert!(lines[0].contains(mentions), "{args:?}: {stderr}");
}

#[test]
fn bad_sweeps_are_refused_with_one_line() {
    let f = scenario("paper_friction.toml");
    assert_bad_input(
        &["sweep", &f, "--set", "controller.arai-tachi.omegaa=10,20"],
        "omegaa",
    );
    assert_bad_input(
        &["sweep", &f, "--set", "controller.arai-tachi.omega=10,fast"],
        "'fast' is not a finite number",
    );
    assert_bad_input(&["sweep", &f, "--set", "nosuch.key=1"], "nosuch");
    assert_bad_input(&["sweep", &f, "--set", "path.type=1"], "path.type");
    assert_bad_input(
        &["sweep", &f, "--set", "controller.arai-tachi.omega=-5"],
        "controller.arai-tachi.omega",
    );
    assert_bad_input(
        &[
            "sweep",
            &f,
            "--set",
            "controller.arai-tachi.omega=10",
            "--shard",
            "3/2",
        ],
        "--shard 3/2",
    );
}

#[test]
fn bad_monte_carlo_options_are_refused_with_one_line() {
    let f = scenario("mc_friction.toml");
    assert_bad_input(&["montecarlo", &f, "--runs", "0"], "--runs 0");
    assert_bad_input(
        &["montecarlo", &f, "--runs", "4", "--shard", "3/2"],
        "--shard 3/2",
    );
    assert_bad_input(
        &["montecarlo", &f, "--runs", "4", "--shard", "0/2"],
        "--shard 0/2",
    );
    assert_bad_input(
        &["montecarlo", &f, "--runs", "4", "--threads", "0"],
        "--threads 0",
    );
    assert_bad_input(
        &[
            "montecarlo",
            &scenario("paper_friction.toml"),
            "--runs",
            "4",
        ],
        "[montecarlo]",
    );
}

#[test]
fn bad_merges_are_refused_with_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let junk = dir.path().join("junk.json");
    std::fs::write(&junk, "{\"not\": \"a study\"}").unwrap();
    let junk = junk.display().to_string();
    assert_bad_input(&["merge", &junk], "not a pathtrack study file");
    assert_bad_input(&["merge", "/nonexistent/shard.json"], "cannot read");
}

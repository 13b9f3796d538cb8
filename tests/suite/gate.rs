//! The CI gate's semantics: strict bound tables, undefined metrics that fail every bound on
//! them, and plans that fail their own verification refused (issue 9; repro cases 07 and 18
//! of the hostile-input cases, `tests/fixtures/bad_input/`).

use std::path::Path;

use crate::common::{pathtrack, scenario_variant};

fn variant(dir: &Path, base: &str, name: &str, edit: impl Fn(String) -> String) -> String {
    scenario_variant(dir, base, name, edit)
}

/// Appends `lines` to the arai-tachi bounds of paper_nominal (its last `[expect]` table is
/// time-scaling's, so the lines go right after `[expect.arai-tachi]`).
fn with_bounds(lines: &'static str) -> impl Fn(String) -> String {
    move |s| {
        s.replace(
            "[expect.arai-tachi]\n",
            &format!("[expect.arai-tachi]\n{lines}\n"),
        )
    }
}

#[test]
fn repro_07_bound_typo_mxa() {
    // `{ min = 0.5, mxa = 0.1 }` was accepted as `{ min = 0.5 }`.
    let dir = tempfile::tempdir().unwrap();
    let f = variant(dir.path(), "paper_friction", "typo", |s| {
        s.replace(
            "saturation_fraction = { min = 0.5 }",
            "saturation_fraction = { min = 0.5, mxa = 1.0 }",
        )
    });
    let (code, stdout, stderr) = pathtrack(&["check", &f]);
    assert_eq!(code, Some(2), "{stdout}{stderr}");
    assert!(
        stderr.contains("expect.arai-tachi.saturation_fraction.mxa")
            && stderr.contains("typo.toml"),
        "{stderr}"
    );
    assert_eq!(stderr.trim().lines().count(), 1, "one line: {stderr}");
}

#[test]
fn an_empty_bound_table_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let f = variant(
        dir.path(),
        "paper_nominal",
        "empty",
        with_bounds("rms_normal_error_m = {}"),
    );
    let (code, _, stderr) = pathtrack(&["check", &f]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(
        stderr.contains("expect.arai-tachi.rms_normal_error_m") && stderr.contains("empty"),
        "{stderr}"
    );
}

#[test]
fn the_plant_sanity_figure_is_not_a_bound() {
    let dir = tempfile::tempdir().unwrap();
    let f = variant(
        dir.path(),
        "paper_nominal",
        "sanity",
        with_bounds("max_torque_excess = 0.0"),
    );
    let (code, _, stderr) = pathtrack(&["check", &f]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(
        stderr.contains("expect.arai-tachi.max_torque_excess")
            && stderr.contains("max_eq17_excess"),
        "{stderr}"
    );
}

#[test]
fn a_stalled_run_fails_a_min_only_time_bound_with_a_message() {
    // Out of time at 0.5 s of a 0.95 s plan: stalled. Its completion time is undefined, which
    // used to read as +∞ and pass `{ min = 1.0 }`.
    let dir = tempfile::tempdir().unwrap();
    let f = variant(dir.path(), "paper_nominal", "stalled", |s| {
        let s = s.replace("max_time = 3.0", "max_time = 0.5");
        let s = s.replace(
            "time_ratio = { min = 0.999, max = 1.002 }",
            "time_ratio = { min = 1.0 }",
        );
        s.replace("status = \"completed\"\n", "")
    });
    let (code, stdout, stderr) = pathtrack(&["check", &f]);
    assert_eq!(code, Some(1), "{stdout}{stderr}");
    let line = stdout
        .lines()
        .find(|l| l.contains("arai-tachi") && l.contains("time_ratio"))
        .unwrap_or_else(|| panic!("no time_ratio outcome:\n{stdout}"));
    assert!(
        line.starts_with("FAIL") && line.contains("undefined: the run did not complete"),
        "{line}"
    );
}

#[test]
fn a_run_that_never_settles_fails_its_settle_bounds() {
    // Stopped at 0.1 s, still millimetres off: never settled.
    let dir = tempfile::tempdir().unwrap();
    let f = variant(dir.path(), "paper_initial_error", "unsettled", |s| {
        s.replace("max_time = 3.0", "max_time = 0.1")
    });
    let (code, stdout, stderr) = pathtrack(&["check", &f]);
    assert_eq!(code, Some(1), "{stdout}{stderr}");
    let line = |metric: &str| {
        stdout
            .lines()
            .find(|l| l.contains("arai-tachi ") && l.contains(metric))
            .unwrap_or_else(|| panic!("no {metric} outcome:\n{stdout}"))
    };
    let settle = line("settle_time_s");
    assert!(
        settle.starts_with("FAIL") && settle.contains("never settled"),
        "{settle}"
    );
    // The error over the run's tail is defined, and millimetres: it fails too.
    let tail = line("tail_max_normal_error_m");
    assert!(tail.starts_with("FAIL"), "{tail}");
}

#[test]
fn finishing_means_the_end_of_the_path_within_a_tenth_of_a_millimetre() {
    // With friction the baselines come to rest 0.34 mm short of the end: not completed (they
    // were, with the former 0.5 mm tolerance); the proposed method finishes 0.03 mm from it.
    let (code, stdout, stderr) = pathtrack(&[
        "run",
        "scenarios/paper_friction.toml",
        "--json",
        "--no-record",
    ]);
    assert_eq!(code, Some(0), "{stderr}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    for run in v["runs"].as_array().unwrap() {
        let (name, status, end) = (
            run["controller"].as_str().unwrap(),
            run["status"].as_str().unwrap(),
            run["end_error_m"].as_f64().unwrap(),
        );
        println!("{name}: {status}, {:.4} mm from the end", end * 1e3);
        if status == "completed" {
            assert!(end <= 1e-4, "{name} completed {end} m from the end");
        }
        if name == "arai-tachi" {
            assert_eq!(status, "completed");
            assert!(end < 0.035e-3, "{name}: {end} m (measured 0.0295 mm)");
        } else {
            assert_eq!(status, "stalled", "{name}: {end} m from the end");
        }
    }
    // The tolerance is a scenario key: at 0.5 mm the baselines complete again.
    let dir = tempfile::tempdir().unwrap();
    let f = variant(dir.path(), "paper_friction", "loose", |s| {
        s.replace(
            "max_time = 4.0 ",
            "end_tolerance_m = 5.0e-4\nmax_time = 4.0 ",
        )
    });
    let (code, stdout, stderr) = pathtrack(&["run", &f, "--json", "--no-record"]);
    assert_eq!(code, Some(0), "{stderr}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert!(
        v["runs"]
            .as_array()
            .unwrap()
            .iter()
            .all(|r| r["status"] == "completed"),
        "{stdout}"
    );
}

#[test]
fn repro_18_laps_1e_9_excess() {
    // `laps = 1e-9`: the replay found 60139 % torque excess, and the runs still "completed".
    // Since issue 27 (fault 9) such a path (6e-10 m) is refused at load as shorter than 1 mm.
    let dir = tempfile::tempdir().unwrap();
    let f = variant(dir.path(), "paper_friction", "tiny", |s| {
        s.replace("laps = 1\n", "laps = 1e-9\n")
    });
    for cmd in ["plan", "run", "check"] {
        let (code, stdout, stderr) =
            pathtrack(&[cmd, &f, "--no-record"][..if cmd == "run" { 3 } else { 2 }]);
        assert_eq!(code, Some(2), "{cmd}: {stdout}{stderr}");
        assert!(
            stderr.contains("tiny.toml")
                && stderr.contains("path.laps")
                && stderr.contains("at least 0.001 m long"),
            "{cmd}: {stderr}"
        );
    }
}

//! A recording is never left broken: runs that stall, runs that panic half-way, and a
//! recorder dropped by an unwinding panic all leave two readable files that say what
//! happened. The CLI reports a recording it cannot write with exit code 3 after the runs.

use crate::record_support;

use std::process::Command;

use pathtrack::bench::prepare;
use pathtrack::record::{FileRecorder, RecordOptions};
use pathtrack::sim::Status;
use record_support::{read_mcap, read_rrd, record, scenario, Tap};

#[test]
fn stalled_runs_leave_two_readable_files_that_say_so() {
    // 0.3 s is far shorter than the 0.98 s plan: every run stalls on max_time.
    let s = scenario(
        "paper_friction",
        &[("sim.max_time", toml::Value::Float(0.3))],
    );
    let r = record(&s, |_| {});
    assert!(r.result.runs.iter().all(|m| m.status == Status::Stalled));
    let mcap = read_mcap(&r.mcap);
    assert!(mcap.has_summary);
    for run in &r.result.runs {
        let meta = mcap.meta(&format!("run {}", run.controller)).unwrap();
        assert_eq!(meta["status"], "stalled");
        assert!(meta["reason"].contains("max_time"), "{}", meta["reason"]);
        assert_eq!(mcap.on(&format!("/{}/torque", run.controller)).len(), 300);
    }
    let rrd = read_rrd(&r.rrd);
    assert!(rrd.blueprint_activated);
    for run in &r.result.runs {
        assert!(rrd.texts[&format!("log/{}", run.controller)][0].contains("stalled"));
    }
}

#[test]
fn a_panic_inside_a_run_leaves_two_readable_files_that_say_so() {
    let s = scenario("paper_friction", &[]);
    // The second run (computed-torque) panics at its 200th control period.
    let r = record(&s, |tap: &mut Tap| tap.panic_at = Some((1, 200)));
    let ct = &r.result.runs[1];
    assert_eq!(ct.status, Status::Fault);
    assert!(ct.reason.contains("injected panic"), "{}", ct.reason);
    // The next run goes on as without the panic (time-scaling stops 0.34 mm short of the end
    // under friction: stalled).
    assert_eq!(
        r.result.runs[2].status,
        Status::Stalled,
        "the next run is recorded: {}",
        r.result.runs[2].reason
    );

    let mcap = read_mcap(&r.mcap);
    assert!(mcap.has_summary);
    let meta = mcap.meta("run computed-torque").unwrap();
    assert_eq!(meta["status"], "fault");
    assert!(meta["reason"].contains("panic inside the run"));
    assert_eq!(meta["recorded_periods"], "200");
    assert_eq!(mcap.on("/computed-torque/torque").len(), 200);
    assert_eq!(mcap.on("/time-scaling/metrics").len(), 1);

    let rrd = read_rrd(&r.rrd);
    assert_eq!(
        rrd.entities["error/computed-torque"], 201,
        "style row + 200 periods"
    );
    assert!(rrd.texts["log/computed-torque"][0].contains("fault"));
    assert!(rrd.texts["summary"]
        .last()
        .unwrap()
        .contains("| computed-torque | fault |"));
}

#[test]
fn a_recorder_dropped_by_a_panic_still_finishes_both_files() {
    let s = scenario(
        "paper_friction",
        &[("sim.max_time", toml::Value::Float(0.2))],
    );
    let dir = tempfile::tempdir().unwrap();
    let prep = prepare(&s).unwrap();
    let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        let mut rec = FileRecorder::create(dir.path(), &s.name, RecordOptions::default()).unwrap();
        let mut tap = Tap::new(&mut rec);
        tap.panic_in_end_scenario = true;
        // Not caught by the bench: unwinds through here and drops the recorder unfinished.
        let _ = prep.run_all(&mut tap);
    }));
    assert!(outcome.is_err());
    let (mcap, rrd) = FileRecorder::paths(dir.path(), &s.name);
    let mcap = read_mcap(&mcap);
    assert!(mcap.has_summary, "Drop finished the MCAP file");
    assert_eq!(mcap.meta("run arai-tachi").unwrap()["status"], "stalled");
    let rrd = read_rrd(&rrd);
    assert!(
        rrd.blueprint_activated,
        "Drop sent the blueprint and closed the .rrd"
    );
    assert!(rrd.entities.contains_key("torque/time-scaling/applied"));
}

fn pathtrack() -> Command {
    Command::new(env!("CARGO_BIN_EXE_pathtrack"))
}

#[test]
fn the_cli_records_two_files_or_exits_3_after_the_runs() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = record_support::scenario_file("paper_friction");
    let out = pathtrack()
        .arg("run")
        .arg(&scenario)
        .arg("--out")
        .arg(dir.path().join("rec"))
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(dir.path().join("rec/paper_friction.mcap").is_file());
    assert!(dir.path().join("rec/paper_friction.rrd").is_file());

    // A file where the directory should be: the runs still happen, then exit code 3.
    let blocker = dir.path().join("blocker");
    std::fs::write(&blocker, "not a directory").unwrap();
    let out = pathtrack()
        .arg("run")
        .arg(&scenario)
        .arg("--out")
        .arg(&blocker)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "{stderr}");
    assert!(
        stdout.contains("arai-tachi"),
        "the table is printed: {stdout}"
    );
    assert!(
        stderr.contains("blocker"),
        "the error names the path: {stderr}"
    );

    // --no-record writes nothing.
    let out = pathtrack()
        .arg("run")
        .arg(&scenario)
        .arg("--no-record")
        .arg("--out")
        .arg(dir.path().join("none"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    assert!(!dir.path().join("none").exists());
}

#[test]
fn spawn_without_a_viewer_on_path_fails_clearly() {
    let dir = tempfile::tempdir().unwrap();
    let out = pathtrack()
        .arg("run")
        .arg(record_support::scenario_file("paper_friction"))
        .arg("--spawn")
        .arg("--out")
        .arg(dir.path())
        .env("PATH", dir.path())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "{stderr}");
    assert!(stderr.contains("pip install rerun-sdk==0.36.3"), "{stderr}");
    assert!(out.stdout.is_empty(), "no runs without the viewer");
}

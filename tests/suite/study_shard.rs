//! Sharding: the N shards of a study, merged, are exactly the unsharded study (the same JSON,
//! byte for byte), through the library and through the command line; shards that do not make
//! up one study are refused.

use std::path::{Path, PathBuf};
use std::process::Command;

use pathtrack::bench::prepare;
use pathtrack::scenario::Scenario;
use pathtrack::sim::{Metrics, Status};
use pathtrack::study::{run_montecarlo, run_sweep, Axis, Shard, StudyFile, SweepGrid};

fn scenario_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join(name)
}

fn through_json(f: &StudyFile) -> StudyFile {
    serde_json::from_str(&f.to_json().unwrap()).unwrap()
}

#[test]
fn merged_monte_carlo_shards_are_the_unsharded_study() {
    let s = Scenario::load(scenario_path("mc_friction.toml")).unwrap();
    let prep = prepare(&s).unwrap();
    let mut d = s.montecarlo.clone().unwrap();
    d.runs = 10;
    let whole = run_montecarlo(&prep, &d, None, &|| ()).unwrap();
    let n = 3;
    let shards: Vec<(String, StudyFile)> = (1..=n)
        .rev() // any order
        .map(|k| {
            let f = run_montecarlo(&prep, &d, Some(Shard { k, n }), &|| ()).unwrap();
            (format!("shard{k}"), through_json(&f))
        })
        .collect();
    assert_eq!(shards.iter().map(|s| s.1.points.len()).sum::<usize>(), 10);
    let merged = StudyFile::merge(shards.clone()).unwrap();
    assert_eq!(merged.to_json().unwrap(), whole.to_json().unwrap());

    // A missing shard, a shard given twice, or a shard of another study is refused.
    assert!(StudyFile::merge(shards[..2].to_vec()).is_err());
    let mut twice = shards.clone();
    twice.push(shards[0].clone());
    assert!(StudyFile::merge(twice).is_err());
    let mut other = d.clone();
    other.seed += 1;
    let mut mixed = shards.clone();
    mixed[0].1 = run_montecarlo(&prep, &other, Some(Shard { k: n, n }), &|| ()).unwrap();
    assert!(StudyFile::merge(mixed).is_err());
}

#[test]
fn merged_sweep_shards_are_the_unsharded_study() {
    let base = Scenario::load(scenario_path("paper_friction.toml")).unwrap();
    let doc: toml::Table = toml::from_str(&base.text).unwrap();
    let grid = SweepGrid {
        axes: vec![
            Axis::parse("plan.torque_margin=0.85,0.9", &doc).unwrap(),
            Axis::parse("controller.arai-tachi.omega=30,60", &doc).unwrap(),
        ],
    };
    let whole = run_sweep(&base, &grid, None, &|| ()).unwrap();
    assert!(whole.plan.is_none(), "a swept plan key: one plan per point");
    let shards: Vec<(String, StudyFile)> = (1..=3)
        .map(|k| {
            let f = run_sweep(&base, &grid, Some(Shard { k, n: 3 }), &|| ()).unwrap();
            (format!("shard{k}"), through_json(&f))
        })
        .collect();
    let merged = StudyFile::merge(shards).unwrap();
    assert_eq!(merged.to_json().unwrap(), whole.to_json().unwrap());
}

#[test]
fn shards_merge_on_the_command_line() {
    let exe = env!("CARGO_BIN_EXE_pathtrack");
    let dir = tempfile::tempdir().unwrap();
    let scenario = scenario_path("mc_friction.toml");
    let run = |args: &[&str]| {
        let out = Command::new(exe).args(args).output().unwrap();
        assert!(
            out.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    };
    let path = |name: &str| dir.path().join(name).display().to_string();
    let sc = scenario.display().to_string();
    run(&[
        "montecarlo",
        &sc,
        "--runs",
        "6",
        "--seed",
        "5",
        "--json",
        &path("whole.json"),
    ]);
    for k in 1..=2 {
        let shard = format!("{k}/2");
        let out = path(&format!("shard{k}.json"));
        run(&[
            "montecarlo",
            &sc,
            "--runs",
            "6",
            "--seed",
            "5",
            "--shard",
            &shard,
            "--json",
            &out,
        ]);
    }
    run(&[
        "merge",
        &path("shard2.json"),
        &path("shard1.json"),
        "--json",
        &path("merged.json"),
    ]);
    let whole = std::fs::read(path("whole.json")).unwrap();
    let merged = std::fs::read(path("merged.json")).unwrap();
    assert!(
        whole == merged,
        "merged shards differ from the unsharded study"
    );
}

#[test]
fn a_faulted_run_round_trips_through_json() {
    //! A NaN metric is written as `null`; it must read back (as NaN) or shard files with a
    //! faulted run could not be merged.
    let m = Metrics::fault("c", "arai-tachi", 1.0, "x".into());
    let back: Metrics = serde_json::from_str(&serde_json::to_string(&m).unwrap()).unwrap();
    assert!(back.max_normal_error_m.is_nan() && back.end_error_m.is_nan());
    assert_eq!(back.status, Status::Fault);
    assert_eq!(back.plan_duration_s, 1.0);
}

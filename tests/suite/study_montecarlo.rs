//! Monte Carlo studies: the same seed gives the same bytes in any thread count, every run has
//! a status even under wide distributions, the worst run replays exactly from its scenario
//! file, and `pathtrack check` holds percentile bounds over the runs.

use std::path::{Path, PathBuf};
use std::process::Command;

use pathtrack::bench::{prepare, run_scenario};
use pathtrack::scenario::Scenario;
use pathtrack::sim::Status;
use pathtrack::study::{run_montecarlo, worst_case, Distributions, StudyFile};

fn scenario_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join(name)
}

fn mc_friction() -> Scenario {
    Scenario::load(scenario_path("mc_friction.toml")).unwrap()
}

fn distributions(s: &Scenario, runs: usize, seed: u64) -> Distributions {
    let mut d = s.montecarlo.clone().expect("a [montecarlo] table");
    d.runs = runs;
    d.seed = seed;
    d
}

fn study_in_pool(threads: Option<usize>, runs: usize, seed: u64) -> StudyFile {
    let s = mc_friction();
    let prep = prepare(&s).unwrap();
    let d = distributions(&s, runs, seed);
    let run = || run_montecarlo(&prep, &d, None, &|| ()).unwrap();
    match threads {
        Some(t) => rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build()
            .unwrap()
            .install(run),
        None => rayon::ThreadPoolBuilder::new()
            .build()
            .unwrap()
            .install(run),
    }
}

#[test]
fn same_seed_gives_identical_json_with_one_thread_and_with_all() {
    let one = study_in_pool(Some(1), 18, 42).to_json().unwrap();
    let all = study_in_pool(None, 18, 42).to_json().unwrap();
    assert!(one == all, "1 thread and all threads differ");
    // And a different seed is a different study.
    let other = study_in_pool(None, 18, 43).to_json().unwrap();
    assert_ne!(all, other);
}

#[test]
fn every_run_has_a_status_under_wide_distributions() {
    let s = mc_friction();
    let prep = prepare(&s).unwrap();
    let d = Distributions {
        runs: 12,
        seed: 7,
        friction_scale: Some([0.0, 4.0]),
        payload_kg: Some([0.0, 3.0]),
        normal_offset_m: Some([-0.05, 0.05]),
        torque_noise_std: Some([0.0, 0.3]),
        sensor_noise_q_std: Some([0.0, 2e-3]),
        sensor_noise_qd_std: Some([0.0, 2e-2]),
        drive: Default::default(),
        mismatch: Default::default(),
    };
    let study = run_montecarlo(&prep, &d, None, &|| ()).unwrap();
    assert_eq!(study.points.len(), 12);
    let mut statuses = Vec::new();
    for p in &study.points {
        assert_eq!(p.runs.len(), s.controllers.len());
        for m in &p.runs {
            assert!(
                !m.reason.is_empty(),
                "run {} of {} has no reason",
                p.index,
                m.controller
            );
            assert!(m.sim_time_s <= s.sim.max_time + s.sim.control_period);
            assert!(
                !m.reason.contains("panic"),
                "run {} of {} panicked: {}",
                p.index,
                m.controller,
                m.reason
            );
            statuses.push(m.status);
        }
    }
    for c in &study.summary.controllers {
        assert_eq!(c.status.total(), 12, "{}", c.controller);
    }
    // The distributions are wide enough that not everything completes.
    assert!(statuses.iter().any(|s| *s != Status::Completed));
}

#[test]
fn the_worst_run_replays_exactly_from_its_scenario_file() {
    let study = study_in_pool(None, 10, 3);
    let dir = tempfile::tempdir().unwrap();
    // The report writes the same files.
    let report = pathtrack::study::write_report(&study, &dir.path().join("report")).unwrap();
    let names: Vec<String> = report
        .iter()
        .map(|f| f.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    for want in [
        "summary.md",
        "worst_arai_tachi.toml",
        "hist_max_normal_error_arai_tachi.svg",
    ] {
        assert!(names.iter().any(|n| n == want), "{want} not in {names:?}");
    }
    for (name, _) in &study.controllers {
        let text = worst_case(&study, name)
            .expect("a Monte Carlo study")
            .unwrap();
        assert!(!text.contains("[montecarlo]"));
        let file = dir.path().join(format!("worst_{name}.toml"));
        std::fs::write(&file, &text).unwrap();
        let replay = run_scenario(&Scenario::load(&file).unwrap()).unwrap();
        let worst = study
            .summary
            .controllers
            .iter()
            .find(|c| &c.controller == name)
            .and_then(|c| c.worst.clone())
            .unwrap();
        let original = &study.points[worst.index]
            .runs
            .iter()
            .find(|m| &m.controller == name)
            .unwrap();
        let again = replay.runs.iter().find(|m| &m.controller == name).unwrap();
        // Bit for bit (NaN-free here: compare the JSON).
        assert_eq!(
            serde_json::to_string(again).unwrap(),
            serde_json::to_string(original).unwrap(),
            "{name}"
        );
    }
}

/// `mc_friction.toml` with a smaller study and the given `[expect]` tables instead of its own,
/// the URDF path made absolute.
fn small_mc(dir: &Path, expect: &str) -> PathBuf {
    let urdf = Path::new(env!("CARGO_MANIFEST_DIR")).join("models/scara.urdf");
    let text = std::fs::read_to_string(scenario_path("mc_friction.toml"))
        .unwrap()
        .replace("../models/scara.urdf", &urdf.display().to_string())
        .replace("runs = 200", "runs = 12");
    // The file's own bounds are for 200 runs: keep everything before them.
    let text = text.split("\n[expect").next().unwrap();
    let file = dir.join("mc_small.toml");
    std::fs::write(&file, format!("{text}\n{expect}")).unwrap();
    file
}

fn check(file: &Path) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_pathtrack"))
        .arg("check")
        .arg(file)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
    )
}

#[test]
fn check_holds_percentile_bounds_over_the_monte_carlo_runs() {
    let dir = tempfile::tempdir().unwrap();
    let ok = small_mc(
        dir.path(),
        "[expect.arai-tachi]\np95_max_normal_error_m = 0.0205\ncompleted_fraction = { min = 1.0 }\n",
    );
    let (code, out) = check(&ok);
    assert_eq!(code, 0, "{out}");
    assert!(out.contains("p95_max_normal_error_m"), "{out}");
    // A bound below the initial offsets the distribution draws cannot hold.
    let bad = small_mc(
        dir.path(),
        "[expect.arai-tachi]\np50_max_normal_error_m = 1.0e-3\n",
    );
    let (code, out) = check(&bad);
    assert_eq!(code, 1, "{out}");
    assert!(out.contains("FAIL"), "{out}");
}

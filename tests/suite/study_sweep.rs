//! Sweeps: the paper's gain claim on the friction case (method §5) as a sweep of every
//! controller's ω, and a sweep point equal to an independent run of the overridden scenario
//! (the shared plan changes nothing).

use std::path::{Path, PathBuf};

use pathtrack::bench::run_scenario;
use pathtrack::scenario::Scenario;
use pathtrack::study::{run_sweep, Axis, StudyFile, SweepGrid};

fn scenario_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join(name)
}

fn error(study: &StudyFile, controller: &str, omega: f64) -> f64 {
    let p = study.points.iter().find(|p| p.values[0] == omega).unwrap();
    p.runs
        .iter()
        .find(|m| m.controller == controller)
        .unwrap()
        .max_normal_error_m
}

#[test]
fn a_gain_sweep_shows_the_papers_claim() {
    let base = Scenario::load(scenario_path("paper_friction.toml")).unwrap();
    let doc: toml::Table = toml::from_str(&base.text).unwrap();
    let axis = Axis::parse("controller.*.omega=15,30,60,90", &doc).unwrap();
    assert_eq!(axis.keys.len(), base.controllers.len());
    let study = run_sweep(&base, &SweepGrid { axes: vec![axis] }, None, &|| ()).unwrap();
    assert!(study.plan.is_some(), "no plan key swept: one plan");
    let at = |w| error(&study, "arai-tachi", w);
    let ct = |w| error(&study, "computed-torque", w);
    // The proposed method: the error falls as the gains rise.
    assert!(
        at(15.0) > at(30.0) && at(30.0) > at(60.0),
        "{} {} {}",
        at(15.0),
        at(30.0),
        at(60.0)
    );
    assert!(at(15.0) > 5.0 * at(90.0));
    // Computed torque: past a middle gain, raising it makes the error larger.
    assert!(ct(90.0) > 1.5 * ct(30.0), "{} {}", ct(90.0), ct(30.0));
    // And at every gain the proposed method is the better one.
    for w in [15.0, 30.0, 60.0, 90.0] {
        assert!(at(w) < ct(w));
    }
}

#[test]
fn a_sweep_point_equals_a_run_of_the_overridden_scenario() {
    let file = scenario_path("paper_friction.toml");
    let base = Scenario::load(&file).unwrap();
    let doc: toml::Table = toml::from_str(&base.text).unwrap();
    let grid = SweepGrid {
        axes: vec![
            Axis::parse("plant.friction_scale=0.5,1.5", &doc).unwrap(),
            Axis::parse("initial.normal_offset_m=0.005", &doc).unwrap(),
        ],
    };
    let study = run_sweep(&base, &grid, None, &|| ()).unwrap();
    let p = &study.points[1];
    assert_eq!(p.values, [1.5, 0.005]);
    let overrides = grid.overrides(1);
    let alone = Scenario::from_str(&base.text, &file, file.parent().unwrap(), &overrides).unwrap();
    let direct = run_scenario(&alone).unwrap();
    assert_eq!(
        serde_json::to_string(&p.runs).unwrap(),
        serde_json::to_string(&direct.runs).unwrap()
    );
}

#[test]
fn a_sweep_report_has_its_summary_and_charts() {
    let base = Scenario::load(scenario_path("paper_friction.toml")).unwrap();
    let doc: toml::Table = toml::from_str(&base.text).unwrap();
    let axis = Axis::parse("controller.*.omega=30,60", &doc).unwrap();
    let study = run_sweep(&base, &SweepGrid { axes: vec![axis] }, None, &|| ()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let files = pathtrack::study::write_report(&study, dir.path()).unwrap();
    let md = std::fs::read_to_string(dir.path().join("summary.md")).unwrap();
    assert!(md.contains("error_vs_controller_all_omega.svg"), "{md}");
    assert!(md.contains("| 60 | arai-tachi | completed |"), "{md}");
    for f in files
        .iter()
        .filter(|f| f.extension().is_some_and(|e| e == "svg"))
    {
        let svg = std::fs::read_to_string(f).unwrap();
        assert!(
            svg.contains("<svg") && svg.contains("arai-tachi"),
            "{}",
            f.display()
        );
    }
}

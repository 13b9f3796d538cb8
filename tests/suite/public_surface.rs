//! The public surface (issue 30): a user's program written against the documented paths only
//! (those `src/lib.rs` maps) loads, prepares, runs its own recorder and a built-in controller
//! it builds itself, and checks bounds, with the same bits as the bench's own run; and the
//! crate's map names exactly the public modules. (The other programs on the surface alone:
//! `examples/custom_controller.rs`, compiled into this suite, and the doc tests of `src/lib.rs`.)

use crate::common;

use pathtrack::bench::{check, prepare, run_scenario};
use pathtrack::control::{AraiTachi, AraiTachiGains};
use pathtrack::record::{Recorder, StepRecord};
use pathtrack::scenario::Scenario;
use pathtrack::sim::{Metrics, Status};

/// A user's recorder: counts the periods and keeps the largest normal error it was shown.
#[derive(Default)]
struct Counting {
    runs: usize,
    steps: usize,
    max_error: f64,
    ended: Option<Metrics>,
}

impl Recorder for Counting {
    fn begin_run(&mut self, _controller: &str, _kind: &str) {
        self.runs += 1;
    }
    fn step(&mut self, r: &StepRecord) {
        self.steps += 1;
        self.max_error = self.max_error.max(r.normal_error);
    }
    fn end_run(&mut self, m: &Metrics) {
        self.ended = Some(m.clone());
    }
}

#[test]
fn a_program_on_the_documented_surface_runs_as_the_bench_does() {
    let scenario = Scenario::load(common::repo("scenarios/paper_friction.toml")).unwrap();
    let prep = prepare(&scenario).unwrap();
    // The scenario's own gains of `arai-tachi`, read through its controller spec.
    let (_, spec) = scenario
        .controllers
        .iter()
        .find(|(name, _)| name == "arai-tachi")
        .unwrap();
    let gains = *spec.config::<AraiTachiGains>().unwrap();
    let mine = AraiTachi::new("arai-tachi", &prep.context(), gains).unwrap();
    let mut rec = Counting::default();
    let m = prep.run_controller(Box::new(mine), &mut rec).unwrap();
    // The bench's own run of the same scenario.
    let bench = run_scenario(&scenario).unwrap();
    let theirs = bench
        .runs
        .iter()
        .find(|r| r.controller == "arai-tachi")
        .unwrap();
    println!(
        "mine: {:?} in {} periods, max normal error {:.4} mm; the bench's: {:.4} mm",
        m.status,
        m.periods,
        m.max_normal_error_m * 1e3,
        theirs.max_normal_error_m * 1e3
    );
    assert_eq!(m.status, Status::Completed, "{}", m.reason);
    // Every metric, bit for bit (JSON with round-trip floats).
    assert_eq!(
        serde_json::to_string(&m).unwrap(),
        serde_json::to_string(theirs).unwrap(),
        "the same controller through the library: {} vs {} m",
        m.max_normal_error_m,
        theirs.max_normal_error_m
    );
    // The recorder saw every period of the one run: the run's periods (which end where its
    // rest at the end began) and the settle window that confirmed it (measured: 1263 steps,
    // 1213 periods, 50 in the window of 0.05 s).
    assert_eq!(rec.runs, 1);
    let window = (scenario.sim.settle_time / scenario.sim.control_period).round() as usize;
    assert_eq!(
        rec.steps,
        m.periods + window,
        "{} steps recorded, {} periods, a settle window of {window}",
        rec.steps,
        m.periods
    );
    assert_eq!(rec.ended.as_ref().map(|e| e.periods), Some(m.periods));
    assert!(
        rec.max_error <= m.max_normal_error_m && rec.max_error > 0.0,
        "recorded max {} m vs {} m",
        rec.max_error,
        m.max_normal_error_m
    );
    // The scenario's bounds, checked as values: they hold for the bench's run...
    let outcomes = check::evaluate(&scenario.name, &scenario.expect, &[&bench]);
    assert!(!outcomes.is_empty());
    assert!(outcomes.iter().all(|o| o.pass), "{outcomes:#?}");
    // ... and fail for a run whose error is ten times larger.
    let mut worse = bench.clone();
    for r in &mut worse.runs {
        r.max_normal_error_m *= 10.0;
    }
    let outcomes = check::evaluate(&scenario.name, &scenario.expect, &[&worse]);
    assert!(outcomes.iter().any(|o| !o.pass));
}

#[test]
fn the_option_structs_are_built_from_their_defaults() {
    // `#[non_exhaustive]`: outside the crate a user starts from the default and sets fields.
    let mut options = pathtrack::plant::PlantOptions::default();
    options.payload_kg = 0.25;
    options.drive.delay_periods = 1;
    let mut config = pathtrack::sim::SimConfig::default();
    config.max_time = 2.0;
    let mut gains = AraiTachiGains::from_omega(60.0, 20.0);
    gains.ki = 0.0;
    let urdf = pathtrack::model::UrdfSource::load(common::repo("models/scara.urdf")).unwrap();
    let plant = pathtrack::plant::RapierPlant::new(&urdf, None, options).unwrap();
    assert_eq!(plant.options().payload_kg, 0.25);
    assert_eq!(plant.options().drive.delay_periods, 1);
    assert_eq!(config.control_period, 0.001);
    assert_eq!(gains.ks, 20.0);
}

/// The `pub mod` lines of `src/lib.rs` and the modules its map's first column names.
#[test]
fn the_crate_map_names_exactly_the_public_modules() {
    let lib = std::fs::read_to_string(common::repo("src/lib.rs")).unwrap();
    let public: std::collections::BTreeSet<String> = lib
        .lines()
        .filter_map(|l| l.strip_prefix("pub mod "))
        .map(|m| m.trim_end_matches(';').to_string())
        .collect();
    let mut mapped = std::collections::BTreeSet::new();
    for row in lib.lines().filter_map(|l| l.strip_prefix("//! | [`")) {
        // "| [`model`], [`path`], [`plan`] | ..." → model, path, plan
        let first = row.split(" |").next().unwrap();
        for m in first.split("[`") {
            let name = m.trim_start_matches('`').split('`').next().unwrap();
            if !name.is_empty() && !name.contains(' ') {
                mapped.insert(name.trim_start_matches("[`").to_string());
            }
        }
    }
    println!("public: {public:?}\nmapped: {mapped:?}");
    assert_eq!(
        public, mapped,
        "src/lib.rs: the map and the pub mod lines differ"
    );
}

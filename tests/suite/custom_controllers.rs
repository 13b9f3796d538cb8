//! Bring your own controller (issue 11): a user's kind registered from Rust (the example's
//! `joint-pd`) and a controller in another process (`kind = "process"`, Python) run the
//! paper's scenarios end to end with recordings and pass `check` on bounds written for them;
//! faulty processes end their run `fault` with a reason naming the reply line while the other
//! controllers of the scenario still run; the example binary is `pathtrack` plus a kind.

use crate::record_support;

#[allow(dead_code)]
#[path = "../../examples/custom_controller.rs"]
mod example;

use std::path::{Path, PathBuf};
use std::process::Command;

use pathtrack::bench::prepare;
use pathtrack::scenario::Scenario;
use pathtrack::sim::Status;
use pathtrack::study::check_prepared;
use record_support::{read_mcap, read_rrd, record};

fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

/// `target/release/examples/custom_controller` (cargo test builds the examples).
fn example_bin() -> PathBuf {
    let bin = Path::new(env!("CARGO_BIN_EXE_pathtrack"))
        .parent()
        .unwrap()
        .join("examples/custom_controller");
    assert!(bin.exists(), "{} not built", bin.display());
    bin
}

fn run(bin: &Path, args: &[&str]) -> (Option<i32>, String, String) {
    let out = Command::new(bin)
        .args(args)
        .current_dir(repo(""))
        .output()
        .unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn load(rel: &str, overrides: &[(&str, toml::Value)]) -> Scenario {
    let file = repo(rel);
    let text = std::fs::read_to_string(&file).unwrap();
    let o: Vec<(String, toml::Value)> = overrides
        .iter()
        .map(|(k, v)| (k.to_string(), v.clone()))
        .collect();
    Scenario::from_str(&text, &file, file.parent().unwrap(), &o).unwrap()
}

#[test]
fn the_example_kind_and_the_python_controller_pass_their_bounds_with_recordings() {
    pathtrack::control::register(example::JointPdKind);
    for rel in [
        "examples/scenarios/custom_friction.toml",
        "examples/scenarios/custom_initial_error.toml",
    ] {
        let s = load(rel, &[]);
        let kinds: Vec<&str> = s.controllers.iter().map(|(_, c)| c.kind()).collect();
        assert_eq!(kinds, ["arai-tachi", "joint-pd", "process"], "{rel}");
        // End to end with both recordings, read back.
        let r = record(&s, |_| {});
        let mcap = read_mcap(&r.mcap);
        assert!(mcap.has_summary, "{rel}");
        let rrd = read_rrd(&r.rrd);
        for m in &r.result.runs {
            assert_ne!(
                m.status,
                Status::Fault,
                "{rel} {}: {}",
                m.controller,
                m.reason
            );
            let meta = mcap.meta(&format!("run {}", m.controller)).unwrap();
            assert_eq!(meta["status"], m.status.as_str());
            // Every period is recorded (a completed run's count stops where it came to rest,
            // before the 50 ms confirmation window).
            let steps = mcap.on(&format!("/{}/torque", m.controller)).len();
            assert!(
                steps >= m.periods && m.periods > 0,
                "{rel} {}",
                m.controller
            );
            assert!(rrd.texts.contains_key(&format!("log/{}", m.controller)));
        }
        // `check` on the bounds written for them: every one passes, and there are some for
        // each user controller.
        let prep = prepare(&s).unwrap();
        let outcomes = check_prepared(&prep, None).unwrap();
        for name in ["joint-pd", "python-pd"] {
            assert!(
                outcomes.iter().filter(|o| o.controller == name).count() >= 3,
                "{rel}: {name} has no bounds"
            );
        }
        let failed: Vec<_> = outcomes.iter().filter(|o| !o.pass).collect();
        assert!(failed.is_empty(), "{rel}: {failed:?}");
        // The same scenario gives bit-identical metrics (the Python controller is
        // deterministic too).
        let again = prep.run_all(&mut pathtrack::record::NullRecorder).unwrap();
        assert_eq!(
            serde_json::to_string(&again).unwrap(),
            serde_json::to_string(&r.result).unwrap(),
            "{rel}"
        );
    }
}

#[test]
fn the_bounds_written_for_user_controllers_can_fail() {
    pathtrack::control::register(example::JointPdKind);
    let tight = toml::Value::Float(0.01);
    let s = load(
        "examples/scenarios/custom_friction.toml",
        &[
            ("expect.joint-pd.max_normal_error_m", tight.clone()),
            ("expect.python-pd.max_normal_error_m", tight),
        ],
    );
    let outcomes = check_prepared(&prepare(&s).unwrap(), None).unwrap();
    let failed: Vec<String> = outcomes
        .iter()
        .filter(|o| !o.pass)
        .map(|o| format!("{}.{}", o.controller, o.metric))
        .collect();
    assert_eq!(
        failed,
        [
            "joint-pd.max_normal_error_m",
            "python-pd.max_normal_error_m"
        ]
    );
}

#[test]
fn faulty_processes_end_fault_naming_the_line_and_the_others_still_run() {
    let s = load("tests/fixtures/process_faults.toml", &[]);
    let r = record(&s, |_| {});
    let by = |name: &str| r.result.runs.iter().find(|m| m.controller == name).unwrap();
    let expect = [
        (
            "crash",
            vec!["reply line 300", "exit status: 3", "crashing on purpose"],
        ),
        ("hang", vec!["reply line 300", "within 0.2 s"]),
        (
            "garbage",
            vec!["reply line 300", "not JSON", "this is not json"],
        ),
        ("nan", vec!["reply line 300", "non-finite"]),
    ];
    for (name, words) in &expect {
        let m = by(name);
        assert_eq!(m.status, Status::Fault, "{name}: {}", m.reason);
        for w in words {
            assert!(m.reason.contains(w), "{name}: '{}' lacks '{w}'", m.reason);
        }
        // 299 periods answered before the faulty reply.
        assert_eq!(m.periods, 299, "{name}");
    }
    // The built-in and the working process controller ran as if alone.
    let at = by("arai-tachi");
    assert_eq!(at.status, Status::Completed, "{}", at.reason);
    assert!(at.max_normal_error_m < 0.5e-3);
    let pd = by("python-pd");
    assert_eq!(pd.status, Status::Stalled, "{}", pd.reason);
    assert!(pd.max_normal_error_m < 25e-3);
    // Both recordings read back and say what happened.
    let mcap = read_mcap(&r.mcap);
    assert!(mcap.has_summary);
    for m in &r.result.runs {
        let meta = mcap.meta(&format!("run {}", m.controller)).unwrap();
        assert_eq!(meta["status"], m.status.as_str(), "{}", m.controller);
        let steps = mcap.on(&format!("/{}/torque", m.controller)).len();
        assert!(steps >= m.periods && m.periods > 0, "{}", m.controller);
    }
    let rrd = read_rrd(&r.rrd);
    for (name, _) in &expect {
        assert!(
            rrd.texts[&format!("log/{name}")]
                .iter()
                .any(|t| t.contains("fault")),
            "{name}"
        );
    }
}

#[test]
fn replies_of_the_wrong_length_or_null_and_a_deaf_process_fault_too() {
    let sleeper = ["python3", "-c", "import time; time.sleep(60)"];
    for (command, startup, words) in [
        (
            &["python3", "controllers/faulty.py", "short", "5"][..],
            10.0,
            vec!["reply line 5", "has 1 values, needs 2"],
        ),
        (
            &["python3", "controllers/faulty.py", "null", "5"][..],
            10.0,
            vec!["reply line 5", "tau[0] = null"],
        ),
        // Never reads its stdin (the 100 kB set-up line fills the pipe) nor answers: the
        // bench must not block writing to it.
        (
            &sleeper[..],
            0.3,
            vec!["no reply line 1 within 0.3 s (startup_timeout_s)"],
        ),
    ] {
        let mode = command.join(" ");
        let cmd = toml::Value::Array(
            command
                .iter()
                .map(|s| toml::Value::String(s.to_string()))
                .collect(),
        );
        let s = load(
            "tests/fixtures/process_faults.toml",
            &[
                ("controller.garbage.command", cmd),
                (
                    "controller.garbage.startup_timeout_s",
                    toml::Value::Float(startup),
                ),
            ],
        );
        let prep = prepare(&s).unwrap();
        let (name, spec) = s.controllers.iter().find(|(n, _)| n == "garbage").unwrap();
        let m = prep
            .run_one(
                name,
                spec,
                &s.plant,
                &s.normal_offset,
                &s.disturbance,
                &mut pathtrack::record::NullRecorder,
            )
            .unwrap();
        assert_eq!(m.status, Status::Fault, "{mode}");
        for w in words {
            assert!(m.reason.contains(w), "{mode}: '{}' lacks '{w}'", m.reason);
        }
    }
}

#[test]
fn the_example_binary_is_pathtrack_with_one_more_kind() {
    let bin = example_bin();
    // The built-ins are registered in it too: the shipped scenario runs exactly as in pathtrack.
    let args = [
        "run",
        "scenarios/paper_friction.toml",
        "--json",
        "--no-record",
    ];
    let (code, ours, err) = run(&bin, &args);
    assert_eq!(code, Some(0), "{err}");
    let (code, theirs, err) = run(Path::new(env!("CARGO_BIN_EXE_pathtrack")), &args);
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(ours, theirs);
    // check over the user scenarios passes; pathtrack itself does not know joint-pd.
    let files = [
        "examples/scenarios/custom_friction.toml",
        "examples/scenarios/custom_initial_error.toml",
    ];
    let (code, out, err) = run(&bin, &[&["check"][..], &files].concat());
    assert_eq!(code, Some(0), "{out}{err}");
    assert!(out.contains("0 violated"), "{out}");
    let (code, _, err) = run(
        Path::new(env!("CARGO_BIN_EXE_pathtrack")),
        &["check", files[0]],
    );
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("controller.joint-pd.kind") && err.contains("'joint-pd' is not a controller"),
        "{err}"
    );
}

#[test]
fn process_controllers_sweep_and_montecarlo_deterministically() {
    let bin = example_bin();
    let dir = tempfile::tempdir().unwrap();
    let sweep = |out: &Path| {
        let (code, _, err) = run(
            &bin,
            &[
                "sweep",
                "examples/scenarios/custom_initial_error.toml",
                "--set",
                "controller.python-pd.kd=12,16",
                "--json",
                out.to_str().unwrap(),
            ],
        );
        assert_eq!(code, Some(0), "{err}");
        std::fs::read_to_string(out).unwrap()
    };
    let a = sweep(&dir.path().join("a.json"));
    assert_eq!(a, sweep(&dir.path().join("b.json")));
    let v: serde_json::Value = serde_json::from_str(&a).unwrap();
    let errs: Vec<f64> = v["points"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|p| p["runs"].as_array().unwrap().iter())
        .filter(|r| r["controller"] == "python-pd")
        .map(|r| r["max_normal_error_m"].as_f64().unwrap())
        .collect();
    assert_eq!(errs.len(), 2);
    assert_ne!(errs[0], errs[1], "the swept gain reached the process");
    let mc = |out: &Path| {
        let (code, _, err) = run(
            Path::new(env!("CARGO_BIN_EXE_pathtrack")),
            &[
                "montecarlo",
                "tests/fixtures/process_mc.toml",
                "--json",
                out.to_str().unwrap(),
            ],
        );
        assert_eq!(code, Some(0), "{err}");
        std::fs::read_to_string(out).unwrap()
    };
    let a = mc(&dir.path().join("mc_a.json"));
    assert_eq!(a, mc(&dir.path().join("mc_b.json")));
    let v: serde_json::Value = serde_json::from_str(&a).unwrap();
    let runs: Vec<&serde_json::Value> = v["points"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|p| p["runs"].as_array().unwrap().iter())
        .collect();
    assert_eq!(runs.len(), 4);
    assert!(runs.iter().all(|r| r["status"] != "fault"), "{a}");
}

#[test]
fn bad_process_and_user_tables_are_one_line_naming_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let base = std::fs::read_to_string(repo("examples/scenarios/custom_friction.toml"))
        .unwrap()
        .replace(
            "\"../../models/scara.urdf\"",
            &format!("\"{}\"", repo("models/scara.urdf").display()),
        );
    let cases: [(&str, &str, &str, Vec<&str>); 5] = [
        (
            "no_command",
            "command = [\"python3\", \"../../scenarios/controllers/pd.py\"]\n",
            "",
            vec!["controller.python-pd.command", "needs command"],
        ),
        (
            "bad_program",
            "[\"python3\", \"../../scenarios/controllers/pd.py\"]",
            "[\"no-such-program-pathtrack\"]",
            vec!["controller.python-pd.command", "does not start"],
        ),
        (
            "bad_timeout",
            "kd = 16.0\n",
            "kd = 16.0\ntimeout_s = -1\n",
            vec!["controller.python-pd.timeout_s", "-1 must be > 0"],
        ),
        (
            "user_gain",
            "kind = \"joint-pd\"           # examples/custom_controller.rs\nomega = 60.0",
            "kind = \"joint-pd\"\nomega = -60.0",
            vec!["controller.joint-pd.omega", "-60 must be > 0"],
        ),
        (
            "user_unknown_key",
            "kind = \"joint-pd\"           # examples/custom_controller.rs\nomega = 60.0",
            "kind = \"joint-pd\"\nomega = 60.0\nomgea = 1",
            vec!["controller.joint-pd.omgea", "unknown field"],
        ),
    ];
    for (name, from, to, words) in cases {
        let text = base.replacen(from, to, 1);
        assert_ne!(text, base, "{name}: edit did not apply");
        let file = dir.path().join(format!("{name}.toml"));
        std::fs::write(&file, text).unwrap();
        let (code, _, err) = run(
            &example_bin(),
            &["run", "--no-record", file.to_str().unwrap()],
        );
        assert_eq!(code, Some(2), "{name}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{name}: {err}");
        assert!(!err.contains("panicked"), "{name}: {err}");
        for w in &words {
            assert!(err.contains(w), "{name}: '{}' lacks '{w}'", err.trim());
        }
    }
}

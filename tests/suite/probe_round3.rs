//! Regression tests of issue 39 ("Trust, round 3"): the faults a hostile probe found on the
//! newest surface, one test per class (named `item_NN_…`). Each failed on main before the fix.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use crate::common::{repo, wait_or_kill};

const BIN: &str = env!("CARGO_BIN_EXE_pathtrack");

/// Runs the binary in `cwd`, killing it (and failing) after `limit`: exit code, stdout, stderr.
fn bench_in(cwd: &Path, args: &[&str], limit: Duration) -> (Option<i32>, String, String) {
    let child = Command::new(BIN)
        .args(args)
        .current_dir(cwd)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let r = wait_or_kill(child, limit, &format!("{args:?}"));
    assert!(!r.2.contains("panicked"), "{args:?} panicked: {}", r.2);
    r
}

fn bench(args: &[&str]) -> (Option<i32>, String, String) {
    bench_in(&repo(""), args, Duration::from_secs(120))
}

/// Bad input: exit 2, one line, naming every needle.
fn assert_refused(r: &(Option<i32>, String, String), needles: &[&str]) {
    let (code, _, err) = r;
    assert_eq!(*code, Some(2), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "one line: {err}");
    for n in needles {
        assert!(err.contains(n), "'{n}' not in: {err}");
    }
}

/// A small scenario in `dir`: the SCARA on the paper's circle, 0.3 s, with `rest` appended
/// (tables) and one Arai–Tachi controller unless `rest` has controllers.
fn scenario(dir: &Path, name: &str, rest: &str) -> PathBuf {
    let text = format!(
        "name = \"{name}\"\n[robot]\nurdf = \"{}\"\nik_seed = [0.0, 1.5]\n[path]\ntype = \"circle\"\ncenter = [0.0, 0.4]\nradius = 0.1\nstart_angle = 0.0\nlaps = 1\n[plan]\ntorque_margin = 0.9\nresolution = 300\n[plant]\nfriction = \"urdf\"\n[sim]\ncontrol_period = 0.001\nmax_time = 0.3\n{rest}\n",
        repo("models/scara.urdf").display()
    );
    let text = if rest.contains("[controller.") {
        text
    } else {
        format!("{text}[controller.arai-tachi]\nomega = 60.0\n")
    };
    let f = dir.join(format!("{name}.toml"));
    std::fs::write(&f, text).unwrap();
    f
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn item_01_a_run_whose_state_went_non_finite_fails_every_error_bound() {
    let d = tempfile::tempdir().unwrap();
    // A 1e300 N push at t = 0: the state is non-finite after the first step.
    let f = scenario(
        d.path(),
        "blowup",
        "[[plant.events]]\ntime = 0.0\nduration = 0.01\nforce = [1e300, 0.0, 0.0]\n\
         [controller.arai-tachi]\nomega = 60.0\n\
         [expect.arai-tachi]\nmax_normal_error_m = 0.01\nrms_normal_error_m = 0.01\n\
         final_normal_error_m = 0.01\npeak_excess_m = 0.01\nmax_eq17_excess = 1e-9\n",
    );
    let (code, out, err) = bench(&["run", s(&f), "--no-record", "--json"]);
    assert_eq!(code, Some(0), "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let run = &v["runs"][0];
    assert_eq!(run["status"], "diverged", "{run}");
    assert!(
        run["reason"].as_str().unwrap().contains("non-finite"),
        "{run}"
    );
    // Undefined, not 0.
    for k in [
        "max_normal_error_m",
        "rms_normal_error_m",
        "final_normal_error_m",
        "peak_excess_m",
    ] {
        assert!(run[k].is_null(), "{k}: {run}");
    }
    let (code, out, err) = bench(&["check", s(&f), "--json"]);
    assert_eq!(code, Some(1), "the gate must fail: {out}{err}");
    let outcomes: Vec<serde_json::Value> = serde_json::from_str(&out).unwrap();
    assert_eq!(outcomes.len(), 5);
    for o in &outcomes {
        assert_eq!(o["pass"], false, "{o}");
        assert!(o["measured"].is_null(), "{o}");
        assert!(
            o["undefined"].as_str().unwrap().contains("non-finite"),
            "{o}"
        );
    }
    // The JUnit file says why from the typed outcome.
    let junit = d.path().join("j.xml");
    let (code, _, err) = bench(&["check", s(&f), "--junit", s(&junit)]);
    assert_eq!(code, Some(1), "{err}");
    let xml = std::fs::read_to_string(&junit).unwrap();
    assert!(
        xml.contains("an undefined metric fails every bound on it"),
        "{xml}"
    );
    assert!(xml.contains("failures=\"5\""), "{xml}");
}

fn mkfifo(p: &Path) {
    let c = std::ffi::CString::new(s(p)).unwrap();
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
}

fn is_fifo(p: &Path) -> bool {
    use std::os::unix::fs::FileTypeExt;
    std::fs::symlink_metadata(p)
        .map(|m| m.file_type().is_fifo())
        .unwrap_or(false)
}

/// A thread reading `fifo` to its end.
fn read_fifo(fifo: &Path) -> std::thread::JoinHandle<String> {
    let fifo = fifo.to_path_buf();
    std::thread::spawn(move || std::fs::read_to_string(fifo).unwrap_or_default())
}

#[test]
fn item_02_a_fifo_output_is_written_as_a_stream_never_renamed_over() {
    let d = tempfile::tempdir().unwrap();
    let f = scenario(
        d.path(),
        "small",
        "[expect.arai-tachi]\nmax_normal_error_m = 0.5\n",
    );
    // `check --junit FIFO`: before, the FIFO was replaced by a regular file.
    let fifo = d.path().join("junit.fifo");
    mkfifo(&fifo);
    let reader = read_fifo(&fifo);
    let (code, _, err) = bench(&["check", s(&f), "--junit", s(&fifo)]);
    assert_eq!(code, Some(0), "{err}");
    assert!(is_fifo(&fifo), "the FIFO was replaced");
    let xml = reader.join().unwrap();
    assert!(
        xml.starts_with("<?xml") && xml.contains("<testsuites"),
        "{xml}"
    );
    // `sweep --json FIFO`, `--csv FIFO`.
    for flag in ["--json", "--csv"] {
        let fifo = d.path().join(format!("study{flag}.fifo"));
        mkfifo(&fifo);
        let reader = read_fifo(&fifo);
        let (code, _, err) = bench(&[
            "sweep",
            s(&f),
            "--set",
            "controller.arai-tachi.omega=50,60",
            flag,
            s(&fifo),
        ]);
        assert_eq!(code, Some(0), "{err}");
        assert!(is_fifo(&fifo), "{flag}: the FIFO was replaced");
        assert!(reader.join().unwrap().contains("60"), "{flag}");
    }
    // A directory is refused, never replaced.
    let dir = d.path().join("adir");
    std::fs::create_dir(&dir).unwrap();
    let (code, _, err) = bench(&["check", s(&f), "--junit", s(&dir)]);
    assert_eq!(code, Some(3), "{err}");
    assert!(err.contains("adir"), "{err}");
    assert!(dir.is_dir());
    // No temporary file is left beside any of them.
    let left: Vec<_> = std::fs::read_dir(d.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".tmp"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

#[test]
fn item_17_junit_dash_is_stdout() {
    let d = tempfile::tempdir().unwrap();
    let f = scenario(
        d.path(),
        "small",
        "[expect.arai-tachi]\nmax_normal_error_m = 0.5\n",
    );
    let (code, out, err) = bench_in(
        d.path(),
        &["check", s(&f), "--junit", "-"],
        Duration::from_secs(120),
    );
    assert_eq!(code, Some(0), "{err}");
    assert!(out.starts_with("<?xml"), "stdout is the XML alone: {out}");
    assert!(out.contains("small"), "{out}");
    // The table goes to stderr.
    assert!(err.contains("bounds checked"), "{err}");
    assert!(!d.path().join("-").exists(), "a file named '-' was written");
    // With --json too, both would be stdout: refused.
    let r = bench_in(
        d.path(),
        &["check", s(&f), "--junit", "-", "--json"],
        Duration::from_secs(60),
    );
    assert_refused(&r, &["--junit -", "--json"]);
}

#[test]
fn item_12_an_output_over_its_own_input_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let f = scenario(
        d.path(),
        "small",
        "[expect.arai-tachi]\nmax_normal_error_m = 0.5\n",
    );
    let before = std::fs::read(&f).unwrap();
    let link = d.path().join("link.toml");
    std::os::unix::fs::symlink(&f, &link).unwrap();
    for out in [&f, &link] {
        let r = bench(&["check", s(&f), "--junit", s(out)]);
        assert_refused(&r, &["--junit", "the same file"]);
        assert_eq!(
            std::fs::read(&f).unwrap(),
            before,
            "the scenario was overwritten"
        );
    }
    let r = bench(&[
        "sweep",
        s(&f),
        "--set",
        "controller.arai-tachi.omega=50,60",
        "--csv",
        s(&link),
    ]);
    assert_refused(&r, &["--csv", "the same file"]);
    // merge a.json b.json --json a.json.
    let shard = |k: &str| {
        let p = d.path().join(format!("shard{}.json", &k[..1]));
        let (code, _, err) = bench(&[
            "sweep",
            s(&f),
            "--set",
            "controller.arai-tachi.omega=50,60",
            "--shard",
            k,
            "--json",
            s(&p),
        ]);
        assert_eq!(code, Some(0), "{err}");
        p
    };
    let (a, b) = (shard("1/2"), shard("2/2"));
    let shard_a = std::fs::read(&a).unwrap();
    let r = bench(&["merge", s(&a), s(&b), "--json", s(&a)]);
    assert_refused(&r, &["--json", "the same file"]);
    assert_eq!(
        std::fs::read(&a).unwrap(),
        shard_a,
        "the shard was overwritten"
    );
    assert_eq!(std::fs::read(&f).unwrap(), before);
}

#[test]
fn item_09_an_interrupted_check_report_leaves_no_temporary_file() {
    let d = tempfile::tempdir().unwrap();
    // A silent controller process: the run waits for its first reply until the signal.
    let f = scenario(
        d.path(),
        "probe",
        &format!(
            "[controller.arai-tachi]\nomega = 60.0\n[controller.silent]\nkind = \"process\"\ncommand = [\"python3\", \"{}\", \"silent\"]\nstartup_timeout_s = 3600\n",
            repo("tests/fixtures/controllers/hostile.py").display()
        ),
    );
    let report = d.path().join("rep");
    let rec = report.join("recordings");
    let child = Command::new(BIN)
        .args(["check", s(&f), "--report", s(&report)])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    let tmp_files = || -> Vec<String> {
        std::fs::read_dir(&rec)
            .map(|r| {
                r.map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                    .filter(|n| n.ends_with(".tmp"))
                    .collect()
            })
            .unwrap_or_default()
    };
    while tmp_files().is_empty() {
        assert!(start.elapsed() < Duration::from_secs(60), "never started");
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(500));
    unsafe { libc::kill(child.id() as i32, libc::SIGINT) };
    let (code, _, err) = wait_or_kill(child, Duration::from_secs(30), "check --report");
    assert_eq!(code, Some(130), "{err}");
    assert!(tmp_files().is_empty(), "left: {:?}", tmp_files());
    // The partial recording went beside, under its own name.
    assert!(rec.join("probe.interrupted.mcap").exists(), "{err}");
    assert!(!rec.join("probe.mcap").exists());
}

#[test]
fn item_13_a_name_too_long_for_a_file_is_refused_at_load() {
    let d = tempfile::tempdir().unwrap();
    let long = "n".repeat(250);
    let f = scenario(d.path(), "x", "");
    let text = std::fs::read_to_string(&f)
        .unwrap()
        .replace("name = \"x\"", &format!("name = \"{long}\""));
    std::fs::write(&f, text).unwrap();
    let report = d.path().join("rep");
    // Before: JUnit and the report said all passed, then exit 3 "File name too long".
    let r = bench(&["check", s(&f), "--report", s(&report)]);
    assert_eq!(r.0, Some(2), "{}", r.2);
    let error = r.2.lines().find(|l| l.starts_with("error:")).unwrap_or("");
    for n in ["x.toml", "name", "250 bytes", "at most 200"] {
        assert!(error.contains(n), "'{n}' not in: {}", r.2);
    }
    assert_refused(
        &bench(&["run", s(&f), "--no-record"]),
        &["x.toml", "name", "250 bytes"],
    );
    // The longest name allowed records, and interrupted names fit too.
    let ok = "m".repeat(200);
    let text = std::fs::read_to_string(&f)
        .unwrap()
        .replace(&format!("name = \"{long}\""), &format!("name = \"{ok}\""));
    std::fs::write(&f, text).unwrap();
    let (code, _, err) = bench(&["run", s(&f), "--out", s(&d.path().join("o"))]);
    assert_eq!(code, Some(0), "{err}");
    assert!(d.path().join("o").join(format!("{ok}.mcap")).exists());
}

#[test]
fn item_16_controller_names_are_validated_like_scenario_names() {
    let d = tempfile::tempdir().unwrap();
    for (key, needle) in [
        ("\"a\\u001b[31mred\"", "a\\u{1b}[31mred"),
        ("\"two\\nlines\"", "two\\nlines"),
        ("\"\"", "''"),
    ] {
        let f = scenario(
            d.path(),
            "ctl",
            &format!("[controller.{key}]\nkind = \"arai-tachi\"\nomega = 60.0\n"),
        );
        let r = bench(&["check", s(&f)]);
        assert_refused(&r, &["ctl.toml", "controller", needle]);
        assert!(!r.2.contains('\u{1b}'), "raw ESC: {}", r.2);
    }
    let f = scenario(
        d.path(),
        "ctl",
        &format!(
            "[controller.{}]\nkind = \"arai-tachi\"\nomega = 60.0\n",
            "c".repeat(65)
        ),
    );
    assert_refused(
        &bench(&["run", s(&f), "--no-record"]),
        &["at most 64 bytes"],
    );
}

#[test]
fn item_03_scales_the_f32_engine_cannot_hold_are_refused_at_load() {
    let d = tempfile::tempdir().unwrap();
    for (kind, name, v) in [
        ("mass_scale", "link2", "1e300"),
        ("mass_scale", "link2", "1e-300"),
        ("inertia_scale", "link1", "1e300"),
        ("effort_scale", "joint1", "1e-40"),
        ("effort_scale", "joint1", "1e39"),
    ] {
        let f = scenario(
            d.path(),
            "scale",
            &format!("[plant.mismatch]\n{kind} = {{ {name} = {v} }}\n"),
        );
        let r = bench(&["run", s(&f), "--no-record"]);
        assert_refused(
            &r,
            &[
                "scale.toml",
                &format!("plant.mismatch.{kind}.{name}"),
                "f32",
                "1.1754944e-38",
                "3.4028235e38",
            ],
        );
    }
    // A sweep value and a Monte Carlo range end alike.
    let f = scenario(
        d.path(),
        "scale",
        "[plant.mismatch]\nmass_scale = { link2 = 1.1 }\n",
    );
    let r = bench(&[
        "sweep",
        s(&f),
        "--set",
        "plant.mismatch.mass_scale.link2=1,1e300",
    ]);
    assert_eq!(r.0, Some(2), "{}", r.2);
    assert!(r.2.contains("f32"), "{}", r.2);
    let f = scenario(
        d.path(),
        "mc",
        "[montecarlo]\nruns = 2\n[montecarlo.mismatch]\nmass_scale = { link2 = [1.0, 1e300] }\n",
    );
    let r = bench(&["montecarlo", s(&f), "--runs", "2"]);
    assert_refused(&r, &["montecarlo.mismatch.mass_scale.link2", "f32"]);
}

#[test]
fn item_04_extra_vector_components_are_refused() {
    let d = tempfile::tempdir().unwrap();
    let f = scenario(
        d.path(),
        "vec",
        "[plant.mismatch]\ncom_offset_m = { link2 = [0.005, 0.0, 0.0, 99.0] }\n",
    );
    let r = bench(&["run", s(&f), "--no-record"]);
    assert_refused(&r, &["vec.toml", "link2", "4 components", "exactly 3"]);
    let f = scenario(
        d.path(),
        "vec",
        "[montecarlo]\nruns = 2\n[montecarlo.mismatch]\nmass_scale = { link2 = [0.8, 1.0, 1.2] }\n",
    );
    let r = bench(&["montecarlo", s(&f), "--runs", "2"]);
    assert_refused(&r, &["vec.toml", "link2", "3 components", "exactly 2"]);
    let f = scenario(
        d.path(),
        "vec",
        "[montecarlo]\nruns = 2\n[montecarlo.mismatch]\ncom_offset_m = { link2 = [[0.0, 0.001], [0.0, 0.0]] }\n",
    );
    let r = bench(&["montecarlo", s(&f), "--runs", "2"]);
    assert_refused(&r, &["vec.toml", "link2", "2 components"]);
}

#[test]
fn item_07_an_encoder_offset_that_starts_the_plant_past_its_stop_is_refused() {
    let d = tempfile::tempdir().unwrap();
    for (joint, v) in [
        ("joint2", "6.283185307179586"),
        ("joint1", "4.0"),
        ("joint1", "-1e6"),
    ] {
        let f = scenario(
            d.path(),
            "enc",
            &format!("[plant]\nhard_stop_fault = true\n[plant.mismatch]\nencoder_offset = {{ {joint} = {v} }}\n"),
        );
        // `[plant]` twice is a TOML error: put the key under the scenario's own table.
        let text = std::fs::read_to_string(&f)
            .unwrap()
            .replacen("[plant]\nfriction = \"urdf\"\n", "", 1)
            .replace(
                "[plant]\nhard_stop_fault = true\n",
                "[plant]\nfriction = \"urdf\"\nhard_stop_fault = true\n",
            );
        std::fs::write(&f, text).unwrap();
        let r = bench(&["run", s(&f), "--no-record"]);
        assert_refused(
            &r,
            &[
                "enc.toml",
                &format!("plant.mismatch.encoder_offset.{joint}"),
                "outside the joint's URDF limits",
            ],
        );
    }
    // A small offset within the stops still runs.
    let f = scenario(
        d.path(),
        "enc",
        "[plant.mismatch]\nencoder_offset = { joint2 = 0.001 }\n",
    );
    let (code, _, err) = bench(&["run", s(&f), "--no-record"]);
    assert_eq!(code, Some(0), "{err}");
}

#[test]
fn item_08_a_reserve_the_torque_limits_cannot_hold_is_refused() {
    let d = tempfile::tempdir().unwrap();
    for v in ["1e3", "1e300"] {
        let f = scenario(
            d.path(),
            "res",
            &format!(
                "[controller.r]\nkind = \"arai-tachi-robust\"\nomega = 60.0\nreserve_accel = {v}\n"
            ),
        );
        let r = bench(&["run", s(&f), "--no-record"]);
        assert_refused(
            &r,
            &[
                "res.toml",
                "controller.r.reserve_accel",
                "torque limit",
                "must be below",
            ],
        );
    }
    // The default reserve runs.
    let f = scenario(
        d.path(),
        "res",
        "[controller.r]\nkind = \"arai-tachi-robust\"\nomega = 60.0\n",
    );
    let (code, _, err) = bench(&["run", s(&f), "--no-record"]);
    assert_eq!(code, Some(0), "{err}");
}

#[test]
fn item_15_values_that_would_change_or_do_nothing_are_refused() {
    let d = tempfile::tempdir().unwrap();
    let ctl = |extra: &str| {
        format!(
            "[controller.p]\nkind = \"process\"\ncommand = [\"python3\", \"{}\", \"zeros\"]\n{extra}\n",
            repo("tests/fixtures/controllers/hostile.py").display()
        )
    };
    // A process controller's NaN / infinity arrived as null, a datetime as a private map.
    for (extra, needles) in [
        ("kp = nan", &["controller.p.kp", "NaN or infinity"][..]),
        ("kp = inf", &["controller.p.kp", "NaN or infinity"][..]),
        (
            "gains = [1.0, -inf]",
            &["controller.p.gains[1]", "NaN or infinity"][..],
        ),
        (
            "when = 1979-05-27T07:32:00Z",
            &["controller.p.when", "datetime"][..],
        ),
    ] {
        let f = scenario(d.path(), "proc", &ctl(extra));
        assert_refused(&bench(&["run", s(&f), "--no-record"]), needles);
    }
    // A linear encoder resolution on the SCARA (no prismatic joint) did nothing.
    let f = scenario(d.path(), "enc", "");
    let text = std::fs::read_to_string(&f).unwrap().replace(
        "friction = \"urdf\"\n",
        "friction = \"urdf\"\nencoder_resolution_m = 1e-5\n",
    );
    std::fs::write(&f, text).unwrap();
    assert_refused(
        &bench(&["run", s(&f), "--no-record"]),
        &[
            "enc.toml",
            "plant.encoder_resolution_m",
            "no prismatic joint",
        ],
    );
    // A push shorter than the physics step did nothing.
    let f = scenario(
        d.path(),
        "push",
        "[[plant.events]]\ntime = 0.1\nduration = 0.0001\nforce = [5.0, 0.0, 0.0]\n",
    );
    assert_refused(
        &bench(&["run", s(&f), "--no-record"]),
        &["push.toml", "plant.events[0].duration", "no physics step"],
    );
}

#[test]
fn item_11_a_link_name_a_dotted_key_cannot_address_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let urdf = std::fs::read_to_string(repo("models/scara.urdf"))
        .unwrap()
        .replace("\"link2\"", "\"arm.link2\"");
    let u = d.path().join("dotted.urdf");
    std::fs::write(&u, urdf).unwrap();
    for table in [
        "[plant.mismatch]\nmass_scale = { \"arm.link2\" = 1.1 }\n",
        "[montecarlo]\nruns = 2\n[montecarlo.mismatch]\nmass_scale = { \"arm.link2\" = [0.9, 1.1] }\n",
        "[plant.mismatch]\ncom_offset_m = { \"arm[1]\" = [0.0, 0.0, 0.0] }\n",
    ] {
        let f = scenario(d.path(), "dot", table);
        let text = std::fs::read_to_string(&f)
            .unwrap()
            .replace(&repo("models/scara.urdf").display().to_string(), s(&u));
        std::fs::write(&f, text).unwrap();
        let r = bench(&["montecarlo", s(&f), "--runs", "2", "--report", s(&d.path().join("r"))]);
        assert_refused(&r, &["dot.toml", "mismatch", "dotted key", "rename the link"]);
    }
}

/// The two shards of a small Monte Carlo study of the scenario `f`, as JSON text.
fn mc_shards(d: &Path, f: &Path) -> (PathBuf, PathBuf) {
    let shard = |k: &str| {
        let p = d.join(format!("mc{}.json", &k[..1]));
        let (code, _, err) = bench(&[
            "montecarlo",
            s(f),
            "--runs",
            "4",
            "--shard",
            k,
            "--json",
            s(&p),
        ]);
        assert_eq!(code, Some(0), "{err}");
        p
    };
    (shard("1/2"), shard("2/2"))
}

#[test]
fn item_10_merge_refuses_forged_points() {
    let d = tempfile::tempdir().unwrap();
    let f = scenario(
        d.path(),
        "mcm",
        "[montecarlo]\nruns = 4\nseed = 7\nfriction_scale = [0.9, 1.1]\n[montecarlo.mismatch]\nmass_scale = { link2 = [0.9, 1.1] }\n",
    );
    let (a, b) = mc_shards(d.path(), &f);
    let text = std::fs::read_to_string(&a).unwrap();
    let (code, _, err) = bench(&["merge", s(&a), s(&b), "--json", s(&d.path().join("m.json"))]);
    assert_eq!(code, Some(0), "the genuine shards merge: {err}");
    let forged = d.path().join("forged.json");
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let renamed = {
        let mut v = v.clone();
        let m = v["points"][0]["mismatch"].as_object_mut().unwrap();
        let x = m.remove("plant.mismatch.mass_scale.link2").unwrap();
        m.insert("plant.mismatch.mass_scale.nolink".into(), x);
        v
    };
    let draw = {
        let mut v = v.clone();
        v["points"][0]["mismatch"]["plant.mismatch.mass_scale.link2"] = serde_json::json!(1.05);
        v
    };
    let name = {
        let mut v = v.clone();
        v["scenario"] = serde_json::json!("other");
        v
    };
    let sample = {
        let s = v["points"][0]["sample"].as_object_mut().unwrap();
        s.insert("friction_scale".into(), serde_json::json!(1.0));
        v.clone()
    };
    for (what, forged_value, needle) in [
        ("a renamed link", renamed, "mismatch draw of seed 7"),
        ("an edited draw", draw, "mismatch draw of seed 7"),
        ("an edited sample", sample, "the draw of seed 7"),
        (
            "an edited name",
            name,
            "is not the name of its scenario_text",
        ),
    ] {
        std::fs::write(
            &forged,
            serde_json::to_string_pretty(&forged_value).unwrap(),
        )
        .unwrap();
        let r = bench(&[
            "merge",
            s(&forged),
            s(&b),
            "--json",
            s(&d.path().join("m.json")),
        ]);
        assert_eq!(r.0, Some(2), "{what}: {}", r.2);
        assert!(r.2.contains(needle), "{what}: {}", r.2);
    }
    // A key twice in one object (the last one would win without a word).
    let dup = text.replacen(
        "\"scenario\":",
        "\"scenario\": \"mcm\",\n  \"scenario\":",
        1,
    );
    std::fs::write(&forged, dup).unwrap();
    let r = bench(&[
        "merge",
        s(&forged),
        s(&b),
        "--json",
        s(&d.path().join("m.json")),
    ]);
    assert_eq!(r.0, Some(2), "{}", r.2);
    assert!(r.2.contains("given twice"), "{}", r.2);
}

#[test]
fn item_14_messages_name_the_real_cause() {
    let d = tempfile::tempdir().unwrap();
    // An offset that breaks the plant names its entry, not only `plant.mismatch`.
    let f = scenario(
        d.path(),
        "msg",
        "[plant.mismatch]\ncom_offset_m = { link2 = [0.0, 1e300, 0.0] }\n",
    );
    assert_refused(
        &bench(&["run", s(&f), "--no-record"]),
        &["plant.mismatch.com_offset_m.link2[1]", "1e300"],
    );
    // A key with a newline: one error line.
    let f = scenario(
        d.path(),
        "msg",
        "[controller.arai-tachi]\nomega = 60.0\n\"bad\\nkey\" = 1\n",
    );
    assert_refused(&bench(&["run", s(&f), "--no-record"]), &["bad\\nkey"]);
    // A huge whole number says the range, not "whole number ≥ 1".
    let f = scenario(
        d.path(),
        "msg",
        "[controller.r]\nkind = \"arai-tachi-robust\"\nomega = 60.0\nrefresh_nodes = 9223372036854775807\n",
    );
    assert_refused(
        &bench(&["run", s(&f), "--no-record"]),
        &["refresh_nodes", "from 1 to 1000000"],
    );
    // Two component indices.
    let f = scenario(d.path(), "msg", "");
    let r = bench(&[
        "sweep",
        s(&f),
        "--set",
        "plant.mismatch.com_offset_m.link2[0][0]=0.001,0.002",
    ]);
    assert_eq!(r.0, Some(2), "{}", r.2);
    assert!(r.2.contains("one component index"), "{}", r.2);
    assert!(!r.2.contains("no joint of this name"), "{}", r.2);
    // A symbolic link loop is not "does not exist".
    let loop_a = d.path().join("loop_a.urdf");
    let loop_b = d.path().join("loop_b.urdf");
    std::os::unix::fs::symlink(&loop_b, &loop_a).unwrap();
    std::os::unix::fs::symlink(&loop_a, &loop_b).unwrap();
    let text = std::fs::read_to_string(&f)
        .unwrap()
        .replace(&repo("models/scara.urdf").display().to_string(), s(&loop_a));
    std::fs::write(&f, text).unwrap();
    let r = bench(&["run", s(&f), "--no-record"]);
    assert_refused(&r, &["robot.urdf", "symbolic link that leads nowhere"]);
    let r = bench(&["run", s(&loop_a), "--no-record"]);
    assert_eq!(r.0, Some(2), "{}", r.2);
    assert!(r.2.contains("symbolic link that leads nowhere"), "{}", r.2);
}

#[test]
fn item_14_a_merge_index_out_of_range_is_named() {
    let d = tempfile::tempdir().unwrap();
    let f = scenario(
        d.path(),
        "mci",
        "[montecarlo]\nruns = 4\nfriction_scale = [0.9, 1.1]\n",
    );
    let (a, b) = mc_shards(d.path(), &f);
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&a).unwrap()).unwrap();
    v["points"][0]["index"] = serde_json::json!(40);
    std::fs::write(&a, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    let r = bench(&["merge", s(&a), s(&b), "--json", s(&d.path().join("m.json"))]);
    assert_eq!(r.0, Some(2), "{}", r.2);
    assert!(
        r.2.contains("point 40 is outside the study's 4 points"),
        "{}",
        r.2
    );
}

#[test]
fn item_02_a_fifo_named_like_a_recording_is_refused_never_replaced() {
    let d = tempfile::tempdir().unwrap();
    let f = scenario(d.path(), "rec", "");
    let out = d.path().join("o");
    std::fs::create_dir(&out).unwrap();
    let fifo = out.join("rec.mcap");
    mkfifo(&fifo);
    let (code, _, err) = bench(&["run", s(&f), "--out", s(&out)]);
    assert_eq!(code, Some(3), "{err}");
    assert!(err.contains("rec.mcap") && err.contains("FIFO"), "{err}");
    assert!(is_fifo(&fifo), "the FIFO was replaced");
}

#[test]
fn item_14_a_segment_ending_a_hair_inside_the_reach_names_the_singularity() {
    // The reference arm reaches 0.6 m; a segment ending 1e-7 m inside that said "non-finite
    // value (duration)". It is the kinematic singularity of the stretched arm.
    let d = tempfile::tempdir().unwrap();
    let text = format!(
        "name = \"seg\"\ndescription = \"a segment to the edge of the reach\"\n[robot]\nurdf = \"{}\"\nik_seed = [0.0, 1.5]\n[path]\ntype = \"segment\"\nstart = [0.3, 0.3]\nend = [0.5999999, 0.0]\n[controller.arai-tachi]\nomega = 60.0\nks = 20.0\n",
        repo("models/scara.urdf").display()
    );
    let f = d.path().join("seg.toml");
    std::fs::write(&f, text).unwrap();
    let (code, out, err) = bench(&["plan", &f.to_string_lossy()]);
    assert_eq!(code, Some(2), "{out}{err}");
    assert!(
        err.contains("kinematic singularity") && !err.contains("non-finite"),
        "{err}"
    );
}

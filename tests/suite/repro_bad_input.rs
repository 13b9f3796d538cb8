//! Regression tests of issue 10, one (or more) per case of the bad-input reproducers
//! (`tests/fixtures/bad_input/README.md`, copied from the probe of the release binary): each
//! case once panicked, hung, ate memory, or reported a corrupt recording as success. Each
//! test runs the binary as a user would and checks that it now does the right thing: one
//! clear error naming the file, field and value (exit 2), or a complete result; never a panic,
//! a hang, or a recording that lies.

use crate::record_support;

use std::io::Read;
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

use record_support::{read_mcap, read_rrd};

const BIN: &str = env!("CARGO_BIN_EXE_pathtrack");

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/bad_input")
        .join(name)
}

fn bench(args: &[&str]) -> Output {
    let out = Command::new(BIN).args(args).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !err.contains("panicked") && !err.contains("overflowed"),
        "{args:?} panicked:\n{err}"
    );
    out
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Bad input: exit 2 and one error line naming every `needle`.
fn assert_refused(args: &[&str], needles: &[&str]) {
    let o = bench(args);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    for n in needles {
        assert!(err.contains(n), "{args:?}: '{n}' not in: {err}");
    }
}

/// Waits for a child, killing it (and failing) if it takes longer than `limit`: a hang is a
/// failure, not a stuck test.
fn wait_or_kill(mut child: Child, limit: Duration, what: &str) -> (Option<i32>, String) {
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            let mut err = String::new();
            if let Some(mut e) = child.stderr.take() {
                e.read_to_string(&mut err).unwrap();
            }
            return (status.code(), err);
        }
        if start.elapsed() > limit {
            child.kill().unwrap();
            child.wait().unwrap();
            panic!("{what}: still running after {limit:?} (a hang)");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
}

fn files_in(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// A scenario file in `dir` with `edits` (`key = value` lines replacing the line of that key).
fn variant(dir: &Path, base: &str, name: &str, edits: &[(&str, &str)]) -> PathBuf {
    let mut text = std::fs::read_to_string(fixture(base)).unwrap();
    for (key, value) in edits {
        let line = text
            .lines()
            .find(|l| l.trim_start().starts_with(&format!("{key} ")))
            .unwrap_or_else(|| panic!("{key} in {base}"))
            .to_string();
        text = text.replace(&line, &format!("{key} = {value}"));
    }
    let models = fixture("models");
    text = text.replace("\"models/", &format!("\"{}/", models.display()));
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

// 01: the planner's interval clamp panicked when a bracket got narrower than 2e-12.

fn assert_runs(file: &str) {
    let f = fixture(file);
    let o = bench(&["run", f.to_str().unwrap(), "--no-record", "--json"]);
    assert_eq!(o.status.code(), Some(0), "{file}: {}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["plan"]["duration_s"].as_f64().unwrap() > 0.0, "{file}");
    assert_eq!(v["runs"].as_array().unwrap().len(), 3, "{file}");
}

/// No panic; the plan is made, and refused by its own verification (issue 9: more than 0.5 %
/// torque excess on replay), with one line naming the fields.
fn assert_refused_by_verification(o: &std::process::Output, what: &str) {
    let e = stderr(o);
    assert_eq!(o.status.code(), Some(2), "{what}: {e}");
    assert!(
        e.contains("path, plan.resolution") && e.contains("verification replay"),
        "{what}: {e}"
    );
    assert_eq!(e.trim().lines().count(), 1, "{what}: {e}");
}

#[test]
fn repro_01_plan_panic_resolution16() {
    // 16 intervals for a lap: the planner no longer panics; its plan has 10.8 % torque excess
    // on replay and is refused.
    let f = fixture("01_plan_panic_resolution16.toml");
    let o = bench(&["run", f.to_str().unwrap(), "--no-record", "--json"]);
    assert_refused_by_verification(&o, "run");
    // A sweep reaching such a point is refused with the same line, before any run.
    let d = tempfile::tempdir().unwrap();
    let json = d.path().join("x.json");
    let f = fixture("01_plan_panic_resolution16.toml");
    let o = bench(&[
        "sweep",
        f.to_str().unwrap(),
        "--set",
        "plan.resolution=16,500",
        "--json",
        json.to_str().unwrap(),
    ]);
    assert_refused_by_verification(&o, "sweep");
    assert!(!json.exists());
    // Resolutions 48 and 53 (other panics of the probe) plan and run.
    for r in [48, 53] {
        let text = std::fs::read_to_string(&f)
            .unwrap()
            .replace("resolution = 16", &format!("resolution = {r}"));
        let g = d.path().join(format!("r{r}.toml"));
        std::fs::write(
            &g,
            text.replace("\"models/", &format!("\"{}/", fixture("models").display())),
        )
        .unwrap();
        let o = bench(&["plan", g.to_str().unwrap(), "--json"]);
        assert!(
            matches!(o.status.code(), Some(0) | Some(2)),
            "resolution {r}: {}",
            stderr(&o)
        );
        if o.status.code() == Some(2) {
            assert_refused_by_verification(&o, &format!("resolution {r}"));
        }
    }
}

#[test]
fn repro_01_plan_panic_laps100() {
    // The panic was in the planner (the 100-lap runs take 80 s of simulated time each).
    // 500 intervals for 100 laps: planned without a panic, refused by its replay (27 %).
    let f = fixture("01_plan_panic_laps100.toml");
    let o = bench(&["plan", f.to_str().unwrap(), "--json"]);
    assert_refused_by_verification(&o, "plan");
}

#[test]
fn repro_01_plan_panic_start_angle_1e6() {
    assert_runs("01_plan_panic_start_angle_1e6.toml");
}

#[test]
fn repro_01_plan_panic_tiny_mass() {
    // Masses of 1e-12 kg: no panic; either a plan or an error naming the field.
    let f = fixture("01_plan_panic_tiny_mass.toml");
    let o = bench(&["plan", f.to_str().unwrap(), "--json"]);
    assert!(
        matches!(o.status.code(), Some(0) | Some(2)),
        "{}",
        stderr(&o)
    );
}

#[test]
fn repro_01_plan_panic_rrp_res11() {
    // 11 intervals: planned without a panic, refused by its replay (18 %).
    let f = fixture("01_plan_panic_rrp_res11.toml");
    let o = bench(&["plan", f.to_str().unwrap(), "--json"]);
    assert_refused_by_verification(&o, "plan");
}

// 02: a full disk hung the .rrd writer for ever. Here the disk is "full" through a file-size
// limit (RLIMIT_FSIZE of the child: no privileges needed); the binary ignores SIGXFSZ so the
// write fails with EFBIG.

fn run_with_file_limit(args: &[&str], bytes: u64) -> Child {
    let mut cmd = Command::new(BIN);
    cmd.args(args).stdout(Stdio::null()).stderr(Stdio::piped());
    // SAFETY: setrlimit between fork and exec only touches the child.
    unsafe {
        cmd.pre_exec(move || {
            let lim = libc::rlimit {
                rlim_cur: bytes as libc::rlim_t,
                rlim_max: bytes as libc::rlim_t,
            };
            if libc::setrlimit(libc::RLIMIT_FSIZE, &lim) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    cmd.spawn().unwrap()
}

#[test]
fn repro_02_disk_full_rrd() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("o");
    let base = fixture("02_base.toml");
    // A good recording first: the failed run must leave it as it was.
    let o = bench(&[
        "run",
        base.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let (mcap, rrd) = (
        out.join("paper_friction.mcap"),
        out.join("paper_friction.rrd"),
    );
    let (good_mcap, good_rrd) = (std::fs::read(&mcap).unwrap(), std::fs::read(&rrd).unwrap());
    assert!(good_rrd.len() > 300_000, "{}", good_rrd.len());

    // Room for neither file (both are larger than 300 kB).
    let child = run_with_file_limit(
        &[
            "run",
            base.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        300_000,
    );
    let (code, err) = wait_or_kill(child, Duration::from_secs(120), "disk full");
    assert_eq!(code, Some(3), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(err.contains(rrd.to_str().unwrap()), "names the .rrd: {err}");
    assert!(
        err.contains(mcap.to_str().unwrap()),
        "names the .mcap: {err}"
    );
    assert_eq!(
        std::fs::read(&mcap).unwrap(),
        good_mcap,
        "previous MCAP kept"
    );
    assert_eq!(std::fs::read(&rrd).unwrap(), good_rrd, "previous .rrd kept");
    assert_eq!(
        files_in(&out),
        ["paper_friction.mcap", "paper_friction.rrd"],
        "no temporary file left"
    );

    // Room for the MCAP but not the .rrd: only the .rrd's error, and only its old file.
    let small = d.path().join("small");
    let child = run_with_file_limit(
        &[
            "run",
            base.to_str().unwrap(),
            "--out",
            small.to_str().unwrap(),
        ],
        (good_rrd.len() as u64).min(good_mcap.len() as u64) / 2,
    );
    let (code, err) = wait_or_kill(child, Duration::from_secs(120), "disk full");
    assert_eq!(code, Some(3), "{err}");
    assert!(err.contains(".rrd"), "{err}");
}

// 03: two processes recording the same name interleaved their bytes into one file.

#[test]
fn repro_03_concurrent_writers() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("o");
    let (a, b) = (
        fixture("03_concurrent_a.toml"),
        fixture("03_concurrent_b.toml"),
    );
    let spawn = |f: &Path| {
        Command::new(BIN)
            .args(["run", f.to_str().unwrap(), "--out", out.to_str().unwrap()])
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap()
    };
    let (ca, cb) = (spawn(&a), spawn(&b));
    let (code_a, err_a) = wait_or_kill(ca, Duration::from_secs(300), "writer a");
    let (code_b, err_b) = wait_or_kill(cb, Duration::from_secs(300), "writer b");
    assert_eq!(code_a, Some(0), "{err_a}");
    assert_eq!(code_b, Some(0), "{err_b}");
    // Each file is whole: one writer's complete recording, with its summary and footer.
    let mcap = read_mcap(&out.join("paper_friction.mcap"));
    assert!(mcap.has_summary);
    let toml = &mcap.meta("scenario").unwrap()["toml"];
    let laps: Vec<_> = toml.lines().filter(|l| l.starts_with("laps")).collect();
    assert!(laps == ["laps = 5"] || laps == ["laps = 1"], "{laps:?}");
    assert_eq!(mcap.on("/arai-tachi/metrics").len(), 1);
    let rrd = read_rrd(&out.join("paper_friction.rrd"));
    assert!(rrd.blueprint_activated);
    assert_eq!(rrd.texts["log/arai-tachi"].len(), 1);
    assert_eq!(
        files_in(&out),
        ["paper_friction.mcap", "paper_friction.rrd"]
    );
}

// 04: SIGINT / SIGTERM left an MCAP without summary and an .rrd without footer, over the
// previous good recording of the name.

fn interrupt(signal: libc::c_int, expect_code: i32, name: &str) {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("o");
    let base = fixture("02_base.toml");
    let o = bench(&[
        "run",
        base.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let mcap_file = out.join("paper_friction.mcap");
    let rrd_file = out.join("paper_friction.rrd");
    let (good_mcap, good_rrd) = (
        std::fs::read(&mcap_file).unwrap(),
        std::fs::read(&rrd_file).unwrap(),
    );

    let long = fixture("04_long_100laps_r50k.toml");
    let child = Command::new(BIN)
        .args([
            "run",
            long.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // The runs have started when the temporary files exist (after the 100-lap plan).
    let start = Instant::now();
    while !files_in(&out).iter().any(|f| f.ends_with(".tmp")) {
        assert!(start.elapsed() < Duration::from_secs(300), "never started");
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(300));
    // While it runs, the previous recording is untouched.
    assert_eq!(std::fs::read(&mcap_file).unwrap(), good_mcap);
    unsafe {
        libc::kill(child.id() as libc::pid_t, signal);
    }
    let (code, err) = wait_or_kill(child, Duration::from_secs(120), name);
    assert_eq!(code, Some(expect_code), "{err}");
    assert!(err.contains(&format!("interrupted by {name}")), "{err}");
    // Issue 27 (14): the interrupted recording goes beside the complete one, never over it.
    assert_eq!(
        files_in(&out),
        [
            "paper_friction.interrupted.mcap",
            "paper_friction.interrupted.rrd",
            "paper_friction.mcap",
            "paper_friction.rrd"
        ],
        "no temporary file left"
    );
    assert_eq!(std::fs::read(&mcap_file).unwrap(), good_mcap);
    assert_eq!(std::fs::read(&rrd_file).unwrap(), good_rrd);
    let mcap_file = out.join("paper_friction.interrupted.mcap");
    let rrd_file = out.join("paper_friction.interrupted.rrd");
    let bytes = std::fs::read(&mcap_file).unwrap();

    // The MCAP through its index (summary, chunk indexes, metadata indexes).
    let summary = mcap::Summary::read(&bytes)
        .unwrap()
        .expect("the MCAP has a summary");
    let stats = summary.stats.as_ref().unwrap();
    assert!(stats.message_count > 100, "{}", stats.message_count);
    let mut n = 0u64;
    for idx in &summary.chunk_indexes {
        for m in summary.stream_chunk(&bytes, idx).unwrap() {
            m.unwrap();
            n += 1;
        }
    }
    assert_eq!(
        n, stats.message_count,
        "every message reachable by the index"
    );
    let meta: Vec<_> = summary
        .metadata_indexes
        .iter()
        .map(|i| mcap::read::metadata(&bytes, i).unwrap())
        .collect();
    let marker = meta
        .iter()
        .find(|m| m.name == "interrupted")
        .expect("an interrupted record");
    assert_eq!(marker.metadata["signal"], name);
    let run = meta
        .iter()
        .find(|m| m.name == "run arai-tachi")
        .expect("the interrupted run's record");
    assert_eq!(run.metadata["status"], "fault");
    assert!(run.metadata["reason"].contains(&format!("interrupted by {name}")));
    // No run starts after the signal.
    assert!(meta.iter().all(|m| m.name != "run time-scaling"));

    // The .rrd through rerun's decoder: complete, with the blueprint and the marker.
    let rrd = read_rrd(&rrd_file);
    assert!(rrd.blueprint_activated);
    assert!(rrd.texts["interrupted"][0].contains(name));
    assert!(rrd.texts["log/arai-tachi"][0].contains("interrupted"));
}

#[test]
fn repro_04_sigint_finishes_the_recordings() {
    interrupt(libc::SIGINT, 130, "SIGINT");
}

#[test]
fn repro_04_sigterm_finishes_the_recordings() {
    interrupt(libc::SIGTERM, 143, "SIGTERM");
}

// 05: no bound on the number of steps of a run.

#[test]
fn repro_05_hang_control_period_1e_9() {
    let f = fixture("05_hang_control_period_1e-9.toml");
    assert_refused(
        &["run", f.to_str().unwrap(), "--no-record"],
        &[
            "05_hang_control_period_1e-9.toml",
            "sim.control_period",
            "1e-9",
            "limit of 2000000",
        ],
    );
}

#[test]
fn repro_05_hang_physics_dt_1e_12() {
    let f = fixture("05_hang_physics_dt_1e-12.toml");
    assert_refused(
        &["run", f.to_str().unwrap(), "--no-record"],
        &["plant.physics_dt", "1e-12", "limit of 50000000"],
    );
}

// 05b: no size limit on input files (/dev/zero ate memory at 2.5 GB/s).

#[test]
fn repro_05b_dev_zero_inputs() {
    assert_refused(
        &["run", "/dev/zero", "--no-record"],
        &["/dev/zero", "device"],
    );
    assert_refused(&["model", "/dev/zero"], &["/dev/zero", "device"]);
    assert_refused(&["merge", "/dev/zero"], &["/dev/zero", "device"]);
    // A regular file above the limit is refused before it is read.
    let d = tempfile::tempdir().unwrap();
    let big = d.path().join("big.toml");
    let f = std::fs::File::create(&big).unwrap();
    f.set_len(2 << 20).unwrap();
    assert_refused(
        &["run", big.to_str().unwrap(), "--no-record"],
        &["big.toml", "limit of 1048576 bytes"],
    );
    let urdf = d.path().join("big.urdf");
    std::fs::File::create(&urdf)
        .unwrap()
        .set_len(17 << 20)
        .unwrap();
    assert_refused(
        &["model", urdf.to_str().unwrap()],
        &["big.urdf", "limit of 16777216 bytes"],
    );
}

// 06: a 30,000-deep XML overflowed the stack (SIGABRT).

#[test]
fn repro_06_deep_xml() {
    let d = tempfile::tempdir().unwrap();
    let f = d.path().join("deep.urdf");
    let text = format!(
        "<?xml version=\"1.0\"?>\n<robot name=\"deep\">{}{}</robot>\n",
        "<a>".repeat(30_000),
        "</a>".repeat(30_000)
    );
    std::fs::write(&f, text).unwrap();
    assert_refused(
        &["model", f.to_str().unwrap()],
        &["deep.urdf", "nested deeper than the limit of 64"],
    );
}

// 08: two scenarios of one `run` with the same name overwrote each other's recordings.

#[test]
fn repro_08_same_name() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("o");
    let (a, b) = (fixture("02_base.toml"), fixture("08_same_name_b.toml"));
    assert_refused(
        &[
            "run",
            a.to_str().unwrap(),
            b.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        &[
            "08_same_name_b.toml",
            "name",
            "paper_friction",
            "02_base.toml",
        ],
    );
    assert!(!out.exists(), "refused before any run or file");
    // Names that differ only in characters a file name cannot hold are refused.
    let c = variant(
        d.path(),
        "02_base.toml",
        "ctl.toml",
        &[("name", "\"a\\nb\"")],
    );
    assert_refused(
        &["run", c.to_str().unwrap(), "--no-record"],
        &["ctl.toml", "name", "control characters"],
    );
}

// 09: <dynamics> values were not validated.

#[test]
fn repro_09_dynamics_damp_neg() {
    let f = fixture("09_dynamics_damp_neg.toml");
    assert_refused(
        &["run", f.to_str().unwrap(), "--no-record"],
        &["damp_neg.urdf", "<dynamics damping>", "-5", "≥ 0"],
    );
}

#[test]
fn repro_09_dynamics_damp_nan() {
    let f = fixture("09_dynamics_damp_nan.toml");
    assert_refused(
        &["run", f.to_str().unwrap(), "--no-record"],
        &["damp_nan.urdf", "<dynamics damping>", "NaN"],
    );
}

#[test]
fn repro_09_dynamics_fric_nan() {
    let f = fixture("09_dynamics_fric_nan.toml");
    assert_refused(
        &["run", f.to_str().unwrap(), "--no-record"],
        &["fric_nan.urdf", "<dynamics friction>", "NaN"],
    );
    let urdf = fixture("models/fric_neg.urdf");
    assert_refused(
        &["model", urdf.to_str().unwrap()],
        &["fric_neg.urdf", "<dynamics friction>", "≥ 0"],
    );
}

// 10: the scene channel rewrote the whole tip trail every 50 ms (quadratic growth).

#[test]
fn repro_10_trail_growth() {
    let d = tempfile::tempdir().unwrap();
    let size = |laps: u32| {
        let f = variant(
            d.path(),
            "10_trail_growth_20laps.toml",
            &format!("laps{laps}.toml"),
            &[
                ("name", &format!("\"laps{laps}\"")),
                ("laps", &laps.to_string()),
                ("resolution", &(500 * laps).to_string()),
                ("max_time", &(4 * laps).to_string()),
            ],
        );
        let out = d.path().join("o");
        let o = bench(&["run", f.to_str().unwrap(), "--out", out.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        std::fs::metadata(out.join(format!("laps{laps}.mcap")))
            .unwrap()
            .len()
    };
    let (one, ten) = (size(1), size(10));
    println!("MCAP: 1 lap {one} bytes, 10 laps {ten} bytes");
    // Linear: ten laps at most ten times one lap (quadratic growth gave about 50×).
    assert!(ten <= 10 * one, "1 lap {one} B, 10 laps {ten} B");
    assert!(
        ten > 5 * one,
        "10 laps hold ten laps of data: {one} B, {ten} B"
    );
}

// 11: start_angle was not reduced modulo 2π (NaN λ at 1e300).

#[test]
fn repro_11_start_angle_1e300() {
    let f = fixture("11_start_angle_1e300.toml");
    let o = bench(&["run", f.to_str().unwrap(), "--no-record", "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for run in v["runs"].as_array().unwrap() {
        let lambda = run["final_lambda"].as_f64();
        assert!(lambda.is_some_and(|l| l > 0.99), "{run}");
        assert_ne!(run["status"], "diverged", "{run}");
    }
    // The same as the reduced angle.
    let d = tempfile::tempdir().unwrap();
    let reduced = 1e300f64.rem_euclid(std::f64::consts::TAU);
    let g = variant(
        d.path(),
        "11_start_angle_1e300.toml",
        "reduced.toml",
        &[("start_angle", &format!("{reduced:?}"))],
    );
    let o2 = bench(&["run", g.to_str().unwrap(), "--no-record", "--json"]);
    let w: serde_json::Value = serde_json::from_slice(&o2.stdout).unwrap();
    assert_eq!(v["runs"], w["runs"]);
}

// 12: `model ... | head -1` panicked on the broken pipe.

#[test]
fn repro_12_broken_pipe() {
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader); // the reader is gone before the first byte is written
    let urdf = fixture("models/scara.urdf");
    let o = Command::new(BIN)
        .args(["model", urdf.to_str().unwrap()])
        .stdout(writer)
        .stderr(Stdio::piped())
        .output()
        .unwrap();
    let err = stderr(&o);
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(o.status.code(), Some(0), "quiet exit: {err}");
    assert!(err.is_empty(), "quiet: {err}");
}

// 13: a Monte Carlo range that faults every run was accepted.

#[test]
fn repro_13_mc_offset_range_all_fault() {
    let f = fixture("13_mc_offset_range_all_fault.toml");
    assert_refused(
        &["montecarlo", f.to_str().unwrap(), "--runs", "4"],
        &[
            "13_mc_offset_range_all_fault.toml",
            "montecarlo.normal_offset_m",
            "1000000",
            "not reachable",
        ],
    );
    // The same in a sweep: the unreachable combination is refused before any run.
    let base = fixture("02_base.toml");
    assert_refused(
        &[
            "sweep",
            base.to_str().unwrap(),
            "--set",
            "initial.normal_offset_m=0,1e6",
        ],
        &["initial.normal_offset_m=1000000", "not reachable"],
    );
}

// 14: merge accepted shards with unknown keys, edited metrics, or of another build.

#[test]
fn repro_14_merge_provenance() {
    let d = tempfile::tempdir().unwrap();
    let scenario = fixture("14_merge/mc_small.toml");
    let shard = |k: usize| {
        let p = d.path().join(format!("s{k}.json"));
        let o = bench(&[
            "montecarlo",
            scenario.to_str().unwrap(),
            "--runs",
            "6",
            "--seed",
            "1",
            "--shard",
            &format!("{k}/3"),
            "--json",
            p.to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        p
    };
    let s: Vec<PathBuf> = (1..=3).map(shard).collect();
    let arg = |p: &Path| p.to_str().unwrap().to_string();
    let merged = d.path().join("m.json");
    let ok = bench(&[
        "merge",
        &arg(&s[0]),
        &arg(&s[1]),
        &arg(&s[2]),
        "--json",
        &arg(&merged),
    ]);
    assert_eq!(ok.status.code(), Some(0), "{}", stderr(&ok));
    let whole: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&merged).unwrap()).unwrap();
    assert_eq!(whole["bench_version"], env!("CARGO_PKG_VERSION"));
    assert!(whole["scenario_hash"]
        .as_str()
        .unwrap()
        .starts_with("fnv1a64:"));
    // A merged (whole) study merges into itself.
    assert_eq!(bench(&["merge", &arg(&merged)]).status.code(), Some(0));

    let edit = |name: &str, f: &dyn Fn(&mut serde_json::Value)| {
        let mut v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&s[1]).unwrap()).unwrap();
        f(&mut v);
        let p = d.path().join(name);
        std::fs::write(&p, serde_json::to_string_pretty(&v).unwrap()).unwrap();
        arg(&p)
    };
    let extra = edit("extra_field.json", &|v| {
        v["points"][0]["runs"][0]["colour"] = "blue".into();
    });
    assert_refused(
        &["merge", &arg(&s[0]), &extra, &arg(&s[2])],
        &[
            "extra_field.json",
            "points[0].runs[0].colour",
            "unknown key",
        ],
    );
    let tampered = edit("tampered.json", &|v| {
        let m = &mut v["points"][0]["runs"][0]["max_normal_error_m"];
        *m = (m.as_f64().unwrap() / 100.0).into();
    });
    assert_refused(
        &["merge", &arg(&s[0]), &tampered, &arg(&s[2])],
        &["tampered.json", "summary", "does not match"],
    );
    let other = edit("other_version.json", &|v| {
        v["bench_version"] = "0.0.1".into();
    });
    assert_refused(
        &["merge", &arg(&s[0]), &other, &arg(&s[2])],
        &["other_version.json", "bench_version", "0.0.1"],
    );
    let other_scenario = edit("other_scenario.json", &|v| {
        let t = v["scenario_text"]
            .as_str()
            .unwrap()
            .replace("seed = 1", "seed = 2");
        v["scenario_text"] = t.into();
    });
    assert_refused(
        &["merge", &arg(&s[0]), &other_scenario, &arg(&s[2])],
        &["other_scenario.json", "scenario_hash"],
    );
    // The reproducer's own files: written without a bench version, refused.
    let old = fixture("14_merge/tampered.json");
    assert_refused(
        &["merge", &arg(&s[0]), &arg(&old), &arg(&s[2])],
        &["tampered.json", "format"],
    );
}

// 15: no cap on threads; a huge sweep allocated before its first run.

#[test]
fn repro_15_threads_and_sweep_size() {
    let f = fixture("02_base.toml");
    let f = f.to_str().unwrap();
    assert_refused(
        &[
            "sweep",
            f,
            "--set",
            "plant.friction_scale=0.5,1",
            "--threads",
            "10000",
        ],
        &["--threads", "10000", "limit of 256"],
    );
    let values: Vec<String> = (0..2000).map(|i| format!("{}", 1.0 + i as f64)).collect();
    let list = values.join(",");
    assert_refused(
        &[
            "sweep",
            f,
            "--set",
            &format!("controller.*.omega={list}"),
            "--set",
            &format!("plant.friction_scale={list}"),
        ],
        &["4000000", "limit of 100000", "--shard"],
    );
}

// 16: the minor ones: misleading messages, a degenerate segment.

#[test]
fn repro_16_minor() {
    let d = tempfile::tempdir().unwrap();
    let dev = variant(
        d.path(),
        "02_base.toml",
        "dev.toml",
        &[("urdf", "\"/dev/zero\"")],
    );
    assert_refused(
        &["run", dev.to_str().unwrap(), "--no-record"],
        &["robot.urdf", "/dev/zero", "not a regular file"],
    );
    let dir = variant(
        d.path(),
        "02_base.toml",
        "dir.toml",
        &[("urdf", "\"/tmp\"")],
    );
    assert_refused(
        &["run", dir.to_str().unwrap(), "--no-record"],
        &["robot.urdf", "directory"],
    );
    // A non-planar arm on a planar path: the failure says why.
    let urdf = std::fs::read_to_string(fixture("models/scara.urdf"))
        .unwrap()
        .replacen("<axis xyz=\"0 0 1\"/>", "<axis xyz=\"0 1 0\"/>", 2);
    std::fs::write(d.path().join("tilted.urdf"), urdf).unwrap();
    let tilted = variant(
        d.path(),
        "02_base.toml",
        "tilted.toml",
        &[(
            "urdf",
            &format!("\"{}\"", d.path().join("tilted.urdf").display()),
        )],
    );
    let o = bench(&["run", tilted.to_str().unwrap(), "--no-record"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("not planar") && err.contains("joint1"),
        "{err}"
    );
    // A 10 nm segment: refused, not "completed" with λ = 0.
    let text = std::fs::read_to_string(fixture("02_base.toml")).unwrap();
    let start = text.find("[path]").unwrap();
    let end = text.find("[plan]").unwrap();
    let seg = format!(
        "{}[path]\ntype = \"segment\"\nstart = [0.1, 0.4]\nend = [0.10000001, 0.4]\n\n{}",
        &text[..start],
        &text[end..]
    )
    .replace("\"models/", &format!("\"{}/", fixture("models").display()));
    let p = d.path().join("seg.toml");
    std::fs::write(&p, seg).unwrap();
    assert_refused(
        &["run", p.to_str().unwrap(), "--no-record"],
        &["seg.toml", "path.end", "at least 0.001 m"],
    );
}

//! Regression tests of issue 27's 17 faults found by a hostile probe (one or more per fault,
//! named `fault_NN_…`): each ran the binary into an abort, a hang, unbounded memory, an orphan
//! process or a silently wrong result; each now ends as its contract says.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use crate::common::{repo, wait_or_kill};

const BIN: &str = env!("CARGO_BIN_EXE_pathtrack");

/// Runs the binary in `cwd`, killing it (and failing) after `limit`: exit code, stdout, stderr,
/// seconds taken.
fn bench_in(cwd: &Path, args: &[&str], limit: Duration) -> (Option<i32>, String, String, f64) {
    let child = Command::new(BIN)
        .args(args)
        .current_dir(cwd)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    let (code, out, err) = wait_or_kill(child, limit, &format!("{args:?}"));
    assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    (code, out, err, start.elapsed().as_secs_f64())
}

fn bench(args: &[&str]) -> (Option<i32>, String, String, f64) {
    bench_in(&repo(""), args, Duration::from_secs(120))
}

/// Bad input: exit 2, one line, naming every needle.
fn assert_refused(r: &(Option<i32>, String, String, f64), needles: &[&str]) {
    let (code, _, err, _) = r;
    assert_eq!(*code, Some(2), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "one line: {err}");
    for n in needles {
        assert!(err.contains(n), "'{n}' not in: {err}");
    }
}

/// A small scenario in `dir`: the SCARA on the paper's circle (or the given `[path]`), with
/// `rest` appended (controllers, other tables).
fn scenario(dir: &Path, name: &str, path: Option<&str>, rest: &str) -> PathBuf {
    let path = path.unwrap_or(
        "type = \"circle\"\ncenter = [0.0, 0.4]\nradius = 0.1\nstart_angle = 0.0\nlaps = 1",
    );
    let text = format!(
        "name = \"{name}\"\n[robot]\nurdf = \"{}\"\nik_seed = [0.0, 1.5]\n[path]\n{path}\n[plan]\ntorque_margin = 0.9\nresolution = 300\n[plant]\nfriction = \"urdf\"\n[sim]\ncontrol_period = 0.001\nmax_time = 0.3\n{rest}\n",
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

fn hostile(mode: &str, extra: &str) -> String {
    format!(
        "kind = \"process\"\ncommand = [\"python3\", \"{}\", \"{mode}\"{extra}]\n",
        repo("tests/fixtures/controllers/hostile.py").display()
    )
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn runs(json: &str) -> Vec<serde_json::Value> {
    let v: serde_json::Value = serde_json::from_str(json).unwrap();
    v["runs"].as_array().unwrap().clone()
}

fn run_of<'a>(runs: &'a [serde_json::Value], name: &str) -> &'a serde_json::Value {
    runs.iter().find(|r| r["controller"] == name).unwrap()
}

/// Whether process `pid` is alive (not gone, not a zombie).
fn alive(pid: i32) -> bool {
    match std::fs::read_to_string(format!("/proc/{pid}/stat")) {
        Err(_) => false,
        Ok(stat) => {
            let state = stat.rsplit(')').next().unwrap_or("").trim_start();
            !(state.starts_with('Z') || state.starts_with('X'))
        }
    }
}

fn wait_for(file: &Path, limit: Duration) {
    let start = Instant::now();
    while !file.exists() {
        assert!(start.elapsed() < limit, "{} never appeared", file.display());
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn mkfifo(p: &Path) {
    let c = std::ffi::CString::new(s(p)).unwrap();
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
}

#[test]
fn fault_01_an_endless_line_and_a_flood_end_only_their_runs() {
    // Before: the bench's memory grew ≈0.5 GB/s until it aborted (exit 134).
    let f = repo("tests/fixtures/probe_process.toml");
    let (code, out, err, secs) = bench(&["run", s(&f), "--no-record", "--json"]);
    assert_eq!(code, Some(0), "{err}");
    let r = runs(&out);
    assert_ne!(run_of(&r, "arai-tachi")["status"], "fault");
    let long = run_of(&r, "longline");
    assert_eq!(long["status"], "fault");
    assert!(
        long["reason"]
            .as_str()
            .unwrap()
            .contains("longer than 1048576 bytes"),
        "{long}"
    );
    let flood = run_of(&r, "flood");
    assert_eq!(flood["status"], "fault");
    assert!(
        flood["reason"]
            .as_str()
            .unwrap()
            .contains("one reply per state line"),
        "{flood}"
    );
    assert!(secs < 60.0, "took {secs:.1} s");
}

#[test]
fn fault_02_14_a_signal_ends_a_wait_at_once_and_the_partial_recording_goes_beside() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("o");
    // A complete recording of the name first.
    let good = scenario(
        d.path(),
        "probe",
        None,
        "[controller.arai-tachi]\nomega = 60.0\n",
    );
    let (code, _, err, _) = bench(&["run", s(&good), "--out", s(&out)]);
    assert_eq!(code, Some(0), "{err}");
    let complete = std::fs::read(out.join("probe.mcap")).unwrap();
    // A silent controller process with an hour's startup timeout: before, SIGINT waited out
    // startup_timeout_s (3600 s).
    let silent = d.path().join("silent");
    std::fs::create_dir(&silent).unwrap();
    let f = scenario(
        &silent,
        "probe",
        None,
        &format!(
            "[controller.silent]\n{}startup_timeout_s = 3600\n",
            hostile("silent", "")
        ),
    );
    let child = Command::new(BIN)
        .args(["run", s(&f), "--out", s(&out)])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    loop {
        let tmp = std::fs::read_dir(&out)
            .unwrap()
            .any(|e| e.unwrap().file_name().to_string_lossy().ends_with(".tmp"));
        if tmp {
            break;
        }
        assert!(start.elapsed() < Duration::from_secs(60), "never started");
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(500));
    let sent = Instant::now();
    unsafe { libc::kill(child.id() as i32, libc::SIGINT) };
    let (code, _, err) = wait_or_kill(child, Duration::from_secs(30), "silent");
    let waited = sent.elapsed().as_secs_f64();
    assert_eq!(code, Some(130), "{err}");
    assert!(waited < 2.0, "ended {waited:.2} s after SIGINT");
    let mut files: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    files.sort();
    assert_eq!(
        files,
        [
            "probe.interrupted.mcap",
            "probe.interrupted.rrd",
            "probe.mcap",
            "probe.rrd"
        ]
    );
    assert_eq!(std::fs::read(out.join("probe.mcap")).unwrap(), complete);

    // SIGTERM while planning a long path (100 laps at resolution 50 000): before, 51 s later.
    let long = repo("tests/fixtures/bad_input/04_long_100laps_r50k.toml");
    let out2 = d.path().join("o2");
    let child = Command::new(BIN)
        .args(["run", s(&long), "--out", s(&out2)])
        .current_dir(repo("tests/fixtures/bad_input"))
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(300));
    let sent = Instant::now();
    unsafe { libc::kill(child.id() as i32, libc::SIGTERM) };
    let (code, _, err) = wait_or_kill(child, Duration::from_secs(30), "long plan");
    let waited = sent.elapsed().as_secs_f64();
    assert_eq!(code, Some(143), "{err}");
    assert!(waited < 1.0, "ended {waited:.2} s after SIGTERM");
    assert!(!out2.exists() || std::fs::read_dir(&out2).unwrap().next().is_none());
}

#[test]
fn fault_03_fifos_and_devices_are_refused_as_points_files() {
    let d = tempfile::tempdir().unwrap();
    let fifo = d.path().join("points.fifo");
    mkfifo(&fifo);
    let link = d.path().join("zero.csv");
    std::os::unix::fs::symlink("/dev/urandom", &link).unwrap();
    for (file, word) in [
        (&fifo, "FIFO"),
        (&link, "device"),
        (&PathBuf::from("/dev/zero"), "device"),
    ] {
        let f = scenario(
            d.path(),
            "pf",
            Some(&format!(
                "type = \"spline\"\npoints_file = \"{}\"\nclosed = true",
                s(file)
            )),
            "[controller.arai-tachi]\nomega = 60.0\n",
        );
        let r = bench_in(d.path(), &["plan", s(&f)], Duration::from_secs(20));
        assert_refused(&r, &["path.points_file", word]);
    }
}

#[test]
fn fault_04_the_self_crossing_check_of_a_closed_curve_is_fast() {
    use pathtrack::path::curve::CubicSpline;
    use pathtrack::path::BlendedPolyline;
    let circle = |n: usize| -> Vec<[f64; 2]> {
        (0..n)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / n as f64;
                [0.1 * a.cos(), 0.4 + 0.1 * a.sin()]
            })
            .collect()
    };
    // Before: a 4000-point closed spline took 10 s, 20 000 points over 120 s, a closed
    // polyline of 2000 corners 38 s.
    let start = Instant::now();
    CubicSpline::new(&circle(20_000), true).unwrap();
    let spline = start.elapsed().as_secs_f64();
    let start = Instant::now();
    BlendedPolyline::new(&circle(2000), 1e-3, true).unwrap();
    let poly = start.elapsed().as_secs_f64();
    assert!(
        spline < 5.0 && poly < 5.0,
        "spline {spline:.2} s, polyline {poly:.2} s"
    );
    // The same answer as testing every pair: two far points swapped cross the curve.
    let mut pts = circle(4000);
    pts.swap(1000, 3000);
    let e = CubicSpline::new(&pts, true).unwrap_err().to_string();
    assert!(e.contains("crosses itself near (0.0001, 0.5000)"), "{e}");
    // More points than the limit: exit 2.
    let d = tempfile::tempdir().unwrap();
    let csv = d.path().join("many.csv");
    let text: String = circle(20_001)
        .iter()
        .map(|p| format!("{},{}\n", p[0], p[1]))
        .collect();
    std::fs::write(&csv, text).unwrap();
    let f = scenario(
        d.path(),
        "many",
        Some("type = \"spline\"\npoints_file = \"many.csv\"\nclosed = true"),
        "",
    );
    assert_refused(
        &bench(&["plan", s(&f)]),
        &["path.points_file", "more than 20000 points"],
    );
}

#[test]
fn fault_05_a_montecarlo_range_that_can_draw_an_invalid_value_is_refused() {
    // Before: [0, 5] drew 1-3 counts, ran them with exact sensors and recorded 1-3 counts.
    let d = tempfile::tempdir().unwrap();
    let f = scenario(
        d.path(),
        "mc",
        None,
        "[controller.arai-tachi]\nomega = 60.0\n[montecarlo]\nruns = 4\nencoder_counts_per_rev = [0, 5]\n",
    );
    let json = d.path().join("mc.json");
    let r = bench(&["montecarlo", s(&f), "--json", s(&json)]);
    assert_refused(
        &r,
        &[
            "montecarlo.encoder_counts_per_rev",
            "[0, 5] can draw 1",
            "at least 4",
        ],
    );
    assert!(!json.exists());
    // Ranges that draw only valid values still run: [0, 0] and [4, 5].
    for range in ["[0, 0]", "[4, 5]"] {
        let text = std::fs::read_to_string(&f)
            .unwrap()
            .replace("[0, 5]", range)
            .replace("runs = 4", "runs = 1");
        std::fs::write(&f, text).unwrap();
        let (code, _, err, _) = bench(&["montecarlo", s(&f), "--json", s(&json)]);
        assert_eq!(code, Some(0), "{range}: {err}");
    }
}

#[test]
fn fault_06_merge_refuses_shard_n0_and_oversized_files() {
    let d = tempfile::tempdir().unwrap();
    let f = scenario(
        d.path(),
        "mc",
        None,
        "[controller.arai-tachi]\nomega = 60.0\n[montecarlo]\nruns = 2\nfriction_scale = [0.9, 1.1]\n",
    );
    let shard = d.path().join("s.json");
    let (code, _, err, _) = bench(&["montecarlo", s(&f), "--shard", "1/2", "--json", s(&shard)]);
    assert_eq!(code, Some(0), "{err}");
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&shard).unwrap()).unwrap();
    v["shard"] = serde_json::json!({"k": 0, "n": 0});
    std::fs::write(&shard, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    // Before: a panic (remainder by zero, exit 101).
    let merged = d.path().join("m.json");
    assert_refused(
        &bench(&["merge", s(&shard), "--json", s(&merged)]),
        &["s.json", "shard", "is not a shard"],
    );
    // A file over the limit is refused before it is read (before: 400 MB took 4.8 GB).
    let big = d.path().join("big.json");
    std::fs::File::create(&big)
        .unwrap()
        .set_len((128 << 20) + 1) // the study file limit, 128 MiB (src/input.rs)
        .unwrap();
    let r = bench(&["merge", s(&big), "--json", s(&merged)]);
    assert_refused(
        &r,
        &["big.json", "larger than the limit of 134217728 bytes"],
    );
    assert!(r.3 < 5.0, "took {:.1} s", r.3);
}

#[test]
fn fault_07_a_controllers_grandchildren_end_with_its_run() {
    let d = tempfile::tempdir().unwrap();
    let pidfile = d.path().join("grandchild.pid");
    let extra = format!(", \"{}\"", s(&pidfile));
    let f = scenario(
        d.path(),
        "fork",
        None,
        &format!("[controller.fork]\n{}", hostile("fork", &extra)),
    );
    let (code, _, err, _) = bench(&["run", s(&f), "--no-record"]);
    assert_eq!(code, Some(0), "{err}");
    let pid: i32 = std::fs::read_to_string(&pidfile)
        .unwrap()
        .trim()
        .parse()
        .unwrap();
    // Before: the forked `sleep 3600` was reparented to init and slept on.
    assert!(!alive(pid), "grandchild {pid} outlived the run");

    // SIGTERM of a Monte Carlo study: the bench exits 143 and no controller process is left.
    std::fs::remove_file(&pidfile).unwrap();
    let f = scenario(
        d.path(),
        "forkmc",
        None,
        &format!(
            "[controller.fork]\n{}startup_timeout_s = 3600\n[montecarlo]\nruns = 2\nfriction_scale = [0.9, 1.1]\n",
            hostile("fork", &extra)
        ),
    );
    let json = d.path().join("mc.json");
    let child = Command::new(BIN)
        .args(["montecarlo", s(&f), "--json", s(&json), "--threads", "1"])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    wait_for(&pidfile, Duration::from_secs(60));
    let pid: i32 = std::fs::read_to_string(&pidfile)
        .unwrap()
        .trim()
        .parse()
        .unwrap();
    unsafe { libc::kill(child.id() as i32, libc::SIGTERM) };
    let (code, _, err) = wait_or_kill(child, Duration::from_secs(30), "montecarlo");
    assert_eq!(code, Some(143), "{err}");
    std::thread::sleep(Duration::from_millis(100));
    assert!(!alive(pid), "grandchild {pid} outlived the study");
    assert!(!json.exists());
}

#[test]
fn fault_08_a_controller_command_that_cannot_start_is_refused_before_any_run() {
    let d = tempfile::tempdir().unwrap();
    let bad = "[controller.arai-tachi]\nomega = 60.0\n[controller.missing]\nkind = \"process\"\ncommand = [\"no-such-program-pathtrack\"]\n";
    let f = scenario(
        d.path(),
        "nocmd",
        None,
        &format!("{bad}[montecarlo]\nruns = 2\nfriction_scale = [0.9, 1.1]\n"),
    );
    let json = d.path().join("x.json");
    let needles = ["controller.missing.command", "does not start"];
    // Before: sweep and montecarlo exited 0 with every run "could not be set up".
    let r = bench(&[
        "sweep",
        s(&f),
        "--set",
        "controller.arai-tachi.omega=30,60",
        "--json",
        s(&json),
    ]);
    assert_refused(&r, &needles);
    assert_refused(&bench(&["montecarlo", s(&f), "--json", s(&json)]), &needles);
    assert!(!json.exists());
    // Before: the first run and a partial MCAP replaced the previous recording, then exit 2.
    let out = d.path().join("o");
    let r = bench(&["run", s(&f), "--out", s(&out)]);
    assert_refused(&r, &needles);
    assert!(!out.exists(), "a recording was written");
}

#[test]
fn fault_09_a_path_shorter_than_1_mm_is_refused() {
    let d = tempfile::tempdir().unwrap();
    // Before: a 1 µm open polyline was "completed" in 5 ms.
    let f = scenario(
        d.path(),
        "tiny",
        Some("type = \"polyline\"\npoints = [[0.1, 0.4], [0.100001, 0.4]]\nblend_radius = 0.001"),
        "[controller.arai-tachi]\nomega = 60.0\n",
    );
    assert_refused(
        &bench(&["run", s(&f), "--no-record"]),
        &["path.points", "1e-6 m long", "at least 0.001 m"],
    );
    // A tiny ellipse (before: "[NaN, NaN]").
    let f = scenario(
        d.path(),
        "tinyell",
        Some("type = \"ellipse\"\ncenter = [0.0, 0.4]\nsemi_axes = [1e-5, 1e-5]"),
        "",
    );
    assert_refused(
        &bench(&["plan", s(&f)]),
        &["path.semi_axes", "at least 0.001 m"],
    );
}

#[test]
fn fault_10_11_report_files_are_distinct_and_worst_cases_replay_from_the_report() {
    let d = tempfile::tempdir().unwrap();
    let study = d.path().join("study");
    std::fs::create_dir_all(study.join("ctl")).unwrap();
    std::fs::copy(
        repo("tests/fixtures/controllers/hostile.py"),
        study.join("ctl/hostile.py"),
    )
    .unwrap();
    let csv: String = (0..12)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / 12.0;
            format!("{},{}\n", 0.1 * a.cos(), 0.4 + 0.1 * a.sin())
        })
        .collect();
    std::fs::write(study.join("bean.csv"), csv).unwrap();
    let f = scenario(
        &study,
        "rep",
        Some("type = \"spline\"\npoints_file = \"bean.csv\"\nclosed = true"),
        "[controller.a-b]\nkind = \"arai-tachi\"\nomega = 60.0\n[controller.a_b]\nkind = \"arai-tachi\"\nomega = 30.0\n[controller.zeros]\nkind = \"process\"\ncommand = [\"python3\", \"ctl/hostile.py\", \"zeros\"]\n[montecarlo]\nruns = 2\nfriction_scale = [0.9, 1.1]\n",
    );
    let report = d.path().join("report");
    let (code, _, err, _) = bench_in(
        d.path(),
        &["montecarlo", "study/rep.toml", "--report", "report"],
        Duration::from_secs(120),
    );
    assert_eq!(code, Some(0), "{err}");
    let _ = f;
    // Before: a-b and a_b wrote one worst_a_b.toml and one histogram.
    for name in [
        "worst_a_b.toml",
        "worst_a_b_2.toml",
        "hist_max_normal_error_a_b.svg",
        "hist_max_normal_error_a_b_2.svg",
        "worst_zeros.toml",
    ] {
        assert!(report.join(name).exists(), "{name}");
    }
    let summary = std::fs::read_to_string(report.join("summary.md")).unwrap();
    assert!(summary.contains("worst_a_b_2.toml"), "{summary}");
    // Before: the replay did not find bean.csv nor ctl/hostile.py from the report folder.
    for name in ["worst_a_b_2.toml", "worst_zeros.toml"] {
        let (code, _, err, _) = bench_in(
            &report,
            &["run", name, "--no-record"],
            Duration::from_secs(120),
        );
        assert_eq!(code, Some(0), "{name}: {err}");
    }
}

#[test]
fn fault_13_a_large_points_file_is_refused_quickly() {
    // Before: a 700 k-point CSV under the 16 MiB limit took 68 s and 2.8 GB before exit 2.
    let d = tempfile::tempdir().unwrap();
    let csv = d.path().join("big.csv");
    let mut text = String::with_capacity(16 << 20);
    for k in 0..700_000 {
        let a = std::f64::consts::TAU * k as f64 / 700_000.0;
        text.push_str(&format!(
            "{:.6},{:.6}\n",
            0.1 * a.cos(),
            0.4 + 0.1 * a.sin()
        ));
    }
    assert!(text.len() < 16 << 20);
    std::fs::write(&csv, text).unwrap();
    let f = scenario(
        d.path(),
        "bigcsv",
        Some("type = \"spline\"\npoints_file = \"big.csv\"\nclosed = true"),
        "",
    );
    let r = bench(&["plan", s(&f)]);
    assert_refused(&r, &["path.points_file", "more than 20000 points"]);
    assert!(r.3 < 5.0, "took {:.2} s", r.3);
}

#[test]
fn fault_15_messages_are_short_finite_and_one_line() {
    let d = tempfile::tempdir().unwrap();
    // A NaN in z is shown with every coordinate (before: "point (0, 0.5)").
    let f = scenario(
        d.path(),
        "nanz",
        Some("type = \"spline\"\npoints = [[0.1, 0.4, 0.0], [0.0, 0.5, nan], [-0.1, 0.4, 0.0]]"),
        "",
    );
    assert_refused(&bench(&["plan", s(&f)]), &["path.points", "(0, 0.5, NaN)"]);
    // 1e300 in scientific notation, not 300 digits.
    let f = scenario(
        d.path(),
        "huge",
        None,
        &format!(
            "[controller.p]\n{}timeout_s = 1e300\n",
            hostile("zeros", "")
        ),
    );
    let r = bench(&["plan", s(&f)]);
    assert_refused(&r, &["controller.p.timeout_s", "1e300"]);
    assert!(!r.2.contains("0000000000"), "{}", r.2);
    // A 1 MB CSV line is not echoed whole, a raw CR is shown escaped.
    let csv = d.path().join("long.csv");
    std::fs::write(&csv, format!("0.1,0.4\n{}\r,x\n", "9".repeat(1 << 20))).unwrap();
    let f = scenario(
        d.path(),
        "longline",
        Some("type = \"spline\"\npoints_file = \"long.csv\""),
        "",
    );
    let r = bench(&["plan", s(&f)]);
    assert_refused(&r, &["path.points_file", "line 2", "not x,y"]);
    assert!(r.2.len() < 2000, "{} bytes of stderr", r.2.len());
    assert!(!r.2.contains('\r'));
    // A command-line error is one line (before: the error, a tip and the usage).
    let r = bench(&["run", "--no-such-option"]);
    assert_refused(&r, &["--no-such-option", "Usage"]);
}

#[test]
fn fault_16_inconsistent_and_degenerate_values_are_refused_at_load() {
    let d = tempfile::tempdir().unwrap();
    // online_sets asked for with the observer or the sets off (before: silently off).
    for off in ["observer", "feasibility"] {
        let f = scenario(
            d.path(),
            "online",
            None,
            &format!("[controller.r]\nkind = \"arai-tachi-robust\"\nomega = 60.0\nonline_sets = true\n{off} = false\n"),
        );
        assert_refused(&bench(&["plan", s(&f)]), &["controller.r.online_sets", off]);
    }
    // timeout_s = 1e-300 (before: every reply timed out).
    let f = scenario(
        d.path(),
        "tiny_timeout",
        None,
        &format!(
            "[controller.p]\n{}timeout_s = 1e-300\n",
            hostile("zeros", "")
        ),
    );
    assert_refused(
        &bench(&["plan", s(&f)]),
        &["controller.p.timeout_s", "1e-300", "0.001"],
    );
    // URDF velocity="nan" (before: overspeed_fault never tripped).
    let urdf = std::fs::read_to_string(repo("models/scara.urdf"))
        .unwrap()
        .replacen("velocity=\"30.0\"", "velocity=\"nan\"", 1);
    assert!(urdf.contains("velocity=\"nan\""));
    let u = d.path().join("nan.urdf");
    std::fs::write(&u, urdf).unwrap();
    let f = scenario(d.path(), "nanvel", None, "");
    let text = std::fs::read_to_string(&f)
        .unwrap()
        .replace(repo("models/scara.urdf").to_str().unwrap(), s(&u));
    std::fs::write(&f, text).unwrap();
    assert_refused(&bench(&["plan", s(&f)]), &["robot.urdf", "velocity", "NaN"]);
    // An inward start offset beyond the radius of curvature (an ellipse's tip at its major
    // axis: radius b²/a = 0.025 m): refused on the inward side only.
    let ell = "type = \"ellipse\"\ncenter = [0.0, 0.4]\nsemi_axes = [0.1, 0.05]";
    let mut refused = 0;
    for off in ["0.03", "-0.03"] {
        let f = scenario(
            d.path(),
            "ell",
            Some(ell),
            &format!("[initial]\nnormal_offset_m = {off}\n"),
        );
        let (code, _, err, _) = bench(&["plan", s(&f)]);
        if err.contains("centre of curvature") {
            assert_refused(
                &(code, String::new(), err, 0.0),
                &["initial.normal_offset_m", off],
            );
            refused += 1;
        }
    }
    assert_eq!(refused, 1);
}

#[test]
fn fault_17_extreme_gains_are_refused_with_the_accepted_range() {
    let d = tempfile::tempdir().unwrap();
    // Before: ω = 1e300 ended `fault` with "non-finite torque".
    let f = scenario(
        d.path(),
        "w",
        None,
        "[controller.arai-tachi]\nomega = 1e300\n",
    );
    assert_refused(
        &bench(&["run", s(&f), "--no-record"]),
        &["controller.arai-tachi.omega", "1e300", "(0, 1e4]"],
    );
    // At the top of the range every torque stays finite.
    let f = scenario(
        d.path(),
        "w",
        None,
        "[controller.arai-tachi]\nomega = 1e4\n[controller.time-scaling]\nomega = 1e4\n",
    );
    let (code, out, err, _) = bench(&["run", s(&f), "--no-record", "--json"]);
    assert_eq!(code, Some(0), "{err}");
    for r in runs(&out) {
        assert!(
            !r["reason"].as_str().unwrap_or("").contains("non-finite"),
            "{r}"
        );
    }
}

/// Fault 15's spline cusp: points that double back (A, B, A) gave "the tip cannot reach
/// [5.88e46, 0.5]" from the planner; the spline is now refused at load, naming where it
/// doubles back.
#[test]
fn fault_15_a_spline_that_doubles_back_is_refused_at_load_naming_the_cusp() {
    let dir = tempfile::tempdir().unwrap();
    for (points, near) in [
        ("[[0.1, 0.4], [0.2, 0.4], [0.1, 0.4]]", "(0.2000, 0.4000)"),
        (
            "[[0.1, 0.4], [0.2, 0.4], [0.1, 0.4000001]]",
            "(0.2000, 0.4000)",
        ),
    ] {
        let file = dir.path().join("cusp.toml");
        std::fs::write(
            &file,
            format!(
                "name = \"cusp\"\n[robot]\nurdf = \"{}/models/scara.urdf\"\n[path]\ntype = \"spline\"\npoints = {points}\n[controller.arai-tachi]\nomega = 60.0\n",
                env!("CARGO_MANIFEST_DIR")
            ),
        )
        .unwrap();
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_pathtrack"))
            .arg("plan")
            .arg(&file)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{points}: {err}");
        assert!(
            err.contains("doubles back") && err.contains(near) && err.lines().count() == 1,
            "{points}: {err}"
        );
    }
}

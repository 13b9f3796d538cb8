//! Issue 39, items 5 and 6: the adaptive default refines where a coarse grid finds no positive
//! speed on a feasible path (short blends against long intervals: many laps, many corners)
//! instead of declaring it infeasible; and a plan at the largest `plan.resolution` stays within
//! a gigabyte of memory.

use std::path::Path;

use crate::common::repo;
use pathtrack::bench::prepare;
use pathtrack::scenario::Scenario;

fn polyline(points: &str, blend: f64, closed: bool, laps: Option<u32>) -> Scenario {
    let laps = laps.map(|l| format!("laps = {l}\n")).unwrap_or_default();
    let text = format!(
        r#"name = "refine"
description = "a polyline the base grid is too coarse for"
[robot]
urdf = "{}"
ik_seed = [0.0, 1.5]
[path]
type = "polyline"
points = {points}
blend_radius = {blend}
closed = {closed}
{laps}[plan]
torque_margin = 0.9
[controller.arai-tachi]
omega = 60.0
ks = 20.0
"#,
        repo("models/scara.urdf").display()
    );
    Scenario::from_str(&text, Path::new("refine.toml"), Path::new("."), &[]).unwrap()
}

const SQUARE: &str = "[[0.15, 0.30], [0.15, 0.45], [-0.15, 0.45], [-0.15, 0.30]]";

#[test]
fn many_laps_of_millimetre_blends_plan_as_one_lap_does() {
    // One lap of the square with 1 mm blends planned (at 965 intervals); two laps, on 500
    // intervals over twice the length, found "no positive path speed at s = 0.5987" inside the
    // first lap. Measured: one lap 1.523428 s, two laps 3.028350 s at 1514 intervals.
    let one = prepare(&polyline(SQUARE, 0.001, true, Some(1))).unwrap();
    let two = prepare(&polyline(SQUARE, 0.001, true, Some(2)))
        .unwrap_or_else(|e| panic!("two laps: {e}"));
    let (t1, t2) = (one.plan.duration, two.plan.duration);
    println!(
        "one lap {t1:.6} s ({} intervals), two laps {t2:.6} s ({} intervals)",
        one.plan.resolution, two.plan.resolution
    );
    // Two laps: twice the lap less one stop and one start (the corners between the laps are
    // taken at speed).
    assert!(t2 > 1.9 * t1 && t2 < 2.0 * t1, "{t2} vs {t1}");
    assert!(two.plan.max_torque_excess <= pathtrack::plan::TARGET_EXCESS);
    // 30 mm blends at 50 laps (measured 64.63 s at 26 207 intervals).
    let fifty = prepare(&polyline(SQUARE, 0.03, true, Some(50)))
        .unwrap_or_else(|e| panic!("fifty laps: {e}"));
    assert!(fifty.plan.duration > 60.0, "{}", fifty.plan.duration);
}

#[test]
fn a_polyline_of_many_corners_plans_at_the_default() {
    // 140 points of a zig-zag with 0.4 mm blends: "no positive path speed at s = 1.1038" at the
    // default before (measured after: 20.81 s at 36 724 intervals).
    let points: Vec<String> = (0..140)
        .map(|i| {
            let x = -0.15 + 0.3 * i as f64 / 139.0;
            let y = 0.35 + if i % 2 == 1 { 0.03 } else { -0.03 };
            format!("[{x:.5}, {y:.5}]")
        })
        .collect();
    let s = polyline(&format!("[{}]", points.join(", ")), 0.0004, false, None);
    let p = prepare(&s).unwrap_or_else(|e| panic!("140 corners: {e}"));
    println!(
        "140 corners: {:.6} s at {} intervals",
        p.plan.duration, p.plan.resolution
    );
    assert!(p.plan.resolution > 500 && p.plan.resolution_auto);
    assert!(p.plan.max_torque_excess <= pathtrack::plan::TARGET_EXCESS);
}

#[test]
fn a_plan_at_the_largest_resolution_stays_within_a_gigabyte() {
    // The reference lap at plan.resolution = 10⁶ (the documented maximum): 3.2 GB before
    // (the sampler and the replay remembered every sample and replay point, useful only to the
    // adaptive default's rounds); measured 0.48 GB after.
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(repo("scenarios/paper_nominal.toml"))
        .unwrap()
        .replace("resolution = 500", "resolution = 1000000")
        .replace(
            "\"../models/scara.urdf\"",
            &format!("\"{}\"", repo("models/scara.urdf").display()),
        );
    let file = dir.path().join("res1e6.toml");
    std::fs::write(&file, text).unwrap();
    // Reaped by wait4 below (which also gives its peak memory), not by Child::wait.
    #[allow(clippy::zombie_processes)]
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_pathtrack"))
        .args(["plan", &file.to_string_lossy()])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let mut status = 0;
    // SAFETY: an all-zero rusage is a valid value; wait4 fills it for our own child.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    let pid = unsafe { libc::wait4(child.id() as libc::pid_t, &mut status, 0, &mut usage) };
    assert_eq!(pid, child.id() as libc::pid_t);
    assert!(
        libc::WIFEXITED(status) && libc::WEXITSTATUS(status) == 0,
        "{status}"
    );
    let gb = usage.ru_maxrss as f64 / 1e6; // kB on Linux
    println!("plan at 10⁶ intervals: peak resident {gb:.3} GB");
    assert!(gb < 1.0, "peak resident {gb:.3} GB (measured 0.48)");
}

//! The side-by-side table of controller runs.

use crate::sim::ScenarioResult;

fn mm(v: f64) -> String {
    if v.is_finite() {
        format!("{:.4}", v * 1e3)
    } else {
        "-".into()
    }
}

/// Prints one scenario's runs as columns.
pub(crate) fn print(result: &ScenarioResult, path: &str) {
    let p = &result.plan;
    println!("scenario {}: {path}", result.scenario);
    println!(
        "plan: {:.4} s at torque margin {} ({} nodes), {} switching and {} zero-inertia points, replay excess {:.4} %",
        p.duration_s,
        p.torque_margin,
        p.nodes,
        p.switching_points.len(),
        p.singular_points.len(),
        p.max_torque_excess * 100.0
    );
    let names: Vec<&str> = result.runs.iter().map(|m| m.controller.as_str()).collect();
    let w = names.iter().map(|n| n.len()).max().unwrap_or(0).max(12) + 2;
    let row = |label: &str, cells: Vec<String>| {
        let mut line = format!("{label:<26}");
        for c in cells {
            line.push_str(&format!("{c:>w$}"));
        }
        println!("{line}");
    };
    row("", names.iter().map(|n| n.to_string()).collect());
    let runs = &result.runs;
    row(
        "status",
        runs.iter().map(|m| m.status.as_str().to_string()).collect(),
    );
    row(
        "max normal error (mm)",
        runs.iter().map(|m| mm(m.max_normal_error_m)).collect(),
    );
    row(
        "rms normal error (mm)",
        runs.iter().map(|m| mm(m.rms_normal_error_m)).collect(),
    );
    if runs.iter().any(|m| m.max_yaw_error_rad.is_some()) {
        let mrad = |v: Option<f64>| v.map_or("-".into(), |v| format!("{:.4}", v * 1e3));
        row(
            "max yaw error (mrad)",
            runs.iter().map(|m| mrad(m.max_yaw_error_rad)).collect(),
        );
        row(
            "rms yaw error (mrad)",
            runs.iter().map(|m| mrad(m.rms_yaw_error_rad)).collect(),
        );
    }
    row(
        "settled at (s)",
        runs.iter()
            .map(|m| {
                m.settle_time_s
                    .map_or("never".into(), |t| format!("{t:.3}"))
            })
            .collect(),
    );
    row(
        "settled max error (mm)",
        runs.iter()
            .map(|m| m.settled_max_normal_error_m.map_or("-".into(), mm))
            .collect(),
    );
    row(
        "final normal error (mm)",
        runs.iter().map(|m| mm(m.final_normal_error_m)).collect(),
    );
    row(
        "completion time (s)",
        runs.iter()
            .map(|m| {
                m.completion_time_s
                    .map_or("-".into(), |t| format!("{t:.3}"))
            })
            .collect(),
    );
    row(
        "time / plan",
        runs.iter()
            .map(|m| {
                m.completion_time_s
                    .map_or("-".into(), |t| format!("{:.3}", t / m.plan_duration_s))
            })
            .collect(),
    );
    row(
        "saturated periods",
        runs.iter()
            .map(|m| format!("{:.3}", m.saturation_fraction))
            .collect(),
    );
    row(
        "projected periods",
        runs.iter()
            .map(|m| format!("{:.3}", m.projection_fraction))
            .collect(),
    );
    row(
        "final λ",
        runs.iter()
            .map(|m| format!("{:.5}", m.final_lambda))
            .collect(),
    );
    row(
        "end error (mm)",
        runs.iter().map(|m| mm(m.end_error_m)).collect(),
    );
    row(
        "before-clamp excess",
        runs.iter()
            .map(|m| format!("{:.1e}", m.max_eq17_excess))
            .collect(),
    );
    row(
        "commanded beyond limit",
        runs.iter()
            .map(|m| format!("{:.0} %", m.max_command_excess * 100.0))
            .collect(),
    );
    for m in runs {
        println!("  {}: {}", m.controller, m.reason);
    }
}

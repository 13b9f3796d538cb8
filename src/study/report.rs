//! `--report DIR`: a Markdown summary of a study with SVG charts and, for a Monte Carlo
//! study, the worst run of each controller as a replayable scenario file.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::plot::{chart, histogram, ChartStyle, Series};
use super::table::{number, percentile_table, status_table, sweep_error_table, sweep_table};
use super::{worst_case, Design, Sample, StudyError, StudyFile};
use crate::sim::Status;

/// A file-name-safe form of a key (`controller.*.omega` → `controller_all_omega`).
fn slug(key: &str) -> String {
    key.replace('*', "all")
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect()
}

/// A distinct file-name part for each controller (`a-b` and `a_b` would both be `a_b`): the
/// slug, with `_2`, `_3`, ... after it for a later controller whose slug is taken.
fn controller_slugs(study: &StudyFile) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for (name, _) in &study.controllers {
        let base = slug(name);
        let mut s = base.clone();
        let mut k = 2;
        while out.contains(&s) {
            s = format!("{base}_{k}");
            k += 1;
        }
        out.push(s);
    }
    out
}

/// Writes `DIR/summary.md`, the charts and (Monte Carlo) `DIR/worst_<controller>.toml`;
/// returns the files written.
pub fn write_report(study: &StudyFile, dir: &Path) -> Result<Vec<PathBuf>, StudyError> {
    std::fs::create_dir_all(dir).map_err(|e| StudyError::write(dir, e))?;
    let mut md = String::new();
    let mut files = Vec::new();
    let kind = match study.design {
        Design::Sweep { .. } => "sweep",
        Design::MonteCarlo { .. } => "Monte Carlo study",
    };
    let _ = writeln!(md, "# {} of `{}`\n", capitalise(kind), study.scenario);
    let _ = writeln!(
        md,
        "Scenario file `{}`; {} point(s){}, {} controller run(s) per point.",
        study.scenario_file,
        study.total_points,
        study.shard.map_or(String::new(), |s| format!(
            " (this file: shard {s}, {} points)",
            study.points.len()
        )),
        study.controllers.len()
    );
    if let Some(p) = &study.plan {
        let _ = writeln!(
            md,
            "Plan: {:.4} s at torque margin {} ({} nodes).",
            p.duration_s, p.torque_margin, p.nodes
        );
    }
    md.push('\n');
    match &study.design {
        Design::Sweep { grid } => {
            for a in &grid.axes {
                let _ = writeln!(
                    md,
                    "- `{}` ∈ {{{}}}{}",
                    a.key,
                    a.values
                        .iter()
                        .map(|v| number(*v))
                        .collect::<Vec<_>>()
                        .join(", "),
                    if a.keys.len() > 1 || a.keys[0] != a.key {
                        format!(
                            " (sets {})",
                            a.keys
                                .iter()
                                .map(|k| format!("`{k}`"))
                                .collect::<Vec<_>>()
                                .join(", ")
                        )
                    } else {
                        String::new()
                    }
                );
            }
            md.push('\n');
            let _ = writeln!(
                md,
                "## Max normal error (mm)\n\nIn brackets: runs that did not complete.\n\n{}",
                sweep_error_table(study).markdown()
            );
            files.extend(sweep_charts(study, dir, &mut md)?);
            let _ = writeln!(md, "## Runs\n\n{}", sweep_table(study).markdown());
        }
        Design::MonteCarlo { distributions: d } => {
            let _ = writeln!(md, "Seed {}, {} runs; uniform ranges:\n", d.seed, d.runs);
            for (k, r) in ranges(d) {
                let _ = writeln!(md, "- `{k}` ∈ [{}, {}]", number(r[0]), number(r[1]));
            }
            md.push('\n');
            let _ = writeln!(md, "## Status\n\n{}", status_table(study).markdown());
            let _ = writeln!(
                md,
                "## Percentiles\n\n{}",
                percentile_table(study).markdown()
            );
            files.extend(montecarlo_charts(study, dir, &mut md)?);
            let mut worst = String::new();
            let slugs = controller_slugs(study);
            for ((name, _), slug) in study.controllers.iter().zip(&slugs) {
                match worst_case(study, name) {
                    None => {}
                    Some(Ok(text)) => {
                        let f = dir.join(format!("worst_{slug}.toml"));
                        std::fs::write(&f, text).map_err(|e| StudyError::write(&f, e))?;
                        let _ = writeln!(
                            worst,
                            "- `{name}`: [{0}]({0}) (`pathtrack run {0}`)",
                            f.file_name().unwrap_or_default().to_string_lossy()
                        );
                        files.push(f);
                    }
                    // E.g. a merge on a machine without the scenario's URDF: the report
                    // still stands, without this file.
                    Some(Err(e)) => {
                        let _ = writeln!(worst, "- `{name}`: not written: {e}");
                    }
                }
            }
            if !worst.is_empty() {
                let _ = writeln!(md, "## Worst runs, replayable\n\n{worst}");
            }
        }
    }
    let f = dir.join("summary.md");
    std::fs::write(&f, md).map_err(|e| StudyError::write(&f, e))?;
    files.insert(0, f);
    Ok(files)
}

fn capitalise(s: &str) -> String {
    let mut c = s.chars();
    c.next()
        .map(|f| f.to_uppercase().collect::<String>() + c.as_str())
        .unwrap_or_default()
}

/// The ranged parameters of a Monte Carlo design and how to read them from a sample.
type Getter = fn(&Sample) -> Option<f64>;

fn ranges(d: &super::Distributions) -> Vec<(&'static str, [f64; 2])> {
    params()
        .into_iter()
        .filter_map(|(k, r, _)| r(d).map(|r| (k, r)))
        .collect()
}

#[allow(clippy::type_complexity)]
fn params() -> Vec<(
    &'static str,
    fn(&super::Distributions) -> Option<[f64; 2]>,
    Getter,
)> {
    vec![
        ("friction_scale", |d| d.friction_scale, |s| s.friction_scale),
        ("payload_kg", |d| d.payload_kg, |s| s.payload_kg),
        (
            "normal_offset_m",
            |d| d.normal_offset_m,
            |s| s.normal_offset_m,
        ),
        (
            "torque_noise_std",
            |d| d.torque_noise_std,
            |s| s.torque_noise_std,
        ),
        (
            "sensor_noise_q_std",
            |d| d.sensor_noise_q_std,
            |s| s.sensor_noise_q_std,
        ),
        (
            "sensor_noise_qd_std",
            |d| d.sensor_noise_qd_std,
            |s| s.sensor_noise_qd_std,
        ),
        (
            "delay_periods",
            |d| d.drive.delay_periods,
            |s| s.drive.delay_periods,
        ),
        (
            "actuator_bandwidth_hz",
            |d| d.drive.actuator_bandwidth_hz,
            |s| s.drive.actuator_bandwidth_hz,
        ),
        (
            "torque_slew_rate",
            |d| d.drive.torque_slew_rate,
            |s| s.drive.torque_slew_rate,
        ),
        (
            "encoder_counts_per_rev",
            |d| d.drive.encoder_counts_per_rev,
            |s| s.drive.encoder_counts_per_rev,
        ),
        (
            "encoder_resolution_m",
            |d| d.drive.encoder_resolution_m,
            |s| s.drive.encoder_resolution_m,
        ),
        (
            "velocity_filter_hz",
            |d| d.drive.velocity_filter_hz,
            |s| s.drive.velocity_filter_hz,
        ),
    ]
}

fn image(md: &mut String, file: &Path, caption: &str) {
    let name = file.file_name().unwrap_or_default().to_string_lossy();
    let _ = writeln!(md, "![{caption}]({name})\n");
}

/// Error and completion time against the first axis, one line per controller (and per value
/// of the other axes).
fn sweep_charts(
    study: &StudyFile,
    dir: &Path,
    md: &mut String,
) -> Result<Vec<PathBuf>, StudyError> {
    let Design::Sweep { grid } = &study.design else {
        return Ok(vec![]);
    };
    let axis = &grid.axes[0];
    // Series key: (controller position, values of the other axes).
    type Points = Vec<(f64, f64, bool)>;
    let mut err: BTreeMap<(usize, String), Points> = BTreeMap::new();
    let mut time: BTreeMap<(usize, String), Points> = BTreeMap::new();
    for p in &study.points {
        let rest: Vec<String> = grid.axes[1..]
            .iter()
            .zip(&p.values[1..])
            .map(|(a, v)| format!("{}={}", a.key, number(*v)))
            .collect();
        for (c, m) in p.runs.iter().enumerate() {
            let key = (c, rest.join(", "));
            err.entry(key.clone()).or_default().push((
                p.values[0],
                m.max_normal_error_m * 1e3,
                m.status != Status::Completed,
            ));
            if let Some(t) = m.completion_time_s {
                time.entry(key)
                    .or_default()
                    .push((p.values[0], t / m.plan_duration_s, false));
            }
        }
    }
    let label = |(c, rest): &(usize, String)| {
        let name = &study.controllers[*c].0;
        if rest.is_empty() {
            name.clone()
        } else {
            format!("{name} ({rest})")
        }
    };
    let to_series = |m: BTreeMap<(usize, String), Points>| -> Vec<Series> {
        m.into_iter()
            .map(|(k, mut points)| {
                points.sort_by(|a, b| a.0.total_cmp(&b.0));
                Series {
                    label: label(&k),
                    points: points.iter().map(|p| (p.0, p.1)).collect(),
                    open: points.iter().map(|p| p.2).collect(),
                }
            })
            .collect()
    };
    let s = slug(&axis.key);
    let f_err = dir.join(format!("error_vs_{s}.svg"));
    let title = format!("max normal error against {}", axis.key);
    chart(
        &f_err,
        &ChartStyle {
            title: &title,
            x_desc: &axis.key,
            y_desc: "max normal error (mm, log)",
            log_y: true,
            lines: true,
            reference: None,
        },
        &to_series(err),
    )?;
    let _ = writeln!(md, "## Normal error against `{}`\n", axis.key);
    if axis.key.ends_with("omega") {
        let _ = writeln!(
            md,
            "The paper's claim on gains (method §5): raising the feedback gains makes the proposed \
             method's error fall and the conventional (computed-torque) method's error rise.\n"
        );
    }
    image(md, &f_err, &title);
    let _ = writeln!(
        md,
        "Open circles: runs that did not complete (stalled, diverged or faulted).\n"
    );
    let f_time = dir.join(format!("completion_vs_{s}.svg"));
    let title = format!("completion time / plan duration against {}", axis.key);
    chart(
        &f_time,
        &ChartStyle {
            title: &title,
            x_desc: &axis.key,
            y_desc: "completion time / plan (completed runs)",
            log_y: false,
            lines: true,
            reference: Some((1.0, "plan")),
        },
        &to_series(time),
    )?;
    let _ = writeln!(md, "## Completion time against the plan\n");
    image(md, &f_time, &title);
    Ok(vec![f_err, f_time])
}

/// Histograms of the error per controller, completion time against the plan, and the error
/// against each varied parameter.
fn montecarlo_charts(
    study: &StudyFile,
    dir: &Path,
    md: &mut String,
) -> Result<Vec<PathBuf>, StudyError> {
    let Design::MonteCarlo { distributions } = &study.design else {
        return Ok(vec![]);
    };
    let mut files = Vec::new();
    let _ = writeln!(md, "## Distribution of the max normal error\n");
    let slugs = controller_slugs(study);
    for (c, (name, _)) in study.controllers.iter().enumerate() {
        let v: Vec<f64> = study
            .points
            .iter()
            .map(|p| p.runs[c].max_normal_error_m * 1e3)
            .collect();
        let f = dir.join(format!("hist_max_normal_error_{}.svg", slugs[c]));
        let title = format!("{name}: max normal error over {} runs", v.len());
        histogram(
            &f,
            &title,
            "max normal error (mm)",
            &[(name.clone(), v)],
            30,
            None,
        )?;
        image(md, &f, &title);
        files.push(f);
    }
    let times: Vec<(String, Vec<f64>)> = study
        .controllers
        .iter()
        .enumerate()
        .map(|(c, (name, _))| {
            let v = study
                .points
                .iter()
                .filter_map(|p| p.runs[c].completion_time_s)
                .collect();
            (name.clone(), v)
        })
        .collect();
    let f = dir.join("completion_time.svg");
    let plan = study.plan.as_ref().map(|p| p.duration_s);
    histogram(
        &f,
        "completion time of the completed runs against the plan",
        "completion time (s)",
        &times,
        40,
        plan.map(|d| (d, "plan duration")),
    )?;
    let _ = writeln!(md, "## Completion time against the plan\n");
    image(md, &f, "completion time");
    files.push(f);
    let varied: Vec<(&str, Getter)> = params()
        .into_iter()
        .filter(|(_, r, _)| r(distributions).is_some())
        .map(|(k, _, g)| (k, g))
        .collect();
    // The drawn `[montecarlo.mismatch]` values, by scenario key.
    let drawn: Vec<String> = study
        .points
        .first()
        .map(|p| p.mismatch.keys().cloned().collect())
        .unwrap_or_default();
    if !varied.is_empty() || !drawn.is_empty() {
        let _ = writeln!(md, "## Normal error against each varied parameter\n");
    }
    for key in &drawn {
        // A component whose range is one value ([0, 0]) is not plotted.
        let xs: Vec<f64> = study
            .points
            .iter()
            .filter_map(|p| p.mismatch.get(key).copied())
            .collect();
        if xs.iter().all(|x| Some(x) == xs.first()) {
            continue;
        }
        let series: Vec<Series> = study
            .controllers
            .iter()
            .enumerate()
            .map(|(c, (name, _))| Series {
                label: name.clone(),
                points: study
                    .points
                    .iter()
                    .filter_map(|p| {
                        let x = *p.mismatch.get(key)?;
                        Some((x, p.runs[c].max_normal_error_m * 1e3))
                    })
                    .collect(),
                open: vec![],
            })
            .collect();
        let short = key.trim_start_matches("plant.mismatch.");
        let stem: String = short
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || c == '_' {
                    c
                } else {
                    '_'
                }
            })
            .collect();
        let f = dir.join(format!("error_vs_mismatch_{stem}.svg"));
        let title = format!("max normal error against {short}");
        chart(
            &f,
            &ChartStyle {
                title: &title,
                x_desc: short,
                y_desc: "max normal error (mm, log)",
                log_y: true,
                lines: false,
                reference: None,
            },
            &series,
        )?;
        image(md, &f, &title);
        files.push(f);
    }
    for (key, get) in varied {
        let series: Vec<Series> = study
            .controllers
            .iter()
            .enumerate()
            .map(|(c, (name, _))| Series {
                label: name.clone(),
                points: study
                    .points
                    .iter()
                    .filter_map(|p| {
                        let x = p.sample.as_ref().and_then(get)?;
                        Some((x, p.runs[c].max_normal_error_m * 1e3))
                    })
                    .collect(),
                open: vec![],
            })
            .collect();
        let f = dir.join(format!("error_vs_{key}.svg"));
        let title = format!("max normal error against {key}");
        chart(
            &f,
            &ChartStyle {
                title: &title,
                x_desc: key,
                y_desc: "max normal error (mm, log)",
                log_y: true,
                lines: false,
                reference: None,
            },
            &series,
        )?;
        image(md, &f, &title);
        files.push(f);
    }
    Ok(files)
}

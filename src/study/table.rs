//! The study's tables, for the terminal and for the Markdown report.

use super::{Design, StudyFile};
use crate::sim::Metrics;

/// A table of text cells; the first `left` columns are left-aligned, the rest right-aligned.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    pub header: Vec<String>,
    pub rows: Vec<Vec<String>>,
    pub left: usize,
}

impl Table {
    fn widths(&self) -> Vec<usize> {
        let mut w: Vec<usize> = self.header.iter().map(|h| h.chars().count()).collect();
        for r in &self.rows {
            for (i, c) in r.iter().enumerate() {
                w[i] = w[i].max(c.chars().count());
            }
        }
        w
    }

    /// Aligned columns for a terminal.
    pub fn text(&self) -> String {
        let w = self.widths();
        let line = |cells: &[String]| {
            let mut out = String::new();
            for (i, c) in cells.iter().enumerate() {
                let pad = w[i] - c.chars().count();
                if i > 0 {
                    out.push_str("  ");
                }
                if i < self.left {
                    out.push_str(c);
                    out.push_str(&" ".repeat(pad));
                } else {
                    out.push_str(&" ".repeat(pad));
                    out.push_str(c);
                }
            }
            out.trim_end().to_string() + "\n"
        };
        let mut out = line(&self.header);
        for r in &self.rows {
            out.push_str(&line(r));
        }
        out
    }

    /// A GitHub-flavoured Markdown table.
    pub fn markdown(&self) -> String {
        let row = |cells: &[String]| format!("| {} |\n", cells.join(" | "));
        let mut out = row(&self.header);
        let rule: Vec<String> = (0..self.header.len())
            .map(|i| {
                if i < self.left {
                    ":--".into()
                } else {
                    "--:".into()
                }
            })
            .collect();
        out.push_str(&row(&rule));
        for r in &self.rows {
            out.push_str(&row(r));
        }
        out
    }
}

/// A length in mm with 4 decimals, `-` when not finite.
pub fn mm(v: f64) -> String {
    if v.is_finite() {
        format!("{:.4}", v * 1e3)
    } else {
        "-".into()
    }
}

fn fixed(v: Option<f64>, digits: usize) -> String {
    v.filter(|x| x.is_finite())
        .map_or("-".into(), |x| format!("{x:.digits$}"))
}

/// A number as the user would type it (`15`, `0.5`, `1e-3`).
pub fn number(v: f64) -> String {
    format!("{v}")
}

/// One row per (sweep combination, controller).
pub fn sweep_table(study: &StudyFile) -> Table {
    let Design::Sweep { grid } = &study.design else {
        return Table {
            header: vec![],
            rows: vec![],
            left: 0,
        };
    };
    let mut header: Vec<String> = grid.axes.iter().map(|a| a.key.clone()).collect();
    let left = header.len() + 1;
    header.extend(
        [
            "controller",
            "status",
            "max err (mm)",
            "rms err (mm)",
            "completion (s)",
            "time/plan",
            "saturated",
        ]
        .map(String::from),
    );
    let mut rows = Vec::new();
    for p in &study.points {
        for m in &p.runs {
            let mut r: Vec<String> = p.values.iter().map(|v| number(*v)).collect();
            r.push(m.controller.clone());
            r.push(m.status.as_str().into());
            r.push(mm(m.max_normal_error_m));
            r.push(mm(m.rms_normal_error_m));
            r.push(fixed(m.completion_time_s, 3));
            r.push(fixed(m.completion_time_s.map(|t| t / m.plan_duration_s), 3));
            r.push(fixed(Some(m.saturation_fraction), 3));
            rows.push(r);
        }
    }
    Table { header, rows, left }
}

/// The max normal error (mm) of a sweep at a glance: one row per controller (and per value
/// of the axes after the first), one column per value of the first axis; runs that did not
/// complete in brackets.
pub fn sweep_error_table(study: &StudyFile) -> Table {
    let Design::Sweep { grid } = &study.design else {
        return Table {
            header: vec![],
            rows: vec![],
            left: 0,
        };
    };
    let first = &grid.axes[0];
    let mut header = vec!["controller".to_string()];
    header.extend(grid.axes[1..].iter().map(|a| a.key.clone()));
    let left = header.len();
    header.extend(
        first
            .values
            .iter()
            .map(|v| format!("{} = {}", first.key, number(*v))),
    );
    // Row key: (other axes' values, controller); cells in first-axis order.
    let mut rows: Vec<(Vec<u64>, usize, Vec<String>)> = Vec::new();
    for p in &study.points {
        let rest: Vec<u64> = p.values[1..].iter().map(|v| v.to_bits()).collect();
        let col = first
            .values
            .iter()
            .position(|v| *v == p.values[0])
            .unwrap_or(0);
        for (c, m) in p.runs.iter().enumerate() {
            let i = match rows.iter().position(|r| r.0 == rest && r.1 == c) {
                Some(i) => i,
                None => {
                    let mut cells = vec![study.controllers[c].0.clone()];
                    cells.extend(p.values[1..].iter().map(|v| number(*v)));
                    cells.extend(first.values.iter().map(|_| "-".to_string()));
                    rows.push((rest.clone(), c, cells));
                    rows.len() - 1
                }
            };
            let e = mm(m.max_normal_error_m);
            rows[i].2[left + col] = if m.status == crate::sim::Status::Completed {
                e
            } else {
                format!("({e})")
            };
        }
    }
    rows.sort_by_key(|r| r.1);
    Table {
        header,
        rows: rows.into_iter().map(|r| r.2).collect(),
        left,
    }
}

/// Runs per status and the worst run, one row per controller.
pub fn status_table(study: &StudyFile) -> Table {
    let header = [
        "controller",
        "runs",
        "completed",
        "stalled",
        "diverged",
        "fault",
        "worst run",
        "worst max err (mm)",
    ]
    .map(String::from)
    .to_vec();
    let rows = study
        .summary
        .controllers
        .iter()
        .map(|c| {
            vec![
                c.controller.clone(),
                c.runs.to_string(),
                c.status.completed.to_string(),
                c.status.stalled.to_string(),
                c.status.diverged.to_string(),
                c.status.fault.to_string(),
                c.worst.as_ref().map_or("-".into(), |w| w.index.to_string()),
                c.worst
                    .as_ref()
                    .map_or("-".into(), |w| mm(w.max_normal_error_m.unwrap_or(f64::NAN))),
            ]
        })
        .collect();
    Table {
        header,
        rows,
        left: 1,
    }
}

/// The metrics shown in percentile tables: key, label, scale to the shown unit, digits.
pub const PERCENTILE_METRICS: [(&str, &str, f64, usize); 5] = [
    ("max_normal_error_m", "max normal error (mm)", 1e3, 4),
    ("rms_normal_error_m", "rms normal error (mm)", 1e3, 4),
    ("time_ratio", "completion time / plan", 1.0, 3),
    ("saturation_fraction", "saturated periods", 1.0, 3),
    ("end_error_m", "end error (mm)", 1e3, 4),
];

/// Percentiles of the main metrics, one row per (controller, metric).
pub fn percentile_table(study: &StudyFile) -> Table {
    let header = [
        "controller",
        "metric",
        "n",
        "p5",
        "p50",
        "p95",
        "p99",
        "max",
    ]
    .map(String::from)
    .to_vec();
    let mut rows = Vec::new();
    for c in &study.summary.controllers {
        for (key, label, scale, digits) in PERCENTILE_METRICS {
            debug_assert!(Metrics::KEYS.contains(&key));
            let Some(s) = c.stats(key) else { continue };
            let f = |v: Option<f64>| fixed(v.map(|x| x * scale), digits);
            rows.push(vec![
                c.controller.clone(),
                label.to_string(),
                s.finite.to_string(),
                f(s.p5),
                f(s.p50),
                f(s.p95),
                f(s.p99),
                f(s.max),
            ]);
        }
    }
    Table {
        header,
        rows,
        left: 2,
    }
}

fn csv_number(v: Option<f64>) -> String {
    v.filter(|x| x.is_finite())
        .map_or(String::new(), |x| x.to_string())
}

/// One CSV row per (point, controller): the point's parameters, the status and every metric
/// (empty cells for non-finite values).
pub fn csv(study: &StudyFile) -> String {
    let mut header: Vec<String> = vec!["index".into()];
    // The drive keys with a Monte Carlo range (none: the columns as before they existed).
    let drive: Vec<&str> = match &study.design {
        Design::MonteCarlo { distributions } => crate::plant::DRIVE_KEYS
            .iter()
            .map(|(k, _)| *k)
            .filter(|k| distributions.drive.get(k).is_some())
            .collect(),
        Design::Sweep { .. } => vec![],
    };
    let params: Vec<String> = match &study.design {
        Design::Sweep { grid } => grid.axes.iter().map(|a| a.key.clone()).collect(),
        Design::MonteCarlo { .. } => [
            "friction_scale",
            "payload_kg",
            "normal_offset_m",
            "torque_noise_std",
            "sensor_noise_q_std",
            "sensor_noise_qd_std",
            "disturbance_seed",
        ]
        .iter()
        .chain(&drive)
        .map(|k| k.to_string())
        .collect(),
    };
    header.extend(params.iter().cloned());
    // The drawn `[montecarlo.mismatch]` values, by scenario key (none: no columns).
    let mismatch: Vec<String> = study
        .points
        .first()
        .map(|p| p.mismatch.keys().cloned().collect())
        .unwrap_or_default();
    header.extend(mismatch.iter().cloned());
    header.extend(["controller", "kind", "status"].map(String::from));
    header.extend(Metrics::KEYS.iter().map(|k| k.to_string()));
    header.extend(["periods", "reason"].map(String::from));
    // Quoting by the csv crate (fields holding a comma, a quote or a line break); `\n` ends
    // each record. Writing into memory cannot fail.
    let mut out = csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(Vec::new());
    let mut put = |record: &[String]| {
        out.write_record(record)
            .expect("a CSV record into memory is always written");
    };
    put(&header);
    for p in &study.points {
        let mut head = vec![p.index.to_string()];
        match &p.sample {
            Some(s) => {
                for v in [
                    s.friction_scale,
                    s.payload_kg,
                    s.normal_offset_m,
                    s.torque_noise_std,
                    s.sensor_noise_q_std,
                    s.sensor_noise_qd_std,
                ] {
                    head.push(csv_number(v));
                }
                head.push(s.disturbance_seed.to_string());
                let drawn = s.drive.values();
                for k in &drive {
                    head.push(csv_number(
                        drawn.iter().find(|(d, _)| d == k).map(|(_, v)| *v),
                    ));
                }
            }
            None => head.extend(p.values.iter().map(|v| csv_number(Some(*v)))),
        }
        for k in &mismatch {
            head.push(csv_number(p.mismatch.get(k).copied()));
        }
        for m in &p.runs {
            let mut row = head.clone();
            row.push(m.controller.clone());
            row.push(m.kind.to_string());
            row.push(m.status.as_str().into());
            row.extend(Metrics::KEYS.iter().map(|k| csv_number(m.get(k))));
            row.push(m.periods.to_string());
            row.push(m.reason.clone());
            put(&row);
        }
    }
    let bytes = out
        .into_inner()
        .expect("a CSV writer into memory flushes without error");
    String::from_utf8(bytes).expect("CSV of UTF-8 strings is UTF-8")
}

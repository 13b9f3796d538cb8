//! `--report DIR` of `check` and `run`: `DIR/index.html`, one static page with inline SVG
//! figures (plotters, through the study charts' [`crate::study::Figure`]), readable without
//! JavaScript and fetching nothing. Per scenario: the top view (the desired path, each
//! controller's tip path, the arm at the start), the normal error against time, each
//! controller's joint torques against their limits with the saturated periods shaded, the
//! phase plane ṡ(s) with the velocity curve, the plan and each run, the metrics, and the
//! bound table with the violated bounds highlighted and links to the recordings.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use plotters::style::{Color, RGBAColor, RGBColor};

use super::series::{RunSeries, ScenarioSeries};
use crate::bench::check::Outcome;
use crate::record::controller_colour;
use crate::study::{figure_svg, palette, Figure, Layer};

/// The most points one line of a figure keeps (its envelope: the lowest and highest point of
/// each of `MAX_POINTS / 2` buckets).
pub(crate) const MAX_POINTS: usize = 1200;

/// A link from the report to a file beside it.
#[derive(Debug, Clone)]
pub(crate) struct Link {
    pub(crate) label: String,
    /// Relative to the report's directory (or absolute).
    pub(crate) href: String,
}

/// One scenario's section, rendered.
struct Section {
    id: String,
    name: String,
    /// Bounds checked and violated (`None`: the scenario could not be read or prepared).
    bounds: Option<(usize, usize)>,
    html: String,
}

/// The page being built, section by section.
pub(crate) struct HtmlReport {
    title: String,
    sections: Vec<Section>,
}

/// HTML / XML text with `& < > " '` escaped.
pub(crate) fn esc(s: &str) -> String {
    quick_xml::escape::escape(s).into_owned()
}

fn rgba(c: [f32; 4], alpha: f64) -> RGBAColor {
    let u = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
    RGBColor(u(c[0]), u(c[1]), u(c[2])).mix(alpha)
}

/// Keeps at most [`MAX_POINTS`] of `points`: in time order, the lowest and highest of each
/// bucket, so peaks survive.
pub(crate) fn envelope(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    if points.len() <= MAX_POINTS {
        return points.to_vec();
    }
    let per = points.len().div_ceil(MAX_POINTS / 2);
    let mut out = Vec::with_capacity(MAX_POINTS + 2);
    for chunk in points.chunks(per) {
        let lo = chunk
            .iter()
            .enumerate()
            .min_by(|a, b| a.1 .1.total_cmp(&b.1 .1));
        let hi = chunk
            .iter()
            .enumerate()
            .max_by(|a, b| a.1 .1.total_cmp(&b.1 .1));
        if let (Some((i, a)), Some((j, b))) = (lo, hi) {
            if i == j {
                out.push(*a);
            } else if i < j {
                out.extend([*a, *b]);
            } else {
                out.extend([*b, *a]);
            }
        }
    }
    out
}

/// Every `k`-th point of a path (and its last), at most [`MAX_POINTS`].
fn thin(points: &[[f64; 2]]) -> Vec<(f64, f64)> {
    let k = points.len().div_ceil(MAX_POINTS).max(1);
    let mut out: Vec<(f64, f64)> = points.iter().step_by(k).map(|p| (p[0], p[1])).collect();
    if let Some(l) = points.last() {
        if !(points.len() - 1).is_multiple_of(k) {
            out.push((l[0], l[1]));
        }
    }
    out.retain(|p| p.0.is_finite() && p.1.is_finite());
    out
}

/// The periods where `flags` holds, as time spans, neighbours closer than `gap` merged.
pub(crate) fn spans(t: &[f64], flags: &[bool], period: f64, gap: f64) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = Vec::new();
    for (&ti, _) in t.iter().zip(flags).filter(|(_, f)| **f) {
        match out.last_mut() {
            Some(last) if ti - last.1 <= gap => last.1 = ti + period,
            _ => out.push((ti, ti + period)),
        }
    }
    out
}

fn svg(figure: Figure) -> String {
    match figure_svg(&figure) {
        Ok(s) => s,
        Err(e) => format!("<p class=\"fail\">figure not drawn: {}</p>", esc(&e)),
    }
}

fn run_colour(k: usize) -> [f32; 4] {
    controller_colour(k)
}

fn top_view(sc: &ScenarioSeries) -> String {
    let mut layers = Vec::new();
    if let Some(arm) = &sc.arm {
        for (k, (area, c)) in arm.areas.iter().enumerate() {
            layers.push(Layer::Area {
                label: (k == 0).then(|| "arm at the start".to_string()),
                points: area.iter().map(|p| (p[0], p[1])).collect(),
                colour: rgba(*c, 0.55),
            });
        }
        for (k, [a, b]) in arm.lines.iter().enumerate() {
            layers.push(Layer::Line {
                label: (k == 0 && arm.areas.is_empty()).then(|| "arm at the start".to_string()),
                points: vec![(a[0], a[1]), (b[0], b[1])],
                colour: rgba([0.3, 0.3, 0.35, 1.0], 1.0),
                width: 4,
            });
        }
    }
    layers.push(Layer::Line {
        label: Some("desired path".into()),
        points: thin(&sc.desired),
        colour: rgba([0.55, 0.55, 0.55, 1.0], 1.0),
        width: 5,
    });
    for (k, r) in sc.runs.iter().enumerate() {
        layers.push(Layer::Line {
            label: Some(format!("{} tip", r.controller)),
            points: thin(&r.tip),
            colour: rgba(run_colour(k), 1.0),
            width: 2,
        });
    }
    svg(Figure {
        title: "Top view: desired path, tip paths, arm at the start",
        x_desc: "x (m)",
        y_desc: "y (m)",
        size: (620, 560),
        equal_aspect: true,
        y_floor: None,
        layers,
    })
}

fn error_plot(sc: &ScenarioSeries) -> String {
    let layers = sc
        .runs
        .iter()
        .enumerate()
        .map(|(k, r)| {
            let pts: Vec<(f64, f64)> =
                r.t.iter()
                    .zip(&r.error)
                    .filter(|(_, e)| e.is_finite())
                    .map(|(t, e)| (*t, e * 1e3))
                    .collect();
            Layer::Line {
                label: Some(r.controller.clone()),
                points: envelope(&pts),
                colour: rgba(run_colour(k), 1.0),
                width: 2,
            }
        })
        .collect();
    svg(Figure {
        title: "Normal error",
        x_desc: "t (s)",
        y_desc: "distance from the path (mm)",
        size: (620, 560),
        equal_aspect: false,
        y_floor: Some(0.0),
        layers,
    })
}

fn torque_plot(sc: &ScenarioSeries, r: &RunSeries) -> String {
    let n = sc.limits.len();
    let mut layers = Vec::new();
    let (t0, t1) = (
        r.t.first().copied().unwrap_or(0.0),
        r.t.last().copied().unwrap_or(0.0),
    );
    let period = if r.t.len() > 1 {
        (t1 - t0) / (r.t.len() - 1) as f64
    } else {
        0.0
    };
    let bands = spans(&r.t, &r.saturated, period, (t1 - t0) / 600.0);
    if !bands.is_empty() {
        layers.push(Layer::Bands {
            label: Some("a joint at its limit".into()),
            spans: bands,
            colour: rgba([0.84, 0.15, 0.16, 1.0], 0.13),
        });
    }
    for j in 0..n {
        let c = palette(j);
        let limit = sc.limits[j];
        for sign in [1.0, -1.0] {
            layers.push(Layer::Line {
                label: (sign > 0.0).then(|| format!("{} limit ±{limit}", sc.joint_names[j])),
                points: vec![(t0, sign * limit), (t1, sign * limit)],
                colour: c.mix(0.45),
                width: 1,
            });
        }
        let pts: Vec<(f64, f64)> =
            r.t.iter()
                .enumerate()
                .filter_map(|(i, t)| r.tau.get(i * n + j).map(|v| (*t, *v)))
                .filter(|p| p.1.is_finite())
                .collect();
        layers.push(Layer::Line {
            label: Some(sc.joint_names[j].clone()),
            points: envelope(&pts),
            colour: c,
            width: 2,
        });
    }
    let unit = if sc.prismatic.iter().any(|p| *p) {
        "applied torque (N·m; N for prismatic joints)"
    } else {
        "applied torque (N·m)"
    };
    let title = format!("Joint torques of {}", r.controller);
    svg(Figure {
        title: &title,
        x_desc: "t (s)",
        y_desc: unit,
        size: (620, 440),
        equal_aspect: false,
        y_floor: None,
        layers,
    })
}

fn phase_plot(sc: &ScenarioSeries) -> String {
    let plan_top = sc.plan.iter().map(|p| p.1).fold(0.0f64, f64::max);
    let runs_top = sc
        .runs
        .iter()
        .flat_map(|r| r.phase.iter().map(|p| p[1]))
        .filter(|v| v.is_finite())
        .fold(0.0f64, f64::max);
    // The velocity curve clipped above the plan, as the recording's phase plane draws it.
    let top = (1.3 * plan_top).max(1.05 * runs_top).max(1e-9);
    let mut layers = vec![
        Layer::Line {
            label: Some("MVC ṡ_max(s)".into()),
            points: sc.plan.iter().map(|p| (p.0, p.2.min(top))).collect(),
            colour: rgba([0.2, 0.2, 0.2, 1.0], 1.0),
            width: 1,
        },
        Layer::Line {
            label: Some("plan ṡ_n(s)".into()),
            points: sc.plan.iter().map(|p| (p.0, p.1)).collect(),
            colour: rgba([0.6, 0.6, 0.6, 1.0], 1.0),
            width: 4,
        },
    ];
    for (k, r) in sc.runs.iter().enumerate() {
        if r.phase.is_empty() {
            continue;
        }
        layers.push(Layer::Line {
            label: Some(r.controller.clone()),
            points: thin(&r.phase)
                .into_iter()
                .map(|(s, v)| (s, v.clamp(0.0, top)))
                .collect(),
            colour: rgba(run_colour(k), 1.0),
            width: 2,
        });
    }
    svg(Figure {
        title: "Phase plane ṡ(s): MVC, plan, runs",
        x_desc: "s",
        y_desc: "ṡ",
        size: (620, 440),
        equal_aspect: false,
        y_floor: Some(0.0),
        layers,
    })
}

/// A fragment id from a scenario name.
fn anchor(name: &str, taken: &[Section]) -> String {
    let base: String = name
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '-' })
        .collect();
    let mut id = format!("s-{base}");
    let mut k = 2;
    while taken.iter().any(|s| s.id == id) {
        id = format!("s-{base}-{k}");
        k += 1;
    }
    id
}

fn number(v: Option<f64>, scale: f64, digits: usize) -> String {
    match v {
        Some(v) if v.is_finite() => format!("{:.*}", digits, v * scale),
        _ => "–".into(),
    }
}

/// What a scenario's section says besides its figures.
pub(crate) struct SectionText<'a> {
    pub(crate) file: &'a Path,
    pub(crate) description: &'a str,
    pub(crate) scenario_hash: &'a str,
    /// The plan and, for bounds over a Monte Carlo, which runs they hold over.
    pub(crate) notes: Vec<String>,
    /// Mesh warnings.
    pub(crate) warnings: &'a [String],
    pub(crate) recordings: &'a [Link],
}

impl HtmlReport {
    pub(crate) fn new(title: &str) -> Self {
        HtmlReport {
            title: title.to_string(),
            sections: Vec::new(),
        }
    }

    /// Adds a scenario's section: its figures from `series` and its bound table.
    pub(crate) fn add_scenario(
        &mut self,
        series: &ScenarioSeries,
        text: &SectionText,
        outcomes: &[Outcome],
    ) {
        let mut h = String::new();
        let id = anchor(&series.name, &self.sections);
        let failed = outcomes.iter().filter(|o| !o.pass).count();
        let _ = writeln!(
            h,
            "<section id=\"{id}\">\n<h2>{} <span class=\"{}\">{}</span></h2>",
            esc(&series.name),
            if failed > 0 { "bad" } else { "good" },
            if outcomes.is_empty() {
                "no bounds".to_string()
            } else if failed > 0 {
                format!("{failed} of {} bounds violated", outcomes.len())
            } else {
                format!("{} bounds met", outcomes.len())
            }
        );
        let _ = writeln!(
            h,
            "<p class=\"meta\"><code>{}</code> · scenario hash <code>{}</code>{}</p>",
            esc(&text.file.display().to_string()),
            esc(text.scenario_hash),
            if text.description.is_empty() {
                String::new()
            } else {
                format!(" · {}", esc(text.description))
            }
        );
        for n in &text.notes {
            let _ = writeln!(h, "<p>{}</p>", esc(n));
        }
        for w in text.warnings {
            let _ = writeln!(h, "<p class=\"warn\">warning: {}</p>", esc(w));
        }
        // Bounds.
        if !outcomes.is_empty() {
            h.push_str("<table class=\"bounds\">\n<tr><th></th><th>controller</th><th>metric</th><th>measured</th><th>bound</th></tr>\n");
            for o in outcomes {
                let _ = writeln!(
                    h,
                    "<tr class=\"{}\"><td>{}</td><td>{}</td><td><code>{}</code></td><td>{}</td><td>{}</td></tr>",
                    if o.pass { "ok" } else { "fail" },
                    if o.pass { "ok" } else { "FAIL" },
                    esc(&o.controller),
                    esc(&o.metric),
                    esc(&o.value_text()),
                    esc(&o.bound_text())
                );
            }
            h.push_str("</table>\n");
        }
        // Metrics of the runs drawn.
        // The tool yaw's columns where a run has a yaw (n = 4).
        let yaw = series.runs.iter().any(|r| {
            r.metrics
                .as_ref()
                .is_some_and(|m| m.max_yaw_error_rad.is_some())
        });
        let _ = writeln!(
            h,
            "<table class=\"metrics\">\n<tr><th>controller</th><th>status</th><th>max normal error (mm)</th><th>rms (mm)</th>{}<th>settled at (s)</th><th>completion (s)</th><th>time / plan</th><th>saturated periods</th></tr>",
            if yaw {
                "<th>max yaw error (mrad)</th><th>rms (mrad)</th>"
            } else {
                ""
            }
        );
        for (k, r) in series.runs.iter().enumerate() {
            let Some(m) = &r.metrics else { continue };
            let c = run_colour(k);
            let yaw_cells = if yaw {
                format!(
                    "<td>{}</td><td>{}</td>",
                    number(m.max_yaw_error_rad, 1e3, 4),
                    number(m.rms_yaw_error_rad, 1e3, 4)
                )
            } else {
                String::new()
            };
            let _ = writeln!(
                h,
                "<tr><td><span class=\"key\" style=\"background:rgb({},{},{})\"></span>{}</td><td title=\"{}\">{}</td><td>{}</td><td>{}</td>{}<td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
                (c[0] * 255.0) as u8,
                (c[1] * 255.0) as u8,
                (c[2] * 255.0) as u8,
                esc(&r.controller),
                esc(&m.reason),
                m.status.as_str(),
                number(Some(m.max_normal_error_m), 1e3, 4),
                number(Some(m.rms_normal_error_m), 1e3, 4),
                yaw_cells,
                m.settle_time_s.map_or("never".into(), |t| format!("{t:.3}")),
                number(m.completion_time_s, 1.0, 3),
                number(m.value("time_ratio").and_then(|v| v.ok()), 1.0, 3),
                number(Some(m.saturation_fraction), 1.0, 3),
            );
        }
        h.push_str("</table>\n");
        // Recordings.
        if text.recordings.is_empty() {
            h.push_str("<p>Recordings: none (not recorded).</p>\n");
        } else {
            let links: Vec<String> = text
                .recordings
                .iter()
                .map(|l| format!("<a href=\"{}\">{}</a>", esc(&l.href), esc(&l.label)))
                .collect();
            let _ = writeln!(
                h,
                "<p>Recordings: {} (open the .rrd with <code>rerun</code>, the .mcap with Foxglove).</p>",
                links.join(", ")
            );
        }
        // Figures.
        h.push_str("<div class=\"figs\">\n");
        for f in [top_view(series), error_plot(series), phase_plot(series)] {
            let _ = writeln!(h, "<figure>{f}</figure>");
        }
        for r in series.runs.iter().filter(|r| !r.t.is_empty()) {
            let _ = writeln!(h, "<figure>{}</figure>", torque_plot(series, r));
        }
        h.push_str("</div>\n</section>\n");
        self.sections.push(Section {
            id,
            name: series.name.clone(),
            bounds: Some((outcomes.len(), failed)),
            html: h,
        });
    }

    /// Adds the section of a scenario that could not be read or prepared.
    pub(crate) fn add_error(&mut self, name: &str, file: &Path, message: &str) {
        let id = anchor(name, &self.sections);
        let html = format!(
            "<section id=\"{id}\">\n<h2>{} <span class=\"bad\">error</span></h2>\n<p class=\"meta\"><code>{}</code></p>\n<p class=\"fail\">{}</p>\n</section>\n",
            esc(name),
            esc(&file.display().to_string()),
            esc(message)
        );
        self.sections.push(Section {
            id,
            name: name.to_string(),
            bounds: None,
            html,
        });
    }

    /// The whole page.
    pub(crate) fn html(&self) -> String {
        let mut h = String::new();
        let (checked, violated) = self
            .sections
            .iter()
            .filter_map(|s| s.bounds)
            .fold((0, 0), |a, b| (a.0 + b.0, a.1 + b.1));
        let errors = self.sections.iter().filter(|s| s.bounds.is_none()).count();
        let _ = write!(
            h,
            "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{}</title>\n<style>\n{STYLE}</style>\n</head>\n<body>\n<h1>{}</h1>\n<p>pathtrack {}: {} scenario(s), {checked} bounds checked, {violated} violated{}.</p>\n<ul class=\"toc\">\n",
            esc(&self.title),
            esc(&self.title),
            crate::study::BENCH_VERSION,
            self.sections.len(),
            if errors > 0 {
                format!(", {errors} scenario(s) not run (error)")
            } else {
                String::new()
            }
        );
        for s in &self.sections {
            let (class, what) = match s.bounds {
                None => ("bad", "error".to_string()),
                Some((_, f)) if f > 0 => ("bad", format!("{f} violated")),
                Some((n, _)) => ("good", format!("{n} ok")),
            };
            let _ = writeln!(
                h,
                "<li><a href=\"#{}\">{}</a> <span class=\"{class}\">{what}</span></li>",
                s.id,
                esc(&s.name)
            );
        }
        h.push_str("</ul>\n");
        for s in &self.sections {
            h.push_str(&s.html);
        }
        h.push_str("</body>\n</html>\n");
        h
    }

    /// Writes `dir/index.html` (atomically: a reader sees the previous page or the new one);
    /// returns its path.
    pub(crate) fn write(&self, dir: &Path) -> std::io::Result<PathBuf> {
        std::fs::create_dir_all(dir)?;
        let path = dir.join("index.html");
        crate::record::write_file(&path, self.html().as_bytes())?;
        Ok(path)
    }
}

const STYLE: &str = "body{font-family:sans-serif;margin:1.5em;color:#222;max-width:1900px}
h2{border-top:2px solid #ccc;padding-top:.6em;margin-top:1.6em}
h2 span{font-size:60%;padding:.15em .5em;border-radius:.3em;vertical-align:middle}
.good{background:#d8f0d8;color:#145214}.bad{background:#f8d0d0;color:#8a1010}
table{border-collapse:collapse;margin:.6em 0}
td,th{border:1px solid #bbb;padding:.2em .6em;text-align:left;font-size:90%}
th{background:#eee}
tr.fail td{background:#fbd5d5;font-weight:bold}
p.fail{color:#8a1010;font-weight:bold}p.warn{color:#8a5a00}
.meta{color:#555}.key{display:inline-block;width:.9em;height:.9em;margin-right:.4em;vertical-align:middle}
.figs{display:flex;flex-wrap:wrap;gap:.5em}
figure{margin:0}figure svg{max-width:100%;height:auto;border:1px solid #ddd}
.toc li{display:inline-block;margin:.15em .8em .15em 0}.toc span{font-size:85%;padding:0 .3em}
";

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_envelope_keeps_the_peak_of_a_long_series() {
        let pts: Vec<(f64, f64)> = (0..100_000)
            .map(|i| (i as f64, if i == 54_321 { 9.0 } else { (i % 7) as f64 }))
            .collect();
        let e = envelope(&pts);
        assert!(e.len() <= MAX_POINTS, "{}", e.len());
        assert!(e.contains(&(54_321.0, 9.0)));
        assert!(e.windows(2).all(|w| w[0].0 < w[1].0), "in time order");
    }

    #[test]
    fn saturated_periods_merge_across_short_gaps() {
        let t: Vec<f64> = (0..10).map(|i| i as f64).collect();
        let f = [
            true, true, false, true, false, false, false, true, true, false,
        ];
        assert_eq!(spans(&t, &f, 1.0, 1.0), [(0.0, 4.0), (7.0, 9.0)]);
    }
}

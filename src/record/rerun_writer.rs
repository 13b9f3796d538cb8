//! The Rerun recording (`.rrd`, or a live viewer with `--spawn`), with a blueprint that opens
//! ready to read. Timeline `sim_time`: simulated time (integer nanoseconds); every run starts
//! at 0, so the controllers overlay.
//!
//! Entities (`<c>` is a controller's name):
//!
//! - `top/desired_path`, `top/<c>/arm`, `top/<c>/arm/discs`, `top/<c>/tip`, `top/<c>/path`:
//!   the top view (world x right, world y up: the 2-D view draws `(x, −y)` because its y axis
//!   points down). The arm is drawn from the URDF visuals every 10 ms of simulated time; the
//!   tip path of each run in its controller's colour (the paper's Fig. 7 and 9). Mesh visuals
//!   are drawn as their outlines seen from above (`top/<c>/arm/meshes`); an arm with nothing
//!   else to draw, or a mesh that could not be loaded, as link lines between the joint origins
//!   (`top/<c>/arm/links`, `top/<c>/arm/joints`). The view is framed on what is drawn.
//! - `arm3d/desired_path`, `arm3d/<c>/<link>/mesh<k>`, `arm3d/<c>/links`, `arm3d/<c>/tip`:
//!   when the URDF has mesh visuals that could be loaded, a 3-D view of the arm with the meshes
//!   as `Asset3D` (the file's contents) under a `Transform3D` per link every 10 ms.
//! - `torque/<c>/{applied,commanded,limits}`, `torque/<c>/saturated/<joint>`: joint torques
//!   at every control period, ± limit lines, and a marker on every saturated period (Fig. 8
//!   (b)(c)).
//! - `error/<c>`: the plant-side distance of the tip from the desired path, mm.
//! - `phase/{axes,mvc,plan}`, `phase/<c>/{trace,now}`: the phase plane ṡ against s: the
//!   maximum velocity curve, the plan's ṡ_n(s) and each run (Fig. 4 (a), Fig. 8 (a)). The
//!   plot is scaled to a 1.6 × 1 box; the axes carry the real values.
//! - `accel/<c>/...`: the acceleration space of method §4 (Fig. 5) at the current step:
//!   Ũ' (the feasible interval of ẍ), the feasible `[s̈_min, s̈_max]` at ẍ_a, the wanted
//!   `(ẍ_c, s̈_c)` and the realised `(ẍ_a, s̈_a)`, with an arrow where ẍ_c was projected.
//!   Drawn for controllers that report Ũ' (Arai–Tachi, n = 2).
//! - `xdd/<c>/{u_prime,xdd_c,xdd_a,projected}`: the same over time.
//! - `log/<c>`: how each run ended (status and reason); `summary`: the metrics table;
//!   `scenario`: the scenario file.
//!
//! The per-period series are buffered during a run and sent as columns when it ends (or when
//! the recording is finished), which keeps the cost per control period to a few pushes.

use std::path::{Path, PathBuf};

use rerun::blueprint::components::Corner2D;
use rerun::components::MarkerShape;
use rerun::components::Range1D;
use rerun::external::re_sdk_types::blueprint::archetypes::ScalarAxis;
use rerun::{
    Arrows2D, Asset3D, Color, EntityPath, EntityPathPart, LineStrips2D, LineStrips3D, Points2D,
    Points3D, RecordingStream, RecordingStreamBuilder, Scalars, SeriesLines, SeriesPoints,
    TextDocument, TextLog, TimeCell, TimeColumn, Transform3D,
};

use super::blueprint::{self, Node};
use super::rrd_sink::RrdFile;
use super::visuals::{LinkVisuals, TopShape};
use super::{controller_colour, nanos, RecordError, Recorder, ScenarioInfo, StepRecord};
use crate::sim::ScenarioResult;
use crate::sim::{Metrics, Status};

/// The timeline of simulated time.
pub const TIMELINE: &str = "sim_time";
/// The arm, the tip and the acceleration picture are drawn every this much simulated time, s.
pub const FRAME_PERIOD: f64 = 0.01;
/// The Rerun version of the SDK (and of the viewer to use).
pub const RERUN_VERSION: &str = "0.36.3";
/// The application id of the recordings.
const APP_ID: &str = "pathtrack";
const RED: [f32; 4] = [0.84, 0.15, 0.16, 1.0];
/// Saturation markers are drawn at this multiple of the limit (just outside its line).
const SATURATION_MARK: f64 = 1.06;

/// A legend: a coloured dot and a label per entry, in rows of `columns` entries `dx` apart,
/// rows `dy` apart downwards from `at` (view units).
fn legend(
    at: [f32; 2],
    columns: usize,
    dx: f32,
    dy: f32,
    entries: &[(String, [f32; 4])],
) -> Points2D {
    let columns = columns.max(1);
    let positions: Vec<[f32; 2]> = (0..entries.len())
        .map(|k| {
            [
                at[0] + dx * (k % columns) as f32,
                at[1] + dy * (k / columns) as f32,
            ]
        })
        .collect();
    Points2D::new(positions)
        .with_colors(entries.iter().map(|(_, c)| colour(*c)))
        .with_labels(entries.iter().map(|(l, _)| l.clone()))
        .with_radii([rerun::Radius::new_ui_points(5.0)])
        .with_show_labels(true)
        .with_draw_order(6.0)
}

fn path(parts: &[&str]) -> EntityPath {
    EntityPath::new(parts.iter().map(|p| EntityPathPart::new(*p)).collect())
}

fn colour(c: [f32; 4]) -> Color {
    let u = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
    Color::from_unmultiplied_rgba(u(c[0]), u(c[1]), u(c[2]), u(c[3]))
}

fn lighter(c: [f32; 4], k: f32) -> [f32; 4] {
    [
        c[0] + (1.0 - c[0]) * k,
        c[1] + (1.0 - c[1]) * k,
        c[2] + (1.0 - c[2]) * k,
        c[3],
    ]
}

/// Joint colours of the torque plots.
const JOINT_COLOURS: [[f32; 4]; 6] = [
    [0.12, 0.47, 0.71, 1.0],
    [1.0, 0.5, 0.05, 1.0],
    [0.17, 0.63, 0.17, 1.0],
    [0.84, 0.15, 0.16, 1.0],
    [0.58, 0.4, 0.74, 1.0],
    [0.55, 0.34, 0.29, 1.0],
];

/// `count` round tick values covering `[lo, hi]`.
fn ticks(lo: f64, hi: f64, count: usize) -> Vec<f64> {
    if !lo.is_finite() || !hi.is_finite() || hi <= lo {
        return vec![];
    }
    let raw = (hi - lo) / count.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let mut v = (lo / step).ceil() * step;
    let mut out = Vec::new();
    while v <= hi + 1e-9 * step {
        out.push(if v.abs() < 1e-12 * step { 0.0 } else { v });
        v += step;
    }
    out
}

fn label(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 {
        "0".into()
    } else if !(1e-3..1e4).contains(&a) {
        format!("{v:.1e}")
    } else if a >= 100.0 {
        format!("{v:.0}")
    } else if a >= 10.0 {
        format!("{v:.1}")
    } else {
        format!("{v:.3}")
            .trim_end_matches('0')
            .trim_end_matches('.')
            .to_string()
    }
}

/// A 2-D plot box: data `(x, y)` → view coordinates, y up.
#[derive(Debug, Clone, Copy)]
struct PlotBox {
    x0: f64,
    x1: f64,
    y0: f64,
    y1: f64,
    /// Size of the box in view units.
    w: f64,
    h: f64,
}

impl PlotBox {
    /// View coordinates, clamped a little outside the box.
    fn map(&self, x: f64, y: f64) -> [f32; 2] {
        let u = ((x - self.x0) / (self.x1 - self.x0)).clamp(-0.08, 1.08) * self.w;
        let v = ((y - self.y0) / (self.y1 - self.y0)).clamp(-0.08, 1.08) * self.h;
        [u as f32, -v as f32]
    }
}

/// What the scenario gives every run.
struct ScenarioData {
    n: usize,
    joint_names: Vec<String>,
    visuals: LinkVisuals,
    phase: PlotBox,
    /// Scale of s̈ in the acceleration picture (from the plan).
    sdd_scale: f64,
    /// Whether a joint is prismatic (its effort is a force, N).
    prismatic: bool,
    /// Where the top view's legend starts and its line spacing (view units).
    top_legend: [f32; 2],
    top_legend_step: f32,
}

/// A run as the blueprint and the summary need it.
struct RunInfo {
    name: String,
    accel: bool,
    xdd: bool,
    metrics: Option<Metrics>,
}

/// Buffers of the run being recorded (reused from run to run).
#[derive(Default)]
struct Buffers {
    t: Vec<i64>,
    applied: Vec<f64>,
    commanded: Vec<f64>,
    error: Vec<f64>,
    /// Per joint: (time, applied torque) at saturated periods.
    saturated: Vec<(Vec<i64>, Vec<f64>)>,
    /// Rows with a finite Ũ' / ẍ_c / ẍ_a (first normal coordinate).
    u_t: Vec<i64>,
    u_prime: Vec<f64>,
    xc_t: Vec<i64>,
    xdd_c: Vec<f64>,
    xa_t: Vec<i64>,
    xdd_a: Vec<f64>,
    projected: (Vec<i64>, Vec<f64>),
    tip: Vec<[f32; 2]>,
    trace: Vec<[f32; 2]>,
    shapes: Vec<(TopShape, [f32; 4])>,
    lines: Vec<[[f64; 3]; 2]>,
    outlines: Vec<(Vec<[f64; 2]>, [f32; 4])>,
}

impl Buffers {
    fn clear(&mut self, n: usize) {
        self.t.clear();
        self.applied.clear();
        self.commanded.clear();
        self.error.clear();
        self.saturated.resize_with(n, Default::default);
        for (t, v) in &mut self.saturated {
            t.clear();
            v.clear();
        }
        self.u_t.clear();
        self.u_prime.clear();
        self.xc_t.clear();
        self.xdd_c.clear();
        self.xa_t.clear();
        self.xdd_a.clear();
        self.projected.0.clear();
        self.projected.1.clear();
        self.tip.clear();
        self.trace.clear();
    }
}

/// The run being recorded.
struct Run {
    index: usize,
    name: String,
    colour: [f32; 4],
    next_frame_t: f64,
    /// The acceleration picture's box, set at the first step with a finite Ũ'.
    accel: Option<PlotBox>,
    last_t_ns: i64,
}

/// Writes `<scenario>.rrd` (and streams to a viewer with `--spawn`).
pub struct RerunRecorder {
    rec: Option<RecordingStream>,
    /// The file the stream's sink writes; finished after the stream is dropped.
    rrd: RrdFile,
    file: PathBuf,
    /// The scenario name (the recording's name).
    name: String,
    error: Option<RecordError>,
    scenario: Option<ScenarioData>,
    runs: Vec<RunInfo>,
    run: Option<Run>,
    buf: Buffers,
    /// Torque limits, N·m, per joint.
    limits: Vec<f64>,
    /// What the top view draws, in view units: [x min, x max, y min, y max].
    top_bounds: [f64; 4],
}

const NO_BOUNDS: [f64; 4] = [
    f64::INFINITY,
    f64::NEG_INFINITY,
    f64::INFINITY,
    f64::NEG_INFINITY,
];

/// Grows `b` to hold the view point `(x, y)` with a margin `r` around it.
fn grow(b: &mut [f64; 4], x: f64, y: f64, r: f64) {
    if x.is_finite() && y.is_finite() {
        b[0] = b[0].min(x - r);
        b[1] = b[1].max(x + r);
        b[2] = b[2].min(y - r);
        b[3] = b[3].max(y + r);
    }
}

impl RerunRecorder {
    /// Creates the recording; with `spawn`, also starts a `rerun` viewer found on PATH and
    /// streams to it.
    pub fn create(file: impl AsRef<Path>, name: &str, spawn: bool) -> Result<Self, RecordError> {
        let file = file.as_ref().to_path_buf();
        let builder = RecordingStreamBuilder::new(APP_ID).recording_name(name);
        let viewer = if spawn {
            let info =
                rerun::spawn(&rerun::SpawnOptions::default()).map_err(|e| RecordError::Spawn {
                    message: e.to_string(),
                    version: RERUN_VERSION,
                })?;
            // A viewer that cannot open a window exits at once; streaming to it would block.
            let addr = std::net::SocketAddr::from(([127, 0, 0, 1], info.port));
            let listening = (0..50).any(|_| {
                let ok = std::net::TcpStream::connect_timeout(
                    &addr,
                    std::time::Duration::from_millis(200),
                )
                .is_ok();
                if !ok {
                    std::thread::sleep(std::time::Duration::from_millis(200));
                }
                ok
            });
            if !listening {
                return Err(RecordError::Spawn {
                    message: format!(
                        "a `rerun` viewer was started but is not listening on {addr} \
                         (it needs a display; without one, record to a file and open it \
                         elsewhere, or run `rerun --serve-web` on the file)"
                    ),
                    version: RERUN_VERSION,
                });
            }
            let uri: rerun::external::re_uri::ProxyUri =
                format!("rerun+http://127.0.0.1:{}/proxy", info.port)
                    .parse()
                    .map_err(|e| RecordError::Spawn {
                        message: format!("bad viewer address: {e}"),
                        version: RERUN_VERSION,
                    })?;
            Some(rerun::sink::GrpcSink::new(uri))
        } else {
            None
        };
        // The file through a sink the bench controls (see `rrd_sink`): no flush can hang.
        let (rrd, sink) = RrdFile::create(&file, viewer)?;
        let rec = builder
            .buffered()
            .map_err(|e| RecordError::rerun(&file, e))?;
        rec.set_sink(sink);
        rec.set_log_time_enabled(false);
        rec.set_log_tick_enabled(false);
        Ok(RerunRecorder {
            rec: Some(rec),
            rrd,
            file,
            name: name.to_string(),
            error: None,
            scenario: None,
            runs: Vec::new(),
            run: None,
            buf: Buffers::default(),
            limits: Vec::new(),
            top_bounds: NO_BOUNDS,
        })
    }

    /// The file being written.
    pub fn file(&self) -> &Path {
        &self.file
    }

    fn check<T, E: std::fmt::Display>(&mut self, r: Result<T, E>) {
        if let Err(e) = r {
            if self.error.is_none() {
                self.error = Some(RecordError::rerun(&self.file, e));
            }
        }
    }

    fn log_static(&mut self, p: EntityPath, what: &dyn rerun::AsComponents) {
        let Some(rec) = &self.rec else { return };
        let r = rec.log_static(p, what);
        self.check(r);
    }

    fn log_at(&mut self, t_ns: i64, p: EntityPath, what: &dyn rerun::AsComponents) {
        let Some(rec) = &self.rec else { return };
        rec.set_time(TIMELINE, TimeCell::from_duration_nanos(t_ns));
        let r = rec.log(p, what);
        self.check(r);
    }

    /// A series of `per_row` scalars at each of `t`.
    fn send_scalars(&mut self, p: EntityPath, t: &[i64], values: &[f64], per_row: usize) {
        let Some(rec) = &self.rec else { return };
        if t.is_empty() || per_row == 0 || values.len() != t.len() * per_row {
            return;
        }
        let times = TimeColumn::new_duration_nanos(TIMELINE, t.iter().copied());
        let r = Scalars::new(values.iter().copied())
            .columns(std::iter::repeat_n(per_row, t.len()))
            .map_err(|e| e.to_string())
            .and_then(|cols| {
                rec.send_columns(p, [times], cols)
                    .map_err(|e| e.to_string())
            });
        self.check(r);
    }

    /// Draws axes with ticks and titles for a plot box.
    #[allow(clippy::too_many_arguments)]
    fn axes(&mut self, p: EntityPath, b: &PlotBox, x_title: &str, y_title: &str, zero_y: bool) {
        let axis = [0.45, 0.45, 0.5, 1.0];
        let mut strips: Vec<Vec<[f32; 2]>> = Vec::new();
        let y_axis_x = if b.x0 <= 0.0 && b.x1 >= 0.0 && zero_y {
            0.0
        } else {
            b.x0
        };
        let x_axis_y = if b.y0 <= 0.0 && b.y1 >= 0.0 {
            0.0
        } else {
            b.y0
        };
        strips.push(vec![b.map(b.x0, x_axis_y), b.map(b.x1, x_axis_y)]);
        strips.push(vec![b.map(y_axis_x, b.y0), b.map(y_axis_x, b.y1)]);
        // A light frame around the box.
        strips.push(vec![
            b.map(b.x0, b.y0),
            b.map(b.x1, b.y0),
            b.map(b.x1, b.y1),
            b.map(b.x0, b.y1),
            b.map(b.x0, b.y0),
        ]);
        let tick = 0.015 * b.h.max(b.w) as f32;
        let mut labels = Vec::new();
        let mut points = Vec::new();
        for v in ticks(b.x0, b.x1, 5) {
            let [u, w] = b.map(v, x_axis_y);
            strips.push(vec![[u, w - tick], [u, w + tick]]);
            points.push([u, w + 2.5 * tick]);
            labels.push(label(v));
        }
        for v in ticks(b.y0, b.y1, 4) {
            let [u, w] = b.map(y_axis_x, v);
            strips.push(vec![[u - tick, w], [u + tick, w]]);
            points.push([u - 3.0 * tick, w]);
            labels.push(label(v));
        }
        let n_strips = strips.len();
        let mut colours = vec![colour(axis); n_strips];
        colours[2] = colour([0.8, 0.8, 0.85, 1.0]);
        self.log_static(
            p.join(&path(&["lines"])),
            &LineStrips2D::new(strips)
                .with_colors(colours)
                .with_radii([rerun::Radius::new_ui_points(0.75)])
                .with_draw_order(0.5),
        );
        points.push(b.map(b.x1, x_axis_y));
        labels.push(x_title.to_string());
        points.push(b.map(y_axis_x, b.y1));
        labels.push(y_title.to_string());
        self.log_static(
            p.join(&path(&["labels"])),
            &Points2D::new(points)
                .with_labels(labels)
                .with_radii([rerun::Radius::new_ui_points(0.5)])
                .with_colors([colour(axis)])
                .with_show_labels(true),
        );
    }

    /// Sends the buffered series of the open run, with their styles.
    fn flush_run(&mut self, metrics: Option<&Metrics>) {
        let Some(run) = self.run.take() else { return };
        let Some(sc) = self.scenario.as_ref() else {
            return;
        };
        let n = sc.n;
        let names = sc.joint_names.clone();
        let c = run.name.as_str();
        let c_rgba = run.colour;
        let b = std::mem::take(&mut self.buf);
        let joint_colours: Vec<[f32; 4]> = (0..n)
            .map(|j| JOINT_COLOURS[j % JOINT_COLOURS.len()])
            .collect();
        // Torques. The applied torque, the limit lines and the saturation markers of a joint
        // share its name, so the legend has one entry per joint.
        self.send_scalars(path(&["torque", c, "applied"]), &b.t, &b.applied, n);
        self.log_static(
            path(&["torque", c, "applied"]),
            &SeriesLines::new()
                .with_colors(joint_colours.iter().map(|c| colour(*c)))
                .with_names(names.iter().cloned())
                .with_widths([1.5f32]),
        );
        let differs = b
            .commanded
            .iter()
            .zip(&b.applied)
            .any(|(c, a)| (c - a).abs() > 1e-9 * (1.0 + a.abs()));
        if differs {
            self.send_scalars(path(&["torque", c, "commanded"]), &b.t, &b.commanded, n);
            self.log_static(
                path(&["torque", c, "commanded"]),
                &SeriesLines::new()
                    .with_colors(joint_colours.iter().map(|c| colour(lighter(*c, 0.55))))
                    .with_names(names.iter().map(|j| format!("{j} commanded")))
                    .with_widths([1.0f32]),
            );
        }
        for (j, (t, v)) in b.saturated.iter().enumerate().take(n) {
            let name = names.get(j).map(String::as_str).unwrap_or("joint");
            let p = path(&["torque", c, "saturated", name]);
            self.send_scalars(p.clone(), t, v, 1);
            self.log_static(
                p,
                &SeriesPoints::new()
                    .with_colors([colour(joint_colours[j])])
                    .with_names([name.to_string()])
                    .with_markers([MarkerShape::Square])
                    .with_marker_sizes([1.5f32]),
            );
        }
        // Limit lines from the first to the last period.
        if let (Some(&t0), Some(&t1)) = (b.t.first(), b.t.last()) {
            let limits = self.limits.clone();
            let mut v = Vec::with_capacity(4 * n);
            for _ in 0..2 {
                for l in &limits {
                    v.push(*l);
                    v.push(-*l);
                }
            }
            let p = path(&["torque", c, "limits"]);
            self.send_scalars(p.clone(), &[t0, t1.max(t0 + 1)], &v, 2 * n);
            let mut limit_colours = Vec::new();
            let mut limit_names = Vec::new();
            for (j, name) in names.iter().enumerate() {
                let c = colour(lighter(joint_colours[j], 0.35));
                limit_colours.extend([c, c]);
                limit_names.extend([name.clone(), name.clone()]);
            }
            self.log_static(
                p,
                &SeriesLines::new()
                    .with_colors(limit_colours)
                    .with_names(limit_names)
                    .with_widths([0.75f32]),
            );
        }
        // The normal error, mm.
        let error_mm: Vec<f64> = b.error.iter().map(|e| e * 1e3).collect();
        self.send_scalars(path(&["error", c]), &b.t, &error_mm, 1);
        self.log_static(
            path(&["error", c]),
            &SeriesLines::new()
                .with_colors([colour(c_rgba)])
                .with_names([c.to_string()])
                .with_widths([1.5f32]),
        );
        // Normal accelerations.
        if !b.u_t.is_empty() {
            let p = path(&["xdd", c, "u_prime"]);
            self.send_scalars(p.clone(), &b.u_t, &b.u_prime, 2);
            self.log_static(
                p,
                &SeriesLines::new()
                    .with_colors([colour(lighter(c_rgba, 0.5)); 2])
                    .with_names([format!("{c} Ũ'"), format!("{c} Ũ'")])
                    .with_widths([1.0f32]),
            );
        }
        if !b.xc_t.is_empty() {
            let p = path(&["xdd", c, "xdd_c"]);
            self.send_scalars(p.clone(), &b.xc_t, &b.xdd_c, 1);
            self.log_static(
                p,
                &SeriesLines::new()
                    .with_colors([colour(RED)])
                    .with_names([format!("{c} ẍ_c")])
                    .with_widths([1.0f32]),
            );
        }
        if !b.xa_t.is_empty() {
            let p = path(&["xdd", c, "xdd_a"]);
            self.send_scalars(p.clone(), &b.xa_t, &b.xdd_a, 1);
            self.log_static(
                p,
                &SeriesLines::new()
                    .with_colors([colour(c_rgba)])
                    .with_names([format!("{c} ẍ_a")])
                    .with_widths([1.5f32]),
            );
        }
        if !b.projected.0.is_empty() {
            let p = path(&["xdd", c, "projected"]);
            self.send_scalars(p.clone(), &b.projected.0, &b.projected.1, 1);
            self.log_static(
                p,
                &SeriesPoints::new()
                    .with_colors([colour(RED)])
                    .with_names([format!("{c} projected")])
                    .with_markers([MarkerShape::Cross])
                    .with_marker_sizes([2.0f32]),
            );
        }
        // The whole tip path and phase-plane trace.
        let col = colour(c_rgba);
        if b.tip.len() >= 2 {
            self.log_static(
                path(&["top", c, "path"]),
                &LineStrips2D::new([b.tip.clone()])
                    .with_colors([col])
                    .with_radii([rerun::Radius::new_ui_points(1.5)])
                    .with_draw_order(2.0),
            );
        }
        if b.trace.len() >= 2 {
            self.log_static(
                path(&["phase", c, "trace"]),
                &LineStrips2D::new([b.trace.clone()])
                    .with_colors([col])
                    .with_radii([rerun::Radius::new_ui_points(1.5)])
                    .with_draw_order(3.0),
            );
        }
        if let Some(m) = metrics {
            let level = match m.status {
                Status::Completed => "INFO",
                Status::Stalled => "WARN",
                Status::Diverged | Status::Fault => "ERROR",
            };
            let text = format!(
                "{c} ({}): {} — {} [{} periods, max normal error {:.3} mm]",
                m.kind,
                m.status.as_str(),
                m.reason,
                m.periods,
                m.max_normal_error_m * 1e3
            );
            let t = run.last_t_ns.max(nanos(m.sim_time_s) as i64);
            self.log_at(
                t,
                path(&["log", c]),
                &TextLog::new(text).with_level(level).with_color(col),
            );
        }
        if let Some(info) = self.runs.get_mut(run.index) {
            info.accel = run.accel.is_some();
            info.xdd = !b.xc_t.is_empty();
            info.metrics = metrics.cloned();
        }
        self.buf = b;
        self.log_summary();
        self.log_legends();
    }

    /// The legends of the top view and the phase plane: a dot and a name per curve.
    fn log_legends(&mut self) {
        let Some(sc) = self.scenario.as_ref() else {
            return;
        };
        let status = |r: &RunInfo| match &r.metrics {
            Some(m) => format!("{} ({})", r.name, m.status.as_str()),
            None => format!("{} (interrupted)", r.name),
        };
        let mut entries: Vec<(String, [f32; 4])> =
            vec![("desired path".into(), [0.55, 0.55, 0.55, 1.0])];
        entries.extend(
            self.runs
                .iter()
                .enumerate()
                .map(|(i, r)| (status(r), controller_colour(i))),
        );
        // Under the base, two to a row (labels are drawn centred under their dots).
        let (at, step) = (sc.top_legend, sc.top_legend_step);
        let rows = entries.len().div_ceil(2) as f32;
        let legend_box = [
            (at[0] - 2.0 * step, at[1] - step),
            (at[0] + 12.0 * step, at[1] + 2.0 * step * rows),
        ];
        let top = legend(
            sc.top_legend,
            2,
            10.0 * sc.top_legend_step,
            2.0 * sc.top_legend_step,
            &entries,
        );
        let mut entries: Vec<(String, [f32; 4])> = vec![
            ("MVC ṡ_max(s)".into(), [0.2, 0.2, 0.2, 1.0]),
            ("plan ṡ_n(s)".into(), [0.6, 0.6, 0.6, 1.0]),
        ];
        entries.extend(
            self.runs
                .iter()
                .enumerate()
                .map(|(i, r)| (r.name.clone(), controller_colour(i))),
        );
        // Under the s axis, three to a row.
        let w = sc.phase.w as f32;
        let phase = legend([0.15, 0.2], 3, w / 3.0, 0.14, &entries);
        for (x, y) in legend_box {
            grow(&mut self.top_bounds, x as f64, y as f64, 0.0);
        }
        self.log_static(path(&["top", "legend"]), &top);
        self.log_static(path(&["phase", "legend"]), &phase);
    }

    fn log_summary(&mut self) {
        let mut md = String::from(
            "| controller | status | max error (mm) | rms error (mm) | settled at (s) \
             | settled max (mm) | final error (mm) | completion (s) | plan (s) | saturated \
             | projected | eq. 17 excess | reason |\n\
             |---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
        );
        for r in &self.runs {
            match &r.metrics {
                Some(m) => md.push_str(&format!(
                    "| {} | {} | {:.3} | {:.3} | {} | {} | {:.4} | {} | {:.3} | {:.0} % | {:.0} % | {:.1e} | {} |\n",
                    r.name,
                    m.status.as_str(),
                    m.max_normal_error_m * 1e3,
                    m.rms_normal_error_m * 1e3,
                    m.settle_time_s
                        .map(|t| format!("{t:.3}"))
                        .unwrap_or_else(|| "never".into()),
                    m.settled_max_normal_error_m
                        .map(|e| format!("{:.4}", e * 1e3))
                        .unwrap_or_else(|| "—".into()),
                    m.final_normal_error_m * 1e3,
                    m.completion_time_s
                        .map(|t| format!("{t:.3}"))
                        .unwrap_or_else(|| "—".into()),
                    m.plan_duration_s,
                    m.saturation_fraction * 100.0,
                    m.projection_fraction * 100.0,
                    m.max_eq17_excess,
                    m.reason.replace('|', "/"),
                )),
                None => md.push_str(&format!(
                    "| {} | interrupted | | | | | | | | | | | the recording ended before the run did |\n",
                    r.name
                )),
            }
        }
        self.log_static(path(&["summary"]), &TextDocument::from_markdown(md));
    }

    /// The layout: top view and phase plane | torques per controller and the normal error |
    /// acceleration space, normal accelerations, and the run summary.
    fn layout(&self) -> Node {
        let mut top = Node::view(
            "2D",
            "Top view: arm, desired path, tip paths",
            path(&["top"]),
        );
        let b = self.top_bounds;
        if b[0] < b[1] && b[2] < b[3] {
            // Framed on what is drawn, with a margin.
            let m = 0.06 * (b[1] - b[0]).max(b[3] - b[2]);
            top = top.with(
                "VisualBounds2D",
                &rerun::external::re_sdk_types::blueprint::archetypes::VisualBounds2D::new(
                    rerun::datatypes::Range2D {
                        x_range: rerun::datatypes::Range1D([b[0] - m, b[1] + m]),
                        y_range: rerun::datatypes::Range1D([b[2] - m, b[3] + m]),
                    },
                ),
            );
        }
        let top = if self
            .scenario
            .as_ref()
            .is_some_and(|sc| !sc.visuals.meshes.is_empty())
        {
            Node::tabs(vec![
                top,
                Node::view("3D", "Arm in 3-D: URDF meshes", path(&["arm3d"])),
            ])
        } else {
            top
        };
        let phase = Node::view("2D", "Phase plane ṡ(s): MVC, plan, runs", path(&["phase"]));
        let unit = match &self.scenario {
            Some(sc) if sc.prismatic => "N·m; N for prismatic joints",
            _ => "N·m",
        };
        let mut middle: Vec<Node> = self
            .runs
            .iter()
            .map(|r| {
                // The range shows the limits and the applied torque; a command far beyond
                // them (the computed-torque baseline at high gain) runs off the top and
                // bottom rather than flattening everything else.
                let top = 1.3 * self.limits.iter().copied().fold(0.0, f64::max).max(1e-9);
                Node::view(
                    "TimeSeries",
                    format!("Joint torque ({unit}), ±limit, ■ saturated: {}", r.name),
                    path(&["torque", &r.name]),
                )
                .legend(Corner2D::RightTop)
                .with(
                    "ScalarAxis",
                    &ScalarAxis::new()
                        .with_range(Range1D::new(-top, top))
                        .with_zoom_lock(true),
                )
            })
            .collect();
        let mut errors = vec![Node::view(
            "TimeSeries",
            "Normal error |x − x_d| (mm)",
            path(&["error"]),
        )
        .legend(Corner2D::LeftTop)];
        errors.extend(self.runs.iter().map(|r| {
            Node::view(
                "TimeSeries",
                format!("Normal error (mm): {}", r.name),
                path(&["error", &r.name]),
            )
            .legend(Corner2D::LeftTop)
        }));
        middle.push(Node::tabs(errors));
        let n_middle = middle.len();
        let mut right: Vec<Node> = Vec::new();
        let accel: Vec<Node> = self
            .runs
            .iter()
            .filter(|r| r.accel)
            .map(|r| {
                Node::view(
                    "2D",
                    format!("Acceleration space (ẍ, s̈) now: {}", r.name),
                    path(&["accel", &r.name]),
                )
            })
            .collect();
        match accel.len() {
            0 => {}
            1 => right.extend(accel),
            _ => right.push(Node::tabs(accel)),
        }
        if self.runs.iter().any(|r| r.xdd) {
            right.push(
                Node::view(
                    "TimeSeries",
                    "Normal acceleration: Ũ', ẍ_c, ẍ_a",
                    path(&["xdd"]),
                )
                .legend(Corner2D::LeftBottom),
            );
        }
        right.push(Node::tabs(vec![
            Node::view("TextDocument", "Runs", path(&["summary"])),
            Node::view("TextLog", "How the runs ended", path(&["log"])),
            Node::view("TextDocument", "Scenario", path(&["scenario"])),
        ]));
        let mut right_shares = vec![1.0; right.len()];
        if let Some(last) = right_shares.last_mut() {
            *last = 0.7;
        }
        Node::horizontal(
            vec![
                Node::vertical(vec![top, phase], vec![3.0, 2.0]),
                Node::vertical(middle, vec![1.0; n_middle]),
                Node::vertical(right, right_shares),
            ],
            vec![1.15, 1.1, 1.0],
        )
    }

    /// Sends the buffered data and the blueprint, flushes and closes the file. Called once;
    /// later calls return `Ok`.
    pub fn finish(&mut self) -> Result<(), RecordError> {
        if self.run.is_some() {
            self.flush_run(None);
        }
        let Some(rec) = self.rec.take() else {
            return match self.error.take() {
                Some(e) => Err(e),
                None => Ok(()),
            };
        };
        let seed = self.name.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
            (h ^ b as u64).wrapping_mul(0x100_0000_01b3)
        });
        let r = blueprint::send(
            &rec,
            APP_ID,
            &format!("{}_blueprint", self.name),
            seed,
            &self.layout(),
            TIMELINE,
        );
        self.rec = Some(rec);
        self.check(r);
        if let Some(rec) = self.rec.take() {
            let r = rec.flush_with_timeout(std::time::Duration::from_secs(30));
            self.check(r);
            drop(rec);
        }
        // The footer, then the rename into place (or, after an error, nothing replaces the
        // previous recording).
        if let Err(e) = self.rrd.finish() {
            self.error.get_or_insert(e);
        }
        match self.error.take() {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }
}

impl Recorder for RerunRecorder {
    fn begin_scenario(&mut self, info: &ScenarioInfo) {
        let n = info.chain.dof();
        let plan = info.plan;
        let (s0, sf) = (
            plan.s.first().copied().unwrap_or(0.0),
            plan.s.last().copied().unwrap_or(1.0),
        );
        let sdot_max_plan = plan.x.iter().map(|x| x.max(0.0).sqrt()).fold(0.0, f64::max);
        let phase = PlotBox {
            x0: s0,
            x1: if sf > s0 { sf } else { s0 + 1.0 },
            y0: 0.0,
            y1: if sdot_max_plan > 0.0 {
                1.3 * sdot_max_plan
            } else {
                1.0
            },
            w: 1.6,
            h: 1.0,
        };
        let sdd_plan = plan
            .u_start
            .iter()
            .chain(&plan.u_end)
            .fold(0.0f64, |a, u| a.max(u.abs()));
        self.limits = info.chain.joints.iter().map(|j| j.effort).collect();
        // The top view spans the desired path and the base; its legend goes to the right.
        let z = info.geometry.start()[2];
        let desired: Vec<[f32; 2]> = info
            .path
            .polyline(720, z)
            .iter()
            .map(|p| [p[0] as f32, -p[1] as f32])
            .collect();
        let (mut lo, mut hi) = ([0.0f32; 2], [0.0f32; 2]);
        for p in &desired {
            for k in 0..2 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        let span = (hi[0] - lo[0]).max(hi[1] - lo[1]).max(1e-3);
        self.top_bounds = NO_BOUNDS;
        for p in &desired {
            grow(&mut self.top_bounds, p[0] as f64, p[1] as f64, 0.0);
        }
        // The base.
        grow(&mut self.top_bounds, 0.0, 0.0, 0.0);
        let visuals = LinkVisuals::load(info.urdf, Some(info.package_paths));
        self.scenario = Some(ScenarioData {
            prismatic: info
                .chain
                .joints
                .iter()
                .any(|j| j.kind == crate::model::JointKind::Prismatic),
            top_legend: [lo[0] + 0.1 * span, hi[1] + 0.2 * span],
            top_legend_step: 0.06 * span,
            n,
            joint_names: info.chain.joints.iter().map(|j| j.name.clone()).collect(),
            visuals,
            phase,
            sdd_scale: if sdd_plan > 0.0 { 1.5 * sdd_plan } else { 1.0 },
        });

        self.log_static(
            path(&["scenario"]),
            &TextDocument::from_markdown(format!(
                "# {}\n\n{}\n\nRobot `{}` ({} joints), URDF `{}`; pathtrack {}.\n\n```toml\n{}\n```\n",
                info.name,
                info.path.describe(),
                info.chain.name,
                n,
                info.urdf.file.display(),
                env!("CARGO_PKG_VERSION"),
                info.text
            )),
        );
        // Meshes that could not be loaded: a warning here and on stderr (the arm is drawn with
        // link lines instead).
        let warnings = self
            .scenario
            .as_ref()
            .map(|sc| sc.visuals.warnings.clone())
            .unwrap_or_default();
        for w in &warnings {
            eprintln!("warning: {w}");
            self.log_static(
                path(&["log", "visuals"]),
                &TextLog::new(w.clone()).with_level(rerun::TextLogLevel::WARN),
            );
        }
        if self
            .scenario
            .as_ref()
            .is_some_and(|sc| !sc.visuals.meshes.is_empty())
        {
            let desired3: Vec<[f32; 3]> = info
                .path
                .polyline(720, z)
                .iter()
                .map(|p| [p[0] as f32, p[1] as f32, p[2] as f32])
                .collect();
            self.log_static(
                path(&["arm3d", "desired_path"]),
                &LineStrips3D::new([desired3])
                    .with_colors([colour([0.55, 0.55, 0.55, 1.0])])
                    .with_radii([rerun::Radius::new_ui_points(2.0)]),
            );
        }
        // The desired path in the top view.
        self.log_static(
            path(&["top", "desired_path"]),
            &LineStrips2D::new([desired])
                .with_colors([colour([0.55, 0.55, 0.55, 1.0])])
                .with_radii([rerun::Radius::new_ui_points(2.5)])
                .with_draw_order(1.0),
        );
        // The phase plane: axes, the MVC (clipped to the box) and the plan.
        self.axes(path(&["phase", "axes"]), &phase, "s", "ṡ", false);
        let mvc: Vec<[f32; 2]> = plan
            .s
            .iter()
            .zip(&plan.mvc)
            .map(|(s, x)| {
                let v = if x.is_finite() {
                    x.max(0.0).sqrt()
                } else {
                    f64::INFINITY
                };
                phase.map(*s, v.min(phase.y1 * 1.06))
            })
            .collect();
        let nominal: Vec<[f32; 2]> = plan
            .s
            .iter()
            .zip(&plan.x)
            .map(|(s, x)| phase.map(*s, x.max(0.0).sqrt()))
            .collect();
        self.log_static(
            path(&["phase", "mvc"]),
            &LineStrips2D::new([mvc])
                .with_colors([colour([0.2, 0.2, 0.2, 1.0])])
                .with_radii([rerun::Radius::new_ui_points(1.5)])
                .with_draw_order(1.0),
        );
        self.log_static(
            path(&["phase", "plan"]),
            &LineStrips2D::new([nominal])
                .with_colors([colour([0.6, 0.6, 0.6, 1.0])])
                .with_radii([rerun::Radius::new_ui_points(2.5)])
                .with_draw_order(2.0),
        );
    }

    fn begin_run(&mut self, controller: &str, _kind: &str) {
        if self.run.is_some() {
            self.flush_run(None);
        }
        let Some(sc) = self.scenario.as_ref() else {
            return;
        };
        let n = sc.n;
        let index = self.runs.len();
        self.runs.push(RunInfo {
            name: controller.to_string(),
            accel: false,
            xdd: false,
            metrics: None,
        });
        self.buf.clear(n);
        // The run's copy of each loaded mesh, fixed to its link's entity.
        let meshes: Vec<(EntityPath, Transform3D, Asset3D)> = sc
            .visuals
            .meshes
            .iter()
            .enumerate()
            .map(|(k, m)| {
                let link = &sc.visuals.link_names[m.link];
                let t = m.origin.translation.vector;
                let q = m.origin.rotation;
                let origin = Transform3D::from_translation_rotation_scale(
                    [t.x as f32, t.y as f32, t.z as f32],
                    rerun::Quaternion::from_xyzw([q.i as f32, q.j as f32, q.k as f32, q.w as f32]),
                    [m.scale[0] as f32, m.scale[1] as f32, m.scale[2] as f32],
                );
                let asset = Asset3D::from_file_contents(
                    m.contents.as_ref().clone(),
                    Some(if m.media_type == "model/obj" {
                        rerun::components::MediaType::obj()
                    } else {
                        rerun::components::MediaType::stl()
                    }),
                )
                .with_albedo_factor(colour(m.rgba).0);
                (
                    path(&["arm3d", controller, link, &format!("mesh{k}")]),
                    origin,
                    asset,
                )
            })
            .collect();
        for (p, origin, asset) in meshes {
            self.log_static(p.clone(), &origin);
            self.log_static(p, &asset);
        }
        self.run = Some(Run {
            index,
            name: controller.to_string(),
            colour: controller_colour(index),
            next_frame_t: 0.0,
            accel: None,
            last_t_ns: 0,
        });
    }

    fn wants_steps(&self) -> bool {
        true
    }

    fn step(&mut self, r: &StepRecord) {
        let (Some(run), Some(sc)) = (self.run.as_mut(), self.scenario.as_ref()) else {
            return;
        };
        let n = sc.n.min(r.tau_applied.len());
        let t = nanos(r.t) as i64;
        run.last_t_ns = t;
        let b = &mut self.buf;
        b.t.push(t);
        b.applied.extend_from_slice(&r.tau_applied[..n]);
        b.commanded.extend_from_slice(&r.tau_cmd[..n]);
        b.error.push(r.normal_error);
        for (j, (st, sv)) in b.saturated.iter_mut().enumerate().take(n) {
            if r.saturated.get(j).copied().unwrap_or(false) {
                // The marker sits just outside the limit line it is at.
                st.push(t);
                let limit = r.limits.get(j).copied().unwrap_or(1.0);
                sv.push(r.tau_applied[j].signum() * limit * SATURATION_MARK);
            }
        }
        let i = r.internals;
        if i.u_prime[0].is_finite() && i.u_prime[1].is_finite() {
            b.u_t.push(t);
            b.u_prime.extend_from_slice(&i.u_prime);
        }
        if i.xdd_c[0].is_finite() {
            b.xc_t.push(t);
            b.xdd_c.push(i.xdd_c[0]);
        }
        if i.xdd_a[0].is_finite() {
            b.xa_t.push(t);
            b.xdd_a.push(i.xdd_a[0]);
            if i.projected {
                b.projected.0.push(t);
                b.projected.1.push(i.xdd_a[0]);
            }
        }
        b.tip.push([r.tip[0] as f32, -r.tip[1] as f32]);
        if i.s.is_finite() && i.sdot.is_finite() {
            b.trace.push(sc.phase.map(i.s, i.sdot));
        }
        if r.t + 1e-9 < run.next_frame_t {
            return;
        }
        while run.next_frame_t <= r.t + 1e-9 {
            run.next_frame_t += FRAME_PERIOD;
        }
        self.draw_frame(r, t);
    }

    fn end_run(&mut self, metrics: &Metrics) {
        self.flush_run(Some(metrics));
    }

    fn end_scenario(&mut self, _result: &ScenarioResult) {
        if self.run.is_some() {
            self.flush_run(None);
        }
    }

    fn interrupted(&mut self, signal: &str) {
        let text = format!(
            "interrupted by {signal}: the recording holds the runs so far ({}); the last one ended early",
            self.runs.len()
        );
        self.log_static(path(&["interrupted"]), &TextDocument::new(text));
    }
}

impl RerunRecorder {
    /// The decimated pictures: arm and tip (top view), the phase-plane point and the
    /// acceleration space.
    fn draw_frame(&mut self, r: &StepRecord, t: i64) {
        let (Some(run), Some(sc)) = (self.run.as_mut(), self.scenario.as_ref()) else {
            return;
        };
        let c = run.name.clone();
        let c_rgba = run.colour;
        let col = colour(c_rgba);
        let phase_pt = sc.phase.map(r.internals.s, r.internals.sdot);
        let phase_ok = r.internals.s.is_finite() && r.internals.sdot.is_finite();
        // Top view.
        let mut shapes = std::mem::take(&mut self.buf.shapes);
        sc.visuals.top_view(r.link_poses, &mut shapes);
        let mut bars = Vec::new();
        let mut bar_radii = Vec::new();
        let mut bar_colours = Vec::new();
        let mut discs = Vec::new();
        let mut disc_radii = Vec::new();
        let mut disc_colours = Vec::new();
        for (shape, rgba) in &shapes {
            match *shape {
                TopShape::Bar { a, b, radius } => {
                    bars.push(vec![
                        [a[0] as f32, -a[1] as f32],
                        [b[0] as f32, -b[1] as f32],
                    ]);
                    bar_radii.push(radius as f32);
                    bar_colours.push(colour(*rgba));
                }
                TopShape::Disc { center, radius } => {
                    discs.push([center[0] as f32, -center[1] as f32]);
                    disc_radii.push(radius as f32);
                    disc_colours.push(colour(*rgba));
                }
            }
        }
        self.buf.shapes = shapes;
        // Link lines and mesh outlines.
        let mut lines = std::mem::take(&mut self.buf.lines);
        sc.visuals.link_lines(r.link_poses, &mut lines);
        let mut outlines = std::mem::take(&mut self.buf.outlines);
        sc.visuals.mesh_outlines(r.link_poses, &mut outlines);
        let view = |p: [f64; 3]| [p[0] as f32, -p[1] as f32];
        let link_strips: Vec<Vec<[f32; 2]>> = lines
            .iter()
            .filter(|[a, b]| (a[0] - b[0]).hypot(a[1] - b[1]) > 1e-9)
            .map(|[a, b]| vec![view(*a), view(*b)])
            .collect();
        let joint_points: Vec<[f32; 2]> = lines.iter().map(|[_, b]| view(*b)).collect();
        let lines3: Vec<Vec<[f32; 3]>> = lines
            .iter()
            .map(|[a, b]| {
                vec![
                    [a[0] as f32, a[1] as f32, a[2] as f32],
                    [b[0] as f32, b[1] as f32, b[2] as f32],
                ]
            })
            .collect();
        let outline_strips: Vec<Vec<[f32; 2]>> = outlines
            .iter()
            .map(|(pts, _)| pts.iter().map(|p| [p[0] as f32, -p[1] as f32]).collect())
            .collect();
        let outline_colours: Vec<Color> = outlines.iter().map(|(_, c)| colour(*c)).collect();
        // What is drawn frames the view.
        let tb = &mut self.top_bounds;
        for (s, r) in bars.iter().zip(&bar_radii) {
            for p in s {
                grow(tb, p[0] as f64, p[1] as f64, *r as f64);
            }
        }
        for (p, r) in discs.iter().zip(&disc_radii) {
            grow(tb, p[0] as f64, p[1] as f64, *r as f64);
        }
        for p in joint_points.iter().chain(link_strips.iter().flatten()) {
            grow(tb, p[0] as f64, p[1] as f64, 0.0);
        }
        for p in outline_strips.iter().flatten() {
            grow(tb, p[0] as f64, p[1] as f64, 0.0);
        }
        grow(tb, r.tip[0], -r.tip[1], 0.0);
        // The 3-D view's link transforms (links that carry a mesh).
        let arm3d = !sc.visuals.meshes.is_empty();
        let mut transforms: Vec<(EntityPath, Transform3D)> = Vec::new();
        if arm3d {
            let mut done = vec![false; sc.visuals.link_names.len()];
            for m in &sc.visuals.meshes {
                let (Some(&(p, q)), false) = (r.link_poses.get(m.link), done[m.link]) else {
                    continue;
                };
                done[m.link] = true;
                transforms.push((
                    path(&["arm3d", &c, &sc.visuals.link_names[m.link]]),
                    Transform3D::from_translation_rotation(
                        [p[0] as f32, p[1] as f32, p[2] as f32],
                        rerun::Quaternion::from_xyzw([
                            q[0] as f32,
                            q[1] as f32,
                            q[2] as f32,
                            q[3] as f32,
                        ]),
                    ),
                ));
            }
        }
        self.buf.lines = lines;
        self.buf.outlines = outlines;
        // The acceleration picture, for controllers that report Ũ'.
        let i = *r.internals;
        let accel = if i.u_prime[0].is_finite() && i.u_prime[1].is_finite() {
            let sdd_scale = sc.sdd_scale;
            let b = *run.accel.get_or_insert_with(|| {
                let xs = 1.5
                    * [i.u_prime[0], i.u_prime[1], i.xdd_c[0]]
                        .iter()
                        .filter(|v| v.is_finite())
                        .fold(0.0f64, |a, v| a.max(v.abs()))
                        .max(1e-9);
                PlotBox {
                    x0: -xs,
                    x1: xs,
                    y0: -sdd_scale,
                    y1: sdd_scale,
                    w: 1.4,
                    h: 1.0,
                }
            });
            Some(b)
        } else {
            None
        };
        let new_accel = accel.is_some() && !self.runs.get(run.index).is_some_and(|x| x.accel);
        if let Some(info) = self.runs.get_mut(run.index) {
            info.accel |= accel.is_some();
        }

        if !bars.is_empty() {
            self.log_at(
                t,
                path(&["top", &c, "arm"]),
                &LineStrips2D::new(bars)
                    .with_radii(bar_radii)
                    .with_colors(bar_colours)
                    .with_draw_order(3.0),
            );
        }
        if !link_strips.is_empty() {
            self.log_at(
                t,
                path(&["top", &c, "arm", "links"]),
                &LineStrips2D::new(link_strips)
                    .with_radii([rerun::Radius::new_ui_points(4.0)])
                    .with_colors([colour([0.35, 0.35, 0.4, 1.0])])
                    .with_draw_order(3.0),
            );
            self.log_at(
                t,
                path(&["top", &c, "arm", "joints"]),
                &Points2D::new(joint_points)
                    .with_radii([rerun::Radius::new_ui_points(5.0)])
                    .with_colors([colour([0.2, 0.2, 0.25, 1.0])])
                    .with_draw_order(3.5),
            );
        }
        if !outline_strips.is_empty() {
            self.log_at(
                t,
                path(&["top", &c, "arm", "meshes"]),
                &LineStrips2D::new(outline_strips)
                    .with_radii([rerun::Radius::new_ui_points(1.5)])
                    .with_colors(outline_colours)
                    .with_draw_order(2.5),
            );
        }
        for (p, tf) in transforms {
            self.log_at(t, p, &tf);
        }
        if arm3d {
            if !lines3.is_empty() {
                self.log_at(
                    t,
                    path(&["arm3d", &c, "links"]),
                    &LineStrips3D::new(lines3)
                        .with_radii([rerun::Radius::new_ui_points(3.0)])
                        .with_colors([colour([0.35, 0.35, 0.4, 1.0])]),
                );
            }
            self.log_at(
                t,
                path(&["arm3d", &c, "tip"]),
                &Points3D::new([[r.tip[0] as f32, r.tip[1] as f32, r.tip[2] as f32]])
                    .with_radii([rerun::Radius::new_ui_points(5.0)])
                    .with_colors([col]),
            );
        }
        if !discs.is_empty() {
            self.log_at(
                t,
                path(&["top", &c, "arm", "discs"]),
                &Points2D::new(discs)
                    .with_radii(disc_radii)
                    .with_colors(disc_colours)
                    .with_draw_order(3.5),
            );
        }
        self.log_at(
            t,
            path(&["top", &c, "tip"]),
            &Points2D::new([[r.tip[0] as f32, -r.tip[1] as f32]])
                .with_radii([rerun::Radius::new_ui_points(5.0)])
                .with_colors([col])
                .with_draw_order(5.0),
        );
        if phase_ok {
            self.log_at(
                t,
                path(&["phase", &c, "now"]),
                &Points2D::new([phase_pt])
                    .with_radii([rerun::Radius::new_ui_points(5.0)])
                    .with_colors([col])
                    .with_draw_order(5.0),
            );
        }
        if let Some(b) = accel {
            if new_accel {
                self.axes(path(&["accel", &c, "axes"]), &b, "ẍ", "s̈", true);
            }
            self.draw_accel(&c, c_rgba, &b, &i, t);
        }
    }

    /// Method §4 (Fig. 5) at one step: Ũ' on the ẍ axis, `[s̈_min, s̈_max]` at ẍ_a, the
    /// wanted and realised accelerations.
    fn draw_accel(
        &mut self,
        c: &str,
        c_rgba: [f32; 4],
        b: &PlotBox,
        i: &crate::control::Internals,
        t: i64,
    ) {
        let blue = colour([0.2, 0.45, 0.85, 0.75]);
        let red = colour([0.84, 0.15, 0.16, 1.0]);
        let green = colour(c_rgba);
        self.log_at(
            t,
            path(&["accel", c, "u_prime"]),
            &LineStrips2D::new([vec![b.map(i.u_prime[0], 0.0), b.map(i.u_prime[1], 0.0)]])
                .with_colors([blue])
                .with_radii([rerun::Radius::new_ui_points(6.0)])
                .with_labels(["Ũ'"])
                .with_draw_order(2.0),
        );
        let xa = i.xdd_a[0];
        let readout = format!(
            "Ũ' = [{}, {}]   ẍ_c = {}   ẍ_a = {}{}\n[s̈_min, s̈_max] = [{}, {}]   s̈_c = {}   s̈_a = {}",
            label(i.u_prime[0]),
            label(i.u_prime[1]),
            label(i.xdd_c[0]),
            label(xa),
            if i.projected { " (projected)" } else { "" },
            label(i.sdd_min),
            label(i.sdd_max),
            label(i.sdd_c),
            label(i.sdd_a),
        );
        self.log_at(
            t,
            path(&["accel", c, "readout"]),
            &Points2D::new([[0.5 * b.w as f32, -(b.h as f32) - 0.14]])
                .with_labels([readout])
                .with_radii([rerun::Radius::new_ui_points(0.5)])
                .with_colors([colour([0.3, 0.3, 0.35, 1.0])])
                .with_show_labels(true),
        );
        if xa.is_finite() && i.sdd_min.is_finite() && i.sdd_max.is_finite() {
            let (lo, hi) = if i.sdd_min <= i.sdd_max {
                (i.sdd_min, i.sdd_max)
            } else {
                (i.sdd_max, i.sdd_max)
            };
            self.log_at(
                t,
                path(&["accel", c, "sdd_interval"]),
                &LineStrips2D::new([vec![b.map(xa, lo), b.map(xa, hi)]])
                    .with_colors([colour(lighter(c_rgba, 0.35))])
                    .with_radii([rerun::Radius::new_ui_points(3.0)])
                    .with_labels(["s̈ range at ẍ_a"])
                    .with_draw_order(2.5),
            );
        }
        if i.xdd_c[0].is_finite() && i.sdd_c.is_finite() {
            self.log_at(
                t,
                path(&["accel", c, "wanted"]),
                &Points2D::new([b.map(i.xdd_c[0], i.sdd_c)])
                    .with_radii([rerun::Radius::new_ui_points(5.0)])
                    .with_colors([red])
                    .with_labels(["ẍ_c"])
                    .with_draw_order(4.0),
            );
        }
        if xa.is_finite() && i.sdd_a.is_finite() {
            self.log_at(
                t,
                path(&["accel", c, "realised"]),
                &Points2D::new([b.map(xa, i.sdd_a)])
                    .with_radii([rerun::Radius::new_ui_points(5.0)])
                    .with_colors([green])
                    .with_labels(["ẍ_a"])
                    .with_draw_order(4.5),
            );
            // The projection, ẍ_c → ẍ_a (empty when ẍ_c was feasible).
            let (from, to) = (b.map(i.xdd_c[0], i.sdd_c), b.map(xa, i.sdd_a));
            let arrows = if i.projected && i.xdd_c[0].is_finite() && i.sdd_c.is_finite() {
                Arrows2D::from_vectors([[to[0] - from[0], to[1] - from[1]]])
                    .with_origins([from])
                    .with_colors([red])
                    .with_radii([rerun::Radius::new_ui_points(1.0)])
            } else {
                Arrows2D::from_vectors(Vec::<[f32; 2]>::new())
            };
            self.log_at(t, path(&["accel", c, "projection"]), &arrows);
        }
    }
}

impl Drop for RerunRecorder {
    /// A safety net: the normal path calls [`RerunRecorder::finish`].
    fn drop(&mut self) {
        if self.rec.is_some() {
            let _ = self.finish();
        }
    }
}

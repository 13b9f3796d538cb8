//! The drawn scene: the scenario's static pictures (the desired path in the top and 3-D views,
//! the phase plane's axes, velocity curve and plan), each run's meshes, the decimated frames
//! (the arm, the tip, the phase-plane point, the acceleration space of method §4) and the
//! legends.

use rerun::{
    Arrows2D, Asset3D, Color, EntityPath, LineStrips2D, LineStrips3D, Points2D, Points3D, TextLog,
    Transform3D,
};

use super::plot::{colour, grow, label, legend, lighter, PlotBox};
use super::stream::path;
use super::{RerunRecorder, RunInfo};
use crate::control::Internals;
use crate::record::visuals::{LinkVisuals, TopShape};
use crate::record::{controller_colour, ScenarioInfo, StepRecord};

/// The buffers of a frame's drawing (reused from frame to frame).
#[derive(Default)]
pub(super) struct FrameBuffers {
    shapes: Vec<(TopShape, [f32; 4])>,
    lines: Vec<[[f64; 3]; 2]>,
    outlines: Vec<(Vec<[f64; 2]>, [f32; 4])>,
}

impl RerunRecorder {
    /// The scenario's static pictures: warnings of meshes that could not be loaded, the desired
    /// path (`desired`, in top-view units; in 3-D at height `z` where meshes are drawn) and the
    /// phase plane in `phase`.
    pub(super) fn draw_scenario(
        &mut self,
        info: &ScenarioInfo,
        desired: Vec<[f32; 2]>,
        z: f64,
        phase: PlotBox,
    ) {
        let plan = info.plan;
        // Meshes that could not be loaded: a warning here and on stderr (the arm is drawn with
        // link lines instead).
        let warnings = self
            .scenario
            .as_ref()
            .map(|sc| sc.visuals.warnings.clone())
            .unwrap_or_default();
        for w in &warnings {
            eprintln!("warning: {w}");
            self.stream.log_static(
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
            self.stream.log_static(
                path(&["arm3d", "desired_path"]),
                &LineStrips3D::new([desired3])
                    .with_colors([colour([0.55, 0.55, 0.55, 1.0])])
                    .with_radii([rerun::Radius::new_ui_points(2.0)]),
            );
        }
        // The desired path in the top view.
        self.stream.log_static(
            path(&["top", "desired_path"]),
            &LineStrips2D::new([desired])
                .with_colors([colour([0.55, 0.55, 0.55, 1.0])])
                .with_radii([rerun::Radius::new_ui_points(2.5)])
                .with_draw_order(1.0),
        );
        // The phase plane: axes, the MVC (clipped to the box) and the plan.
        phase.axes(&mut self.stream, path(&["phase", "axes"]), "s", "ṡ", false);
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
        self.stream.log_static(
            path(&["phase", "mvc"]),
            &LineStrips2D::new([mvc])
                .with_colors([colour([0.2, 0.2, 0.2, 1.0])])
                .with_radii([rerun::Radius::new_ui_points(1.5)])
                .with_draw_order(1.0),
        );
        self.stream.log_static(
            path(&["phase", "plan"]),
            &LineStrips2D::new([nominal])
                .with_colors([colour([0.6, 0.6, 0.6, 1.0])])
                .with_radii([rerun::Radius::new_ui_points(2.5)])
                .with_draw_order(2.0),
        );
    }

    /// The run's copy of each loaded mesh, fixed to its link's entity.
    pub(super) fn log_meshes(&mut self, controller: &str) {
        let Some(sc) = self.scenario.as_ref() else {
            return;
        };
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
            self.stream.log_static(p.clone(), &origin);
            self.stream.log_static(p, &asset);
        }
    }

    /// The legends of the top view and the phase plane: a dot and a name per curve.
    pub(super) fn log_legends(&mut self) {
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
        self.stream.log_static(path(&["top", "legend"]), &top);
        self.stream.log_static(path(&["phase", "legend"]), &phase);
    }

    /// The decimated pictures: arm and tip (top view), the phase-plane point and the
    /// acceleration space.
    pub(super) fn draw_frame(&mut self, r: &StepRecord, t: i64) {
        let (Some(run), Some(sc)) = (self.run.as_mut(), self.scenario.as_ref()) else {
            return;
        };
        let c = run.name.clone();
        let c_rgba = run.colour;
        let col = colour(c_rgba);
        let phase_pt = sc.phase.map(r.internals.s, r.internals.sdot);
        let phase_ok = r.internals.s.is_finite() && r.internals.sdot.is_finite();
        let top = TopFrame::new(&sc.visuals, &mut self.frame, r.link_poses);
        top.frame_view(&mut self.top_bounds, r.tip);
        // The 3-D view's link transforms (links that carry a mesh).
        let arm3d = !sc.visuals.meshes.is_empty();
        let transforms = if arm3d {
            arm3d_transforms(&sc.visuals, &c, r.link_poses)
        } else {
            Vec::new()
        };
        // The acceleration picture, for controllers that report Ũ'.
        let i = *r.internals;
        let accel = accel_box(&mut run.accel, sc.sdd_scale, &i);
        let new_accel = accel.is_some() && !self.runs.get(run.index).is_some_and(|x| x.accel);
        if let Some(info) = self.runs.get_mut(run.index) {
            info.accel |= accel.is_some();
        }

        self.log_arm(t, &c, col, top, transforms, arm3d, r.tip);
        if r.tip_yaw.is_finite() {
            // The tool's x axis (a path with a yaw, n = 4): 40 mm arrows from the tip, in the
            // top view (y drawn downwards) and in 3-D.
            let (s, co) = (r.tip_yaw.sin() as f32, r.tip_yaw.cos() as f32);
            let tip = r.tip.map(|v| v as f32);
            self.stream.log_at(
                t,
                path(&["top", &c, "tool"]),
                &Arrows2D::from_vectors([[0.04 * co, -0.04 * s]])
                    .with_origins([[tip[0], -tip[1]]])
                    .with_colors([col])
                    .with_draw_order(5.2),
            );
            if arm3d {
                self.stream.log_at(
                    t,
                    path(&["arm3d", &c, "tool"]),
                    &rerun::Arrows3D::from_vectors([[0.04 * co, 0.04 * s, 0.0]])
                        .with_origins([tip])
                        .with_colors([col]),
                );
            }
        }
        if let Some((chain, data)) = self.believed.as_mut() {
            crate::model::kinematics::forward_kinematics(chain, data, r.q);
            let p = data.tip;
            self.stream.log_at(
                t,
                path(&["top", &c, "believed_tip"]),
                &Points2D::new([[p.x as f32, -p.y as f32]])
                    .with_radii([rerun::Radius::new_ui_points(3.0)])
                    .with_colors([colour([0.1, 0.1, 0.1, 1.0])])
                    .with_labels(["believed"])
                    .with_draw_order(5.5),
            );
        }
        if phase_ok {
            self.stream.log_at(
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
                b.axes(
                    &mut self.stream,
                    path(&["accel", &c, "axes"]),
                    "ẍ",
                    "s̈",
                    true,
                );
            }
            self.draw_accel(&c, c_rgba, &b, &i, t);
        }
    }

    /// A frame's arm: the top view's shapes, link lines, joints and mesh outlines, the 3-D
    /// view's link transforms, lines and tip, and the tip in the top view.
    #[allow(clippy::too_many_arguments)]
    fn log_arm(
        &mut self,
        t: i64,
        c: &str,
        col: Color,
        top: TopFrame,
        transforms: Vec<(EntityPath, Transform3D)>,
        arm3d: bool,
        tip: [f64; 3],
    ) {
        let TopFrame {
            bars,
            bar_radii,
            bar_colours,
            discs,
            disc_radii,
            disc_colours,
            link_strips,
            joint_points,
            lines3,
            outline_strips,
            outline_colours,
        } = top;
        if !bars.is_empty() {
            self.stream.log_at(
                t,
                path(&["top", c, "arm"]),
                &LineStrips2D::new(bars)
                    .with_radii(bar_radii)
                    .with_colors(bar_colours)
                    .with_draw_order(3.0),
            );
        }
        if !link_strips.is_empty() {
            self.stream.log_at(
                t,
                path(&["top", c, "arm", "links"]),
                &LineStrips2D::new(link_strips)
                    .with_radii([rerun::Radius::new_ui_points(4.0)])
                    .with_colors([colour([0.35, 0.35, 0.4, 1.0])])
                    .with_draw_order(3.0),
            );
            self.stream.log_at(
                t,
                path(&["top", c, "arm", "joints"]),
                &Points2D::new(joint_points)
                    .with_radii([rerun::Radius::new_ui_points(5.0)])
                    .with_colors([colour([0.2, 0.2, 0.25, 1.0])])
                    .with_draw_order(3.5),
            );
        }
        if !outline_strips.is_empty() {
            self.stream.log_at(
                t,
                path(&["top", c, "arm", "meshes"]),
                &LineStrips2D::new(outline_strips)
                    .with_radii([rerun::Radius::new_ui_points(1.5)])
                    .with_colors(outline_colours)
                    .with_draw_order(2.5),
            );
        }
        for (p, tf) in transforms {
            self.stream.log_at(t, p, &tf);
        }
        if arm3d {
            if !lines3.is_empty() {
                self.stream.log_at(
                    t,
                    path(&["arm3d", c, "links"]),
                    &LineStrips3D::new(lines3)
                        .with_radii([rerun::Radius::new_ui_points(3.0)])
                        .with_colors([colour([0.35, 0.35, 0.4, 1.0])]),
                );
            }
            self.stream.log_at(
                t,
                path(&["arm3d", c, "tip"]),
                &Points3D::new([[tip[0] as f32, tip[1] as f32, tip[2] as f32]])
                    .with_radii([rerun::Radius::new_ui_points(5.0)])
                    .with_colors([col]),
            );
        }
        if !discs.is_empty() {
            self.stream.log_at(
                t,
                path(&["top", c, "arm", "discs"]),
                &Points2D::new(discs)
                    .with_radii(disc_radii)
                    .with_colors(disc_colours)
                    .with_draw_order(3.5),
            );
        }
        self.stream.log_at(
            t,
            path(&["top", c, "tip"]),
            &Points2D::new([[tip[0] as f32, -tip[1] as f32]])
                .with_radii([rerun::Radius::new_ui_points(5.0)])
                .with_colors([col])
                .with_draw_order(5.0),
        );
    }

    /// Method §4 (Fig. 5) at one step: Ũ' on the ẍ axis, `[s̈_min, s̈_max]` at ẍ_a, the
    /// wanted and realised accelerations.
    fn draw_accel(&mut self, c: &str, c_rgba: [f32; 4], b: &PlotBox, i: &Internals, t: i64) {
        let blue = colour([0.2, 0.45, 0.85, 0.75]);
        let red = colour([0.84, 0.15, 0.16, 1.0]);
        let green = colour(c_rgba);
        self.stream.log_at(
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
        self.stream.log_at(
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
            self.stream.log_at(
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
            self.stream.log_at(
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
            self.stream.log_at(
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
            self.stream
                .log_at(t, path(&["accel", c, "projection"]), &arrows);
        }
    }
}

/// A frame's arm as drawn from the link poses, in the top view's units (y down): the links'
/// shapes (bars and discs), the link lines and joints, the mesh outlines; and the 3-D view's
/// link lines.
struct TopFrame {
    bars: Vec<Vec<[f32; 2]>>,
    bar_radii: Vec<f32>,
    bar_colours: Vec<Color>,
    discs: Vec<[f32; 2]>,
    disc_radii: Vec<f32>,
    disc_colours: Vec<Color>,
    link_strips: Vec<Vec<[f32; 2]>>,
    joint_points: Vec<[f32; 2]>,
    lines3: Vec<Vec<[f32; 3]>>,
    outline_strips: Vec<Vec<[f32; 2]>>,
    outline_colours: Vec<Color>,
}

impl TopFrame {
    /// The arm at `poses` (the shape, line and outline buffers reused from frame to frame).
    fn new(
        visuals: &LinkVisuals,
        frame: &mut FrameBuffers,
        poses: &[([f64; 3], [f64; 4])],
    ) -> Self {
        let mut shapes = std::mem::take(&mut frame.shapes);
        visuals.top_view(poses, &mut shapes);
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
        frame.shapes = shapes;
        // Link lines and mesh outlines.
        let mut lines = std::mem::take(&mut frame.lines);
        visuals.link_lines(poses, &mut lines);
        let mut outlines = std::mem::take(&mut frame.outlines);
        visuals.mesh_outlines(poses, &mut outlines);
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
        frame.lines = lines;
        frame.outlines = outlines;
        TopFrame {
            bars,
            bar_radii,
            bar_colours,
            discs,
            disc_radii,
            disc_colours,
            link_strips,
            joint_points,
            lines3,
            outline_strips,
            outline_colours,
        }
    }

    /// Grows the top view's bounds `tb` by what is drawn and the tip: what is drawn frames
    /// the view.
    fn frame_view(&self, tb: &mut [f64; 4], tip: [f64; 3]) {
        for (s, r) in self.bars.iter().zip(&self.bar_radii) {
            for p in s {
                grow(tb, p[0] as f64, p[1] as f64, *r as f64);
            }
        }
        for (p, r) in self.discs.iter().zip(&self.disc_radii) {
            grow(tb, p[0] as f64, p[1] as f64, *r as f64);
        }
        for p in self
            .joint_points
            .iter()
            .chain(self.link_strips.iter().flatten())
        {
            grow(tb, p[0] as f64, p[1] as f64, 0.0);
        }
        for p in self.outline_strips.iter().flatten() {
            grow(tb, p[0] as f64, p[1] as f64, 0.0);
        }
        grow(tb, tip[0], -tip[1], 0.0);
    }
}

/// The 3-D view's transform of each link that carries a mesh (once per link), under
/// `arm3d/<controller>/<link>`.
fn arm3d_transforms(
    visuals: &LinkVisuals,
    c: &str,
    poses: &[([f64; 3], [f64; 4])],
) -> Vec<(EntityPath, Transform3D)> {
    let mut transforms = Vec::new();
    let mut done = vec![false; visuals.link_names.len()];
    for m in &visuals.meshes {
        let (Some(&(p, q)), false) = (poses.get(m.link), done[m.link]) else {
            continue;
        };
        done[m.link] = true;
        transforms.push((
            path(&["arm3d", c, &visuals.link_names[m.link]]),
            Transform3D::from_translation_rotation(
                [p[0] as f32, p[1] as f32, p[2] as f32],
                rerun::Quaternion::from_xyzw([q[0] as f32, q[1] as f32, q[2] as f32, q[3] as f32]),
            ),
        ));
    }
    transforms
}

/// The acceleration picture's box when the controller reports a finite Ũ' (set at the first
/// such step, `accel`, from Ũ', ẍ_c and the plan's s̈ scale), or `None`.
fn accel_box(accel: &mut Option<PlotBox>, sdd_scale: f64, i: &Internals) -> Option<PlotBox> {
    if !(i.u_prime[0].is_finite() && i.u_prime[1].is_finite()) {
        return None;
    }
    Some(*accel.get_or_insert_with(|| {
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
    }))
}

//! The report's recorder: each run's series as the loop reports them (time, normal error, tip,
//! applied torques and their saturation, the phase-plane trace), the scenario's desired path,
//! plan and velocity curve, and the arm at the start, kept for the figures of
//! [`super::HtmlReport`].

use crate::record::visuals::{LinkVisuals, TopShape};
use crate::sim::{Metrics, Recorder, ScenarioInfo, ScenarioResult, StepRecord};

/// The arm at the start seen from above: filled outlines (world xy, m) and link lines, with
/// their RGBA colours (the recording's top view draws the same shapes).
#[derive(Debug, Clone, Default)]
pub(crate) struct ArmPicture {
    pub(crate) areas: Vec<(Vec<[f64; 2]>, [f32; 4])>,
    pub(crate) lines: Vec<[[f64; 2]; 2]>,
}

/// One controller run, one entry per control period.
#[derive(Debug, Clone, Default)]
pub(crate) struct RunSeries {
    pub(crate) controller: String,
    /// Simulated time, s.
    pub(crate) t: Vec<f64>,
    /// Plant-side distance of the tip from the path, m.
    pub(crate) error: Vec<f64>,
    /// Plant tip, world xy, m.
    pub(crate) tip: Vec<[f64; 2]>,
    /// Applied torques, `n` per period, N·m (N prismatic).
    pub(crate) tau: Vec<f64>,
    /// Whether any joint's applied torque was at its limit.
    pub(crate) saturated: Vec<bool>,
    /// The controller's `(s, ṡ)` where it reports them.
    pub(crate) phase: Vec<[f64; 2]>,
    /// The run's metrics (set when it ends).
    pub(crate) metrics: Option<Metrics>,
}

/// What the report draws of one scenario.
#[derive(Debug, Clone, Default)]
pub(crate) struct ScenarioSeries {
    pub(crate) name: String,
    /// The desired path in the top view, world xy, m.
    pub(crate) desired: Vec<[f64; 2]>,
    pub(crate) joint_names: Vec<String>,
    pub(crate) prismatic: Vec<bool>,
    /// Effort limits, N·m (N prismatic).
    pub(crate) limits: Vec<f64>,
    /// The plan's nodes: `(s, ṡ_n, ṡ_max)` (ṡ_max infinite where the velocity curve is
    /// unbounded).
    pub(crate) plan: Vec<(f64, f64, f64)>,
    /// The arm at the start of the first run.
    pub(crate) arm: Option<ArmPicture>,
    pub(crate) runs: Vec<RunSeries>,
    pub(crate) result: Option<ScenarioResult>,
}

/// Collects a scenario's runs for the HTML report ([`crate::sim::Recorder`]).
#[derive(Default)]
pub(crate) struct ReportRecorder {
    current: Option<ScenarioSeries>,
    visuals: Option<LinkVisuals>,
    shapes: Vec<(TopShape, [f32; 4])>,
    outlines: Vec<(Vec<[f64; 2]>, [f32; 4])>,
    lines: Vec<[[f64; 3]; 2]>,
}

impl ReportRecorder {
    pub(crate) fn new() -> Self {
        Self::default()
    }

    /// The scenario recorded since the last [`Recorder::begin_scenario`], if any.
    pub(crate) fn take(&mut self) -> Option<ScenarioSeries> {
        self.visuals = None;
        self.current.take()
    }

    fn run(&mut self) -> Option<&mut RunSeries> {
        self.current.as_mut().and_then(|s| s.runs.last_mut())
    }
}

/// A disc as a polygon of 24 sides.
fn disc(center: [f64; 2], radius: f64) -> Vec<[f64; 2]> {
    (0..24)
        .map(|k| {
            let a = k as f64 * std::f64::consts::TAU / 24.0;
            [center[0] + radius * a.cos(), center[1] + radius * a.sin()]
        })
        .collect()
}

/// A bar from `a` to `b` of half-width `r` as a polygon with round ends.
fn bar(a: [f64; 2], b: [f64; 2], r: f64) -> Vec<[f64; 2]> {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let len = dx.hypot(dy);
    if len < 1e-12 {
        return disc(a, r);
    }
    let heading = dy.atan2(dx);
    let mut out = Vec::with_capacity(26);
    // Half circle around b from the right side to the left, then around a.
    for (c, start) in [
        (b, heading - std::f64::consts::FRAC_PI_2),
        (a, heading + std::f64::consts::FRAC_PI_2),
    ] {
        for k in 0..=12 {
            let t = start + k as f64 * std::f64::consts::PI / 12.0;
            out.push([c[0] + r * t.cos(), c[1] + r * t.sin()]);
        }
    }
    out
}

impl Recorder for ReportRecorder {
    fn begin_scenario(&mut self, info: &ScenarioInfo) {
        let plan = info.plan;
        let z = info.geometry.start()[2];
        self.visuals = Some(LinkVisuals::load(info.urdf, Some(info.package_paths)));
        self.current = Some(ScenarioSeries {
            name: info.name.to_string(),
            desired: info
                .path
                .polyline(720, z)
                .iter()
                .map(|p| [p[0], p[1]])
                .collect(),
            joint_names: info.chain.joints.iter().map(|j| j.name.clone()).collect(),
            prismatic: info
                .chain
                .joints
                .iter()
                .map(|j| j.kind == crate::model::JointKind::Prismatic)
                .collect(),
            limits: info.chain.joints.iter().map(|j| j.effort).collect(),
            plan: plan
                .s
                .iter()
                .zip(&plan.x)
                .zip(&plan.mvc)
                .map(|((s, x), m)| {
                    let mvc = if m.is_finite() {
                        m.max(0.0).sqrt()
                    } else {
                        f64::INFINITY
                    };
                    (*s, x.max(0.0).sqrt(), mvc)
                })
                .collect(),
            arm: None,
            runs: Vec::new(),
            result: None,
        });
    }

    fn end_scenario(&mut self, result: &ScenarioResult) {
        if let Some(s) = self.current.as_mut() {
            s.result = Some(result.clone());
        }
    }

    fn begin_run(&mut self, controller: &str, _kind: &str) {
        if let Some(s) = self.current.as_mut() {
            s.runs.push(RunSeries {
                controller: controller.to_string(),
                ..RunSeries::default()
            });
        }
    }

    /// Link poses are wanted for the arm at the start.
    fn wants_steps(&self) -> bool {
        true
    }

    fn step(&mut self, r: &StepRecord) {
        // The arm at the start: the first period of the first run.
        let need_arm = self
            .current
            .as_ref()
            .is_some_and(|s| s.arm.is_none() && !r.link_poses.is_empty());
        if need_arm {
            if let Some(v) = self.visuals.as_ref() {
                let mut arm = ArmPicture::default();
                v.top_view(r.link_poses, &mut self.shapes);
                for (shape, rgba) in &self.shapes {
                    let area = match *shape {
                        TopShape::Bar { a, b, radius } => bar(a, b, radius),
                        TopShape::Disc { center, radius } => disc(center, radius),
                    };
                    arm.areas.push((area, *rgba));
                }
                v.mesh_outlines(r.link_poses, &mut self.outlines);
                arm.areas.append(&mut self.outlines);
                v.link_lines(r.link_poses, &mut self.lines);
                arm.lines
                    .extend(self.lines.iter().map(|[a, b]| [[a[0], a[1]], [b[0], b[1]]]));
                if let Some(s) = self.current.as_mut() {
                    s.arm = Some(arm);
                }
            }
        }
        let n = self.current.as_ref().map_or(0, |s| s.limits.len());
        let Some(run) = self.run() else {
            return;
        };
        run.t.push(r.t);
        run.error.push(r.normal_error);
        run.tip.push([r.tip[0], r.tip[1]]);
        run.tau
            .extend((0..n).map(|j| r.tau_applied.get(j).copied().unwrap_or(f64::NAN)));
        run.saturated.push(r.saturated.iter().any(|s| *s));
        let i = r.internals;
        if i.s.is_finite() && i.sdot.is_finite() {
            run.phase.push([i.s, i.sdot]);
        }
    }

    fn end_run(&mut self, metrics: &Metrics) {
        let Some(s) = self.current.as_mut() else {
            return;
        };
        // A run that ended before its first period has no series of its own.
        match s.runs.last_mut() {
            Some(r) if r.metrics.is_none() && r.controller == metrics.controller => {
                r.metrics = Some(metrics.clone())
            }
            _ => s.runs.push(RunSeries {
                controller: metrics.controller.clone(),
                metrics: Some(metrics.clone()),
                ..RunSeries::default()
            }),
        }
    }
}

/// Fans each call out to two recorders (the recording files and the report).
pub(crate) struct Tee<'a> {
    pub(crate) first: &'a mut dyn Recorder,
    pub(crate) second: &'a mut dyn Recorder,
}

impl Recorder for Tee<'_> {
    fn begin_scenario(&mut self, info: &ScenarioInfo) {
        self.first.begin_scenario(info);
        self.second.begin_scenario(info);
    }
    fn end_scenario(&mut self, result: &ScenarioResult) {
        self.first.end_scenario(result);
        self.second.end_scenario(result);
    }
    fn begin_run(&mut self, controller: &str, kind: &str) {
        self.first.begin_run(controller, kind);
        self.second.begin_run(controller, kind);
    }
    fn wants_steps(&self) -> bool {
        self.first.wants_steps() || self.second.wants_steps()
    }
    fn step(&mut self, record: &StepRecord) {
        self.first.step(record);
        self.second.step(record);
    }
    fn end_run(&mut self, metrics: &Metrics) {
        self.first.end_run(metrics);
        self.second.end_run(metrics);
    }
    fn interrupted(&mut self, signal: &str) {
        self.first.interrupted(signal);
        self.second.interrupted(signal);
    }
}

//! The view layout of the recording (the blueprint's tree of containers and views, see
//! `docs/recordings.md`) and the runs table it shows.

use rerun::blueprint::components::Corner2D;
use rerun::components::Range1D;
use rerun::external::re_sdk_types::blueprint::archetypes::ScalarAxis;
use rerun::TextDocument;

use super::blueprint::Node;
use super::stream::path;
use super::RerunRecorder;

impl RerunRecorder {
    /// The layout: top view and phase plane | torques per controller and the normal error |
    /// acceleration space, normal accelerations, and the run summary.
    pub(super) fn layout(&self) -> Node {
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

    /// The runs table (`summary`): one row per run, its metrics or that it was interrupted.
    pub(super) fn log_summary(&mut self) {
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
        self.stream
            .log_static(path(&["summary"]), &TextDocument::from_markdown(md));
    }
}

//! The per-run series (torques, saturation, normal error, normal accelerations, the tip path
//! and the phase-plane trace): buffered at every control period and sent as columns when the
//! run ends, which keeps the cost per period to a few pushes.

use rerun::components::MarkerShape;
use rerun::{LineStrips2D, SeriesLines, SeriesPoints};

use super::plot::{colour, lighter, PlotBox};
use super::stream::{path, Stream};
use super::RED;
use crate::record::StepRecord;

/// Saturation markers are drawn at this multiple of the limit (just outside its line).
const SATURATION_MARK: f64 = 1.06;

/// Joint colours of the torque plots.
const JOINT_COLOURS: [[f32; 4]; 6] = [
    [0.12, 0.47, 0.71, 1.0],
    [1.0, 0.5, 0.05, 1.0],
    [0.17, 0.63, 0.17, 1.0],
    [0.84, 0.15, 0.16, 1.0],
    [0.58, 0.4, 0.74, 1.0],
    [0.55, 0.34, 0.29, 1.0],
];

/// Buffers of the run being recorded (reused from run to run).
#[derive(Default)]
pub(super) struct Buffers {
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
    /// The tip in the top view and the run in the phase plane (view units).
    tip: Vec<[f32; 2]>,
    trace: Vec<[f32; 2]>,
}

impl Buffers {
    /// Empties the buffers for a run of `n` joints.
    pub(super) fn clear(&mut self, n: usize) {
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

    /// Appends one control period at `t` (ns) of `n` joints; the phase-plane trace through
    /// `phase`.
    pub(super) fn push(&mut self, r: &StepRecord, n: usize, t: i64, phase: &PlotBox) {
        let b = self;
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
            b.trace.push(phase.map(i.s, i.sdot));
        }
    }

    /// Whether the run reported a finite ẍ_c (it gets the normal-acceleration view).
    pub(super) fn has_xdd(&self) -> bool {
        !self.xc_t.is_empty()
    }

    /// Sends the buffered series of controller `c` (colour `c_rgba`) with their styles: the
    /// torques of its `n` joints (`names`, effort `limits`), the normal error, the normal
    /// accelerations, and the whole tip path and phase-plane trace.
    pub(super) fn send(
        &self,
        stream: &mut Stream,
        c: &str,
        c_rgba: [f32; 4],
        names: &[String],
        limits: &[f64],
    ) {
        let b = self;
        let n = names.len();
        let joint_colours: Vec<[f32; 4]> = (0..n)
            .map(|j| JOINT_COLOURS[j % JOINT_COLOURS.len()])
            .collect();
        // Torques. The applied torque, the limit lines and the saturation markers of a joint
        // share its name, so the legend has one entry per joint.
        stream.send_scalars(path(&["torque", c, "applied"]), &b.t, &b.applied, n);
        stream.log_static(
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
            stream.send_scalars(path(&["torque", c, "commanded"]), &b.t, &b.commanded, n);
            stream.log_static(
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
            stream.send_scalars(p.clone(), t, v, 1);
            stream.log_static(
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
            let mut v = Vec::with_capacity(4 * n);
            for _ in 0..2 {
                for l in limits {
                    v.push(*l);
                    v.push(-*l);
                }
            }
            let p = path(&["torque", c, "limits"]);
            stream.send_scalars(p.clone(), &[t0, t1.max(t0 + 1)], &v, 2 * n);
            let mut limit_colours = Vec::new();
            let mut limit_names = Vec::new();
            for (j, name) in names.iter().enumerate() {
                let c = colour(lighter(joint_colours[j], 0.35));
                limit_colours.extend([c, c]);
                limit_names.extend([name.clone(), name.clone()]);
            }
            stream.log_static(
                p,
                &SeriesLines::new()
                    .with_colors(limit_colours)
                    .with_names(limit_names)
                    .with_widths([0.75f32]),
            );
        }
        // The normal error, mm.
        let error_mm: Vec<f64> = b.error.iter().map(|e| e * 1e3).collect();
        stream.send_scalars(path(&["error", c]), &b.t, &error_mm, 1);
        stream.log_static(
            path(&["error", c]),
            &SeriesLines::new()
                .with_colors([colour(c_rgba)])
                .with_names([c.to_string()])
                .with_widths([1.5f32]),
        );
        // Normal accelerations.
        if !b.u_t.is_empty() {
            let p = path(&["xdd", c, "u_prime"]);
            stream.send_scalars(p.clone(), &b.u_t, &b.u_prime, 2);
            stream.log_static(
                p,
                &SeriesLines::new()
                    .with_colors([colour(lighter(c_rgba, 0.5)); 2])
                    .with_names([format!("{c} Ũ'"), format!("{c} Ũ'")])
                    .with_widths([1.0f32]),
            );
        }
        if !b.xc_t.is_empty() {
            let p = path(&["xdd", c, "xdd_c"]);
            stream.send_scalars(p.clone(), &b.xc_t, &b.xdd_c, 1);
            stream.log_static(
                p,
                &SeriesLines::new()
                    .with_colors([colour(RED)])
                    .with_names([format!("{c} ẍ_c")])
                    .with_widths([1.0f32]),
            );
        }
        if !b.xa_t.is_empty() {
            let p = path(&["xdd", c, "xdd_a"]);
            stream.send_scalars(p.clone(), &b.xa_t, &b.xdd_a, 1);
            stream.log_static(
                p,
                &SeriesLines::new()
                    .with_colors([colour(c_rgba)])
                    .with_names([format!("{c} ẍ_a")])
                    .with_widths([1.5f32]),
            );
        }
        if !b.projected.0.is_empty() {
            let p = path(&["xdd", c, "projected"]);
            stream.send_scalars(p.clone(), &b.projected.0, &b.projected.1, 1);
            stream.log_static(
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
            stream.log_static(
                path(&["top", c, "path"]),
                &LineStrips2D::new([b.tip.clone()])
                    .with_colors([col])
                    .with_radii([rerun::Radius::new_ui_points(1.5)])
                    .with_draw_order(2.0),
            );
        }
        if b.trace.len() >= 2 {
            stream.log_static(
                path(&["phase", c, "trace"]),
                &LineStrips2D::new([b.trace.clone()])
                    .with_colors([col])
                    .with_radii([rerun::Radius::new_ui_points(1.5)])
                    .with_draw_order(3.0),
            );
        }
    }
}

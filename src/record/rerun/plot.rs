//! The 2-D plot kit of the recording's drawn views (the phase plane, the acceleration space,
//! the top view): colours, a plot box mapping data to view coordinates, axes with round ticks,
//! legends, and the bounds that frame what is drawn.

use rerun::{Color, EntityPath, LineStrips2D, Points2D};

use super::stream::{path, Stream};

/// The Rerun colour of an RGBA in [0, 1].
pub(super) fn colour(c: [f32; 4]) -> Color {
    let u = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
    Color::from_unmultiplied_rgba(u(c[0]), u(c[1]), u(c[2]), u(c[3]))
}

/// `c` moved a fraction `k` of the way to white (alpha kept).
pub(super) fn lighter(c: [f32; 4], k: f32) -> [f32; 4] {
    [
        c[0] + (1.0 - c[0]) * k,
        c[1] + (1.0 - c[1]) * k,
        c[2] + (1.0 - c[2]) * k,
        c[3],
    ]
}

/// `count` round tick values covering `[lo, hi]`.
pub(super) fn ticks(lo: f64, hi: f64, count: usize) -> Vec<f64> {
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

/// A short text of a tick or readout value (3 significant digits or so).
pub(super) fn label(v: f64) -> String {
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
pub(super) struct PlotBox {
    pub(super) x0: f64,
    pub(super) x1: f64,
    pub(super) y0: f64,
    pub(super) y1: f64,
    /// Size of the box in view units.
    pub(super) w: f64,
    pub(super) h: f64,
}

impl PlotBox {
    /// View coordinates, clamped a little outside the box.
    pub(super) fn map(&self, x: f64, y: f64) -> [f32; 2] {
        let u = ((x - self.x0) / (self.x1 - self.x0)).clamp(-0.08, 1.08) * self.w;
        let v = ((y - self.y0) / (self.y1 - self.y0)).clamp(-0.08, 1.08) * self.h;
        [u as f32, -v as f32]
    }

    /// Draws the box's axes with ticks and titles under `p` (`p/lines`, `p/labels`); with
    /// `zero_y`, the y axis at x = 0 where the box spans it.
    pub(super) fn axes(
        &self,
        stream: &mut Stream,
        p: EntityPath,
        x_title: &str,
        y_title: &str,
        zero_y: bool,
    ) {
        let b = self;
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
        stream.log_static(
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
        stream.log_static(
            p.join(&path(&["labels"])),
            &Points2D::new(points)
                .with_labels(labels)
                .with_radii([rerun::Radius::new_ui_points(0.5)])
                .with_colors([colour(axis)])
                .with_show_labels(true),
        );
    }
}

/// A legend: a coloured dot and a label per entry, in rows of `columns` entries `dx` apart,
/// rows `dy` apart downwards from `at` (view units).
pub(super) fn legend(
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

/// Bounds that hold nothing yet, `[x min, x max, y min, y max]` (see [`grow`]).
pub(super) const NO_BOUNDS: [f64; 4] = [
    f64::INFINITY,
    f64::NEG_INFINITY,
    f64::INFINITY,
    f64::NEG_INFINITY,
];

/// Grows `b` to hold the view point `(x, y)` with a margin `r` around it.
pub(super) fn grow(b: &mut [f64; 4], x: f64, y: f64, r: f64) {
    if x.is_finite() && y.is_finite() {
        b[0] = b[0].min(x - r);
        b[1] = b[1].max(x + r);
        b[2] = b[2].min(y - r);
        b[3] = b[3].max(y + r);
    }
}

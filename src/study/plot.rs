//! SVG charts of a study (plotters): lines or scatter of a metric against a parameter, and
//! histograms.

use std::ops::Range;
use std::path::Path;

use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::prelude::*;

use super::StudyError;

/// A labelled set of `(x, y)` points.
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    /// Per point: drawn as an open circle (e.g. a run that did not complete). Empty: none.
    pub open: Vec<bool>,
}

/// How the points of a [`chart`] are drawn and scaled.
pub struct ChartStyle<'a> {
    pub title: &'a str,
    pub x_desc: &'a str,
    pub y_desc: &'a str,
    /// Logarithmic y axis (points with y ≤ 0 are left out).
    pub log_y: bool,
    /// Join the points with lines (else a scatter plot).
    pub lines: bool,
    /// A horizontal reference line and its label.
    pub reference: Option<(f64, &'a str)>,
}

const SIZE: (u32, u32) = (900, 560);

/// Series colours (the "tab10" palette), cycled.
fn colour(i: usize) -> RGBAColor {
    const TAB10: [(u8, u8, u8); 10] = [
        (31, 119, 180),
        (214, 39, 40),
        (44, 160, 44),
        (255, 127, 14),
        (148, 103, 189),
        (140, 86, 75),
        (227, 119, 194),
        (127, 127, 127),
        (188, 189, 34),
        (23, 190, 207),
    ];
    let (r, g, b) = TAB10[i % TAB10.len()];
    RGBColor(r, g, b).to_rgba()
}

fn span(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((a, b)) => Some((a.min(v), b.max(v))),
        })
}

fn padded(lo: f64, hi: f64) -> Range<f64> {
    let pad = if hi > lo {
        0.05 * (hi - lo)
    } else {
        0.5 * lo.abs().max(1e-9)
    };
    lo - pad..hi + pad
}

/// Draws `series` into an SVG file at `path`.
pub fn chart(path: &Path, style: &ChartStyle, series: &[Series]) -> Result<(), StudyError> {
    let keep = |&(x, y): &(f64, f64)| x.is_finite() && y.is_finite() && (!style.log_y || y > 0.0);
    let series: Vec<Series> = series
        .iter()
        .map(|s| {
            let (points, open) = s
                .points
                .iter()
                .enumerate()
                .filter(|(_, p)| keep(p))
                .map(|(i, p)| (*p, s.open.get(i).copied().unwrap_or(false)))
                .unzip();
            Series {
                label: s.label.clone(),
                points,
                open,
            }
        })
        .collect();
    let all = || series.iter().flat_map(|s| s.points.iter());
    let (x0, x1) = span(all().map(|p| p.0)).unwrap_or((0.0, 1.0));
    let refs = style
        .reference
        .map(|r| r.0)
        .filter(|v| !style.log_y || *v > 0.0);
    let (y0, y1) = span(all().map(|p| p.1).chain(refs)).unwrap_or((0.1, 1.0));
    let xr = padded(x0, x1);
    let r = if style.log_y {
        let (lo, hi) = if y1 > y0 {
            (y0, y1)
        } else {
            (y0 * 0.5, y0 * 2.0)
        };
        // Head room above the data for the legend.
        let top = hi * (hi / lo).powf(0.3) * 1.5;
        draw(path, style, &series, xr, (lo / 1.5..top).log_scale())
    } else {
        draw(path, style, &series, xr, padded(y0, y1 + 0.3 * (y1 - y0)))
    };
    r.map_err(|e| StudyError::write(path, e))
}

fn draw<Y>(
    path: &Path,
    style: &ChartStyle,
    series: &[Series],
    xr: Range<f64>,
    yr: Y,
) -> Result<(), Box<dyn std::error::Error>>
where
    Y: AsRangedCoord<Value = f64>,
    Y::CoordDescType: ValueFormatter<f64>,
{
    let root = SVGBackend::new(path, SIZE).into_drawing_area();
    root.fill(&WHITE)?;
    let (xa, xb) = (xr.start, xr.end);
    let mut chart = ChartBuilder::on(&root)
        .caption(style.title, ("sans-serif", 20))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(xr, yr)?;
    chart
        .configure_mesh()
        .x_desc(style.x_desc)
        .y_desc(style.y_desc)
        .draw()?;
    for (i, s) in series.iter().enumerate() {
        let color = colour(i);
        if style.lines {
            chart
                .draw_series(LineSeries::new(
                    s.points.iter().copied(),
                    color.stroke_width(2),
                ))?
                .label(s.label.clone())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                });
            chart.draw_series(s.points.iter().zip(&s.open).map(|(p, &open)| {
                let style = if open {
                    color.stroke_width(2)
                } else {
                    color.filled()
                };
                Circle::new(*p, 4, style)
            }))?;
        } else {
            chart
                .draw_series(
                    s.points
                        .iter()
                        .map(|p| Circle::new(*p, 3, color.mix(0.6).filled())),
                )?
                .label(s.label.clone())
                .legend(move |(x, y)| Circle::new((x + 10, y), 4, color.filled()));
        }
    }
    if let Some((y, label)) = style.reference {
        let grey = RGBColor(90, 90, 90);
        chart
            .draw_series(LineSeries::new([(xa, y), (xb, y)], grey.stroke_width(1)))?
            .label(label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], grey));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()?;
    root.present()?;
    Ok(())
}

/// Histograms of each series' values on common bins, overlaid as outlines (a single series
/// is filled), with an optional vertical reference line.
pub fn histogram(
    path: &Path,
    title: &str,
    x_desc: &str,
    series: &[(String, Vec<f64>)],
    bins: usize,
    reference: Option<(f64, &str)>,
) -> Result<(), StudyError> {
    hist(path, title, x_desc, series, bins.max(1), reference)
        .map_err(|e| StudyError::write(path, e))
}

fn hist(
    path: &Path,
    title: &str,
    x_desc: &str,
    series: &[(String, Vec<f64>)],
    bins: usize,
    reference: Option<(f64, &str)>,
) -> Result<(), Box<dyn std::error::Error>> {
    let values = || series.iter().flat_map(|s| s.1.iter().copied());
    let (lo, hi) = span(values().chain(reference.map(|r| r.0))).unwrap_or((0.0, 1.0));
    let (lo, hi) = if hi > lo {
        (lo, hi)
    } else {
        (lo - 0.5, hi + 0.5)
    };
    let width = (hi - lo) / bins as f64;
    let counts: Vec<Vec<usize>> = series
        .iter()
        .map(|(_, v)| {
            let mut c = vec![0usize; bins];
            for x in v.iter().filter(|x| x.is_finite()) {
                c[(((x - lo) / width) as usize).min(bins - 1)] += 1;
            }
            c
        })
        .collect();
    let top = counts.iter().flatten().copied().max().unwrap_or(1).max(1) as f64 * 1.1;
    let root = SVGBackend::new(path, SIZE).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 20))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(lo - width..hi + width, 0.0..top)?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc("runs")
        .draw()?;
    let edge = |i: usize| lo + i as f64 * width;
    for (k, ((label, _), c)) in series.iter().zip(&counts).enumerate() {
        let color = colour(k);
        if series.len() == 1 {
            chart.draw_series(c.iter().enumerate().map(|(i, &n)| {
                Rectangle::new(
                    [(edge(i), 0.0), (edge(i + 1), n as f64)],
                    color.mix(0.7).filled(),
                )
            }))?;
        }
        let mut outline = vec![(edge(0), 0.0)];
        for (i, &n) in c.iter().enumerate() {
            outline.push((edge(i), n as f64));
            outline.push((edge(i + 1), n as f64));
        }
        outline.push((edge(bins), 0.0));
        chart
            .draw_series(LineSeries::new(outline, color.stroke_width(2)))?
            .label(label.clone())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
    }
    if let Some((x, label)) = reference {
        let grey = RGBColor(90, 90, 90);
        chart
            .draw_series(LineSeries::new([(x, 0.0), (x, top)], grey.stroke_width(2)))?
            .label(label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], grey));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()?;
    root.present()?;
    Ok(())
}

/// One layer of a [`Figure`], drawn in order (the first underneath).
pub(crate) enum Layer {
    /// A polyline (no markers); with a label, an entry in the legend.
    Line {
        label: Option<String>,
        points: Vec<(f64, f64)>,
        colour: RGBAColor,
        width: u32,
    },
    /// A filled polygon in data coordinates; with a label, an entry in the legend.
    Area {
        label: Option<String>,
        points: Vec<(f64, f64)>,
        colour: RGBAColor,
    },
    /// Vertical bands over the whole height, one per `(x0, x1)` span (shaded periods); they do
    /// not widen the axes.
    Bands {
        label: Option<String>,
        spans: Vec<(f64, f64)>,
        colour: RGBAColor,
    },
}

/// A chart of [`Layer`]s as SVG text: what the HTML report of `check` and `run` draws (the
/// top view, the normal error, the torques, the phase plane), with the axes, fonts and legend
/// of the study charts above.
pub(crate) struct Figure<'a> {
    pub title: &'a str,
    pub x_desc: &'a str,
    pub y_desc: &'a str,
    /// Pixels.
    pub size: (u32, u32),
    /// The same data units per pixel on both axes (a top view).
    pub equal_aspect: bool,
    /// The lowest y shown (e.g. 0 for an error or a speed); default: the data's, padded.
    pub y_floor: Option<f64>,
    pub layers: Vec<Layer>,
}

/// The tab10 colour `i` (cycled) of the study charts.
pub(crate) fn palette(i: usize) -> RGBAColor {
    colour(i)
}

/// Draws `figure` as an SVG document (`<svg …>…</svg>`).
pub(crate) fn figure_svg(figure: &Figure) -> Result<String, String> {
    let mut buf = String::new();
    draw_figure(&mut buf, figure).map_err(|e| format!("{}: {e}", figure.title))?;
    Ok(buf)
}

fn draw_figure(buf: &mut String, f: &Figure) -> Result<(), Box<dyn std::error::Error>> {
    let points = || {
        f.layers.iter().flat_map(|l| match l {
            Layer::Line { points, .. } | Layer::Area { points, .. } => points.iter(),
            Layer::Bands { .. } => (&[] as &[(f64, f64)]).iter(),
        })
    };
    let (x0, x1) = span(points().map(|p| p.0)).unwrap_or((0.0, 1.0));
    let (y0, y1) = span(points().map(|p| p.1)).unwrap_or((0.0, 1.0));
    let y0 = f.y_floor.map_or(y0, |v| v.min(y0));
    // Head room above the data for the legend.
    let mut xr = padded(x0, x1);
    let mut yr = padded(y0, y1 + 0.25 * (y1 - y0));
    if let Some(v) = f.y_floor {
        yr.start = v;
    }
    if f.equal_aspect {
        // The plotting area inside the margins, label areas and caption, pixels.
        let (pw, ph) = (
            (f.size.0 as f64 - 100.0).max(1.0),
            (f.size.1 as f64 - 105.0).max(1.0),
        );
        let (ux, uy) = ((xr.end - xr.start) / pw, (yr.end - yr.start) / ph);
        if ux > uy {
            let grow = 0.5 * (ux * ph - (yr.end - yr.start));
            yr = yr.start - grow..yr.end + grow;
        } else {
            let grow = 0.5 * (uy * pw - (xr.end - xr.start));
            xr = xr.start - grow..xr.end + grow;
        }
    }
    let (ya, yb) = (yr.start, yr.end);
    let root = SVGBackend::with_string(buf, f.size).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(f.title, ("sans-serif", 20))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(xr, yr)?;
    chart
        .configure_mesh()
        .x_desc(f.x_desc)
        .y_desc(f.y_desc)
        .draw()?;
    let mut labelled = false;
    for layer in &f.layers {
        match layer {
            Layer::Line {
                label,
                points,
                colour,
                width,
            } => {
                let style = colour.stroke_width(*width);
                let a = chart.draw_series(LineSeries::new(points.iter().copied(), style))?;
                if let Some(l) = label {
                    labelled = true;
                    a.label(l.clone())
                        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
                }
            }
            Layer::Area {
                label,
                points,
                colour,
            } => {
                let style = colour.filled();
                let a = chart.draw_series(std::iter::once(Polygon::new(points.clone(), style)))?;
                if let Some(l) = label {
                    labelled = true;
                    a.label(l.clone())
                        .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 20, y + 5)], style));
                }
            }
            Layer::Bands {
                label,
                spans,
                colour,
            } => {
                let style = colour.filled();
                let a = chart.draw_series(
                    spans
                        .iter()
                        .map(|&(a, b)| Rectangle::new([(a, ya), (b, yb)], style)),
                )?;
                if let Some(l) = label {
                    labelled = true;
                    a.label(l.clone())
                        .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 20, y + 5)], style));
                }
            }
        }
    }
    if labelled {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()?;
    }
    root.present()?;
    Ok(())
}

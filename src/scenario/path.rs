//! `[path]`: the path type and its keys, each type with its own, into a [`PathSpec`] whose
//! points and curves were built once at load (so building the path map later cannot fail).
//!
//! Why not a serde enum tagged by `type` (`#[serde(tag = "type")]`)? It would move the errors
//! away from the field: serde buffers a tagged table before choosing the variant, so a missing
//! key, a key of another type or a wrong value type is reported at the `[path]` header
//! ("missing field `radius`") instead of naming `path.radius` and its line, and an unknown type
//! does not name `path.type`. So the table is read flat, as written (`RawPath`, whose serde
//! errors keep their lines), the type is deserialised on its own (`PathType`) and each type
//! takes its keys by hand below.

use std::path::Path;
use std::sync::Arc;

use serde::de::IntoDeserializer;
use serde::Deserialize;

use super::check::Check;
use super::raw::RawPath;
use super::ScenarioError;
use crate::path::curve::{ArcLength, CubicSpline, CurveError, Ellipse};
use crate::path::{tangent_profile, Appended, Lifted, Profile};
use crate::path::{BlendedPolyline, CubicSpline3, SpaceCurve, TubeMap3};
use crate::path::{Circle, Cylinder, PathMap, Segment, TubeMap};

/// `path.yaw`: the tool's yaw along the path (the fourth task coordinate of a SCARA).
#[derive(Debug, Clone, PartialEq)]
pub enum YawSpec {
    /// A constant world yaw, rad.
    Constant(f64),
    /// The tool's x axis along the path's horizontal tangent, plus `offset` (rad).
    Tangent { offset: f64 },
    /// Given per point (the 4th entry of a spline's or polyline's points), rad, interpolated
    /// through the points' s by a cubic spline.
    Points(Vec<f64>),
}

/// The path of a scenario.
#[derive(Debug, Clone, PartialEq)]
pub enum PathSpec {
    /// The paper's circle, in polar coordinates about its centre (method §1).
    Circle {
        /// `path.center`, m.
        center: [f64; 2],
        /// `path.radius`, m.
        radius: f64,
        /// `path.start_angle`, rad.
        start_angle: f64,
        /// Counter-clockwise (`path.direction = "ccw"`, the default).
        ccw: bool,
        /// `path.laps` (closed paths).
        laps: f64,
    },
    /// A straight segment, in its own Cartesian frame (s in m).
    Segment {
        /// `path.start`, m.
        start: [f64; 2],
        /// `path.end`, m.
        end: [f64; 2],
    },
    /// A circle in a horizontal plane at a height, in cylindrical coordinates (n = 3, method §1).
    Cylinder {
        /// `path.center`, m.
        center: [f64; 2],
        /// `path.radius`, m.
        radius: f64,
        /// `path.height`, m.
        height: f64,
        /// `path.start_angle`, rad.
        start_angle: f64,
        /// Counter-clockwise (`path.direction = "ccw"`, the default).
        ccw: bool,
        /// `path.laps` (closed paths).
        laps: f64,
    },
    /// The cubic spline through `points` by chord length (periodic when closed), in tube
    /// coordinates (method §8).
    Spline {
        /// `path.points` (or read from `path.points_file`), m.
        points: Vec<[f64; 2]>,
        /// `path.closed`.
        closed: bool,
        /// `path.laps` (closed paths).
        laps: f64,
    },
    /// The cubic spline through 3-D points (n = 3), in tube coordinates about its
    /// rotation-minimising frame.
    Spline3 {
        /// `path.points` (or read from `path.points_file`), m.
        points: Vec<[f64; 3]>,
        /// `path.closed`.
        closed: bool,
        /// `path.laps` (closed paths).
        laps: f64,
    },
    /// Straight segments through `points` with each corner rounded by an arc of
    /// `blend_radius`, in tube coordinates.
    Polyline {
        /// `path.points` (or read from `path.points_file`), m.
        points: Vec<[f64; 2]>,
        /// `path.blend_radius`, m.
        blend_radius: f64,
        /// `path.closed`.
        closed: bool,
        /// `path.laps` (closed paths).
        laps: f64,
    },
    /// A curve with the tool's height (`path.z`, a planar curve) and/or its yaw (`path.yaw`)
    /// appended as task coordinates ([`Lifted`]): n = 3 or 4 on a SCARA.
    Task {
        /// The curve of the tip's position.
        curve: Box<PathSpec>,
        /// `path.z`, m.
        z: Option<f64>,
        /// `path.yaw`.
        yaw: Option<YawSpec>,
    },
    /// An ellipse, in tube coordinates (method §8).
    Ellipse {
        /// `path.center`, m.
        center: [f64; 2],
        /// `path.semi_axes`: `[a, b]`, m.
        semi_axes: [f64; 2],
        /// `path.rotation`: the turn of the axes, rad.
        rotation: f64,
        /// `path.start_angle`, rad.
        start_angle: f64,
        /// Counter-clockwise (`path.direction = "ccw"`, the default).
        ccw: bool,
        /// `path.laps` (closed paths).
        laps: f64,
    },
}

impl PathSpec {
    /// The path-coordinate map.
    pub fn build(&self) -> Arc<dyn PathMap> {
        match *self {
            PathSpec::Task {
                ref curve,
                z,
                ref yaw,
            } => {
                let mut map = curve.build();
                if let Some(z) = z {
                    map = Arc::new(Lifted::new(
                        map,
                        Appended::Height,
                        Profile::constant(z),
                        &format!("z = {z} m"),
                    ));
                }
                match yaw {
                    None => map,
                    Some(YawSpec::Constant(v)) => Arc::new(Lifted::new(
                        map,
                        Appended::Yaw,
                        Profile::constant(*v),
                        &format!("yaw {v} rad"),
                    )),
                    Some(YawSpec::Tangent { offset }) => {
                        let prof = tangent_profile(map.as_ref(), *offset);
                        Arc::new(Lifted::new(
                            map,
                            Appended::Yaw,
                            prof,
                            &format!("yaw along the tangent + {offset} rad"),
                        ))
                    }
                    Some(YawSpec::Points(values)) => {
                        let prof =
                            point_profile(map.as_ref(), &curve.points(), values, curve.closed());
                        Arc::new(Lifted::new(map, Appended::Yaw, prof, "yaw per point"))
                    }
                }
            }
            PathSpec::Circle {
                center,
                radius,
                start_angle,
                ccw,
                laps,
            } => Arc::new(Circle::new(center, radius, start_angle, ccw, laps)),
            PathSpec::Segment { start, end } => Arc::new(Segment::new(start, end)),
            PathSpec::Cylinder {
                center,
                radius,
                height,
                start_angle,
                ccw,
                laps,
            } => Arc::new(Cylinder::new(
                center,
                radius,
                height,
                start_angle,
                ccw,
                laps,
            )),
            PathSpec::Spline {
                ref points,
                closed,
                laps,
            } => {
                // The points were checked by the same constructor at load.
                let spline = CubicSpline::new(points, closed)
                    .expect("spline points are validated when the scenario is loaded");
                Arc::new(TubeMap::new(Arc::new(ArcLength::new(spline)), laps))
            }
            PathSpec::Spline3 {
                ref points,
                closed,
                laps,
            } => {
                let curve = CubicSpline3::new(points, closed)
                    .and_then(SpaceCurve::new)
                    .expect("spline points are validated when the scenario is loaded");
                Arc::new(TubeMap3::new(Arc::new(curve), laps))
            }
            PathSpec::Polyline {
                ref points,
                blend_radius,
                closed,
                laps,
            } => {
                let line = BlendedPolyline::new(points, blend_radius, closed)
                    .expect("polyline points are validated when the scenario is loaded");
                Arc::new(TubeMap::new(Arc::new(line), laps))
            }
            PathSpec::Ellipse {
                center,
                semi_axes,
                rotation,
                start_angle,
                ccw,
                laps,
            } => Arc::new(TubeMap::new(
                Arc::new(ArcLength::new(Ellipse::new(
                    center,
                    semi_axes,
                    rotation,
                    start_angle,
                    ccw,
                ))),
                laps,
            )),
        }
    }
    /// Number of path coordinates.
    pub fn dim(&self) -> usize {
        match self {
            PathSpec::Cylinder { .. } | PathSpec::Spline3 { .. } => 3,
            PathSpec::Task { curve, z, yaw } => {
                curve.dim() + usize::from(z.is_some()) + usize::from(yaw.is_some())
            }
            _ => 2,
        }
    }

    /// `path.z`, where given.
    pub fn height(&self) -> Option<f64> {
        match self {
            PathSpec::Task { z, .. } => *z,
            _ => None,
        }
    }

    /// `path.yaw`, where given.
    pub fn yaw(&self) -> Option<&YawSpec> {
        match self {
            PathSpec::Task { yaw, .. } => yaw.as_ref(),
            _ => None,
        }
    }

    /// The points of a spline or polyline (planar ones at z = 0); empty for other types.
    fn points(&self) -> Vec<[f64; 3]> {
        match self {
            PathSpec::Spline { points, .. } | PathSpec::Polyline { points, .. } => {
                points.iter().map(|p| [p[0], p[1], 0.0]).collect()
            }
            PathSpec::Spline3 { points, .. } => points.clone(),
            PathSpec::Task { curve, .. } => curve.points(),
            _ => Vec::new(),
        }
    }

    /// Whether the curve is closed.
    fn closed(&self) -> bool {
        match self {
            PathSpec::Spline { closed, .. }
            | PathSpec::Spline3 { closed, .. }
            | PathSpec::Polyline { closed, .. } => *closed,
            PathSpec::Task { curve, .. } => curve.closed(),
            _ => true,
        }
    }
}

/// The per-point yaw through the points' s on `map` (each point's foot on the path, found
/// from the last one's; an open curve's last point at its end, a closed curve's first point
/// again at its end), a natural cubic spline. Points whose foot does not advance are skipped.
fn point_profile(map: &dyn PathMap, points: &[[f64; 3]], values: &[f64], closed: bool) -> Profile {
    let n = map.dim();
    let (s0, sf) = map.s_range();
    let mut s = vec![s0];
    let mut y = vec![values[0]];
    let mut p = [0.0; crate::model::MAX_DOF];
    let count = points.len().min(values.len());
    for k in 1..count {
        let hint = s[s.len() - 1];
        let sk = if k + 1 == count && !closed {
            sf
        } else if map.coords(&points[k][..n], hint, &mut p[..n]).is_ok() {
            p[n - 1]
        } else {
            continue;
        };
        if sk > hint && sk <= sf {
            s.push(sk);
            y.push(values[k]);
        }
    }
    if closed && s[s.len() - 1] < sf {
        s.push(sf);
        y.push(values[0]);
    }
    if s.len() < 2 {
        return Profile::constant(values[0]);
    }
    Profile::spline(s, y, None)
}

/// The shortest segment path, m (twice the end tolerance of a run).
pub const MIN_SEGMENT_M: f64 = 1e-3;

/// Most laps of a circle, cylinder, ellipse or closed curve.
pub(crate) const MAX_LAPS: f64 = 100.0;

/// `path.type`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
enum PathType {
    Circle,
    Segment,
    Cylinder,
    Spline,
    Polyline,
    Ellipse,
}

impl PathType {
    /// From `path.type`; an unknown type names the field, the value and the types.
    fn parse(c: &Check, kind: &str) -> Result<Self, ScenarioError> {
        PathType::deserialize(kind.into_deserializer()).map_err(|_: serde::de::value::Error| {
            c.err(
                "path.type",
                format!(
                    "'{kind}' is not a path type (circle, segment, cylinder, spline, polyline, ellipse)"
                ),
            )
        })
    }

    /// The keys of `[path]` this type takes (besides `type`).
    fn keys(self) -> &'static [&'static str] {
        match self {
            PathType::Circle => &["center", "radius", "start_angle", "direction", "laps"],
            PathType::Segment => &["start", "end"],
            PathType::Spline => &["points", "points_file", "closed", "laps"],
            PathType::Polyline => &["points", "points_file", "closed", "laps", "blend_radius"],
            PathType::Ellipse => &[
                "center",
                "semi_axes",
                "rotation",
                "start_angle",
                "direction",
                "laps",
            ],
            PathType::Cylinder => &[
                "center",
                "radius",
                "height",
                "start_angle",
                "direction",
                "laps",
            ],
        }
    }
}

/// Reads `[path]` (a points file resolves against `base`): a path of any type at least
/// [`MIN_SEGMENT_M`] long (a shorter one "completes" at once, within the end tolerance).
pub(super) fn read(c: &Check, p: &RawPath, base: &Path) -> Result<PathSpec, ScenarioError> {
    let spec = task_keys(c, p, read_spec(c, p, base)?)?;
    // A spline through points is at least as long as its chords: only a short one is built
    // again to measure it (a polyline's blends cut corners: it is measured).
    let chords = |pts: &mut dyn Iterator<Item = [f64; 3]>| {
        let v: Vec<[f64; 3]> = pts.collect();
        v.windows(2)
            .map(|w| {
                (0..3)
                    .map(|d| (w[1][d] - w[0][d]).powi(2))
                    .sum::<f64>()
                    .sqrt()
            })
            .sum::<f64>()
    };
    let long_enough = match &spec {
        PathSpec::Segment { .. } => true,
        PathSpec::Spline { points, .. } => {
            chords(&mut points.iter().map(|p| [p[0], p[1], 0.0])) >= 4.0 * MIN_SEGMENT_M
        }
        PathSpec::Spline3 { points, .. } => {
            chords(&mut points.iter().copied()) >= 4.0 * MIN_SEGMENT_M
        }
        _ => false,
    };
    if !long_enough {
        let length = spec.build().length();
        if length.is_nan() || length < MIN_SEGMENT_M {
            let laps = match spec {
                PathSpec::Circle { laps, .. }
                | PathSpec::Cylinder { laps, .. }
                | PathSpec::Ellipse { laps, .. }
                | PathSpec::Spline { laps, .. }
                | PathSpec::Spline3 { laps, .. }
                | PathSpec::Polyline { laps, .. } => laps,
                PathSpec::Segment { .. } | PathSpec::Task { .. } => 1.0,
            };
            let field = match spec {
                _ if laps < 1.0 => "path.laps",
                PathSpec::Circle { .. } | PathSpec::Cylinder { .. } => "path.radius",
                PathSpec::Ellipse { .. } => "path.semi_axes",
                _ if p.points_file.is_some() => "path.points_file",
                _ => "path.points",
            };
            return Err(c.err(
                field,
                format!(
                    "gives a path {length:e} m long: a path must be at least {MIN_SEGMENT_M} m long"
                ),
            ));
        }
    }
    Ok(spec)
}

fn read_spec(c: &Check, p: &RawPath, base: &Path) -> Result<PathSpec, ScenarioError> {
    let kind = PathType::parse(c, &p.kind)?;
    let present = [
        ("center", p.center.is_some()),
        ("radius", p.radius.is_some()),
        ("height", p.height.is_some()),
        ("start_angle", p.start_angle.is_some()),
        ("direction", p.direction.is_some()),
        ("laps", p.laps.is_some()),
        ("start", p.start.is_some()),
        ("end", p.end.is_some()),
        ("points", p.points.is_some()),
        ("points_file", p.points_file.is_some()),
        ("closed", p.closed.is_some()),
        ("blend_radius", p.blend_radius.is_some()),
        ("semi_axes", p.semi_axes.is_some()),
        ("rotation", p.rotation.is_some()),
    ];
    for (key, is) in present {
        if is && !kind.keys().contains(&key) {
            return Err(c.err(
                &format!("path.{key}"),
                format!("is not a field of a {} path", p.kind),
            ));
        }
    }
    let need =
        |key: &str, v: Option<f64>| v.ok_or_else(|| c.err(&format!("path.{key}"), "is required"));
    Ok(match kind {
        PathType::Segment => {
            let start = c.need_pair("path.start", &p.start)?;
            let end = c.need_pair("path.end", &p.end)?;
            // Shorter than the end tolerance (0.5 mm), any run would "complete" at once.
            let length = (start[0] - end[0]).hypot(start[1] - end[1]);
            if length < MIN_SEGMENT_M {
                return Err(c.err(
                    "path.end",
                    format!(
                        "{end:?} is {length:e} m from path.start: a segment must be at least {MIN_SEGMENT_M} m long"
                    ),
                ));
            }
            PathSpec::Segment { start, end }
        }
        PathType::Spline => {
            let mut curve = points_spec(c, p, base)?;
            let (field, closed, laps) = (curve.field, curve.closed, curve.laps);
            if curve.dim == 3 {
                let spline = CubicSpline3::new(&curve.points, closed)
                    .map_err(|e| c.err(field, e.to_string()))?;
                SpaceCurve::new(spline).map_err(|e| c.err(field, e.to_string()))?;
                let spec = PathSpec::Spline3 {
                    points: curve.points.clone(),
                    closed,
                    laps,
                };
                curve.with_yaw(spec, None)
            } else {
                let points = curve.planar();
                CubicSpline::new(&points, closed).map_err(|e| c.err(field, e.to_string()))?;
                PathSpec::Spline {
                    points,
                    closed,
                    laps,
                }
            }
        }
        PathType::Polyline => {
            let mut curve = points_spec(c, p, base)?;
            let (field, closed, laps) = (curve.field, curve.closed, curve.laps);
            // Points [x, y, z, ψ]: a planar polyline at the height z (the same in every point).
            let height = match (&curve.yaw, curve.points.first()) {
                (Some(_), Some(first)) => {
                    let z = first[2];
                    if let Some((k, _)) = curve.points.iter().enumerate().find(|(_, p)| p[2] != z) {
                        return Err(c.err(
                            field,
                            format!("point {k} has z = {} but point 0 has {z}: a polyline is planar (one height)", curve.points[k][2]),
                        ));
                    }
                    curve.dim = 2;
                    Some(z)
                }
                _ => None,
            };
            if curve.dim == 3 {
                return Err(c.err(
                    field,
                    "a polyline is planar (n = 2): give its points as [x, y]",
                ));
            }
            let points = curve.planar();
            let r = need("blend_radius", p.blend_radius)?;
            let blend_radius = c.positive("path.blend_radius", r)?;
            BlendedPolyline::new(&points, blend_radius, closed).map_err(|e| {
                let field = match e {
                    CurveError::BlendTooLarge { .. } => "path.blend_radius",
                    _ => field,
                };
                c.err(field, e.to_string())
            })?;
            let spec = PathSpec::Polyline {
                points,
                blend_radius,
                closed,
                laps,
            };
            curve.with_yaw(spec, height)
        }
        PathType::Ellipse => {
            let (center, start_angle, ccw, laps) = round_path(c, p)?;
            let semi_axes = c.need_pair("path.semi_axes", &p.semi_axes)?;
            for (k, v) in semi_axes.iter().enumerate() {
                c.positive(&format!("path.semi_axes[{k}]"), *v)?;
            }
            let rotation = c.finite("path.rotation", p.rotation.unwrap_or(0.0))?;
            PathSpec::Ellipse {
                center,
                semi_axes,
                rotation: rotation.rem_euclid(std::f64::consts::TAU),
                start_angle,
                ccw,
                laps,
            }
        }
        PathType::Circle | PathType::Cylinder => {
            let (center, start_angle, ccw, laps) = round_path(c, p)?;
            let radius = c.positive("path.radius", need("radius", p.radius)?)?;
            if kind == PathType::Circle {
                PathSpec::Circle {
                    center,
                    radius,
                    start_angle,
                    ccw,
                    laps,
                }
            } else {
                let height = c.finite("path.height", need("height", p.height)?)?;
                PathSpec::Cylinder {
                    center,
                    radius,
                    height,
                    start_angle,
                    ccw,
                    laps,
                }
            }
        }
    })
}

/// `path.z`, `path.yaw` and `path.yaw_offset` (and a per-point yaw read with the points): the
/// height of a planar curve and the tool's yaw, appended as task coordinates
/// ([`PathSpec::Task`]). What the arm must have for them (a vertical prismatic joint with the
/// height in its stroke, a last joint about the vertical) is checked with the arm, in
/// `bench::prepare`.
fn task_keys(c: &Check, p: &RawPath, spec: PathSpec) -> Result<PathSpec, ScenarioError> {
    let (curve, mut z, mut yaw) = match spec {
        PathSpec::Task { curve, z, yaw } => (curve, z, yaw),
        other => (Box::new(other), None, None),
    };
    let per_point = matches!(yaw, Some(YawSpec::Points(_)));
    if let Some(v) = p.z {
        let field = "path.z";
        match *curve {
            PathSpec::Cylinder { .. } => {
                return Err(c.err(field, "a cylinder has its height in path.height"))
            }
            PathSpec::Spline3 { .. } => {
                return Err(c.err(
                    field,
                    "a 3-D spline carries z in its points: path.z is for a planar curve",
                ))
            }
            _ if z.is_some() => {
                return Err(c.err(field, "the points give the height already (their z)"))
            }
            _ => z = Some(c.finite(field, v)?),
        }
    }
    let tangent = matches!(&p.yaw, Some(toml::Value::String(t)) if t == "tangent");
    if let Some(v) = &p.yaw {
        let field = "path.yaw";
        if per_point {
            return Err(c.err(
                field,
                "the points carry the yaw already (their 4th entry, [x, y, z, ψ])",
            ));
        }
        yaw = Some(match v {
            toml::Value::Float(_) | toml::Value::Integer(_) => {
                let x = v
                    .as_float()
                    .unwrap_or_else(|| v.as_integer().unwrap_or(0) as f64);
                YawSpec::Constant(c.finite(field, x)?)
            }
            toml::Value::String(t) if t == "tangent" => YawSpec::Tangent {
                offset: c.finite("path.yaw_offset", p.yaw_offset.unwrap_or(0.0))?,
            },
            toml::Value::Array(_) => {
                let takes = matches!(
                    *curve,
                    PathSpec::Spline { .. } | PathSpec::Spline3 { .. } | PathSpec::Polyline { .. }
                );
                return Err(c.err(
                    field,
                    if takes {
                        format!("{v} is not a yaw: a per-point yaw is the 4th entry of each point, [x, y, z, ψ]")
                    } else {
                        format!(
                            "{v}: a {} path takes no per-point yaw (only a spline's or polyline's points carry one, as [x, y, z, ψ]); give a number (rad) or \"tangent\"",
                            p.kind
                        )
                    },
                ));
            }
            other => {
                return Err(c.err(
                    field,
                    format!("{other} must be a number (rad) or \"tangent\""),
                ))
            }
        });
    }
    if p.yaw_offset.is_some() && !tangent {
        return Err(c.err(
            "path.yaw_offset",
            "is an offset of yaw = \"tangent\" (give path.yaw = \"tangent\")",
        ));
    }
    if per_point {
        let laps = match *curve {
            PathSpec::Spline { laps, .. }
            | PathSpec::Spline3 { laps, .. }
            | PathSpec::Polyline { laps, .. } => laps,
            _ => 1.0,
        };
        if laps != 1.0 {
            return Err(c.err(
                "path.laps",
                format!("{laps}: a per-point yaw is given for one lap"),
            ));
        }
    }
    if z.is_none() && yaw.is_none() {
        return Ok(*curve);
    }
    Ok(PathSpec::Task { curve, z, yaw })
}

/// `path.laps`: > 0 and at most [`MAX_LAPS`].
fn laps(c: &Check, v: f64) -> Result<f64, ScenarioError> {
    let laps = c.positive("path.laps", v)?;
    if laps > MAX_LAPS {
        return Err(c.err("path.laps", format!("{laps} must be ≤ {MAX_LAPS}")));
    }
    Ok(laps)
}

/// `path.direction`: `"ccw"` (the default) or `"cw"`. (By hand, not a serde enum: serde's
/// error would name the line, not `path.direction`.)
fn direction(c: &Check, v: &Option<String>) -> Result<bool, ScenarioError> {
    match v.as_deref() {
        None | Some("ccw") => Ok(true),
        Some("cw") => Ok(false),
        Some(other) => Err(c.err(
            "path.direction",
            format!("'{other}' must be \"ccw\" or \"cw\""),
        )),
    }
}

/// The keys a circle, a cylinder and an ellipse share: `center`, `start_angle` (reduced
/// modulo 2π: a huge angle is the same point, and the path maps need an angle whose sine and
/// cosine still carry precision), `direction` and `laps` (at most 100).
fn round_path(c: &Check, p: &RawPath) -> Result<([f64; 2], f64, bool, f64), ScenarioError> {
    let center = c.need_pair("path.center", &p.center)?;
    let start_angle = c
        .finite("path.start_angle", p.start_angle.unwrap_or(0.0))?
        .rem_euclid(std::f64::consts::TAU);
    let ccw = direction(c, &p.direction)?;
    let laps = laps(c, p.laps.unwrap_or(1.0))?;
    Ok((center, start_angle, ccw, laps))
}

/// Largest points file, bytes.
pub(crate) const MAX_POINTS_FILE: u64 = 16 << 20;

/// Most points of a spline or polyline (`path.points` or `path.points_file`): bounds the time
/// of building and checking the curve (a closed one for crossing itself) and of planning it.
pub const MAX_CURVE_POINTS: usize = 20_000;

/// A line of an input file as shown in a message: its first 80 characters, control
/// characters escaped.
fn shown_line(line: &str) -> String {
    let mut s: String = line.chars().take(80).flat_map(char::escape_debug).collect();
    if line.chars().count() > 80 {
        s.push('…');
    }
    s
}

/// The points of a spline or polyline and the field they came from.
struct CurvePoints {
    field: &'static str,
    /// `[x, y, 0]` for planar points.
    points: Vec<[f64; 3]>,
    /// 2 or 3.
    dim: usize,
    closed: bool,
    laps: f64,
    /// The per-point yaw (points given as `[x, y, z, ψ]`), rad.
    yaw: Option<Vec<f64>>,
}

impl CurvePoints {
    /// The curve with its per-point yaw, where the points carry one.
    fn with_yaw(&mut self, curve: PathSpec, z: Option<f64>) -> PathSpec {
        match self.yaw.take() {
            Some(v) => PathSpec::Task {
                curve: Box::new(curve),
                z,
                yaw: Some(YawSpec::Points(v)),
            },
            None => curve,
        }
    }

    /// The points as `[x, y]` (of a planar curve).
    fn planar(&self) -> Vec<[f64; 2]> {
        self.points.iter().map(|p| [p[0], p[1]]).collect()
    }
}

/// The keys a spline and a polyline share: `points` or `points_file` (one `x,y` per line;
/// blank lines and `#` comments skipped), `closed`, `laps` (closed only).
fn points_spec(c: &Check, p: &RawPath, base: &Path) -> Result<CurvePoints, ScenarioError> {
    let closed = p.closed.unwrap_or(false);
    let (field, raw): (&str, Vec<Vec<f64>>) = match (&p.points, &p.points_file) {
        (Some(_), Some(_)) => {
            return Err(c.err("path.points_file", "give points or points_file, not both"))
        }
        (None, None) => return Err(c.err("path.points", "is required (or points_file)")),
        (Some(pts), None) => ("path.points", pts.clone()),
        (None, Some(name)) => {
            let csv = base.join(name);
            // Refuses a FIFO, a device (also through a link) and a file over the limit before
            // reading it.
            let text = crate::input::read_text(&csv, MAX_POINTS_FILE)
                .map_err(|e| c.err("path.points_file", format!("{}: {e}", csv.display())))?;
            // The csv crate reads the rows (comments `#`, blank lines, fields trimmed, rows of
            // 2 or 3 fields); a row that is blank after trimming is skipped as before.
            let mut reader = csv::ReaderBuilder::new()
                .has_headers(false)
                .flexible(true)
                .comment(Some(b'#'))
                .trim(csv::Trim::All)
                .from_reader(text.as_bytes());
            let mut pts = Vec::new();
            for record in reader.records() {
                let record = record.map_err(|e| {
                    let line = e.position().map_or(0, |p| p.line());
                    c.err(
                        "path.points_file",
                        format!("{} line {line}: not CSV ({e})", csv.display()),
                    )
                })?;
                let line = record.position().map_or(0, |p| p.line());
                let first = record.get(0).unwrap_or("");
                if (record.len() == 1 && first.is_empty()) || first.starts_with('#') {
                    continue;
                }
                if pts.len() == MAX_CURVE_POINTS {
                    return Err(c.err(
                        "path.points_file",
                        format!(
                            "{} line {line}: more than {MAX_CURVE_POINTS} points (the limit of a spline or polyline)",
                            csv.display(),
                        ),
                    ));
                }
                let row: Result<Vec<f64>, _> = record.iter().map(str::parse::<f64>).collect();
                match row {
                    Ok(r) if (2..=4).contains(&r.len()) => pts.push(r),
                    _ => {
                        let shown: Vec<&str> = record.iter().collect();
                        return Err(c.err(
                            "path.points_file",
                            format!(
                                "{} line {line}: '{}' is not x,y or x,y,z (or x,y,z,yaw)",
                                csv.display(),
                                shown_line(&shown.join(","))
                            ),
                        ));
                    }
                }
            }
            ("path.points_file", pts)
        }
    };
    if raw.len() > MAX_CURVE_POINTS {
        return Err(c.err(
            field,
            format!(
                "{} points, more than the limit of {MAX_CURVE_POINTS} of a spline or polyline",
                raw.len()
            ),
        ));
    }
    // Every point [x, y] (a planar curve, n = 2) or every point [x, y, z] (n = 3).
    // Or every point [x, y, z, ψ]: the tool's yaw per point (rad).
    let dim = raw.first().map_or(2, |v| v.len());
    let mut points = Vec::with_capacity(raw.len());
    let mut yaw = Vec::new();
    for (k, v) in raw.iter().enumerate() {
        match v.as_slice() {
            [x, y] if dim == 2 => points.push([*x, *y, 0.0]),
            [x, y, z] if dim == 3 => points.push([*x, *y, *z]),
            [x, y, z, psi] if dim == 4 => {
                if !psi.is_finite() {
                    return Err(c.err(
                        field,
                        format!("point {k} {v:?}: the yaw {psi} is not finite"),
                    ));
                }
                points.push([*x, *y, *z]);
                yaw.push(*psi);
            }
            _ => {
                return Err(c.err(
                    field,
                    format!(
                        "point {k} {v:?} is not {}",
                        match dim {
                            3 => "[x, y, z] like point 0",
                            4 => "[x, y, z, ψ] like point 0",
                            _ => "[x, y] like point 0 (or give every point as [x, y, z])",
                        }
                    ),
                ))
            }
        }
    }
    let (dim, yaw) = if dim == 4 {
        (3, Some(yaw))
    } else {
        (dim, None)
    };
    let laps = match p.laps {
        Some(_) if !closed => {
            return Err(c.err("path.laps", "only a closed curve has laps"));
        }
        Some(l) => laps(c, l)?,
        None => 1.0,
    };
    Ok(CurvePoints {
        field,
        points,
        dim,
        closed,
        laps,
        yaw,
    })
}

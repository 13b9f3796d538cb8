//! The desired path as plant-side geometry: a parry3d polyline for point projection, with
//! arc length along it. Independent of every controller's own path-coordinate estimate.

use parry3d::math::Vector;
use parry3d::query::{PointQuery, PointQueryWithLocation};
use parry3d::shape::{Polyline, Segment};

use crate::path::PathMap;

/// Segments per unit of the path's length (m⁻¹): 50 µm chords, whose error on a curve of
/// curvature κ is at most `h² κ / 8` = 0.31 nm × κ (0.003 µm on the reference circle, 0.01 µm on
/// the 30 mm blends of `pick_and_place.toml`; below 1 µm wherever the radius of curvature is
/// above 0.3 mm), beside the f32 vertices' own rounding of about 0.03 µm at 0.5 m.
const SEGMENTS_PER_METRE: f64 = 20_000.0;

/// The desired path in the world: a fine polyline of its points (planar paths at height `z`).
pub struct PathGeometry {
    polyline: Polyline,
    points: Vec<[f64; 3]>,
    /// Arc length at each vertex, m.
    arc: Vec<f64>,
    length: f64,
    /// The tool's desired yaw `ψ_d` at each vertex, rad (a path with a yaw, n = 4; else empty).
    yaw: Vec<f64>,
}

impl PathGeometry {
    /// The polyline of `path` (planar paths at height `z`, m).
    pub fn new(path: &dyn PathMap, z: f64) -> Self {
        let count = ((path.length() * SEGMENTS_PER_METRE).ceil() as usize).clamp(512, 400_000);
        let points = path.polyline(count, z);
        let n = path.dim();
        let yaw = if n == 4 {
            let (s0, sf) = path.s_range();
            (0..=count)
                .map(|k| {
                    let mut q = [0.0; 4];
                    path.desired_point(s0 + (sf - s0) * k as f64 / count as f64, &mut q);
                    q[3]
                })
                .collect()
        } else {
            Vec::new()
        };
        let mut arc = Vec::with_capacity(points.len());
        let mut acc = 0.0;
        for (i, p) in points.iter().enumerate() {
            if i > 0 {
                let q = points[i - 1];
                acc +=
                    ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt();
            }
            arc.push(acc);
        }
        let vertices = points
            .iter()
            .map(|p| Vector::new(p[0] as f32, p[1] as f32, p[2] as f32))
            .collect();
        PathGeometry {
            polyline: Polyline::new(vertices, None),
            points,
            arc,
            length: acc,
            yaw,
        }
    }

    /// Whether the path carries the tool's yaw.
    pub fn has_yaw(&self) -> bool {
        !self.yaw.is_empty()
    }

    /// The tool's yaw error `|ψ − ψ_d|` (on the nearest copy, rad) at the path point of arc
    /// length `progress` on `segment` (what [`Self::progress`] returned and set), `ψ_d`
    /// interpolated linearly between the segment's vertices. NaN without a yaw.
    pub fn yaw_error(&self, yaw: f64, progress: f64, segment: usize) -> f64 {
        if self.yaw.is_empty() {
            return f64::NAN;
        }
        let k = segment.min(self.yaw.len() - 2);
        let span = self.arc[k + 1] - self.arc[k];
        let t = if span > 0.0 {
            ((progress - self.arc[k]) / span).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let want = self.yaw[k] + t * (self.yaw[k + 1] - self.yaw[k]);
        let e = yaw - want;
        (e - std::f64::consts::TAU * (e / std::f64::consts::TAU).round()).abs()
    }

    /// Length of the desired path, m.
    pub fn length(&self) -> f64 {
        self.length
    }

    /// The end point of the path.
    pub fn end(&self) -> [f64; 3] {
        *self.points.last().unwrap_or(&[0.0; 3])
    }

    /// The start point.
    pub fn start(&self) -> [f64; 3] {
        self.points[0]
    }

    /// The points of the polyline (for drawing).
    pub fn points(&self) -> &[[f64; 3]] {
        &self.points
    }

    /// Distance from `p` to the path (parry3d point projection onto the polyline), m.
    pub fn distance(&self, p: [f64; 3]) -> f64 {
        let q = Vector::new(p[0] as f32, p[1] as f32, p[2] as f32);
        // f32 round-off can make a point on the polyline come out a hair below zero.
        (self.polyline.distance_to_local_point(q, false) as f64).max(0.0)
    }

    /// [`Self::distance`], the same value to the bit, found faster from a segment `near` the
    /// nearest one (the one [`Self::progress`] last returned): that segment's distance bounds the
    /// polyline's BVH search, which then visits only the nodes that could hold a nearer one.
    pub fn distance_near(&self, p: [f64; 3], near: usize) -> f64 {
        let q = Vector::new(p[0] as f32, p[1] as f32, p[2] as f32);
        // The bound: parry's own cost of the hint segment, the one its search computes for that
        // leaf, so the global minimum is at most it and strictly below the next float up.
        let seed = self
            .polyline
            .segment(near as u32)
            .project_local_point(q, false);
        let bound = (seed.point - q).length().next_up();
        let proj = match self
            .polyline
            .project_local_point_and_get_location_with_max_dist(q, false, bound)
        {
            Some((proj, _)) => proj,
            // Only when nothing is finite (a diverged arm): the unbounded search's answer.
            None => self.polyline.project_local_point(q, false),
        };
        // As parry's `distance_to_local_point`, then the same clamp as `distance`.
        let dist = (q - proj.point).length();
        let signed = if !proj.is_inside { dist } else { -dist };
        (signed as f64).max(0.0)
    }

    /// Arc length (m) of the point of the path nearest `p` among the segments near
    /// `*segment` (updated): progress that follows the motion even where laps overlap.
    pub fn progress(&self, p: [f64; 3], segment: &mut usize) -> f64 {
        let last = self.points.len() - 2;
        let lo = segment.saturating_sub(64);
        let hi = (*segment + 64).min(last);
        let mut best = (f64::INFINITY, *segment, 0.0);
        for k in lo..=hi {
            let a = self.points[k];
            let b = self.points[k + 1];
            let ab = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
            let len2 = ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2];
            let t = if len2 > 0.0 {
                (((p[0] - a[0]) * ab[0] + (p[1] - a[1]) * ab[1] + (p[2] - a[2]) * ab[2]) / len2)
                    .clamp(0.0, 1.0)
            } else {
                0.0
            };
            let d2 = (a[0] + t * ab[0] - p[0]).powi(2)
                + (a[1] + t * ab[1] - p[1]).powi(2)
                + (a[2] + t * ab[2] - p[2]).powi(2);
            if d2 < best.0 {
                best = (d2, k, t);
            }
        }
        *segment = best.1;
        let k = best.1;
        self.arc[k] + best.2 * (self.arc[k + 1] - self.arc[k])
    }

    /// A segment of the polyline as parry3d sees it.
    pub fn segment(&self, k: usize) -> Segment {
        self.polyline.segment(k as u32)
    }
}

//! Foxglove messages in their JSON form: field for field the messages of the `foxglove`
//! crate, serialised the way Foxglove's JSON schemas describe them (times as `{sec, nsec}`,
//! enums as integers, every non-optional field present). The schemas come from
//! [`foxglove_schema`](super::foxglove_schema); the recording tests validate every message
//! against them.

use serde::Serialize;

/// A time, or a `google.protobuf.Timestamp`: `{sec, nsec}`.
#[derive(Debug, Clone, Copy, Serialize, PartialEq, Eq)]
pub struct Time {
    pub sec: u32,
    pub nsec: u32,
}

impl Time {
    /// From nanoseconds (saturating at `u32::MAX` seconds).
    pub fn from_nanos(ns: u64) -> Self {
        Time {
            sec: (ns / 1_000_000_000).min(u32::MAX as u64) as u32,
            nsec: (ns % 1_000_000_000) as u32,
        }
    }
}

/// `foxglove.Vector3` (also `foxglove.Point3`), m.
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct Vector3 {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

impl From<[f64; 3]> for Vector3 {
    fn from(v: [f64; 3]) -> Self {
        Vector3 {
            x: v[0],
            y: v[1],
            z: v[2],
        }
    }
}

/// `foxglove.Quaternion` (x, y, z, w).
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct Quaternion {
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub w: f64,
}

impl Quaternion {
    pub const IDENTITY: Quaternion = Quaternion {
        x: 0.0,
        y: 0.0,
        z: 0.0,
        w: 1.0,
    };
}

impl From<[f64; 4]> for Quaternion {
    fn from(q: [f64; 4]) -> Self {
        Quaternion {
            x: q[0],
            y: q[1],
            z: q[2],
            w: q[3],
        }
    }
}

/// `foxglove.Pose`.
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct Pose {
    pub position: Vector3,
    pub orientation: Quaternion,
}

impl Pose {
    pub const IDENTITY: Pose = Pose {
        position: Vector3 {
            x: 0.0,
            y: 0.0,
            z: 0.0,
        },
        orientation: Quaternion::IDENTITY,
    };
}

/// `foxglove.Color`, components in [0, 1].
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct Color {
    pub r: f64,
    pub g: f64,
    pub b: f64,
    pub a: f64,
}

impl From<[f32; 4]> for Color {
    fn from(c: [f32; 4]) -> Self {
        Color {
            r: c[0] as f64,
            g: c[1] as f64,
            b: c[2] as f64,
            a: c[3] as f64,
        }
    }
}

/// A type with no values: the element of the lists a message leaves empty.
#[derive(Debug, Clone, Copy, Serialize)]
pub enum Never {}

/// An empty list of anything.
pub const NONE: &[Never] = &[];

/// `foxglove.FrameTransform`: the pose of `child_frame_id` in `parent_frame_id`.
#[derive(Debug, Clone, Serialize)]
pub struct FrameTransform<'a> {
    pub timestamp: Time,
    pub parent_frame_id: &'a str,
    pub child_frame_id: &'a str,
    pub translation: Vector3,
    pub rotation: Quaternion,
}

/// `foxglove.FrameTransforms`.
#[derive(Debug, Clone, Serialize)]
pub struct FrameTransforms<'a> {
    pub transforms: &'a [FrameTransform<'a>],
}

/// `foxglove.PoseInFrame`.
#[derive(Debug, Clone, Serialize)]
pub struct PoseInFrame<'a> {
    pub timestamp: Time,
    pub frame_id: &'a str,
    pub pose: Pose,
}

/// `foxglove.LinePrimitive` type `LINE_STRIP`.
pub const LINE_STRIP: i32 = 0;
/// `foxglove.LinePrimitive` type `LINE_LIST`: point pairs, one segment each.
pub const LINE_LIST: i32 = 2;

/// `foxglove.LinePrimitive`.
#[derive(Debug, Clone, Serialize)]
pub struct LinePrimitive<'a> {
    #[serde(rename = "type")]
    pub kind: i32,
    pub pose: Pose,
    pub thickness: f64,
    pub scale_invariant: bool,
    pub points: &'a [Vector3],
    pub color: Color,
    pub colors: &'a [Never],
    pub indices: &'a [Never],
}

/// `foxglove.CubePrimitive`: a box of `size` (m) centred at `pose`.
#[derive(Debug, Clone, Serialize)]
pub struct CubePrimitive {
    pub pose: Pose,
    pub size: Vector3,
    pub color: Color,
}

/// `foxglove.SpherePrimitive`: an ellipsoid of diameters `size` (m).
#[derive(Debug, Clone, Serialize)]
pub struct SpherePrimitive {
    pub pose: Pose,
    pub size: Vector3,
    pub color: Color,
}

/// `foxglove.CylinderPrimitive`: axis along local z; `size` = (diameter x, diameter y,
/// height), m.
#[derive(Debug, Clone, Serialize)]
pub struct CylinderPrimitive {
    pub pose: Pose,
    pub size: Vector3,
    pub bottom_scale: f64,
    pub top_scale: f64,
    pub color: Color,
}

/// `foxglove.TextPrimitive`.
#[derive(Debug, Clone, Serialize)]
pub struct TextPrimitive<'a> {
    pub pose: Pose,
    pub billboard: bool,
    pub font_size: f64,
    pub scale_invariant: bool,
    pub color: Color,
    pub text: &'a str,
}

/// `foxglove.SceneEntity`. A zero `lifetime` keeps it until replaced.
#[derive(Debug, Clone, Serialize)]
pub struct SceneEntity<'a> {
    pub timestamp: Time,
    pub frame_id: &'a str,
    pub id: &'a str,
    pub lifetime: Time,
    pub frame_locked: bool,
    pub metadata: &'a [Never],
    pub arrows: &'a [Never],
    pub cubes: &'a [CubePrimitive],
    pub spheres: &'a [SpherePrimitive],
    pub cylinders: &'a [CylinderPrimitive],
    pub lines: &'a [LinePrimitive<'a>],
    pub triangles: &'a [Never],
    pub texts: &'a [TextPrimitive<'a>],
    pub models: &'a [Never],
}

impl<'a> SceneEntity<'a> {
    /// An entity with no primitives.
    pub fn empty(timestamp: Time, frame_id: &'a str, id: &'a str) -> Self {
        SceneEntity {
            timestamp,
            frame_id,
            id,
            lifetime: Time { sec: 0, nsec: 0 },
            frame_locked: false,
            metadata: NONE,
            arrows: NONE,
            cubes: &[],
            spheres: &[],
            cylinders: &[],
            lines: &[],
            triangles: NONE,
            texts: &[],
            models: NONE,
        }
    }
}

/// `foxglove.SceneUpdate`.
#[derive(Debug, Clone, Serialize)]
pub struct SceneUpdate<'a> {
    pub deletions: &'a [Never],
    pub entities: &'a [SceneEntity<'a>],
}

//! The arm's URDF visual geometry, for drawing: boxes, cylinders, capsules and spheres with
//! their origins (in the link frame) and colours; STL and OBJ meshes where the file can be
//! found and read (`package://NAME/...` resolved by the package paths, other names relative to
//! the URDF's directory); and the *link lines*, one segment per URDF joint from the parent
//! link's origin to the joint origin, drawn when the URDF has nothing else to draw or a mesh
//! could not be loaded.
//!
//! [`LinkVisuals::top_view`] projects the shapes onto the world xy plane for a view looking
//! down −z: a shape whose footprint is long becomes a thick segment (a capsule outline), a
//! round one a disc; [`LinkVisuals::mesh_outlines`] gives the convex outline of each mesh seen
//! from above, and [`LinkVisuals::link_lines`] the link lines in the world.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use nalgebra::{Isometry3, Point3, Quaternion, Translation3, UnitQuaternion, Vector3};
use rapier3d_urdf::urdf_rs;

use crate::model::chain::urdf_pose;
use crate::model::UrdfSource;

/// A drawable shape in its visual frame (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    /// Full edge lengths.
    Box {
        size: [f64; 3],
    },
    /// Axis along the local z.
    Cylinder {
        radius: f64,
        length: f64,
    },
    Capsule {
        radius: f64,
        length: f64,
    },
    Sphere {
        radius: f64,
    },
}

/// One `<visual>` of a link.
#[derive(Debug, Clone)]
pub struct Visual {
    /// Index into `robot.links`.
    pub link: usize,
    /// Pose of the shape in the link frame.
    pub origin: Isometry3<f64>,
    pub shape: Shape,
    /// RGBA in [0, 1].
    pub rgba: [f32; 4],
}

/// A shape seen from above, in world xy (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TopShape {
    /// A thick segment from `a` to `b`, half-width `radius`.
    Bar {
        a: [f64; 2],
        b: [f64; 2],
        radius: f64,
    },
    /// A disc.
    Disc { center: [f64; 2], radius: f64 },
}

/// Default colour of a visual without a material.
const GREY: [f32; 4] = [0.6, 0.6, 0.65, 1.0];

/// A mesh `<visual>` whose file was found and read.
#[derive(Debug, Clone)]
pub struct MeshVisual {
    /// Index into `robot.links`.
    pub link: usize,
    /// Pose of the mesh in the link frame.
    pub origin: Isometry3<f64>,
    /// The URDF `<mesh scale>` (1 1 1 when absent).
    pub scale: [f64; 3],
    /// The file's contents (logged as they are: Rerun's `Asset3D` decodes them).
    pub contents: Arc<Vec<u8>>,
    /// `model/stl` or `model/obj`.
    pub media_type: &'static str,
    /// Its distinct vertices, in the mesh's frame, scaled (for the outline seen from above).
    pub vertices: Arc<Vec<[f64; 3]>>,
    pub rgba: [f32; 4],
}

/// One URDF joint as a link line: from the origin of link `parent` to `end`, the joint's
/// origin in that link's frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkLine {
    pub parent: usize,
    pub end: [f64; 3],
}

/// Largest mesh file read for drawing, bytes.
pub const MAX_MESH_BYTES: u64 = 64 << 20;
/// Most triangles of a mesh drawn as a mesh; a larger one is drawn as its bounding box (a
/// warning says so), so that its outline per frame stays cheap.
pub const MAX_MESH_TRIANGLES: usize = 100_000;

/// A mesh file as read once (every `<visual>` naming it shares it).
struct MeshFile {
    contents: Arc<Vec<u8>>,
    media_type: &'static str,
    raw: Vec<[f32; 3]>,
}

/// Every drawable visual of a robot, in link order.
#[derive(Debug, Clone, Default)]
pub struct LinkVisuals {
    pub visuals: Vec<Visual>,
    /// Link names, in `robot.links` order.
    pub link_names: Vec<String>,
    /// The mesh visuals that could be loaded.
    pub meshes: Vec<MeshVisual>,
    /// One line per URDF joint (see [`LinkLine`]).
    pub lines: Vec<LinkLine>,
    /// Whether the link lines are drawn: the URDF has no drawable visual, or one of its meshes
    /// could not be loaded.
    pub draw_lines: bool,
    /// The meshes that could not be loaded, one line each (file and why).
    pub warnings: Vec<String>,
}

impl LinkVisuals {
    /// The primitive shapes only: meshes are not loaded (they count as not drawable).
    pub fn from_urdf(urdf: &UrdfSource) -> Self {
        Self::load(urdf, None)
    }

    /// The shapes, and with `packages` (package name → directory) the mesh visuals that can be
    /// read; without, meshes are not looked for.
    pub fn load(urdf: &UrdfSource, packages: Option<&[(String, PathBuf)]>) -> Self {
        let robot = &urdf.robot;
        let mut visuals = Vec::new();
        let mut meshes = Vec::new();
        let mut warnings = Vec::new();
        let mut unloaded = 0usize;
        let dir = urdf.file.parent().unwrap_or(Path::new("."));
        // Each file read once, whatever number of visuals name it.
        let mut files: std::collections::HashMap<PathBuf, Result<Arc<MeshFile>, String>> =
            Default::default();
        for (i, link) in robot.links.iter().enumerate() {
            for v in &link.visual {
                let shape = match &v.geometry {
                    urdf_rs::Geometry::Box { size } => Shape::Box { size: size.0 },
                    urdf_rs::Geometry::Cylinder { radius, length } => Shape::Cylinder {
                        radius: *radius,
                        length: *length,
                    },
                    urdf_rs::Geometry::Capsule { radius, length } => Shape::Capsule {
                        radius: *radius,
                        length: *length,
                    },
                    urdf_rs::Geometry::Sphere { radius } => Shape::Sphere { radius: *radius },
                    urdf_rs::Geometry::Mesh { filename, scale } => {
                        let Some(packages) = packages else {
                            unloaded += 1;
                            continue;
                        };
                        let scale = scale.as_ref().map_or([1.0; 3], |s| s.0);
                        let loaded = resolve_mesh(filename, dir, packages).and_then(|file| {
                            files
                                .entry(file.clone())
                                .or_insert_with(|| read_mesh(&file).map(Arc::new))
                                .clone()
                        });
                        match loaded {
                            Ok(m) if m.raw.len() / 3 > MAX_MESH_TRIANGLES => {
                                // Its bounding box, scaled, about the box's centre.
                                let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
                                for p in &m.raw {
                                    for d in 0..3 {
                                        lo[d] = lo[d].min(p[d] as f64 * scale[d]);
                                        hi[d] = hi[d].max(p[d] as f64 * scale[d]);
                                    }
                                }
                                let centre = Translation3::new(
                                    0.5 * (lo[0] + hi[0]),
                                    0.5 * (lo[1] + hi[1]),
                                    0.5 * (lo[2] + hi[2]),
                                );
                                warnings.push(format!(
                                    "link '{}': mesh '{}' has {} triangles, more than {MAX_MESH_TRIANGLES}: drawn as its bounding box",
                                    link.name,
                                    filename.escape_debug(),
                                    m.raw.len() / 3
                                ));
                                visuals.push(Visual {
                                    link: i,
                                    origin: urdf_pose(&v.origin) * centre,
                                    shape: Shape::Box {
                                        size: [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]],
                                    },
                                    rgba: colour(robot, v.material.as_ref()),
                                });
                            }
                            Ok(m) => meshes.push(MeshVisual {
                                link: i,
                                origin: urdf_pose(&v.origin),
                                scale,
                                contents: m.contents.clone(),
                                media_type: m.media_type,
                                vertices: Arc::new(distinct_scaled(&m.raw, scale)),
                                rgba: colour(robot, v.material.as_ref()),
                            }),
                            Err(why) => {
                                unloaded += 1;
                                warnings.push(format!(
                                    "link '{}': mesh '{}' is drawn as link lines: {why}",
                                    link.name,
                                    filename.escape_debug()
                                ));
                            }
                        }
                        continue;
                    }
                };
                visuals.push(Visual {
                    link: i,
                    origin: urdf_pose(&v.origin),
                    shape,
                    rgba: colour(robot, v.material.as_ref()),
                });
            }
        }
        let lines = robot
            .joints
            .iter()
            .filter_map(|j| {
                let parent = urdf.link_index(&j.parent.link)?;
                Some(LinkLine {
                    parent,
                    end: j.origin.xyz.0,
                })
            })
            .collect();
        let draw_lines = unloaded > 0 || (visuals.is_empty() && meshes.is_empty());
        LinkVisuals {
            visuals,
            link_names: robot.links.iter().map(|l| l.name.clone()).collect(),
            meshes,
            lines,
            draw_lines,
            warnings,
        }
    }

    /// The link lines in the world with the links at `poses` (see [`Self::top_view`]), as
    /// segment end points; `out` is cleared first. Empty unless [`Self::draw_lines`].
    pub fn link_lines(&self, poses: &[([f64; 3], [f64; 4])], out: &mut Vec<[[f64; 3]; 2]>) {
        out.clear();
        if !self.draw_lines {
            return;
        }
        for l in &self.lines {
            let Some(&(p, q)) = poses.get(l.parent) else {
                continue;
            };
            let pose = link_pose(p, q);
            let a = pose.translation.vector;
            let b = pose * Point3::from(l.end);
            out.push([[a.x, a.y, a.z], [b.x, b.y, b.z]]);
        }
    }

    /// The outline of each loaded mesh seen from above (the convex hull of its vertices
    /// projected on world xy, closed) with its colour; `out` is cleared first.
    pub fn mesh_outlines(
        &self,
        poses: &[([f64; 3], [f64; 4])],
        out: &mut Vec<(Vec<[f64; 2]>, [f32; 4])>,
    ) {
        out.clear();
        for m in &self.meshes {
            let Some(&(p, q)) = poses.get(m.link) else {
                continue;
            };
            let pose = link_pose(p, q) * m.origin;
            let pts: Vec<[f64; 2]> = m
                .vertices
                .iter()
                .map(|v| {
                    let w = pose * Point3::from(*v);
                    [w.x, w.y]
                })
                .collect();
            let mut hull = convex_hull_2d(pts);
            if let Some(first) = hull.first().copied() {
                hull.push(first);
            }
            out.push((hull, m.rgba));
        }
    }

    /// The visuals seen from above with the links at `poses` (world position, quaternion
    /// xyzw, in link order); `out` is cleared first. Visuals of links without a pose are
    /// skipped.
    pub fn top_view(&self, poses: &[([f64; 3], [f64; 4])], out: &mut Vec<(TopShape, [f32; 4])>) {
        out.clear();
        for v in &self.visuals {
            let Some(&(p, q)) = poses.get(v.link) else {
                continue;
            };
            let pose = link_pose(p, q) * v.origin;
            out.push((top_shape(&pose, v.shape), v.rgba));
        }
    }
}

/// A link pose from a position and a quaternion xyzw.
pub fn link_pose(p: [f64; 3], q: [f64; 4]) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(p[0], p[1], p[2]),
        UnitQuaternion::from_quaternion(Quaternion::new(q[3], q[0], q[1], q[2])),
    )
}

/// Where a URDF mesh file is: `package://NAME/rest` under the directory of package NAME,
/// `file://path` as written, anything else relative to the URDF's directory.
pub fn resolve_mesh(
    filename: &str,
    urdf_dir: &Path,
    packages: &[(String, PathBuf)],
) -> Result<PathBuf, String> {
    if let Some(rest) = filename.strip_prefix("package://") {
        let (name, tail) = rest.split_once('/').unwrap_or((rest, ""));
        let Some((_, dir)) = packages.iter().find(|(n, _)| n == name) else {
            return Err(format!(
                "package '{name}' has no directory (give --package-path {name}=DIR or robot.package_paths = {{ {name} = \"DIR\" }})"
            ));
        };
        Ok(dir.join(tail))
    } else if let Some(path) = filename.strip_prefix("file://") {
        Ok(PathBuf::from(path))
    } else {
        Ok(urdf_dir.join(filename))
    }
}

/// Reads a mesh file (a regular file of at most [`MAX_MESH_BYTES`]: a FIFO or a device, also
/// through a link, is refused before reading) and its vertices.
fn read_mesh(file: &Path) -> Result<MeshFile, String> {
    let ext = file
        .extension()
        .map(|e| e.to_string_lossy().to_lowercase())
        .unwrap_or_default();
    let media_type = match ext.as_str() {
        "stl" => "model/stl",
        "obj" => "model/obj",
        other => return Err(format!("'.{other}' meshes are not drawn (STL and OBJ are)")),
    };
    crate::input::regular_file(file, MAX_MESH_BYTES)
        .map_err(|e| format!("{}: {e}", file.display()))?;
    let contents = std::fs::read(file).map_err(|e| format!("{}: {e}", file.display()))?;
    let raw = if media_type == "model/stl" {
        stl_vertices(&contents)
    } else {
        obj_vertices(&contents)
    }
    .map_err(|e| format!("{}: {e}", file.display()))?;
    if raw.is_empty() {
        return Err(format!("{}: no vertices", file.display()));
    }
    Ok(MeshFile {
        contents: Arc::new(contents),
        media_type,
        raw,
    })
}

/// The distinct vertices of a mesh, scaled.
fn distinct_scaled(raw: &[[f32; 3]], scale: [f64; 3]) -> Vec<[f64; 3]> {
    let mut keyed: Vec<[u32; 3]> = raw.iter().map(|v| v.map(f32::to_bits)).collect();
    keyed.sort_unstable();
    keyed.dedup();
    keyed
        .iter()
        .map(|k| {
            [
                f32::from_bits(k[0]) as f64 * scale[0],
                f32::from_bits(k[1]) as f64 * scale[1],
                f32::from_bits(k[2]) as f64 * scale[2],
            ]
        })
        .collect()
}

/// The vertices of an STL file, binary or ASCII.
pub fn stl_vertices(bytes: &[u8]) -> Result<Vec<[f32; 3]>, String> {
    if bytes.len() >= 84 {
        let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as u64;
        if 84 + 50 * n == bytes.len() as u64 {
            let mut out = Vec::with_capacity(3 * n as usize);
            for t in 0..n as usize {
                let base = 84 + 50 * t + 12;
                for k in 0..3 {
                    let mut v = [0f32; 3];
                    for (c, x) in v.iter_mut().enumerate() {
                        let o = base + 12 * k + 4 * c;
                        *x = f32::from_le_bytes([
                            bytes[o],
                            bytes[o + 1],
                            bytes[o + 2],
                            bytes[o + 3],
                        ]);
                    }
                    if v.iter().any(|x| !x.is_finite()) {
                        return Err(format!("triangle {t} has a vertex that is not finite"));
                    }
                    out.push(v);
                }
            }
            return Ok(out);
        }
    }
    let text = std::str::from_utf8(bytes)
        .map_err(|_| "neither a binary STL (wrong size for its triangle count) nor ASCII")?;
    if !text.trim_start().starts_with("solid") {
        return Err(
            "neither a binary STL (wrong size for its triangle count) nor ASCII STL".into(),
        );
    }
    let mut out = Vec::new();
    for (k, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        if words.next() == Some("vertex") {
            out.push(three_numbers(words, k + 1)?);
        }
    }
    Ok(out)
}

/// The vertices (`v x y z` lines) of an OBJ file.
pub fn obj_vertices(bytes: &[u8]) -> Result<Vec<[f32; 3]>, String> {
    let text = std::str::from_utf8(bytes).map_err(|_| "an OBJ file must be text")?;
    let mut out = Vec::new();
    for (k, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        if words.next() == Some("v") {
            out.push(three_numbers(words, k + 1)?);
        }
    }
    Ok(out)
}

fn three_numbers<'a>(
    mut words: impl Iterator<Item = &'a str>,
    line: usize,
) -> Result<[f32; 3], String> {
    let mut v = [0f32; 3];
    for x in &mut v {
        *x = words
            .next()
            .and_then(|w| w.parse::<f32>().ok())
            .filter(|x| x.is_finite())
            .ok_or_else(|| format!("line {line}: a vertex needs three finite numbers"))?;
    }
    Ok(v)
}

/// The convex hull of points in the plane, counter-clockwise (Andrew's monotone chain).
pub fn convex_hull_2d(mut pts: Vec<[f64; 2]>) -> Vec<[f64; 2]> {
    pts.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    pts.dedup();
    if pts.len() < 3 {
        return pts;
    }
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let mut hull: Vec<[f64; 2]> = Vec::with_capacity(2 * pts.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &[f64; 2]>> = if pass == 0 {
            Box::new(pts.iter())
        } else {
            Box::new(pts.iter().rev())
        };
        for &p in iter {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0
            {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    hull
}

/// The footprint of `shape` at `pose`, projected on world xy.
fn top_shape(pose: &Isometry3<f64>, shape: Shape) -> TopShape {
    let c = pose.translation.vector;
    let center = [c.x, c.y];
    let axis = |v: Vector3<f64>| {
        let w = pose.rotation * v;
        [w.x, w.y]
    };
    let len = |a: [f64; 2]| (a[0] * a[0] + a[1] * a[1]).sqrt();
    let bar = |half: [f64; 2], radius: f64| TopShape::Bar {
        a: [center[0] - half[0], center[1] - half[1]],
        b: [center[0] + half[0], center[1] + half[1]],
        radius,
    };
    match shape {
        Shape::Sphere { radius } => TopShape::Disc { center, radius },
        Shape::Cylinder { radius, length } | Shape::Capsule { radius, length } => {
            let half = axis(Vector3::z() * (0.5 * length));
            if len(half) <= 0.5 * radius {
                TopShape::Disc { center, radius }
            } else {
                bar(half, radius)
            }
        }
        Shape::Box { size } => {
            // The longest projected edge is the bar; the next one its width.
            let mut edges = [
                axis(Vector3::x() * (0.5 * size[0])),
                axis(Vector3::y() * (0.5 * size[1])),
                axis(Vector3::z() * (0.5 * size[2])),
            ];
            edges.sort_by(|a, b| len(*b).total_cmp(&len(*a)));
            let (long, wide) = (edges[0], len(edges[1]));
            if len(long) <= wide * 1.05 {
                TopShape::Disc {
                    center,
                    radius: len(long).max(wide),
                }
            } else {
                // The bar's round ends add `wide` at each end: shorten it to keep the length.
                let l = len(long);
                let k = ((l - wide) / l).max(0.0);
                bar([long[0] * k, long[1] * k], wide)
            }
        }
    }
}

fn colour(robot: &urdf_rs::Robot, material: Option<&urdf_rs::Material>) -> [f32; 4] {
    let Some(m) = material else {
        return GREY;
    };
    let rgba = m.color.as_ref().map(|c| c.rgba.0).or_else(|| {
        robot
            .materials
            .iter()
            .find(|g| g.name == m.name)
            .and_then(|g| g.color.as_ref().map(|c| c.rgba.0))
    });
    match rgba {
        Some(c) => [c[0] as f32, c[1] as f32, c[2] as f32, c[3] as f32],
        None => GREY,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_box_along_x_is_a_bar_along_its_length() {
        let pose = Isometry3::translation(0.15, 0.0, 0.0);
        let s = top_shape(
            &pose,
            Shape::Box {
                size: [0.3, 0.04, 0.02],
            },
        );
        let TopShape::Bar { a, b, radius } = s else {
            panic!("{s:?}")
        };
        assert!((radius - 0.02).abs() < 1e-12);
        // Ends at 0.02 and 0.28 so that the round caps reach 0 and 0.3.
        assert!(
            (a[0] - 0.02).abs() < 1e-12 && (b[0] - 0.28).abs() < 1e-12,
            "{a:?} {b:?}"
        );
    }

    #[test]
    fn a_vertical_cylinder_is_a_disc() {
        let s = top_shape(
            &Isometry3::identity(),
            Shape::Cylinder {
                radius: 0.04,
                length: 0.06,
            },
        );
        assert_eq!(
            s,
            TopShape::Disc {
                center: [0.0, 0.0],
                radius: 0.04
            }
        );
    }

    #[test]
    fn a_rotated_link_pose_rotates_the_footprint() {
        // Link rotated 90° about z: a box along the link x lies along world y.
        let q = UnitQuaternion::from_euler_angles(0.0, 0.0, std::f64::consts::FRAC_PI_2);
        let poses = [([0.0, 0.0, 0.0], [q.i, q.j, q.k, q.w])];
        let visuals = LinkVisuals {
            visuals: vec![Visual {
                link: 0,
                origin: Isometry3::translation(0.15, 0.0, 0.0),
                shape: Shape::Box {
                    size: [0.3, 0.04, 0.02],
                },
                rgba: GREY,
            }],
            link_names: vec!["l".into()],
            ..Default::default()
        };
        let mut out = Vec::new();
        visuals.top_view(&poses, &mut out);
        let TopShape::Bar { a, b, .. } = out[0].0 else {
            panic!()
        };
        assert!(a[0].abs() < 1e-12 && b[0].abs() < 1e-12);
        assert!((a[1] - 0.02).abs() < 1e-12 && (b[1] - 0.28).abs() < 1e-12);
    }

    #[test]
    fn the_hull_of_a_square_with_inner_points_is_its_corners() {
        let pts = vec![
            [0.0, 0.0],
            [1.0, 0.0],
            [0.5, 0.5],
            [1.0, 1.0],
            [0.0, 1.0],
            [0.2, 0.7],
            [1.0, 0.5],
        ];
        let hull = convex_hull_2d(pts);
        assert_eq!(hull, vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]);
    }

    /// A binary STL of `triangles` small triangles.
    fn stl(triangles: usize) -> Vec<u8> {
        let mut b = vec![0u8; 80];
        b.extend_from_slice(&(triangles as u32).to_le_bytes());
        for k in 0..triangles {
            b.extend_from_slice(&[0u8; 12]);
            let x = k as f32 * 1e-6;
            for v in [[x, 0.0, 0.0], [x, 0.01, 0.0], [x, 0.0, 0.01f32]] {
                for c in v {
                    b.extend_from_slice(&c.to_le_bytes());
                }
            }
            b.extend_from_slice(&[0u8; 2]);
        }
        b
    }

    /// A URDF whose one link has a visual per mesh file name.
    fn urdf_with_meshes(dir: &Path, files: &[&str]) -> UrdfSource {
        let visuals: String = files
            .iter()
            .map(|f| format!("<visual><geometry><mesh filename=\"{f}\"/></geometry></visual>"))
            .collect();
        let text = format!("<robot name=\"r\"><link name=\"base\">{visuals}</link></robot>");
        UrdfSource::from_str(&text, dir.join("r.urdf")).unwrap()
    }

    #[test]
    fn each_mesh_is_read_once_large_ones_are_boxes_and_fifos_are_refused() {
        // Issue 27, fault 12: 40 visuals naming one 60 MB STL read it 40 times (2.4 GB); a
        // 1 M-triangle STL made a 4 s run take 36 s. Fault 3: a FIFO as a mesh hung.
        let d = tempfile::tempdir().unwrap();
        std::fs::write(d.path().join("small.stl"), stl(10)).unwrap();
        std::fs::write(d.path().join("big.stl"), stl(MAX_MESH_TRIANGLES + 1)).unwrap();
        let fifo = d.path().join("pipe.stl");
        let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
        assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
        let mut names = vec!["small.stl"; 40];
        names.extend(["big.stl", "big.stl", "pipe.stl"]);
        let urdf = urdf_with_meshes(d.path(), &names);
        let v = LinkVisuals::load(&urdf, Some(&[]));
        assert_eq!(v.meshes.len(), 40);
        // One read: every visual shares the file's bytes.
        assert!(v
            .meshes
            .iter()
            .all(|m| Arc::ptr_eq(&m.contents, &v.meshes[0].contents)));
        // The large mesh as its bounding box, with a warning each.
        assert_eq!(v.visuals.len(), 2);
        let Shape::Box { size } = v.visuals[0].shape else {
            panic!("{:?}", v.visuals[0].shape)
        };
        assert!(
            (size[1] - 0.01).abs() < 1e-6 && (size[2] - 0.01).abs() < 1e-6,
            "{size:?}"
        );
        assert_eq!(
            v.warnings
                .iter()
                .filter(|w| w.contains("bounding box"))
                .count(),
            2,
            "{:?}",
            v.warnings
        );
        assert!(
            v.warnings
                .iter()
                .any(|w| w.contains("pipe.stl") && w.contains("not a regular file")),
            "{:?}",
            v.warnings
        );
    }

    #[test]
    fn stl_binary_and_ascii_give_their_vertices() {
        let mut bin = vec![0u8; 80];
        bin.extend_from_slice(&1u32.to_le_bytes());
        for v in [
            0.0f32, 0.0, 1.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0,
        ] {
            bin.extend_from_slice(&v.to_le_bytes());
        }
        bin.extend_from_slice(&[0, 0]);
        let v = stl_vertices(&bin).unwrap();
        assert_eq!(v, vec![[1.0, 2.0, 3.0], [4.0, 5.0, 6.0], [7.0, 8.0, 9.0]]);
        let ascii = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n";
        assert_eq!(stl_vertices(ascii.as_bytes()).unwrap().len(), 3);
        assert!(stl_vertices(b"not a mesh").is_err());
        let obj = "# cube\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
        assert_eq!(obj_vertices(obj.as_bytes()).unwrap().len(), 3);
        assert!(obj_vertices(b"v 1 x 2").is_err());
    }
}

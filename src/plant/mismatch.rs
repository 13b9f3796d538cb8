//! Model mismatch you can name (`[plant.mismatch]`): perturbations of the plant's own
//! description, applied to the parsed URDF after it is read and before the engine's bodies are
//! built, so a perturbed plant is the plant of a URDF edited by hand to the same values, bit for
//! bit. The controllers never see any of it: they keep `robot.urdf`.
//!
//! | kind | keyed by | what it does |
//! |---|---|---|
//! | `mass_scale` | link | `<mass>` and the six `<inertia>` entries × k (centre of mass kept) |
//! | `inertia_scale` | link | the six `<inertia>` entries × k |
//! | `com_offset_m` | link | `<inertial><origin xyz>` + `R(rpy) d` (`d` in the inertial frame) |
//! | `joint_origin_offset_m` | joint | `<joint><origin xyz>` + `d` (in the parent link's frame) |
//! | `encoder_offset` | movable joint | the plant's sensor reads `q + δ` (rad or m) |
//! | `effort_scale` | movable joint | the joint gets `k × clamp(τ, ±τ_max)` |
//!
//! The first four edit the description ([`Mismatch::apply`]); the last two are the plant's
//! sensor and actuator ([`JointErrors`], applied by [`super::RapierPlant`]).

use indexmap::IndexMap;
use rapier3d_urdf::urdf_rs;
use serde::{Deserialize, Serialize};

use crate::model::UrdfSource;

/// The perturbation kinds, in the order they are applied, drawn and reported.
pub const MISMATCH_KINDS: [&str; 6] = [
    "mass_scale",
    "inertia_scale",
    "com_offset_m",
    "joint_origin_offset_m",
    "encoder_offset",
    "effort_scale",
];

/// `[plant.mismatch]`: each kind a table keyed by link or joint name, in file order; an empty
/// table (the default) perturbs nothing.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Mismatch {
    /// Link → k > 0: mass and rotational inertia × k, centre of mass unchanged.
    #[serde(default, skip_serializing_if = "IndexMap::is_empty")]
    pub mass_scale: IndexMap<String, f64>,
    /// Link → k > 0: rotational inertia × k.
    #[serde(default, skip_serializing_if = "IndexMap::is_empty")]
    pub inertia_scale: IndexMap<String, f64>,
    /// Link → offset of the centre of mass in the link's inertial frame, m.
    #[serde(
        default,
        skip_serializing_if = "IndexMap::is_empty",
        deserialize_with = "exact::vectors"
    )]
    pub com_offset_m: IndexMap<String, [f64; 3]>,
    /// Joint → offset of its `<origin xyz>`, m (in the parent link's frame: a link-length error).
    #[serde(
        default,
        skip_serializing_if = "IndexMap::is_empty",
        deserialize_with = "exact::vectors"
    )]
    pub joint_origin_offset_m: IndexMap<String, [f64; 3]>,
    /// Movable joint → the sensor's offset, rad or m: the plant reads `q + δ`.
    #[serde(default, skip_serializing_if = "IndexMap::is_empty")]
    pub encoder_offset: IndexMap<String, f64>,
    /// Movable joint → k > 0: the actuator delivers k × the clamped command.
    #[serde(default, skip_serializing_if = "IndexMap::is_empty")]
    pub effort_scale: IndexMap<String, f64>,
}

/// A bad perturbation: the kind, the link or joint it names and why
/// (`plant.mismatch.<kind>.<name>` in a scenario's message).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{kind}.{name}: {message}")]
pub struct MismatchError {
    pub kind: &'static str,
    pub name: String,
    pub message: String,
}

/// The rule every value of `kind` (each component of a vector kind) must meet, for a value of
/// the file, a sweep value or each end of a Monte Carlo range alike. Each rule is an interval
/// (a scale finite and > 0, an offset finite): the valid values are convex, so a range whose
/// two ends are valid draws only valid values.
///
/// A scale must also be a number the engine's f32 holds as a normal number
/// ([`SCALE_RANGE`]: `f32::MIN_POSITIVE` to `f32::MAX`): 1e300 would reach it as infinity and
/// 1e-300 as 0, the two runs bit-identical (issue 39 item 3).
pub fn check_value(kind: &str, v: f64) -> Result<(), String> {
    if !v.is_finite() {
        return Err(format!("{v} is not a finite number"));
    }
    match kind {
        "mass_scale" | "inertia_scale" | "effort_scale" if v <= 0.0 => {
            Err(format!("{v} must be > 0 (a scale)"))
        }
        "mass_scale" | "inertia_scale" | "effort_scale"
            if !(SCALE_RANGE.0..=SCALE_RANGE.1).contains(&v) =>
        {
            Err(format!(
                "{v:e} is outside the range the engine's f32 numbers hold, [{:e}, {:e}]",
                f32::MIN_POSITIVE,
                f32::MAX
            ))
        }
        _ => Ok(()),
    }
}

/// A link or joint name a perturbation may name: one that a dotted key (`--set
/// plant.mismatch.mass_scale.NAME`, a Monte Carlo worst case's replay) can address, so without
/// `.`, `[`, `]`, quotes or control characters (issue 39 item 11: `arm.link2` broke the
/// replay).
pub(crate) fn check_name(name: &str) -> Result<(), String> {
    if name.is_empty() {
        return Err("an empty name names no link or joint".into());
    }
    if let Some(c) = name
        .chars()
        .find(|c| matches!(c, '.' | '[' | ']' | '"' | '\'') || c.is_control())
    {
        return Err(format!(
            "'{}' has a {:?}, which a dotted key (--set, a worst case's replay) cannot address: rename the link or joint in the URDF",
            name.escape_debug(),
            c
        ));
    }
    Ok(())
}

/// The scales the engine's f32 numbers hold as normal numbers: `[f32::MIN_POSITIVE, f32::MAX]`.
pub(crate) const SCALE_RANGE: (f64, f64) = (f32::MIN_POSITIVE as f64, f32::MAX as f64);

/// Vectors and ranges of exactly their length: serde's arrays ignore extra components
/// (`com_offset_m.link2 = [0.005, 0, 0, 99]` read the 99 as nothing, issue 39 item 4).
mod exact {
    use indexmap::IndexMap;
    use serde::de::Error;
    use serde::{Deserialize, Deserializer};

    fn array<E: Error, const N: usize>(name: &str, v: &[f64], what: &str) -> Result<[f64; N], E> {
        v.try_into().map_err(|_| {
            E::custom(format!(
                "{name}: {} components where {what} has exactly {N}",
                v.len()
            ))
        })
    }

    pub(super) fn vectors<'de, D: Deserializer<'de>>(
        d: D,
    ) -> Result<IndexMap<String, [f64; 3]>, D::Error> {
        IndexMap::<String, Vec<f64>>::deserialize(d)?
            .into_iter()
            .map(|(k, v)| Ok((k.clone(), array(&k, &v, "an offset [x, y, z]")?)))
            .collect()
    }

    pub(super) fn ranges<'de, D: Deserializer<'de>>(
        d: D,
    ) -> Result<IndexMap<String, [f64; 2]>, D::Error> {
        IndexMap::<String, Vec<f64>>::deserialize(d)?
            .into_iter()
            .map(|(k, v)| Ok((k.clone(), array(&k, &v, "a range [min, max]")?)))
            .collect()
    }

    pub(super) fn vector_ranges<'de, D: Deserializer<'de>>(
        d: D,
    ) -> Result<IndexMap<String, [[f64; 2]; 3]>, D::Error> {
        IndexMap::<String, Vec<Vec<f64>>>::deserialize(d)?
            .into_iter()
            .map(|(k, v)| {
                if v.len() != 3 {
                    return Err(D::Error::custom(format!(
                        "{k}: {} components where an offset's ranges are exactly 3 ([[min, max], [min, max], [min, max]])",
                        v.len()
                    )));
                }
                let mut out = [[0.0; 2]; 3];
                for (i, r) in v.iter().enumerate() {
                    out[i] = array(&format!("{k}[{i}]"), r, "a range [min, max]")?;
                }
                Ok((k, out))
            })
            .collect()
    }
}

/// The sensor and actuator errors of the plant's driven joints, in chain order (`None`: none).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct JointErrors {
    /// `δ_i`: the plant's sensor reads `q_i + δ_i`, rad or m.
    pub encoder_offset: Option<Vec<f64>>,
    /// `k_i`: joint `i` gets `k_i × clamp(τ_i, ±τ_max,i)`.
    pub effort_scale: Option<Vec<f64>>,
}

impl JointErrors {
    /// Whether there is no sensor or actuator error.
    pub fn is_none(&self) -> bool {
        self.encoder_offset.is_none() && self.effort_scale.is_none()
    }
}

impl Mismatch {
    /// Whether nothing is perturbed.
    pub fn is_empty(&self) -> bool {
        self.mass_scale.is_empty()
            && self.inertia_scale.is_empty()
            && self.com_offset_m.is_empty()
            && self.joint_origin_offset_m.is_empty()
            && self.encoder_offset.is_empty()
            && self.effort_scale.is_empty()
    }

    /// Every entry as `(kind, name, component, value)` (component `None` for a scalar kind),
    /// kinds in [`MISMATCH_KINDS`] order, names in file order.
    pub fn values(&self) -> Vec<(&'static str, &str, Option<usize>, f64)> {
        let mut out = Vec::new();
        push_scalars("mass_scale", &self.mass_scale, &mut out);
        push_scalars("inertia_scale", &self.inertia_scale, &mut out);
        push_vectors("com_offset_m", &self.com_offset_m, &mut out);
        push_vectors(
            "joint_origin_offset_m",
            &self.joint_origin_offset_m,
            &mut out,
        );
        push_scalars("encoder_offset", &self.encoder_offset, &mut out);
        push_scalars("effort_scale", &self.effort_scale, &mut out);
        out
    }

    /// Sets one value (a vector kind's `component`, the others kept or 0 for a new entry).
    pub fn set(
        &mut self,
        kind: &str,
        name: &str,
        component: Option<usize>,
        v: f64,
    ) -> Result<(), String> {
        let scalar = |m: &mut IndexMap<String, f64>| match component {
            None => {
                m.insert(name.to_string(), v);
                Ok(())
            }
            Some(_) => Err(format!("{kind} is a number, not a vector")),
        };
        let vector = |m: &mut IndexMap<String, [f64; 3]>| match component {
            Some(i) if i < 3 => {
                m.entry(name.to_string()).or_insert([0.0; 3])[i] = v;
                Ok(())
            }
            _ => Err(format!(
                "{kind} is a vector: give a component [0], [1] or [2]"
            )),
        };
        match kind {
            "mass_scale" => scalar(&mut self.mass_scale),
            "inertia_scale" => scalar(&mut self.inertia_scale),
            "com_offset_m" => vector(&mut self.com_offset_m),
            "joint_origin_offset_m" => vector(&mut self.joint_origin_offset_m),
            "encoder_offset" => scalar(&mut self.encoder_offset),
            "effort_scale" => scalar(&mut self.effort_scale),
            other => Err(format!("'{other}' is not a mismatch kind")),
        }
    }

    /// Checks every value's own rule.
    pub fn check_values(&self) -> Result<(), MismatchError> {
        for (kind, name, _, _) in self.values() {
            check_name(name).map_err(|message| MismatchError {
                kind,
                name: name.to_string(),
                message,
            })?;
        }
        for (kind, name, component, v) in self.values() {
            check_value(kind, v).map_err(|message| MismatchError {
                kind,
                name: match component {
                    Some(i) => format!("{name}[{i}]"),
                    None => name.to_string(),
                },
                message,
            })?;
        }
        Ok(())
    }

    /// The description perturbed by the four description kinds, each an edit of the parsed
    /// URDF's own numbers as a hand edit of the file would make them (in f64, in
    /// [`MISMATCH_KINDS`] order). Errors name the entry: an unknown link or joint, a massless
    /// link scaled or moved, an inertia the perturbation leaves non-physical (not finite, not
    /// positive definite), a sensor or actuator error on a joint that is not movable.
    pub fn apply(&self, src: &UrdfSource) -> Result<UrdfSource, MismatchError> {
        self.check_values()?;
        let mut out = src.clone();
        let robot = &mut out.robot;
        let links: Vec<String> = robot.links.iter().map(|l| l.name.clone()).collect();
        let joints: Vec<String> = robot.joints.iter().map(|j| j.name.clone()).collect();
        let file = src.file.display().to_string();
        let err = |kind: &'static str, name: &str, message: String| MismatchError {
            kind,
            name: name.to_string(),
            message,
        };
        let no_link = |kind, name: &str| {
            err(
                kind,
                name,
                format!(
                    "{file} has no link of this name (its links: {})",
                    links.join(", ")
                ),
            )
        };
        let no_joint = |kind, name: &str| {
            err(
                kind,
                name,
                format!(
                    "{file} has no joint of this name (its joints: {})",
                    joints.join(", ")
                ),
            )
        };
        let massive = |kind, name: &str, l: &urdf_rs::Link| {
            if l.inertial.mass.value > 0.0 {
                Ok(())
            } else {
                Err(err(
                    kind,
                    name,
                    format!("link '{name}' has no mass in {file}: nothing to perturb"),
                ))
            }
        };
        let mut touched: Vec<(&'static str, String)> = Vec::new();
        for (name, k) in &self.mass_scale {
            let l = robot
                .links
                .iter_mut()
                .find(|l| &l.name == name)
                .ok_or_else(|| no_link("mass_scale", name))?;
            massive("mass_scale", name, l)?;
            l.inertial.mass.value *= k;
            scale_inertia(&mut l.inertial.inertia, *k);
            touched.push(("mass_scale", name.clone()));
        }
        for (name, k) in &self.inertia_scale {
            let l = robot
                .links
                .iter_mut()
                .find(|l| &l.name == name)
                .ok_or_else(|| no_link("inertia_scale", name))?;
            massive("inertia_scale", name, l)?;
            scale_inertia(&mut l.inertial.inertia, *k);
            touched.push(("inertia_scale", name.clone()));
        }
        for (name, d) in &self.com_offset_m {
            let l = robot
                .links
                .iter_mut()
                .find(|l| &l.name == name)
                .ok_or_else(|| no_link("com_offset_m", name))?;
            massive("com_offset_m", name, l)?;
            let o = &mut l.inertial.origin;
            let shift = if o.rpy.0 == [0.0; 3] {
                *d
            } else {
                let r = crate::model::chain::rpy_rotation(o.rpy.0);
                let v = r * nalgebra::Vector3::from(*d);
                [v.x, v.y, v.z]
            };
            for (x, s) in o.xyz.0.iter_mut().zip(shift) {
                *x += s;
            }
        }
        for (name, d) in &self.joint_origin_offset_m {
            let j = robot
                .joints
                .iter_mut()
                .find(|j| &j.name == name)
                .ok_or_else(|| no_joint("joint_origin_offset_m", name))?;
            for (x, s) in j.origin.xyz.0.iter_mut().zip(d) {
                *x += s;
            }
        }
        for (kind, m) in [
            ("encoder_offset", &self.encoder_offset),
            ("effort_scale", &self.effort_scale),
        ] {
            for name in m.keys() {
                let j = robot
                    .joints
                    .iter()
                    .find(|j| &j.name == name)
                    .ok_or_else(|| no_joint(kind, name))?;
                if j.joint_type == urdf_rs::JointType::Fixed {
                    return Err(err(
                        kind,
                        name,
                        format!("joint '{name}' is fixed in {file}: it has no sensor or actuator"),
                    ));
                }
            }
        }
        // What the scales did to each inertia: still the URDF's own rule (finite, positive
        // definite). Positive scaling keeps a positive definite tensor so, but not past the
        // range of f64 (an overflow or an underflow to zero).
        for (kind, name) in touched {
            let l = robot
                .links
                .iter()
                .find(|l| l.name == name)
                .expect("found above");
            let m = l.inertial.mass.value;
            let i = &l.inertial.inertia;
            let iv = [i.ixx, i.ixy, i.ixz, i.iyy, i.iyz, i.izz];
            let mat = nalgebra::Matrix3::new(
                i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
            );
            let physical = m.is_finite()
                && m > 0.0
                && iv.iter().all(|v| v.is_finite())
                && mat.symmetric_eigenvalues().min() > 0.0;
            if !physical {
                return Err(err(
                    kind,
                    &name,
                    format!(
                        "leaves link '{name}' non-physical: mass {m} kg, inertia [ixx={} ixy={} ixz={} iyy={} iyz={} izz={}] (must be finite, > 0 and positive definite)",
                        i.ixx, i.ixy, i.ixz, i.iyy, i.iyz, i.izz
                    ),
                ));
            }
        }
        Ok(out)
    }

    /// The sensor and actuator errors of the driven joints `names` (the plant's, in chain
    /// order). A joint named here that is not among them (unknown, fixed or locked) is an error.
    pub fn joint_errors(&self, names: &[String]) -> Result<JointErrors, MismatchError> {
        let per_joint = |kind: &'static str, m: &IndexMap<String, f64>, neutral: f64| {
            if m.is_empty() {
                return Ok(None);
            }
            for name in m.keys() {
                if !names.contains(name) {
                    return Err(MismatchError {
                        kind,
                        name: name.clone(),
                        message: format!(
                            "is not a driven joint of the plant (its driven joints: {})",
                            names.join(", ")
                        ),
                    });
                }
            }
            Ok(Some(
                names
                    .iter()
                    .map(|n| m.get(n).copied().unwrap_or(neutral))
                    .collect(),
            ))
        };
        Ok(JointErrors {
            encoder_offset: per_joint("encoder_offset", &self.encoder_offset, 0.0)?,
            effort_scale: per_joint("effort_scale", &self.effort_scale, 1.0)?,
        })
    }
}

/// Each `(name, value)` of a scalar kind's table as `(kind, name, None, value)`.
#[allow(clippy::type_complexity)]
fn push_scalars<'a, T: Copy>(
    kind: &'static str,
    m: &'a IndexMap<String, T>,
    out: &mut Vec<(&'static str, &'a str, Option<usize>, T)>,
) {
    for (n, v) in m {
        out.push((kind, n.as_str(), None, *v));
    }
}

/// Each component of a vector kind's table as `(kind, name, Some(i), value)`.
#[allow(clippy::type_complexity)]
fn push_vectors<'a, T: Copy>(
    kind: &'static str,
    m: &'a IndexMap<String, [T; 3]>,
    out: &mut Vec<(&'static str, &'a str, Option<usize>, T)>,
) {
    for (n, v) in m {
        for (i, c) in v.iter().enumerate() {
            out.push((kind, n.as_str(), Some(i), *c));
        }
    }
}

fn scale_inertia(i: &mut urdf_rs::Inertia, k: f64) {
    for v in [
        &mut i.ixx, &mut i.ixy, &mut i.ixz, &mut i.iyy, &mut i.iyz, &mut i.izz,
    ] {
        *v *= k;
    }
}

/// A uniform `[lo, hi]` range.
pub type MismatchRange = [f64; 2];

/// `[montecarlo.mismatch]`: [`Mismatch`]'s tables with a `[lo, hi]` range in place of each
/// value (each component of a vector: `com_offset_m = { link2 = [[lo, hi], [lo, hi], [lo, hi]] }`).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MismatchRanges {
    #[serde(
        default,
        skip_serializing_if = "IndexMap::is_empty",
        deserialize_with = "exact::ranges"
    )]
    pub mass_scale: IndexMap<String, MismatchRange>,
    #[serde(
        default,
        skip_serializing_if = "IndexMap::is_empty",
        deserialize_with = "exact::ranges"
    )]
    pub inertia_scale: IndexMap<String, MismatchRange>,
    #[serde(
        default,
        skip_serializing_if = "IndexMap::is_empty",
        deserialize_with = "exact::vector_ranges"
    )]
    pub com_offset_m: IndexMap<String, [MismatchRange; 3]>,
    #[serde(
        default,
        skip_serializing_if = "IndexMap::is_empty",
        deserialize_with = "exact::vector_ranges"
    )]
    pub joint_origin_offset_m: IndexMap<String, [MismatchRange; 3]>,
    #[serde(
        default,
        skip_serializing_if = "IndexMap::is_empty",
        deserialize_with = "exact::ranges"
    )]
    pub encoder_offset: IndexMap<String, MismatchRange>,
    #[serde(
        default,
        skip_serializing_if = "IndexMap::is_empty",
        deserialize_with = "exact::ranges"
    )]
    pub effort_scale: IndexMap<String, MismatchRange>,
}

impl MismatchRanges {
    /// Whether no range is given.
    pub fn is_empty(&self) -> bool {
        self.ranges().is_empty()
    }

    /// Every range as `(kind, name, component, [lo, hi])`, in [`Mismatch::values`] order.
    pub fn ranges(&self) -> Vec<(&'static str, &str, Option<usize>, MismatchRange)> {
        let mut out = Vec::new();
        push_scalars("mass_scale", &self.mass_scale, &mut out);
        push_scalars("inertia_scale", &self.inertia_scale, &mut out);
        push_vectors("com_offset_m", &self.com_offset_m, &mut out);
        push_vectors(
            "joint_origin_offset_m",
            &self.joint_origin_offset_m,
            &mut out,
        );
        push_scalars("encoder_offset", &self.encoder_offset, &mut out);
        push_scalars("effort_scale", &self.effort_scale, &mut out);
        out
    }

    /// Each range's own rules: `lo ≤ hi` and both ends valid values of the kind
    /// (an interval: every value between two valid ends is valid). Errors name
    /// `<kind>.<name>` (with `[i]` for a vector component).
    pub fn check_values(&self) -> Result<(), MismatchError> {
        for (kind, name, _, _) in self.ranges() {
            check_name(name).map_err(|message| MismatchError {
                kind,
                name: name.to_string(),
                message,
            })?;
        }
        for (kind, name, component, [lo, hi]) in self.ranges() {
            let name = key_name(name, component);
            let err = |message: String| MismatchError {
                kind,
                name: name.clone(),
                message,
            };
            for v in [lo, hi] {
                check_value(kind, v).map_err(|m| err(format!("[{lo}, {hi}]: {m}")))?;
            }
            if lo > hi {
                return Err(err(format!("[{lo}, {hi}]: min must not exceed max")));
            }
        }
        Ok(())
    }
}

/// `name` or `name[i]`.
pub fn key_name(name: &str, component: Option<usize>) -> String {
    match component {
        Some(i) => format!("{name}[{i}]"),
        None => name.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const URDF: &str = include_str!("../../models/scara.urdf");

    fn src() -> UrdfSource {
        UrdfSource::from_str(URDF, "scara.urdf").unwrap()
    }

    #[test]
    fn the_scales_and_offsets_edit_the_description() {
        let mut m = Mismatch::default();
        m.mass_scale.insert("link2".into(), 1.2);
        m.inertia_scale.insert("link1".into(), 1.1);
        m.com_offset_m.insert("link2".into(), [0.005, 0.0, 0.0]);
        m.joint_origin_offset_m
            .insert("joint2".into(), [0.001, 0.0, 0.0]);
        let out = m.apply(&src()).unwrap();
        let l2 = &out.robot.links[2].inertial;
        assert_eq!(l2.mass.value, 1.2);
        assert_eq!(l2.inertia.izz, 0.0075 * 1.2);
        assert_eq!(l2.origin.xyz.0, [0.15 + 0.005, 0.0, 0.0]);
        assert_eq!(out.robot.links[1].inertial.mass.value, 1.0);
        assert_eq!(out.robot.links[1].inertial.inertia.izz, 0.0075 * 1.1);
        assert_eq!(out.robot.joints[1].origin.xyz.0, [0.3 + 0.001, 0.0, 0.0]);
        assert!(Mismatch::default().apply(&src()).is_ok());
    }

    #[test]
    fn bad_entries_are_named() {
        let cases: Vec<(Mismatch, &str, &str)> = vec![
            (
                Mismatch {
                    mass_scale: [("link9".to_string(), 1.2)].into_iter().collect(),
                    ..Default::default()
                },
                "mass_scale.link9",
                "no link",
            ),
            (
                Mismatch {
                    inertia_scale: [("link2".to_string(), 0.0)].into_iter().collect(),
                    ..Default::default()
                },
                "inertia_scale.link2",
                "must be > 0",
            ),
            (
                Mismatch {
                    inertia_scale: [("link2".to_string(), 1e-320)].into_iter().collect(),
                    ..Default::default()
                },
                // Refused by its value (issue 39 item 3) before the inertia it would leave.
                "inertia_scale.link2",
                "outside the range the engine's f32 numbers hold",
            ),
            (
                Mismatch {
                    com_offset_m: [("tip".to_string(), [0.0; 3])].into_iter().collect(),
                    ..Default::default()
                },
                "com_offset_m.tip",
                "no mass",
            ),
            (
                Mismatch {
                    encoder_offset: [("tip_joint".to_string(), 0.001)].into_iter().collect(),
                    ..Default::default()
                },
                "encoder_offset.tip_joint",
                "fixed",
            ),
            (
                Mismatch {
                    joint_origin_offset_m: [("joint2".to_string(), [f64::NAN, 0.0, 0.0])]
                        .into_iter()
                        .collect(),
                    ..Default::default()
                },
                "joint_origin_offset_m.joint2[0]",
                "not a finite number",
            ),
        ];
        for (m, field, what) in cases {
            let e = m.apply(&src()).unwrap_err();
            assert_eq!(format!("{}.{}", e.kind, e.name), field, "{e}");
            assert!(e.message.contains(what), "{field}: {e}");
        }
    }
}

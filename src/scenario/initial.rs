//! `[initial]`: the start point's offset normal to the path.

use super::check::Check;
use super::raw::{OneOrMany, RawInitial};
use super::{PathSpec, ScenarioError};

/// Reads `[initial]` for `path` (of type `kind`, as written): one offset per normal coordinate
/// (a number for n = 2, `[r, z]` for n = 3), never at or past a circle's centre.
pub(super) fn read(
    c: &Check,
    raw: &RawInitial,
    path: &PathSpec,
    kind: &str,
) -> Result<Vec<f64>, ScenarioError> {
    let n_normal = path.dim() - 1;
    let normal_offset = match &raw.normal_offset_m {
        None => vec![0.0; n_normal],
        Some(OneOrMany::One(v)) if n_normal == 1 => {
            vec![c.finite("initial.normal_offset_m", *v)?]
        }
        Some(OneOrMany::Many(v)) if v.len() == n_normal => {
            for (i, x) in v.iter().enumerate() {
                c.finite(&format!("initial.normal_offset_m[{i}]"), *x)?;
            }
            v.clone()
        }
        Some(_) => {
            return Err(c.err(
                "initial.normal_offset_m",
                format!("needs {n_normal} number(s) for a {kind} path"),
            ))
        }
    };
    if inside_out(path, normal_offset[0]) {
        return Err(c.err(
            "initial.normal_offset_m",
            format!(
                "{} puts the start at or past the centre of the circle",
                normal_offset[0]
            ),
        ));
    }
    Ok(normal_offset)
}

/// Whether a (radial) offset puts the start at or past the centre of a circle or cylinder:
/// the rule for `initial.normal_offset_m` and the low end of `montecarlo.normal_offset_m`.
pub(super) fn inside_out(path: &PathSpec, offset: f64) -> bool {
    match *path {
        PathSpec::Circle { radius, .. } | PathSpec::Cylinder { radius, .. } => {
            radius + offset <= 0.0
        }
        _ => false,
    }
}

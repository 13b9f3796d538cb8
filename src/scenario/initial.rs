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
    if inside_out(path, &normal_offset) {
        return Err(c.err(
            "initial.normal_offset_m",
            format!(
                "{} {}",
                if n_normal == 1 {
                    normal_offset[0].to_string()
                } else {
                    format!("{normal_offset:?}")
                },
                inside_out_message(path)
            ),
        ));
    }
    Ok(normal_offset)
}

/// Why [`inside_out`] refuses an offset.
pub(super) fn inside_out_message(path: &PathSpec) -> &'static str {
    match path {
        PathSpec::Circle { .. } | PathSpec::Cylinder { .. } => {
            "puts the start at or past the centre of the circle"
        }
        _ => "puts the start at or past the centre of curvature of the path's start (inward beyond its radius of curvature): its path coordinates are not defined there",
    }
}

/// Whether a (radial) offset puts the start at or past the centre of a circle or cylinder, or
/// of the centre of curvature of a curve's start (an inward offset beyond its radius of
/// curvature, where the tube coordinates fold: the Jacobian of the path map changes sign): the
/// rule for `initial.normal_offset_m` and the low end of `montecarlo.normal_offset_m`.
pub(super) fn inside_out(path: &PathSpec, offset: &[f64]) -> bool {
    match *path {
        PathSpec::Circle { radius, .. } | PathSpec::Cylinder { radius, .. } => {
            radius + offset.first().copied().unwrap_or(0.0) <= 0.0
        }
        PathSpec::Segment { .. } => false,
        _ if offset.iter().all(|v| *v == 0.0) => false,
        _ => {
            let map = path.build();
            let n = map.dim();
            let s0 = map.s_range().0;
            let det = |off: &[f64]| {
                let mut p = vec![0.0; n];
                for (k, v) in p.iter_mut().take(n - 1).enumerate() {
                    *v = map.x_d()[k] + off.get(k).copied().unwrap_or(0.0);
                }
                p[n - 1] = s0;
                let mut j = nalgebra::DMatrix::zeros(n, n);
                map.jacobian(&p, &mut j);
                j.determinant()
            };
            det(offset) * det(&[]) <= 0.0
        }
    }
}

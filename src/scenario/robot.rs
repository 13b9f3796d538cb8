//! `[robot]`: the URDF file, the tip link, the IK seed, locked joints and mesh package paths.
//! What the URDF itself must satisfy (the tip exists, a locked joint is a joint, the seed has
//! one value per joint) is checked against it when the scenario is prepared.

use std::path::{Path, PathBuf};

use super::check::Check;
use super::raw::RawRobot;
use super::ScenarioError;

/// The `[robot]` table, validated.
pub(super) struct Robot {
    pub urdf: PathBuf,
    pub tip: Option<String>,
    pub ik_seed: Option<Vec<f64>>,
    pub locked_joints: Vec<(String, f64)>,
    pub package_paths: Vec<(String, PathBuf)>,
}

/// Reads `[robot]`; relative paths resolve against `base`; with `check_files`, the URDF must
/// be a file.
pub(super) fn read(
    c: &Check,
    raw: RawRobot,
    base: &Path,
    check_files: bool,
) -> Result<Robot, ScenarioError> {
    if raw.urdf.is_empty() {
        return Err(c.err("robot.urdf", "is empty"));
    }
    let urdf = base.join(&raw.urdf);
    if check_files && !urdf.is_file() {
        let what = crate::input::not_a_file(&urdf);
        return Err(c.err(
            "robot.urdf",
            format!("'{}' {what} (resolved to {})", raw.urdf, urdf.display()),
        ));
    }
    if let Some(seed) = &raw.ik_seed {
        for (i, v) in seed.iter().enumerate() {
            c.finite(&format!("robot.ik_seed[{i}]"), *v)?;
        }
    }
    let mut locked_joints = Vec::new();
    for (joint, v) in raw.locked_joints.iter().flatten() {
        let field = format!("robot.locked_joints.{joint}");
        locked_joints.push((joint.clone(), c.finite(&field, *v)?));
    }
    let mut package_paths = Vec::new();
    for (pkg, dir) in raw.package_paths.iter().flatten() {
        let field = format!("robot.package_paths.{pkg}");
        if !valid_package_name(pkg) {
            return Err(c.err(
                &field,
                format!(
                    "'{}' is not a package name (no '/', '\\', '=' or spaces)",
                    pkg.escape_debug()
                ),
            ));
        }
        if dir.is_empty() {
            return Err(c.err(&field, "is empty: give the package's directory"));
        }
        package_paths.push((pkg.clone(), base.join(dir)));
    }
    Ok(Robot {
        urdf,
        tip: raw.tip,
        ik_seed: raw.ik_seed,
        locked_joints,
        package_paths,
    })
}

/// A ROS package name as `package://NAME/...` uses it: not empty, no `/`, `=` or whitespace.
pub fn valid_package_name(name: &str) -> bool {
    !name.is_empty() && !name.contains(['/', '\\', '=']) && !name.chars().any(char::is_whitespace)
}

//! `pathtrack model`: the chain and its model at a state.

use std::path::PathBuf;

use clap::Args;
use serde_json::json;

use super::{parse_list, CliError};
use crate::model::{Chain, ModelData, UrdfSource};

/// A comma-separated list of numbers.
#[derive(Debug, Clone)]
pub(crate) struct Floats(pub Vec<f64>);

fn parse_floats(s: &str) -> Result<Floats, String> {
    parse_list(s).map(Floats)
}

#[derive(Args, Debug)]
pub(crate) struct ModelArgs {
    /// The URDF file.
    pub(crate) urdf: PathBuf,
    /// Joint positions, comma-separated (rad or m; default all 0).
    #[arg(long, value_parser = parse_floats, allow_hyphen_values = true)]
    pub(crate) q: Option<Floats>,
    /// Joint velocities, comma-separated (rad/s or m/s; default all 0).
    #[arg(long, value_parser = parse_floats, allow_hyphen_values = true)]
    pub(crate) qd: Option<Floats>,
    /// The tip link (default: the chain's single leaf link).
    #[arg(long)]
    pub(crate) tip: Option<String>,
    /// Print JSON.
    #[arg(long)]
    pub(crate) json: bool,
}

pub(crate) fn run(a: ModelArgs) -> Result<u8, CliError> {
    let src = UrdfSource::load(&a.urdf).map_err(CliError::bad_input)?;
    // A tree: the joints off the chain to the tip are held at 0, as a scenario holds them.
    let held: Vec<(String, f64)> = a
        .tip
        .as_deref()
        .map(|t| src.joints_off_chain(t, &[]))
        .unwrap_or_default()
        .into_iter()
        .map(|name| (name, 0.0))
        .collect();
    let src = if held.is_empty() {
        src
    } else {
        src.with_locked_joints(&held).map_err(|e| {
            CliError::bad_input(format!(
                "{}: --tip {}: joint '{}' is off the chain to the tip and is held at 0: {}",
                a.urdf.display(),
                a.tip.as_deref().unwrap_or_default(),
                e.joint,
                e.message
            ))
        })?
    };
    let chain = Chain::from_urdf(&src, a.tip.as_deref()).map_err(CliError::bad_input)?;
    let n = chain.dof();
    let vector = |v: Option<Floats>, flag: &str| -> Result<Vec<f64>, CliError> {
        match v.map(|f| f.0) {
            None => Ok(vec![0.0; n]),
            Some(v) if v.len() == n => Ok(v),
            Some(v) => Err(CliError::bad_input(format!(
                "--{flag}: {} value(s) given, the chain has {n} joints",
                v.len()
            ))),
        }
    };
    let q = vector(a.q, "q")?;
    let qd = vector(a.qd, "qd")?;
    let mut data = ModelData::new(&chain);
    data.update(&chain, &q, &qd);
    let rows = |m: &nalgebra::DMatrix<f64>| -> Vec<Vec<f64>> {
        (0..m.nrows())
            .map(|r| m.row(r).iter().copied().collect())
            .collect()
    };
    let joints: Vec<_> = chain
        .joints
        .iter()
        .zip(&chain.bodies)
        .map(|(j, b)| {
            json!({
                "name": j.name,
                "type": j.kind,
                "axis": [j.axis.x, j.axis.y, j.axis.z],
                "effort": j.effort,
                "velocity": if j.velocity > 0.0 { json!(j.velocity) } else { json!(null) },
                "lower": if j.lower.is_finite() { json!(j.lower) } else { json!(null) },
                "upper": if j.upper.is_finite() { json!(j.upper) } else { json!(null) },
                "mass": b.mass,
                "com": [b.com.x, b.com.y, b.com.z],
                "links": b.links,
            })
        })
        .collect();
    if a.json {
        let out = json!({
            "robot": chain.name,
            "tip_link": chain.tip.link,
            "q": q,
            "qd": qd,
            "joints": joints,
            "tip": [data.tip.x, data.tip.y, data.tip.z],
            "mass_matrix": rows(&data.mass),
            "bias": data.bias.iter().copied().collect::<Vec<f64>>(),
            "jacobian": rows(&data.jacobian),
            "jdot_qdot": [data.jdot_qdot.x, data.jdot_qdot.y, data.jdot_qdot.z],
            "held": held.iter().map(|(j, v)| json!({"joint": j, "value": v})).collect::<Vec<_>>(),
        });
        println!(
            "{}",
            serde_json::to_string_pretty(&out).map_err(CliError::internal)?
        );
        return Ok(0);
    }
    println!(
        "robot '{}' from {}: {n} joints, tip link '{}'",
        chain.name,
        a.urdf.display(),
        chain.tip.link
    );
    if !held.is_empty() {
        let names: Vec<String> = held.iter().map(|(j, v)| format!("{j} = {v}")).collect();
        println!(
            "held (off the chain to the tip, fixed in the model and the plant): {}",
            names.join(", ")
        );
    }
    println!(
        "{:<12} {:<10} {:<18} {:>8} {:>8} {:>22} {:>8}",
        "joint", "type", "axis", "effort", "velocity", "limits", "mass kg"
    );
    for (j, b) in chain.joints.iter().zip(&chain.bodies) {
        let limits = if j.lower.is_finite() {
            format!("[{:.4}, {:.4}]", j.lower, j.upper)
        } else {
            "none".into()
        };
        let velocity = if j.velocity > 0.0 {
            format!("{:.3}", j.velocity)
        } else {
            "none".into()
        };
        println!(
            "{:<12} {:<10} {:<18} {:>8.3} {:>8} {:>22} {:>8.4}",
            j.name,
            format!("{:?}", j.kind).to_lowercase(),
            format!("[{:.3} {:.3} {:.3}]", j.axis.x, j.axis.y, j.axis.z),
            j.effort,
            velocity,
            limits,
            b.mass
        );
    }
    println!("at q = {q:?}, qd = {qd:?}:");
    println!(
        "tip (m)      [{:.6}, {:.6}, {:.6}]",
        data.tip.x, data.tip.y, data.tip.z
    );
    let print = |name: &str, m: Vec<Vec<f64>>| {
        for (i, r) in m.iter().enumerate() {
            let cells: Vec<String> = r.iter().map(|v| format!("{v:>12.6}")).collect();
            println!("{:<12} {}", if i == 0 { name } else { "" }, cells.join(" "));
        }
    };
    print("M", rows(&data.mass));
    print("b", data.bias.iter().map(|v| vec![*v]).collect());
    print("J2", rows(&data.jacobian));
    Ok(0)
}

//! `pathtrack mismatch`: the plant's chain (its own URDF with `[plant.mismatch]`) beside the
//! controllers' model, with their differences and, at a state, the two tips.

use std::path::PathBuf;

use clap::Args;
use serde_json::json;

use super::model_cmd::Floats;
use super::{parse_list, CliError};
use crate::bench::{plant_and_model, PlantAndModel};
use crate::model::{kinematics, Chain, ModelData};
use crate::scenario::{Scenario, UrdfInput};

fn parse_floats(s: &str) -> Result<Floats, String> {
    parse_list(s).map(Floats)
}

#[derive(Args, Debug)]
pub(crate) struct MismatchArgs {
    /// The scenario file.
    pub(crate) scenario: PathBuf,
    /// Joint positions at which to compare the tips, comma-separated (rad or m; default all 0).
    #[arg(long, value_parser = parse_floats, allow_hyphen_values = true)]
    pub(crate) q: Option<Floats>,
    /// Print JSON.
    #[arg(long)]
    pub(crate) json: bool,
}

/// One difference between the model and the plant: what, the model's value, the plant's.
struct Difference {
    what: String,
    model: Vec<f64>,
    plant: Vec<f64>,
}

fn differs(a: &[f64], b: &[f64]) -> bool {
    a.iter().zip(b).any(|(x, y)| x != y)
}

/// Every number of the two chains that differs, in chain order, and the plant's sensor and
/// actuator errors and joint friction.
fn differences(pm: &PlantAndModel) -> Vec<Difference> {
    let (m, p) = (&pm.model, &pm.plant);
    let mut out = Vec::new();
    let mut put = |what: String, model: Vec<f64>, plant: Vec<f64>| {
        if differs(&model, &plant) {
            out.push(Difference { what, model, plant });
        }
    };
    let v3 = |v: &nalgebra::Vector3<f64>| vec![v.x, v.y, v.z];
    for (i, (a, b)) in m.joints.iter().zip(&p.joints).enumerate() {
        let n = &a.name;
        put(
            format!("{n} origin xyz (m, in the parent body)"),
            v3(&a.origin.translation.vector),
            v3(&b.origin.translation.vector),
        );
        let (ra, rb) = (
            a.origin.rotation.euler_angles(),
            b.origin.rotation.euler_angles(),
        );
        put(
            format!("{n} origin rpy (rad)"),
            vec![ra.0, ra.1, ra.2],
            vec![rb.0, rb.1, rb.2],
        );
        put(format!("{n} effort limit"), vec![a.effort], vec![b.effort]);
        put(
            format!("{n} position limits"),
            vec![a.lower, a.upper],
            vec![b.lower, b.upper],
        );
        let (da, db) = (pm.model_dynamics[i], pm.plant_dynamics[i]);
        put(
            format!("{n} <dynamics> damping, friction"),
            vec![da.0, da.1],
            vec![db.0, db.1],
        );
        if let Some(off) = &pm.errors.encoder_offset {
            put(format!("{n} encoder offset"), vec![0.0], vec![off[i]]);
        }
        if let Some(k) = &pm.errors.effort_scale {
            put(format!("{n} effort scale"), vec![1.0], vec![k[i]]);
        }
    }
    for (i, (a, b)) in m.bodies.iter().zip(&p.bodies).enumerate() {
        let n = a
            .links
            .first()
            .cloned()
            .unwrap_or_else(|| format!("body {i}"));
        put(format!("{n} body mass (kg)"), vec![a.mass], vec![b.mass]);
        put(
            format!("{n} body centre of mass (m)"),
            v3(&a.com),
            v3(&b.com),
        );
        let ia: Vec<f64> = a.inertia.iter().copied().collect();
        let ib: Vec<f64> = b.inertia.iter().copied().collect();
        put(
            format!("{n} body inertia about its centre of mass (kg·m²)"),
            ia,
            ib,
        );
    }
    put(
        format!("tip '{}' offset in its body (m)", m.tip.link),
        v3(&m.tip.offset.translation.vector),
        v3(&p.tip.offset.translation.vector),
    );
    out
}

fn tip(chain: &Chain, q: &[f64]) -> [f64; 3] {
    let mut d = ModelData::new(chain);
    kinematics::forward_kinematics(chain, &mut d, q);
    [d.tip.x, d.tip.y, d.tip.z]
}

pub(crate) fn run(a: MismatchArgs) -> Result<u8, CliError> {
    let scenario = Scenario::load(&a.scenario).map_err(CliError::bad_input)?;
    let pm = plant_and_model(&scenario).map_err(CliError::bad_input)?;
    let n = pm.model.dof();
    let q = match a.q.map(|f| f.0) {
        None => vec![0.0; n],
        Some(v) if v.len() == n => v,
        Some(v) => {
            return Err(CliError::bad_input(format!(
                "--q: {} value(s) given, the chain has {n} joints",
                v.len()
            )))
        }
    };
    // The plant's tip where its sensors read q (its joints at q − δ).
    let q_plant: Vec<f64> = match &pm.errors.encoder_offset {
        Some(off) => q.iter().zip(off).map(|(q, d)| q - d).collect(),
        None => q.clone(),
    };
    let (tm, tp) = (tip(&pm.model, &q), tip(&pm.plant, &q_plant));
    let d = [tp[0] - tm[0], tp[1] - tm[1], tp[2] - tm[2]];
    let dn = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
    let diffs = differences(&pm);
    let model_file = match &scenario.urdf {
        UrdfInput::File(p) => p.display().to_string(),
        UrdfInput::Builtin { name, .. } => (*name).to_string(),
    };
    let plant_file = scenario
        .plant_urdf
        .as_ref()
        .map_or_else(|| model_file.clone(), |p| p.display().to_string());
    if a.json {
        let out = json!({
            "scenario": scenario.name,
            "model_urdf": model_file,
            "plant_urdf": plant_file,
            "mismatch": scenario.mismatch,
            "differences": diffs.iter().map(|d| json!({
                "what": d.what, "model": d.model, "plant": d.plant,
            })).collect::<Vec<_>>(),
            "q": q,
            "tip_model": tm,
            "tip_plant": tp,
            "tip_difference_m": d,
        });
        println!(
            "{}",
            serde_json::to_string_pretty(&out).map_err(CliError::internal)?
        );
        return Ok(0);
    }
    println!(
        "scenario {}: the controllers' model from {}, the plant from {}{}",
        scenario.name,
        model_file,
        plant_file,
        if scenario.mismatch.is_empty() {
            ""
        } else {
            " with [plant.mismatch]"
        }
    );
    println!(
        "{:<12} {:<10} {:>10} {:>10} {:>14} {:>12}",
        "joint", "type", "effort", "plant", "encoder off", "effort scale"
    );
    for (i, (jm, jp)) in pm.model.joints.iter().zip(&pm.plant.joints).enumerate() {
        println!(
            "{:<12} {:<10} {:>10.4} {:>10.4} {:>14} {:>12}",
            jm.name,
            format!("{:?}", jm.kind).to_lowercase(),
            jm.effort,
            jp.effort,
            pm.errors
                .encoder_offset
                .as_ref()
                .map_or("-".into(), |o| format!("{:e}", o[i])),
            pm.errors
                .effort_scale
                .as_ref()
                .map_or("-".into(), |k| format!("{}", k[i])),
        );
    }
    println!(
        "{:<12} {:>10} {:>10} {:>30} {:>30}",
        "body", "mass", "plant", "com (m)", "plant com (m)"
    );
    for (bm, bp) in pm.model.bodies.iter().zip(&pm.plant.bodies) {
        let c = |v: &nalgebra::Vector3<f64>| format!("[{:.5}, {:.5}, {:.5}]", v.x, v.y, v.z);
        println!(
            "{:<12} {:>10.4} {:>10.4} {:>30} {:>30}",
            bm.links.first().map(String::as_str).unwrap_or("-"),
            bm.mass,
            bp.mass,
            c(&bm.com),
            c(&bp.com)
        );
    }
    if diffs.is_empty() {
        println!("differences: none (the plant is the controllers' model)");
    } else {
        println!("differences (model → plant):");
        for d in &diffs {
            println!("  {}: {:?} → {:?}", d.what, d.model, d.plant);
        }
    }
    println!(
        "at q = {q:?} (as measured): tip model [{:.6}, {:.6}, {:.6}], plant [{:.6}, {:.6}, {:.6}], difference {:.4} mm",
        tm[0],
        tm[1],
        tm[2],
        tp[0],
        tp[1],
        tp[2],
        dn * 1e3
    );
    Ok(0)
}

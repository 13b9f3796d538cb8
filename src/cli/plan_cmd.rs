//! `pathtrack plan`: the time-optimal profile of a scenario's path.

use std::path::PathBuf;

use clap::Args;
use serde_json::json;

use super::CliError;
use crate::bench::prepare;
use crate::scenario::Scenario;

#[derive(Args, Debug)]
pub(crate) struct PlanArgs {
    /// The scenario file.
    pub(crate) scenario: PathBuf,
    /// Print JSON.
    #[arg(long)]
    pub(crate) json: bool,
}

pub(crate) fn run(a: PlanArgs) -> Result<u8, CliError> {
    let scenario = Scenario::load(&a.scenario).map_err(CliError::bad_input)?;
    let prep = prepare(&scenario).map_err(CliError::bad_input)?;
    let plan = &prep.plan;
    if a.json {
        let out = json!({
            "scenario": scenario.name,
            "path": prep.path.describe(),
            "duration_s": plan.duration,
            "torque_margin": plan.torque_margin,
            "resolution": plan.resolution,
            "resolution_auto": plan.resolution_auto,
            "nodes": plan.s.len(),
            "switching_points": plan.switching_points,
            "singular_points": plan.singular_points,
            "max_torque_excess": plan.max_torque_excess,
            "max_torque_excess_at_s": plan.max_excess_s,
            "velocity_limits": plan.velocity_limits.iter().map(|v| v.is_finite().then_some(*v)).collect::<Vec<_>>(),
            "velocity_segments": plan.velocity_segments,
            "max_velocity_excess": plan.max_velocity_excess,
            "max_velocity_excess_at_s": plan.max_velocity_excess_s,
            "active_bounds": plan.active_bounds,
            "plan_time_ms": plan.plan_time_ms,
        });
        println!(
            "{}",
            serde_json::to_string_pretty(&out).map_err(CliError::internal)?
        );
        return Ok(0);
    }
    println!("scenario {}: {}", scenario.name, prep.path.describe());
    println!(
        "duration {:.6} s  (torque margin {}, resolution {}{}, {} nodes, planned in {:.3} ms)",
        plan.duration,
        plan.torque_margin,
        plan.resolution,
        if plan.resolution_auto {
            " chosen by the planner"
        } else {
            ""
        },
        plan.s.len(),
        plan.plan_time_ms
    );
    println!(
        "largest torque excess on replay at 10x resolution: {:.4} % of the limit (at s = {:.4})",
        plan.max_torque_excess * 100.0,
        plan.max_excess_s
    );
    if plan.velocity_limits.iter().any(|v| v.is_finite()) {
        println!(
            "largest joint speed beyond its velocity limit on replay: {:.4} % of the limit (at s = {:.4})",
            plan.max_velocity_excess * 100.0,
            plan.max_velocity_excess_s
        );
    } else {
        println!("velocity limits: off");
    }
    for v in &plan.velocity_segments {
        println!(
            "  on the velocity limit of {} from s = {:.5} to {:.5}",
            v.joint_name, v.s_from, v.s_to
        );
    }
    println!("switching points:");
    for p in &plan.switching_points {
        let kind = serde_json::to_value(p.kind)
            .ok()
            .and_then(|v| v.as_str().map(String::from))
            .unwrap_or_default();
        println!("  s = {:>9.5}  {kind}", p.s);
    }
    println!("zero-inertia points:");
    for p in &plan.singular_points {
        println!(
            "  s = {:>9.5}  {:<10} ṡ_max = {:.4}, ṡ_n = {:.4}{}",
            p.s,
            p.joint_name,
            p.mvc_sdot,
            p.profile_sdot,
            if p.touches_mvc {
                "  (the profile touches the velocity curve)"
            } else {
                ""
            }
        );
    }
    Ok(0)
}

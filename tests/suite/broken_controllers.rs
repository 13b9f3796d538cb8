//! Proof that the gate bites: deliberately broken variants of the proposed method, each
//! substituted for every `arai-tachi` controller of every shipped scenario, must each fail at
//! least one shipped `[expect]` bound under `pathtrack check`'s own logic. A variant that
//! passes everything means a bound is missing.
//!
//! Only the scenarios' `arai-tachi` controllers and their bounds are run (the baselines and
//! their bounds are untouched by the substitution); the Monte Carlo scenario runs its full
//! study, as `pathtrack check` does.

use crate::common;

use std::sync::Arc;

use pathtrack::bench::{prepare, ControllerHook, Prepared};
use pathtrack::control::{AraiTachi, AraiTachiGains, Controller, ControllerContext, Sabotage};
use pathtrack::scenario::{ControllerSpec, Scenario};
use pathtrack::study::check_prepared;

#[derive(Debug, Clone, Copy, PartialEq)]
enum Variant {
    Genuine,
    /// No projection onto Ũ': the infeasible command is clipped per joint.
    NoProjection,
    /// K_p = K_v = K_i = 0.
    NoNormalFeedback,
    /// K_s = 0.
    NoSpeedFeedback,
    /// The PID integral winds up while projected.
    WindUp,
    /// Keeps the normal offset it started with.
    HoldsInitialOffset,
    /// Treats λ = 0.98 as the end of the path.
    StopsAt098,
}

const BROKEN: [Variant; 6] = [
    Variant::NoProjection,
    Variant::NoNormalFeedback,
    Variant::NoSpeedFeedback,
    Variant::WindUp,
    Variant::HoldsInitialOffset,
    Variant::StopsAt098,
];

fn hook(v: Variant) -> ControllerHook {
    Arc::new(
        move |name: &str, spec: &ControllerSpec, ctx: &ControllerContext| {
            let mut g = *spec.config::<AraiTachiGains>()?;
            let sabotage = match v {
                Variant::Genuine => Sabotage::None,
                Variant::NoProjection => Sabotage::ClipInsteadOfProject,
                Variant::NoNormalFeedback => {
                    (g.kp, g.kv, g.ki) = (0.0, 0.0, 0.0);
                    Sabotage::None
                }
                Variant::NoSpeedFeedback => {
                    g.ks = 0.0;
                    Sabotage::None
                }
                Variant::WindUp => Sabotage::WindUp,
                Variant::HoldsInitialOffset => Sabotage::HoldInitialOffset,
                Variant::StopsAt098 => Sabotage::StopAt(0.98),
            };
            Some(
                AraiTachi::new(name, ctx, g)
                    .map(|c| Box::new(c.sabotaged(sabotage)) as Box<dyn Controller>),
            )
        },
    )
}

fn shipped() -> Vec<Prepared> {
    let mut files: Vec<_> = std::fs::read_dir(common::repo("scenarios"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    files
        .iter()
        .map(|f| {
            let mut s = Scenario::load(f).unwrap();
            s.controllers
                .retain(|(_, spec)| spec.kind() == "arai-tachi");
            let kept: Vec<String> = s.controllers.iter().map(|(n, _)| n.clone()).collect();
            s.expect.retain(|e| kept.contains(&e.controller));
            assert!(!s.expect.is_empty(), "{}: no arai-tachi bound", s.name);
            prepare(&s).unwrap()
        })
        .collect()
}

/// The bounds a variant fails in one prepared scenario (as `controller.metric = value`).
fn failures(prep: &mut Prepared, v: Variant) -> Vec<String> {
    prep.substitute = Some(hook(v));
    let outcomes = check_prepared(prep, None).unwrap();
    prep.substitute = None;
    outcomes
        .iter()
        .filter(|o| !o.pass)
        .map(|o| format!("{}.{} = {}", o.controller, o.metric, o.value))
        .collect()
}

#[test]
fn every_broken_variant_of_the_proposed_method_fails_a_shipped_bound() {
    let mut preps = shipped();
    let names: Vec<String> = preps.iter().map(|p| p.scenario.name.clone()).collect();
    // The genuine controller passes every bound.
    for p in preps.iter_mut() {
        let f = failures(p, Variant::Genuine);
        assert!(
            f.is_empty(),
            "genuine arai-tachi fails {}: {f:?}",
            p.scenario.name
        );
    }
    println!(
        "| variant | {} |\n|---|{}",
        names.join(" | "),
        "---|".repeat(names.len())
    );
    let mut passing_everything = Vec::new();
    for v in BROKEN {
        let mut cells = Vec::new();
        let mut failed_any = false;
        for p in preps.iter_mut() {
            let f = failures(p, v);
            failed_any |= !f.is_empty();
            cells.push(if f.is_empty() {
                "pass".to_string()
            } else {
                eprintln!("{v:?} fails {}: {}", p.scenario.name, f.join("; "));
                format!("FAIL ({})", f.len())
            });
        }
        println!("| {v:?} | {} |", cells.join(" | "));
        if !failed_any {
            passing_everything.push(v);
        }
    }
    assert!(
        passing_everything.is_empty(),
        "broken variants that pass every shipped scenario (a bound is missing): {passing_everything:?}"
    );
}

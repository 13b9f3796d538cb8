//! Proof that the gate bites: deliberately broken variants of every built-in kind that has
//! shipped bounds (`arai-tachi`, `arai-tachi-robust`, `controllable-set`, `time-scaling`), each
//! substituted for every controller of its kind in every shipped scenario, must each fail at
//! least one shipped `[expect]` bound under `pathtrack check`'s own logic. A variant that
//! passes everything means a bound is missing.
//!
//! Only the scenarios' controllers of the variant's kind and their bounds are run (the others
//! and their bounds are untouched by the substitution); a Monte Carlo scenario runs its full
//! study, as `pathtrack check` does. The switches are test-only
//! (`pathtrack::control::testing`, `pathtrack::bench::testing`: hidden, not in the API).

use crate::common;

use std::sync::Arc;

use pathtrack::bench::testing::{substitute, ControllerHook};
use pathtrack::bench::{prepare, Prepared};
use pathtrack::control::testing::{self, RobustSabotage, Sabotage, TimeScalingSabotage};
use pathtrack::control::ControllableSetConfig;
use pathtrack::control::{
    AraiTachiGains, Controller, ControllerContext, ControllerSpec, RobustOptions, TimeScalingGains,
};
use pathtrack::model::ModelError;
use pathtrack::scenario::Scenario;
use pathtrack::study::check_prepared;

#[derive(Debug, Clone, Copy, PartialEq)]
enum Variant {
    // arai-tachi
    /// No projection onto Ũ': the infeasible command is kept (the actuator clips it).
    NoProjection,
    /// The projection returns a point halfway back to the infeasible command: eq. 17's torque
    /// leaves the limits while the controller believes it projected.
    InfeasibleProjection,
    /// K_p = K_v = K_i = 0.
    NoNormalFeedback,
    /// K_i = 0 alone.
    NoIntegral,
    /// K_s = 0.
    NoSpeedFeedback,
    /// The PID integral winds up while projected.
    WindUp,
    /// Keeps the normal offset it started with.
    HoldsInitialOffset,
    /// Treats λ = 0.98 as the end of the path.
    StopsAt098,
    /// The wrong sign of the tip's J̇θ̇ in its path dynamics.
    FlippedJdotQdot,
    /// Applies each period the command of the period before (a one-period delay inside).
    OnePeriodDelay,
    // arai-tachi-robust
    /// The observer's disturbance estimate enters b̃ with the wrong sign.
    ObserverSignFlipped,
    /// `reserve_accel = 0`: sets without the normal-correction reserve.
    NoReserve,
    /// `online_sets = false`: the offline sets, never refreshed.
    SetsNeverRefreshed,
    // controllable-set
    /// Aims ṡ² 20 % above the upper edge K⁺ of the next controllable set.
    AimsAboveKPlus,
    // time-scaling
    /// The reference's path acceleration not scaled to the torque limits (the ṡ² law alone).
    Unscaled,
}

const BROKEN: [Variant; 15] = [
    Variant::NoProjection,
    Variant::InfeasibleProjection,
    Variant::NoNormalFeedback,
    Variant::NoIntegral,
    Variant::NoSpeedFeedback,
    Variant::WindUp,
    Variant::HoldsInitialOffset,
    Variant::StopsAt098,
    Variant::FlippedJdotQdot,
    Variant::OnePeriodDelay,
    Variant::ObserverSignFlipped,
    Variant::NoReserve,
    Variant::SetsNeverRefreshed,
    Variant::AimsAboveKPlus,
    Variant::Unscaled,
];

/// The kinds with shipped bounds.
const KINDS: [&str; 4] = [
    "arai-tachi",
    "arai-tachi-robust",
    "controllable-set",
    "time-scaling",
];

impl Variant {
    fn kind(self) -> &'static str {
        use Variant::*;
        match self {
            ObserverSignFlipped | NoReserve | SetsNeverRefreshed => "arai-tachi-robust",
            AimsAboveKPlus => "controllable-set",
            Unscaled => "time-scaling",
            _ => "arai-tachi",
        }
    }
}

/// The broken controller `v` in place of a controller of its kind.
fn build(
    v: Variant,
    name: &str,
    spec: &ControllerSpec,
    ctx: &ControllerContext,
) -> Option<Result<Box<dyn Controller>, ModelError>> {
    use Variant::*;
    Some(match v.kind() {
        "arai-tachi" => {
            let mut g = *spec.config::<AraiTachiGains>()?;
            let sabotage = match v {
                NoProjection => Sabotage::ClipInsteadOfProject,
                InfeasibleProjection => Sabotage::InfeasibleProjection,
                NoNormalFeedback => {
                    (g.kp, g.kv, g.ki) = (0.0, 0.0, 0.0);
                    Sabotage::None
                }
                NoIntegral => {
                    g.ki = 0.0;
                    Sabotage::None
                }
                NoSpeedFeedback => {
                    g.ks = 0.0;
                    Sabotage::None
                }
                WindUp => Sabotage::WindUp,
                HoldsInitialOffset => Sabotage::HoldInitialOffset,
                StopsAt098 => Sabotage::StopAt(0.98),
                FlippedJdotQdot => Sabotage::FlippedJdotQdot,
                OnePeriodDelay => Sabotage::OnePeriodDelay,
                _ => unreachable!(),
            };
            testing::arai_tachi(name, ctx, g, sabotage)
        }
        "arai-tachi-robust" => {
            let mut o: RobustOptions = *spec.config::<RobustOptions>()?;
            let sabotage = match v {
                ObserverSignFlipped => RobustSabotage::ObserverSignFlipped,
                NoReserve => {
                    o.reserve_accel = Some(0.0);
                    o.sampling_reserve = false;
                    RobustSabotage::None
                }
                SetsNeverRefreshed => {
                    o.online_sets = false;
                    RobustSabotage::None
                }
                _ => unreachable!(),
            };
            testing::arai_tachi_robust(name, ctx, o, sabotage)
        }
        "controllable-set" => {
            let c = *spec.config::<ControllableSetConfig>()?;
            testing::controllable_set(
                name,
                ctx,
                c.gains,
                c.margin,
                TimeScalingSabotage::AimAbove(1.2),
            )
        }
        "time-scaling" => {
            let g = *spec.config::<TimeScalingGains>()?;
            testing::time_scaling(name, ctx, g, TimeScalingSabotage::Unscaled)
        }
        other => unreachable!("{other}"),
    })
}

fn hook(v: Variant) -> ControllerHook {
    Arc::new(
        move |name: &str, spec: &ControllerSpec, ctx: &ControllerContext| {
            if spec.kind() != v.kind() {
                return None;
            }
            build(v, name, spec, ctx)
        },
    )
}

/// Every shipped scenario with a bound on a controller of `kind`, prepared with only those
/// controllers and their bounds.
fn shipped(kind: &str) -> Vec<Prepared> {
    let mut files: Vec<_> = std::fs::read_dir(common::repo("scenarios"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    files
        .iter()
        .filter_map(|f| {
            let mut s = Scenario::load(f).unwrap();
            s.controllers.retain(|(_, spec)| spec.kind() == kind);
            let kept: Vec<String> = s.controllers.iter().map(|(n, _)| n.clone()).collect();
            s.expect.retain(|e| kept.contains(&e.controller));
            (!s.expect.is_empty()).then(|| prepare(&s).unwrap())
        })
        .collect()
}

/// The bounds a variant fails in one prepared scenario: (controller.metric, measured, bound).
fn failures(prep: &mut Prepared, v: Option<Variant>) -> Vec<(String, String, String)> {
    substitute(prep, v.map(hook));
    let outcomes = check_prepared(prep, None).unwrap();
    substitute(prep, None);
    outcomes
        .iter()
        .filter(|o| !o.pass)
        .map(|o| {
            (
                format!("{}.{}", o.controller, o.metric),
                o.value_text(),
                o.bound_text(),
            )
        })
        .collect()
}

#[test]
fn every_broken_variant_of_every_bounded_kind_fails_a_shipped_bound() {
    let mut passing_everything = Vec::new();
    println!("| variant | kind | scenario | bound | measured | bound |\n|---|---|---|---|---|---|");
    for kind in KINDS {
        let mut preps = shipped(kind);
        assert!(!preps.is_empty(), "no shipped scenario bounds a {kind}");
        // The genuine controllers pass every bound.
        for p in preps.iter_mut() {
            let f = failures(p, None);
            assert!(
                f.is_empty(),
                "genuine {kind} fails {}: {f:?}",
                p.scenario.name
            );
        }
        for v in BROKEN.into_iter().filter(|v| v.kind() == kind) {
            let mut failed_any = false;
            for p in preps.iter_mut() {
                for (bound, value, limit) in failures(p, Some(v)) {
                    failed_any = true;
                    println!(
                        "| {v:?} | {kind} | {} | {bound} | {value} | {limit} |",
                        p.scenario.name
                    );
                }
            }
            if !failed_any {
                passing_everything.push(v);
            }
        }
    }
    assert!(
        passing_everything.is_empty(),
        "broken variants that pass every shipped scenario (a bound is missing): {passing_everything:?}"
    );
}

/// The torque check is the loop's own: a projection that returns an infeasible point (and a
/// controller that believes it projected) fails `max_eq17_excess` of a shipped scenario, as
/// measured on the torque the controller returned.
#[test]
fn a_projection_returning_an_infeasible_torque_fails_the_loops_torque_check() {
    let s = Scenario::load(common::repo("scenarios/paper_initial_error.toml")).unwrap();
    let mut prep = prepare(&s).unwrap();
    let genuine = failures(&mut prep, None);
    assert!(genuine.is_empty(), "{genuine:?}");
    let f = failures(&mut prep, Some(Variant::InfeasibleProjection));
    println!("{f:?}");
    let excess = f
        .iter()
        .find(|(b, _, _)| b == "arai-tachi.max_eq17_excess")
        .unwrap_or_else(|| panic!("max_eq17_excess passed: {f:?}"));
    let value: f64 = excess.1.parse().unwrap();
    // Measured: 14.70 times a limit beyond it (the bound is 1e-9), where the genuine
    // controller is within the limits up to rounding (4.4e-16).
    assert!(
        (value / 14.69998 - 1.0).abs() < 1e-6,
        "max_eq17_excess {value} (measured 14.69998)"
    );
}

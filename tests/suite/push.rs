//! Recovery from a push mid-path (`scenarios/push_nominal.toml`): 5 N for 20 ms at the tip,
//! outward, half-way through the nominal plan. Each controller's peak normal error and its
//! recovery time, from the push's start until the error stays below 0.1 mm, against the
//! figures measured when the scenario was written.

use crate::common;

use pathtrack::bench::prepare;
use pathtrack::record::{Recorder, StepRecord};
use pathtrack::scenario::Scenario;
use pathtrack::sim::{Metrics, Status};

const PUSH_AT: f64 = 0.477;
const RECOVERED_M: f64 = 1e-4;

/// Per period: time, normal error, tip.
#[derive(Default)]
struct Trace {
    steps: Vec<(f64, f64, [f64; 3])>,
}

impl Recorder for Trace {
    fn begin_run(&mut self, _controller: &str, _kind: &str) {
        self.steps.clear();
    }
    fn step(&mut self, r: &StepRecord) {
        self.steps.push((r.t, r.normal_error, r.tip));
    }
    fn end_run(&mut self, _metrics: &Metrics) {}
}

struct Recovery {
    before: f64,
    peak: f64,
    recovery: Option<f64>,
}

fn recovery(trace: &Trace) -> Recovery {
    let before = trace
        .steps
        .iter()
        .filter(|s| s.0 < PUSH_AT)
        .fold(0.0f64, |m, s| m.max(s.1));
    let peak = trace
        .steps
        .iter()
        .filter(|s| s.0 >= PUSH_AT)
        .fold(0.0f64, |m, s| m.max(s.1));
    // The period after the last one above the threshold.
    let last_above = trace
        .steps
        .iter()
        .rposition(|s| s.0 >= PUSH_AT && s.1 >= RECOVERED_M);
    let recovery = match last_above {
        Some(i) if i + 1 < trace.steps.len() => Some(trace.steps[i + 1].0 - PUSH_AT),
        Some(_) => None,
        None => Some(0.0),
    };
    Recovery {
        before,
        peak,
        recovery,
    }
}

#[test]
fn each_controller_recovers_from_a_push_half_way_round() {
    let s = Scenario::load(common::repo("scenarios/push_nominal.toml")).unwrap();
    let prep = prepare(&s).unwrap();
    // (controller, peak error m, recovery time s) as measured. Since the engine folds the tip
    // frame into link 2's body, the push acts on that body (the same generalized force, other
    // f32 rounding): the peaks were 1.4214 / 34.0234 / 1.4892 mm with the tip its own body.
    let measured: [(&str, f64, f64); 3] = [
        ("arai-tachi", 1.4232e-3, 0.135),
        ("computed-torque", 34.0361e-3, 0.730),
        ("time-scaling", 1.4913e-3, 0.107),
    ];
    for (name, spec) in &s.controllers {
        let mut trace = Trace::default();
        let m = prep
            .run_one(
                name,
                spec,
                &s.plant,
                &s.normal_offset,
                &s.disturbance,
                &mut trace,
            )
            .unwrap();
        let at = trace
            .steps
            .iter()
            .find(|st| st.0 >= PUSH_AT)
            .map(|st| st.2)
            .unwrap();
        let angle = (at[1] - 0.4).atan2(at[0]).to_degrees();
        let r = recovery(&trace);
        println!(
            "{name}: tip at {angle:.1}° when pushed; before {:.4} mm, peak {:.4} mm, recovered after {:?} s; status {} ({})",
            r.before * 1e3,
            r.peak * 1e3,
            r.recovery,
            m.status.as_str(),
            m.reason
        );
        assert_eq!(m.status, Status::Completed, "{name}: {}", m.reason);
        let (_, peak, rec) = measured.iter().find(|x| x.0 == name).unwrap();
        // The push, not the tracking, makes the peak: 0.015 mm at most before it.
        assert!(r.before < 2e-5, "{name}: {} m before the push", r.before);
        assert!(
            (r.peak - peak).abs() < 0.02 * peak,
            "{name}: peak {} m, measured {peak} m",
            r.peak
        );
        let got = r.recovery.expect("recovers");
        assert!(
            (got - rec).abs() <= 0.05 * rec + 0.002,
            "{name}: recovery {got} s, measured {rec} s"
        );
    }
}

//! The cost of the process port (`kind = "process"`): one control period's round trip — a
//! JSON state line to a controller process and its `{"tau": [..]}` line back — against a
//! Python process that only parses and answers zeros (the port's own overhead), and against
//! `scenarios/controllers/pd.py` (the example's full step). `cargo bench --bench process_port`.
//! Needs `python3` on PATH.

use std::hint::black_box;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use pathtrack::control::{
    Controller, ControllerContext, Internals, ProcessConfig, ProcessController,
};
use pathtrack::model::{Chain, UrdfSource};
use pathtrack::path::{Circle, PathMap};
use pathtrack::plan::{plan, PlanOptions};

fn repo(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(rel)
}

fn round_trip(c: &mut Criterion) {
    let urdf = UrdfSource::load(repo("models/scara.urdf")).unwrap();
    let chain = Chain::from_urdf(&urdf, None).unwrap();
    let path: Arc<dyn PathMap> = Arc::new(Circle::new([0.0, 0.4], 0.1, 0.0, true, 1.0));
    let p = Arc::new(plan(&chain, path.as_ref(), &[0.0, 1.5], &PlanOptions::default()).unwrap());
    let ctx = ControllerContext {
        model: &chain,
        path,
        plan: p.clone(),
        control_period: 1e-3,
    };
    let q = [p.theta[10][0], p.theta[10][1]];
    let qd = [0.8, -0.9];
    for (what, command) in [
        (
            "process port: one period's round trip to a Python process answering zeros",
            vec!["python3", "controllers/faulty.py", "zeros"],
        ),
        (
            "process port: one period of scenarios/controllers/pd.py",
            vec!["python3", "../../scenarios/controllers/pd.py"],
        ),
    ] {
        let config = ProcessConfig {
            command: command.iter().map(|s| s.to_string()).collect(),
            cwd: repo("tests/fixtures"),
            timeout: Duration::from_secs(5),
            startup_timeout: Duration::from_secs(10),
            config: serde_json::json!({}),
        };
        let mut ctrl = ProcessController::new("bench", &ctx, config).unwrap();
        ctrl.reset();
        let mut tau = [0.0; 2];
        let mut internals = Internals::default();
        let mut t = 0.0;
        c.bench_function(what, |b| {
            b.iter(|| {
                t += 1e-3;
                ctrl.step(t, black_box(&q), black_box(&qd), &mut tau, &mut internals)
                    .unwrap();
                black_box(tau[0])
            })
        });
    }
}

criterion_group!(benches, round_trip);
criterion_main!(benches);

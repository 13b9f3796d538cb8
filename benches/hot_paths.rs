//! The bench's hot paths: the analytic model evaluation, one control step of each controller,
//! one plant step of a control period, planning the paper's lap, and a whole paper_friction
//! run. `cargo bench --bench hot_paths`.

use std::hint::black_box;
use std::path::PathBuf;
use std::sync::Arc;

use criterion::{criterion_group, criterion_main, Criterion};
use pathtrack::bench::prepare;
use pathtrack::control::{
    AraiTachi, AraiTachiGains, AraiTachiRobust, ComputedTorque, ComputedTorqueGains, Controller,
    ControllerContext, Internals, RobustOptions, TimeScaling, TimeScalingGains,
};
use pathtrack::model::{Chain, ModelData, UrdfSource};
use pathtrack::path::curve::{ArcLength, CubicSpline};
use pathtrack::path::TubeMap;
use pathtrack::path::{BlendedPolyline, Circle, PathMap};
use pathtrack::plan::{plan, PlanOptions};
use pathtrack::plant::{DrivenPlant, Plant, PlantOptions, RapierPlant};
use pathtrack::record::NullRecorder;
use pathtrack::scenario::Scenario;

fn repo(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(rel)
}

fn model(c: &mut Criterion) {
    let chain = Chain::from_file(repo("models/scara.urdf"), None).unwrap();
    let mut data = ModelData::new(&chain);
    let (q, qd) = ([0.3, 1.2], [0.5, -0.7]);
    c.bench_function("model: M, b, J2, J̇2θ̇ of the 2-DOF arm", |b| {
        b.iter(|| {
            data.update(&chain, black_box(&q), black_box(&qd));
            black_box(data.mass[(0, 0)] + data.bias[0] + data.jacobian[(0, 0)] + data.jdot_qdot.x)
        })
    });
}

fn planning(c: &mut Criterion) {
    let chain = Chain::from_file(repo("models/scara.urdf"), None).unwrap();
    let circle = Circle::new([0.0, 0.4], 0.1, 0.0, true, 1.0);
    for resolution in [500, 1000] {
        let mut o = PlanOptions::default();
        o.resolution = Some(resolution);
        o.verify_factor = 0;
        c.bench_function(
            &format!("plan: the paper's lap at resolution {resolution}"),
            |b| b.iter(|| black_box(plan(&chain, &circle, &[0.0, 1.5], &o).unwrap().duration)),
        );
    }
}

fn control(c: &mut Criterion) {
    let urdf = UrdfSource::load(repo("models/scara.urdf")).unwrap();
    let chain = Chain::from_urdf(&urdf, None).unwrap();
    let path: Arc<dyn PathMap> = Arc::new(Circle::new([0.0, 0.4], 0.1, 0.0, true, 1.0));
    let p = Arc::new(plan(&chain, path.as_ref(), &[0.0, 1.5], &PlanOptions::default()).unwrap());
    let ctx = ControllerContext {
        model: &chain,
        path: path.clone(),
        plan: p.clone(),
        control_period: 1e-3,
    };
    // A state on the path near the zero-inertia point of joint 1, moving at the plan's speed.
    let k = p.s.iter().position(|s| *s > 2.6).unwrap();
    let q = [p.theta[k][0], p.theta[k][1]];
    let qd = [0.8, -0.9];
    let mut controllers: Vec<Box<dyn Controller>> = vec![
        Box::new(
            AraiTachi::new("arai-tachi", &ctx, AraiTachiGains::from_omega(60.0, 20.0)).unwrap(),
        ),
        Box::new(
            ComputedTorque::new(
                "computed-torque",
                &ctx,
                ComputedTorqueGains::from_omega(60.0),
            )
            .unwrap(),
        ),
        Box::new(
            TimeScaling::new(
                "time-scaling",
                &ctx,
                TimeScalingGains::from_omega(60.0, 20.0),
            )
            .unwrap(),
        ),
        Box::new(
            AraiTachiRobust::new("arai-tachi-robust", &ctx, RobustOptions::from_omega(60.0))
                .unwrap(),
        ),
    ];
    // The robust controller without its online refresh of the sets (`online_sets = false`):
    // the per-period cost of the rest.
    controllers.push(Box::new(
        AraiTachiRobust::new("arai-tachi-robust-static-sets", &ctx, {
            let mut o = RobustOptions::from_omega(60.0);
            o.online_sets = false;
            o
        })
        .unwrap(),
    ));
    // Its round-2 design (none of issue 28's parts): what they cost.
    controllers.push(Box::new(
        AraiTachiRobust::new("arai-tachi-robust-round2", &ctx, {
            let mut o = RobustOptions::from_omega(60.0);
            o.identify = false;
            o.rest_band_m = 0.0;
            o.interval_ends = false;
            o.integral_preset = false;
            o
        })
        .unwrap(),
    ));
    let mut tau = [0.0; 2];
    let mut internals = Internals::default();
    for ctrl in controllers.iter_mut() {
        let name = if ctrl.name().ends_with("static-sets") || ctrl.name().ends_with("round2") {
            format!("control step: {}", ctrl.name())
        } else {
            format!("control step: {}", ctrl.kind())
        };
        c.bench_function(&name, |b| {
            b.iter(|| {
                ctrl.step(
                    black_box(0.4),
                    black_box(&q),
                    black_box(&qd),
                    &mut tau,
                    &mut internals,
                )
                .unwrap();
                black_box(tau[0])
            })
        });
    }
}

/// Issue 37: one control step of each controller on the whole SCARA task (n = 4: tip x, y, z
/// and the tool's yaw), `scenarios/scara4_contour.toml`, at a state on the path moving at the
/// plan's speed; and the unlocked four-joint plant's period.
fn control4(c: &mut Criterion) {
    let s = Scenario::load(repo("scenarios/scara4_contour.toml")).unwrap();
    let prep = prepare(&s).unwrap();
    let ctx = prep.context();
    let p = &prep.plan;
    let k = p.s.len() / 3;
    let q = p.theta[k];
    let qd = [1.2, -0.9, 0.01, -0.3];
    let mut controllers: Vec<Box<dyn Controller>> = vec![
        Box::new(
            AraiTachi::new("arai-tachi", &ctx, AraiTachiGains::from_omega(60.0, 20.0)).unwrap(),
        ),
        Box::new(
            ComputedTorque::new(
                "computed-torque",
                &ctx,
                ComputedTorqueGains::from_omega(60.0),
            )
            .unwrap(),
        ),
        Box::new(
            TimeScaling::new(
                "time-scaling",
                &ctx,
                TimeScalingGains::from_omega(60.0, 20.0),
            )
            .unwrap(),
        ),
        Box::new(
            AraiTachiRobust::new("arai-tachi-robust", &ctx, RobustOptions::from_omega(60.0))
                .unwrap(),
        ),
    ];
    let mut tau = [0.0; 4];
    let mut internals = Internals::default();
    for ctrl in controllers.iter_mut() {
        c.bench_function(&format!("control step n = 4: {}", ctrl.kind()), |b| {
            b.iter(|| {
                ctrl.step(
                    black_box(0.4),
                    black_box(&q),
                    black_box(&qd),
                    &mut tau,
                    &mut internals,
                )
                .unwrap();
                black_box(tau[0])
            })
        });
    }
    let arm4 = UrdfSource::load(repo("models/scara4.urdf")).unwrap();
    let mut plant4 = RapierPlant::new(&arm4, Some("tool0"), PlantOptions::default()).unwrap();
    plant4.reset(&q, &[0.0; 4]).unwrap();
    c.bench_function(
        "plant: one 1 ms control period of scara4, all four joints free",
        |b| {
            b.iter(|| {
                plant4.step(black_box(&[0.05, -0.02, 0.0, 0.001]));
                black_box(plant4.q()[0])
            })
        },
    );
}

fn plant(c: &mut Criterion) {
    let urdf = UrdfSource::load(repo("models/scara.urdf")).unwrap();
    let mut plant = RapierPlant::new(&urdf, None, PlantOptions::default()).unwrap();
    plant.reset(&[0.3, 1.2], &[0.0, 0.0]).unwrap();
    c.bench_function("plant: one 1 ms control period (Rapier, 8 substeps)", |b| {
        b.iter(|| {
            plant.step(black_box(&[0.05, -0.02]));
            black_box(plant.q()[0])
        })
    });
    // The CAD-style arm of `scenarios/scara4_locked.toml`: 10 links, of which the engine makes
    // 3 bodies (its covers, gripper and tool frame, and the locked quill and wrist, folded).
    let arm4 = UrdfSource::load(repo("models/scara4.urdf"))
        .unwrap()
        .with_locked_joints(&[("joint3".into(), 0.05), ("joint4".into(), 0.5)])
        .unwrap();
    let mut plant4 = RapierPlant::new(&arm4, Some("tool0"), PlantOptions::default()).unwrap();
    plant4.reset(&[0.3, 1.2], &[0.0, 0.0]).unwrap();
    c.bench_function(
        "plant: one 1 ms control period of scara4 with two joints locked (10 links)",
        |b| {
            b.iter(|| {
                plant4.step(black_box(&[0.05, -0.02]));
                black_box(plant4.q()[0])
            })
        },
    );
    let mut opts = PlantOptions::default();
    opts.drive.delay_periods = 1;
    opts.drive.actuator_bandwidth_hz = 300.0;
    opts.drive.encoder_counts_per_rev = 1 << 16;
    opts.drive.velocity_filter_hz = 100.0;
    let engine = RapierPlant::new(&urdf, None, opts).unwrap();
    let prismatic = engine.prismatic_joints();
    let mut driven =
        DrivenPlant::new(engine, &opts.drive, opts.control_period, &prismatic).unwrap();
    driven.reset(&[0.3, 1.2], &[0.0, 0.0]).unwrap();
    c.bench_function(
        "plant: one 1 ms control period behind a drive (delay, lag, encoder, filter)",
        |b| {
            b.iter(|| {
                driven.step(black_box(&[0.05, -0.02]));
                black_box(driven.q()[0])
            })
        },
    );
}

fn whole_run(c: &mut Criterion) {
    let s = Scenario::load(repo("scenarios/paper_friction.toml")).unwrap();
    let prep = prepare(&s).unwrap();
    let (name, spec) = &s.controllers[0];
    let mut g = c.benchmark_group("closed loop");
    g.sample_size(20);
    g.bench_function(
        "paper_friction: one arai-tachi run on the Rapier plant",
        |b| {
            b.iter(|| {
                let m = prep
                    .run_one(
                        name,
                        spec,
                        &s.plant,
                        &s.normal_offset,
                        &s.disturbance,
                        &mut NullRecorder,
                    )
                    .unwrap();
                black_box(m.sim_time_s)
            })
        },
    );
    g.finish();
}

/// The contour of `scenarios/spline_contour.toml` as a tube map.
fn contour() -> Arc<dyn PathMap> {
    let pts = [
        [0.12, 0.40],
        [0.08, 0.49],
        [0.00, 0.47],
        [-0.08, 0.50],
        [-0.12, 0.41],
        [-0.07, 0.32],
        [0.00, 0.31],
        [0.07, 0.32],
    ];
    let spline = CubicSpline::new(&pts, true).unwrap();
    Arc::new(TubeMap::new(Arc::new(ArcLength::new(spline)), 1.0))
}

fn tube_paths(c: &mut Criterion) {
    let urdf = UrdfSource::load(repo("models/scara.urdf")).unwrap();
    let chain = Chain::from_urdf(&urdf, None).unwrap();
    c.bench_function("tube: build the 8-point closed spline's map", |b| {
        b.iter(|| black_box(contour().length()))
    });
    // Issue 13's figure: building the map of a 10-point closed spline and planning it at the
    // default resolution, together.
    let ten = [
        [0.12, 0.40],
        [0.10, 0.46],
        [0.05, 0.49],
        [0.00, 0.47],
        [-0.06, 0.50],
        [-0.12, 0.44],
        [-0.11, 0.35],
        [-0.04, 0.31],
        [0.03, 0.33],
        [0.09, 0.32],
    ];
    let mut default = PlanOptions::default();
    default.torque_margin = 0.9;
    default.verify_factor = 0;
    c.bench_function(
        "tube: build and plan a 10-point closed spline at 500",
        |b| {
            b.iter(|| {
                let spline = CubicSpline::new(black_box(&ten), true).unwrap();
                let map = TubeMap::new(Arc::new(ArcLength::new(spline)), 1.0);
                black_box(plan(&chain, &map, &[0.0, 1.5], &default).unwrap().duration)
            })
        },
    );
    // Issue 26: the adaptive default (no resolution) with its verification replay, on the
    // spline contour, the pick-and-place move (30 mm and 10 mm blends) and a 2.1 m zig-zag.
    let pick = |r: f64| {
        TubeMap::new(
            Arc::new(
                BlendedPolyline::new(
                    &[[0.15, 0.30], [0.15, 0.45], [-0.15, 0.45], [-0.15, 0.30]],
                    r,
                    false,
                )
                .unwrap(),
            ),
            1.0,
        )
    };
    let zigzag = TubeMap::new(
        Arc::new(
            BlendedPolyline::new(
                &[
                    [0.30, 0.20],
                    [-0.30, 0.20],
                    [-0.30, 0.45],
                    [0.30, 0.45],
                    [0.30, 0.25],
                    [-0.20, 0.30],
                ],
                0.03,
                false,
            )
            .unwrap(),
        ),
        1.0,
    );
    let defaults: [(&str, Arc<dyn PathMap>); 4] = [
        ("the spline contour", contour()),
        ("pick-and-place, 30 mm blends", Arc::new(pick(0.03))),
        ("pick-and-place, 10 mm blends", Arc::new(pick(0.01))),
        ("a 2.1 m zig-zag, 30 mm blends", Arc::new(zigzag)),
    ];
    for (name, path) in &defaults {
        for verify_factor in [0, 10] {
            let mut o = PlanOptions::default();
            o.torque_margin = 0.9;
            o.verify_factor = verify_factor;
            let what = if verify_factor > 0 {
                "with its replay"
            } else {
                "no replay"
            };
            c.bench_function(&format!("plan at the default: {name} ({what})"), |b| {
                b.iter(|| {
                    black_box(
                        plan(&chain, path.as_ref(), &[0.0, 1.5], &o)
                            .unwrap()
                            .duration,
                    )
                })
            });
        }
    }
    let path = contour();
    for resolution in [500, 1000] {
        let mut o = PlanOptions::default();
        o.resolution = Some(resolution);
        o.torque_margin = 0.9;
        o.verify_factor = 0;
        c.bench_function(
            &format!("tube: plan the spline contour at resolution {resolution}"),
            |b| {
                b.iter(|| {
                    black_box(
                        plan(&chain, path.as_ref(), &[0.0, 1.5], &o)
                            .unwrap()
                            .duration,
                    )
                })
            },
        );
    }
    let mut q = [0.0; 2];
    let mut pc = [0.0; 2];
    c.bench_function("tube: g and its inverse on the spline", |b| {
        b.iter(|| {
            path.point(black_box(&[0.001, 0.3]), &mut q);
            path.coords(&q, black_box(0.31), &mut pc).unwrap();
            black_box(pc[1])
        })
    });
    let mut o = PlanOptions::default();
    o.resolution = Some(1000);
    o.torque_margin = 0.9;
    let p = Arc::new(plan(&chain, path.as_ref(), &[0.0, 1.5], &o).unwrap());
    let ctx = ControllerContext {
        model: &chain,
        path: path.clone(),
        plan: p.clone(),
        control_period: 1e-3,
    };
    let k = p.s.len() / 3;
    let qs = [p.theta[k][0], p.theta[k][1]];
    let qd = [0.8, -0.9];
    let mut ctrl =
        AraiTachi::new("arai-tachi", &ctx, AraiTachiGains::from_omega(60.0, 200.0)).unwrap();
    let mut tau = [0.0; 2];
    let mut internals = Internals::default();
    c.bench_function("tube: control step arai-tachi on the spline", |b| {
        b.iter(|| {
            ctrl.step(
                black_box(0.4),
                black_box(&qs),
                black_box(&qd),
                &mut tau,
                &mut internals,
            )
            .unwrap();
            black_box(tau[0])
        })
    });
}

criterion_group!(benches, model, planning, control, control4, plant, whole_run, tube_paths);
criterion_main!(benches);

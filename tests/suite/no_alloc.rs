//! The hot paths allocate nothing: the model evaluation, the path-coordinate dynamics and one
//! control step of each controller, counted with a global allocator.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::Arc;

use crate::common::repo;
use pathtrack::control::{
    AraiTachi, AraiTachiGains, AraiTachiRobust, ComputedTorque, ComputedTorqueGains, Controller,
    ControllerContext, Internals, RobustOptions, TimeScaling, TimeScalingGains,
};
use pathtrack::model::{Chain, ModelData, UrdfSource};
use pathtrack::path::{Circle, Cylinder, PathDynamics, PathMap};
use pathtrack::plan::{plan, PlanOptions};

struct Counting;

thread_local! {
    // Per thread: the tests of this file run in parallel, each counts only its own.
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count() {
    let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations_in(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.with(Cell::get);
    f();
    ALLOCATIONS.with(Cell::get) - before
}

fn controllers_allocate_nothing(urdf_file: &str, path: Arc<dyn PathMap>, seed: &[f64]) {
    controllers_allocate_nothing_at((urdf_file, None), path, seed, 500)
}

fn controllers_allocate_nothing_at(
    (urdf_file, tip): (&str, Option<&str>),
    path: Arc<dyn PathMap>,
    seed: &[f64],
    resolution: usize,
) {
    let urdf = UrdfSource::load(repo(urdf_file)).unwrap();
    let chain = Chain::from_urdf(&urdf, tip).unwrap();
    let n = chain.dof();
    let mut o = PlanOptions::default();
    o.resolution = Some(resolution);
    let p = Arc::new(plan(&chain, path.as_ref(), seed, &o).unwrap());
    let ctx = ControllerContext {
        model: &chain,
        path: path.clone(),
        plan: p.clone(),
        control_period: 1e-3,
    };
    let mut controllers: Vec<Box<dyn Controller>> = vec![
        Box::new(AraiTachi::new("a", &ctx, AraiTachiGains::from_omega(60.0, 20.0)).unwrap()),
        Box::new(ComputedTorque::new("c", &ctx, ComputedTorqueGains::from_omega(60.0)).unwrap()),
        Box::new(TimeScaling::new("t", &ctx, TimeScalingGains::from_omega(60.0, 20.0)).unwrap()),
        Box::new(AraiTachiRobust::new("r", &ctx, RobustOptions::from_omega(60.0)).unwrap()),
    ];
    let mut tau = vec![0.0; n];
    let mut internals = Internals::default();
    for c in controllers.iter_mut() {
        // Several steps along the plan, moving, with infeasible commands among them.
        for k in [10, 100, 200, 300, 400] {
            let k = k.min(p.s.len() - 1);
            let q = p.theta[k][..n].to_vec();
            let qd = vec![0.7; n];
            let count = allocations_in(|| {
                c.step(0.001 * k as f64, &q, &qd, &mut tau, &mut internals)
                    .unwrap();
            });
            assert_eq!(
                count,
                0,
                "{} allocated {count} times in one step ({urdf_file})",
                c.kind()
            );
        }
    }
    // The model and the path dynamics on their own.
    let mut data = ModelData::new(&chain);
    let mut dynm = PathDynamics::new(n);
    let limits = chain.effort_limits();
    let q = p.theta[50][..n].to_vec();
    let qd = vec![0.3; n];
    let count = allocations_in(|| {
        data.update(&chain, &q, &qd);
        dynm.update(path.as_ref(), &data, &qd, 0.0, &limits)
            .unwrap();
        let _ = p.sdot(1.0) + p.sddot(2.0);
    });
    assert_eq!(count, 0, "model / path dynamics allocated {count} times");
}

#[test]
fn hot_paths_do_not_allocate() {
    // The counter sees allocations at all.
    assert!(allocations_in(|| drop(std::hint::black_box(vec![1u8; 16]))) >= 1);
    controllers_allocate_nothing(
        "models/scara.urdf",
        Arc::new(Circle::new([0.0, 0.4], 0.1, 0.0, true, 1.0)),
        &[0.0, 1.5],
    );
    controllers_allocate_nothing(
        "models/scara_rrp.urdf",
        Arc::new(Cylinder::new([0.0, 0.4], 0.1, 0.02, 0.0, true, 1.0)),
        &[0.0, 1.5, 0.0],
    );
    // Through the tube maps: a user's spline, a blended polyline, a 3-D spline.
    for (file, urdf, seed) in [
        (
            "scenarios/spline_contour.toml",
            "models/scara.urdf",
            &[0.0, 1.5][..],
        ),
        (
            "scenarios/pick_and_place.toml",
            "models/scara.urdf",
            &[0.0, 1.5][..],
        ),
        (
            "scenarios/rrp_spline3d.toml",
            "models/scara_rrp.urdf",
            &[0.0, 1.5, 0.0][..],
        ),
    ] {
        let s = pathtrack::scenario::Scenario::load(repo(file)).unwrap();
        controllers_allocate_nothing_at((urdf, None), s.path.build(), seed, 2000);
    }
    // The whole SCARA task (n = 4): the height and the yaw appended to the curves' maps, on the
    // unlocked four-joint arm, a constant yaw and a tangent one.
    for (file, seed) in [
        ("scenarios/scara4_contour.toml", &[0.0, 1.5, 0.05, 0.0][..]),
        ("scenarios/scara4_seam.toml", &[0.0, 1.5, 0.05, 0.0][..]),
    ] {
        let s = pathtrack::scenario::Scenario::load(repo(file)).unwrap();
        controllers_allocate_nothing_at(
            ("models/scara4.urdf", Some("tool0")),
            s.path.build(),
            seed,
            500,
        );
    }
}

#[test]
fn the_drive_and_its_sensors_do_not_allocate() {
    use pathtrack::plant::{Actuator, DriveOptions, Encoder};
    let mut o = DriveOptions::default();
    o.delay_periods = 2;
    o.actuator_bandwidth_hz = 300.0;
    o.torque_slew_rate = 100.0;
    o.encoder_counts_per_rev = 4096;
    o.encoder_resolution_m = 1e-5;
    o.velocity_filter_hz = 100.0;
    let mut a = Actuator::new(&o, &[2.0, 1.0, 50.0], 1e-3);
    let mut e = Encoder::new(&o, &[false, false, true], 1e-3);
    e.reset(&[0.1, 0.2, 0.01], &[0.0; 3]);
    let mut q = [0.1, 0.2, 0.01];
    let n = allocations_in(|| {
        for k in 0..100 {
            let cmd = [k as f64 * 0.01, -0.5, 3.0];
            let tau = a.step(&cmd);
            for i in 0..3 {
                q[i] += 1e-3 * tau[i];
            }
            e.read(&q, &[0.0; 3]);
        }
    });
    assert_eq!(
        n, 0,
        "{n} allocations in 100 periods of the drive and its sensors"
    );
}

/// One control period of the physics plant (Rapier, 8 substeps) allocates nothing once its
/// buffers exist: the engine's per-substep LU factorisations, solver buffers, modification lists
/// and energy-guard vectors are reused (vendor/rapier3d/PATCHES.md). Before those patches it made
/// 36 allocations per period on the reference arm. Checked on the three shipped arms, with and
/// without joint friction (which adds the friction constraints), with a payload, and with a
/// wrist fast enough (over 8 rad/s) for the engine's implicit-Coriolis energy guard to run.
/// A property of the patched engine: with the released one (`--no-default-features`,
/// scripts/released-engine.sh) the step allocates, and this test is not built.
#[cfg(feature = "engine-patches")]
#[test]
fn the_physics_plant_does_not_allocate() {
    use pathtrack::plant::{Friction, Plant, PlantOptions, RapierPlant};
    // (file, tip, joints, friction, payload, torque amplitude, a joint speed it must pass)
    type Case<'a> = (&'a str, Option<&'a str>, usize, Friction, f64, f64, f64);
    let urdf = Friction::Urdf { scale: 1.0 };
    let cases: [Case; 5] = [
        ("models/scara.urdf", None, 2, Friction::None, 0.0, 0.5, 0.0),
        ("models/scara.urdf", None, 2, urdf, 0.5, 0.5, 0.0),
        ("models/scara_rrp.urdf", None, 3, urdf, 0.0, 0.5, 0.0),
        ("models/scara4.urdf", Some("tool0"), 4, urdf, 0.0, 0.5, 0.0),
        (
            "models/scara4.urdf",
            Some("tool0"),
            4,
            Friction::None,
            0.0,
            2.0,
            8.0,
        ),
    ];
    for (file, tip, n, friction, payload_kg, amplitude, must_pass) in cases {
        let source = UrdfSource::load(repo(file)).unwrap();
        let mut options = PlantOptions::default();
        options.friction = friction;
        options.payload_kg = payload_kg;
        let mut plant = RapierPlant::new(&source, tip, options).unwrap();
        let q0: Vec<f64> = (0..n).map(|i| 0.2 + 0.1 * i as f64).collect();
        plant.reset(&q0, &vec![0.0; n]).unwrap();
        let mut tau = vec![0.0; n];
        // Warm-up: the first steps size the engine's buffers.
        for k in 0..10 {
            tau[0] = 0.3 * (k as f64 * 0.1).sin();
            plant.step(&tau);
        }
        let mut fastest = 0.0f64;
        let allocations = allocations_in(|| {
            for k in 0..400 {
                let s = (k as f64 * 0.02).sin();
                for (i, t) in tau.iter_mut().enumerate() {
                    *t = s * amplitude / (i + 1) as f64;
                }
                plant.step(&tau);
                fastest = plant.qd().iter().fold(fastest, |m, v| m.max(v.abs()));
            }
        });
        assert_eq!(
            allocations, 0,
            "{file}: {allocations} allocations in 400 plant periods (friction {friction:?})"
        );
        assert!(
            fastest > must_pass,
            "{file}: the fastest joint reached {fastest:.2} rad/s, not past {must_pass} rad/s"
        );
    }
}

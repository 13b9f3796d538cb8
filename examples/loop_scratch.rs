use pathtrack::control::*;
use pathtrack::model::*;
use pathtrack::path::*;
use pathtrack::plan::*;
use pathtrack::plant::*;
use pathtrack::record::*;
use std::io::Write;
use std::sync::Arc;
struct Csv(std::fs::File);
impl Recorder for Csv {
    fn begin_run(&mut self, _c: &str, _k: &str) {}
    fn step(&mut self, r: &StepRecord) {
        let i = r.internals;
        writeln!(self.0, "{:.4},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4},{:.5},{:.4},{:.4},{:.4},{},{:?},{:.3},{:.3},{:.3},{:.3},{:.3},{:.3},{:.5}", r.t, r.normal_error*1e3, r.tau_cmd[0], r.tau_cmd[1], r.tau_applied[0], r.tau_applied[1], i.s, i.sdot, i.sdot_n, i.normal[0]*1e3, r.lambda, i.projected as u8, i.phase, i.xdd_c[0], i.xdd_a[0], i.sdd_c, i.sdd_a, i.sdd_min, i.sdd_max, i.s_ref).unwrap();
    }
    fn end_run(&mut self, _m: &Metrics) {}
}
use pathtrack::sim::*;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let friction: f64 = args.get(1).map(|s| s.parse().unwrap()).unwrap_or(1.0);
    let margin: f64 = args.get(2).map(|s| s.parse().unwrap()).unwrap_or(0.95);
    let offset: f64 = args.get(3).map(|s| s.parse().unwrap()).unwrap_or(0.0);
    let omega: f64 = args.get(4).map(|s| s.parse().unwrap()).unwrap_or(30.0);
    let src = UrdfSource::load("models/scara.urdf").unwrap();
    let chain = Chain::from_urdf(&src, None).unwrap();
    let path: Arc<dyn PathMap> = Arc::new(Circle::new([0.0, 0.4], 0.1, 0.0, true, 1.0));
    let plan = Arc::new(
        plan(
            &chain,
            path.as_ref(),
            &[0.0, 1.5],
            &PlanOptions {
                resolution: 1000,
                torque_margin: margin,
                verify_factor: 0,
            },
        )
        .unwrap(),
    );
    println!("plan T = {:.4}", plan.duration);
    let ctx = ControllerContext {
        urdf: &src,
        tip: None,
        path: path.clone(),
        plan: plan.clone(),
        control_period: 0.001,
    };
    let mut ctrls: Vec<Box<dyn Controller>> = vec![
        Box::new(
            AraiTachi::new("arai-tachi", &ctx, AraiTachiGains::from_omega(omega, 20.0)).unwrap(),
        ),
        Box::new(
            ComputedTorque::new(
                "computed-torque",
                &ctx,
                ComputedTorqueGains::from_omega(omega),
            )
            .unwrap(),
        ),
        Box::new(
            TimeScaling::new(
                "time-scaling",
                &ctx,
                TimeScalingGains::from_omega(omega, 20.0),
            )
            .unwrap(),
        ),
    ];
    let geometry = PathGeometry::new(path.as_ref(), 0.0);
    // initial state: offset radius
    let mut sampler = pathtrack::plan::sampler::Sampler::new(&chain, path.as_ref()).unwrap();
    let mut target = [0.0; 2];
    path.point(&[0.1 + offset, 0.0], &mut target);
    let q0 = sampler
        .inverse_kinematics(&target, &plan.theta[0], 0.0)
        .unwrap();
    let fr = if friction > 0.0 {
        Friction::Urdf { scale: friction }
    } else {
        Friction::None
    };
    for c in ctrls.iter_mut() {
        let mut plant = RapierPlant::new(
            &src,
            None,
            PlantOptions {
                friction: fr,
                ..Default::default()
            },
        )
        .unwrap();
        let t0 = std::time::Instant::now();
        let fname = format!("/tmp/{}.csv", c.name());
        let m = simulate(
            &mut plant,
            c.as_mut(),
            &geometry,
            plan.duration,
            &q0[..2],
            &[0.0, 0.0],
            &SimConfig::default(),
            &Disturbances::default(),
            &mut Csv(std::fs::File::create(&fname).unwrap()),
        );
        println!("{:16} max {:.4} mm rms {:.4} mm T {:?} λ {:.5} sat {:.2} proj {:.2} end {:.3} mm {:?} {} [{:.0} ms]", m.controller, m.max_normal_error_m*1e3, m.rms_normal_error_m*1e3, m.completion_time_s, m.final_lambda, m.saturation_fraction, m.projection_fraction, m.end_error_m*1e3, m.status, m.reason, t0.elapsed().as_secs_f64()*1e3);
    }
}

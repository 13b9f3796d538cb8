use pathtrack::model::*;
use pathtrack::plant::*;
fn torque(t: f64) -> [f64; 2] {
    let chain = Chain::from_file("models/scara.urdf", None).unwrap();
    let mut d = ModelData::new(&chain);
    // theta_d = theta0 + A (1 - cos w t) style
    let (a1, w1, a2, w2) = (0.4, 3.0, 0.3, 5.0);
    let q = [
        0.2 + a1 * (1.0 - (w1 * t).cos()),
        1.4 + a2 * (1.0 - (w2 * t).cos()) - 0.3 * (2.5 * t).sin(),
    ];
    let qd = [
        a1 * w1 * (w1 * t).sin(),
        a2 * w2 * (w2 * t).sin() - 0.75 * (2.5 * t).cos(),
    ];
    let qdd = [
        a1 * w1 * w1 * (w1 * t).cos(),
        a2 * w2 * w2 * (w2 * t).cos() + 1.875 * (2.5 * t).sin(),
    ];
    kinematics::forward_kinematics(&chain, &mut d, &q);
    rnea::inverse_dynamics(&chain, &mut d, &qd, &qdd, true);
    [d.tau[0], d.tau[1]]
}
fn main() {
    let src = UrdfSource::load("models/scara.urdf").unwrap();
    let chain = Chain::from_urdf(&src, None).unwrap();
    let q0 = [0.2, 1.4];
    let qd0 = [0.0, -0.75];
    let mut reference = AnalyticPlant::new(chain.clone(), 0.001, 4);
    reference.reset(&q0, &qd0).unwrap();
    let steps = 3000;
    let mut ref_traj = vec![];
    for k in 0..steps {
        let t = k as f64 * 0.001;
        reference.step(&torque(t));
        ref_traj.push((reference.q().to_vec(), reference.tip_position()));
    }
    for (dt, sub) in [
        (0.001, 1),
        (0.001, 2),
        (0.001, 4),
        (0.001, 8),
        (0.001, 16),
        (0.0005, 16),
        (0.00025, 16),
    ] {
        let opts = PlantOptions {
            physics_dt: dt,
            substeps: sub,
            friction: Friction::None,
            ..Default::default()
        };
        let mut p = RapierPlant::new(&src, None, opts).unwrap();
        p.reset(&q0, &qd0).unwrap();
        let mut maxq: f64 = 0.0;
        let mut maxtip: f64 = 0.0;
        let t0 = std::time::Instant::now();
        for k in 0..steps {
            let t = k as f64 * 0.001;
            p.step(&torque(t));
            let (rq, rt) = &ref_traj[k];
            for i in 0..2 {
                maxq = maxq.max((p.q()[i] - rq[i]).abs());
            }
            let tip = p.tip_position();
            let d =
                ((tip[0] - rt[0]).powi(2) + (tip[1] - rt[1]).powi(2) + (tip[2] - rt[2]).powi(2))
                    .sqrt();
            maxtip = maxtip.max(d);
            if dt == 0.001 && sub == 8 && [10, 100, 500, 1000, 2000, 2999].contains(&k) {
                let tq = torque(t);
                println!("   t={t:.3} tau {:?} rapier {:?} ref {:?}", tq, p.q(), rq);
            }
        }
        println!(
            "  final q rapier {:?} ref {:?}",
            p.q(),
            ref_traj[steps - 1].0
        );
        println!("dt {dt} sub {sub} (h = {:.2e}): max |Δq| = {maxq:.3e} rad, max tip = {maxtip:.3e} m, wall {:.1} ms", dt / sub as f64, t0.elapsed().as_secs_f64()*1e3);
    }
    let mut p = RapierPlant::new(&src, None, PlantOptions::default()).unwrap();
    p.reset(&[0.0, 0.0], &[0.0, 0.0]).unwrap();
    p.step(&[0.0, 0.0]);
    println!("engine Minv {:?}", p.engine_inverse_mass_matrix());
    let mut d = ModelData::new(&chain);
    d.update(&chain, &[0.0, 0.0], &[0.0, 0.0]);
    println!("model M(0) inv {}", d.mass.clone().try_inverse().unwrap());
}

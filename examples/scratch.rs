use pathtrack::model::*;
use pathtrack::path::*;
use pathtrack::plan::*;
fn main() {
    let chain = Chain::from_file("models/scara.urdf", None).unwrap();
    println!("{:#?}", chain.bodies);
    let mut d = ModelData::new(&chain);
    d.update(&chain, &[0.3, 1.2], &[0.5, -0.7]);
    println!(
        "tip {:?}\nM {}\nb {}\nJ {}",
        d.tip, d.mass, d.bias, d.jacobian
    );
    let circle = Circle::new([0.0, 0.4], 0.1, 0.0, true, 1.0);
    for res in [250, 500, 1000, 2000, 4000] {
        for margin in [1.0, 0.95] {
            let opt = PlanOptions {
                resolution: res,
                torque_margin: margin,
                verify_factor: 10,
            };
            let t0 = std::time::Instant::now();
            let p = plan(&chain, &circle, &[0.0, 1.5], &opt).unwrap();
            println!("res {res} margin {margin}: T = {:.6} excess {:.3e} at {:.4} plan {:.3} ms total {:.1} ms nodes {}", p.duration, p.max_torque_excess, p.max_excess_s, p.plan_time_ms, t0.elapsed().as_secs_f64()*1e3, p.s.len());
            if res == 1000 {
                println!(
                    "  switches {:?}\n  singular {:?}",
                    p.switching_points, p.singular_points
                );
            }
        }
    }
}

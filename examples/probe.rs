use pathtrack::model::*;
use pathtrack::plant::*;
fn main() {
    let src = UrdfSource::load("tests/fixtures/general_chain.urdf").unwrap();
    let chain = Chain::from_urdf(&src, None).unwrap();
    let q0 = [0.3, -0.4, 0.05];
    let mut data = ModelData::new(&chain);
    for qdd in [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
    ] {
        data.update(&chain, &q0, &[0.0; 3]);
        rnea::inverse_dynamics(&chain, &mut data, &[0.0; 3], &qdd, true);
        let tau: Vec<f64> = data.tau.iter().copied().collect();
        let mut plant = RapierPlant::new(
            &src,
            None,
            PlantOptions {
                friction: Friction::None,
                substeps: 8,
                physics_dt: 0.001,
                ..Default::default()
            },
        )
        .unwrap();
        plant.reset(&q0, &[0.0; 3]).unwrap();
        plant.step(&tau);
        let acc: Vec<f64> = plant.qd().iter().map(|v| v / 0.001).collect();
        println!("qdd {:?} tau {:?} -> engine acc {:?}", qdd, tau, acc);
    }
    let mut plant = RapierPlant::new(
        &src,
        None,
        PlantOptions {
            friction: Friction::None,
            ..Default::default()
        },
    )
    .unwrap();
    plant.reset(&q0, &[0.0; 3]).unwrap();
    plant.step(&[0.0; 3]);
    let base: Vec<f64> = plant.qd().to_vec();
    for i in 0..3 {
        let mut tau = [0.0; 3];
        tau[i] = 1.0;
        plant.reset(&q0, &[0.0; 3]).unwrap();
        plant.step(&tau);
        let acc: Vec<f64> = plant
            .qd()
            .iter()
            .zip(&base)
            .map(|(v, b)| (v - b) / 0.001)
            .collect();
        println!("unit torque {i}: engine dacc {:?}", acc);
    }
    plant.reset(&q0, &[0.0; 3]).unwrap();
    plant.step(&[0.0; 3]);
    let minv = plant.engine_inverse_mass_matrix();
    data.update(&chain, plant.q(), &[0.0; 3]);
    println!(
        "engine Minv {:?}\nmodel Minv {}",
        minv,
        data.mass.clone().try_inverse().unwrap()
    );
}

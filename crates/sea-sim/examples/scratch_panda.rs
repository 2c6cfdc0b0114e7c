use nalgebra::DVector;
use rand::{rngs::SmallRng, Rng, SeedableRng};
use sea_dynamics::{gravity, mass_matrix, JointSpec, Model, SeaSpec, Workspace};
use sea_sim::{Actuation, Integrator, LinkBackend, ReducedLinks, SeaPlant};
use std::sync::Arc;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let urdf = &args[1];
    let integrator = if args[2] == "split" { Integrator::SplitEuler } else { Integrator::ImplicitMidpoint };
    let passive = args.get(3).is_some_and(|a| a == "passive");
    let model = Arc::new(Model::from_urdf_file(urdf).unwrap());
    let n = model.nv();
    let mut ws = Workspace::new(&model);
    let inertia = mass_matrix(&model, &mut ws, &DVector::zeros(n)).unwrap().diagonal();
    let mut rng = SmallRng::seed_from_u64(1);
    let qs: Vec<DVector<f64>> = (0..64).map(|_| DVector::from_fn(n, |_, _| rng.random_range(-1.0..=1.0))).collect();
    let mut maxg = DVector::<f64>::zeros(n);
    for q in &qs { let g = gravity(&model, &mut ws, q).unwrap(); maxg = maxg.zip_map(g, |m, g| m.max(g.abs())); }
    let omega = 2.0 * std::f64::consts::PI * 20.0;
    let mut spec = SeaSpec::default();
    for (j, joint) in model.joints().iter().enumerate() {
        let i = inertia[j].max(1e-6);
        let effort = joint.limits.effort;
        let limit = if effort.is_finite() && effort > 0.0 { effort } else { (10.0 * maxg[j]).max(1.0) };
        spec.joints.insert(joint.name.clone(), JointSpec { stiffness: Some(i * omega * omega), damping: Some(1.4 * i * omega), motor_inertia: Some(i), motor_torque_limit: Some(limit), ..JointSpec::default() });
        println!("{} I={i:.3e} limit={limit} lim=[{},{}]", joint.name, joint.limits.lower, joint.limits.upper);
    }
    let names: Vec<&str> = model.joint_names().collect();
    let sea = spec.resolve(&names).unwrap();
    let links = ReducedLinks::new(model.clone(), &sea).unwrap();
    let mut plant = SeaPlant::new(sea.clone(), links, Actuation::Sea).unwrap();
    plant.set_integrator(integrator).unwrap();
    let q0 = qs[0].clone();
    let preload = gravity(&model, &mut Workspace::new(&model), &q0).unwrap().clone();
    let torques: Vec<DVector<f64>> = (0..64).map(|k| { let s = (std::f64::consts::TAU * k as f64 / 64.0).sin(); DVector::from_fn(n, |i, _| if passive {0.0} else {preload[i] + 0.05 * sea.motor_torque_limit()[i] * s}) }).collect();
    plant.set_state(&q0, &DVector::zeros(n), &preload).unwrap();
    let steps: usize = args.get(4).map(|s| s.parse().unwrap()).unwrap_or(600_000);
    for i in 0..steps {
        if let Err(e) = plant.step(&torques[(i / 100) % 64], None, 1e-4) { println!("step {i}: {e}"); break; }
        if i % 10000 == 0 || (i > 390_000 && i % 500 == 0 && i < 394_000) {
            let q = plant.links().position();
            let m = mass_matrix(&model, &mut ws, q).unwrap();
            let eig = m.clone().symmetric_eigenvalues();
            println!("t={:.2} q={:.3?} qd={:.3?} th-q={:.2e} Mmin={:.2e} Mmax={:.2e}", plant.time(), q.as_slice(), plant.links().velocity().as_slice(), (plant.motor_position()-q).amax(), eig.min(), eig.max());
        }
    }
}

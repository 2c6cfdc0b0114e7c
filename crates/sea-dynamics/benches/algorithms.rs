//! Criterion benchmarks of every algorithm on the published xArm7 (7-DOF serial arm) and
//! Solo12 (12-DOF branching quadruped held at the base), and with a free-flyer root on
//! ANYmal C (12-DOF quadruped) and the Unitree G1 (29-DOF humanoid): groups `NAME` and
//! `NAME_floating`. Run with `cargo bench -p sea-dynamics`. For the comparison with
//! Pinocchio in the same run use `sea bench URDF [--floating] --pinocchio BIN` (see the
//! README).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use nalgebra::DVector;
use rand::{rngs::SmallRng, Rng, SeedableRng};
use sea_dynamics::*;
use std::hint::black_box;
use std::path::PathBuf;

fn states(n: usize, seed: u64) -> Vec<DVector<f64>> {
    let mut rng = SmallRng::seed_from_u64(seed);
    (0..64)
        .map(|_| DVector::from_fn(n, |_, _| rng.random_range(-1.0..=1.0)))
        .collect()
}

fn robot(name: &str, options: LoadOptions) -> Model {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join(format!("../../robots/published/{name}/{name}.urdf"));
    Model::from_urdf_file_with(path, options).expect("published URDF loads")
}

fn algorithms(c: &mut Criterion) {
    let cases = [
        ("xarm7", LoadOptions::default()),
        ("solo12", LoadOptions::default()),
        ("anymal_c", LoadOptions::floating()),
        ("g1", LoadOptions::floating()),
    ];
    for (name, options) in cases {
        let model = robot(name, options);
        let n = model.nv();
        let mut qs = states(model.nq(), 1);
        // A unit base quaternion, as Pinocchio's randomConfiguration draws.
        qs.iter_mut()
            .for_each(|q| assert!(model.normalize_configuration(q)));
        let (vs, accs) = (states(n, 2), states(n, 3));
        let mut ws = Workspace::new(&model);
        let group_name = if model.is_floating() {
            format!("{name}_floating")
        } else {
            name.to_string()
        };
        let mut group = c.benchmark_group(group_name);
        let mut k = 0usize;
        let mut next = || {
            k = (k + 1) % 64;
            k
        };
        group.bench_function(BenchmarkId::from_parameter("rnea"), |b| {
            b.iter(|| {
                let i = next();
                black_box(rnea(&model, &mut ws, &qs[i], &vs[i], &accs[i]).unwrap()[0])
            })
        });
        group.bench_function(BenchmarkId::from_parameter("crba"), |b| {
            b.iter(|| black_box(mass_matrix(&model, &mut ws, &qs[next()]).unwrap()[(0, 0)]))
        });
        group.bench_function(BenchmarkId::from_parameter("gravity"), |b| {
            b.iter(|| black_box(gravity(&model, &mut ws, &qs[next()]).unwrap()[0]))
        });
        group.bench_function(BenchmarkId::from_parameter("nle"), |b| {
            b.iter(|| {
                let i = next();
                black_box(nonlinear_effects(&model, &mut ws, &qs[i], &vs[i]).unwrap()[0])
            })
        });
        group.bench_function(BenchmarkId::from_parameter("coriolis"), |b| {
            b.iter(|| {
                let i = next();
                black_box(coriolis_matrix(&model, &mut ws, &qs[i], &vs[i]).unwrap()[(0, 0)])
            })
        });
        group.bench_function(BenchmarkId::from_parameter("forward_dynamics"), |b| {
            b.iter(|| {
                let i = next();
                black_box(forward_dynamics(&model, &mut ws, &qs[i], &vs[i], &accs[i]).unwrap()[0])
            })
        });
        group.bench_function(BenchmarkId::from_parameter("fk"), |b| {
            b.iter(|| {
                forward_kinematics(&model, &mut ws, &qs[next()]).unwrap();
                black_box(ws.body_placement(0).translation.x)
            })
        });
        group.bench_function(BenchmarkId::from_parameter("jacobians"), |b| {
            b.iter(|| black_box(joint_jacobians(&model, &mut ws, &qs[next()]).unwrap()[(0, 0)]))
        });
        group.finish();
    }
}

criterion_group!(benches, algorithms);
criterion_main!(benches);

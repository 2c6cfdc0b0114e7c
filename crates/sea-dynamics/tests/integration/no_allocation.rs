//! The algorithms do not touch the heap once a [`Workspace`] exists (the promise of
//! `workspace.rs`, needed in real-time control loops).
//!
//! The counting global allocator of this test binary (`main.rs`) wraps the system
//! allocator and counts `alloc`, `alloc_zeroed` and `realloc` calls made by threads that
//! have switched counting on (a thread-local flag, so the harness's threads and the other
//! tests of the binary, which run on other threads, cannot add to the count). Everything
//! is measured in one `#[test]`, the only one here that counts. For xarm7 (a
//! serial arm) and solo12 (a tree of four legs), each with a fixed base and with a
//! free-flyer root (then also `Model::integrate_into`), the Model, Workspace and all inputs
//! are created first, each algorithm is called once to warm up, and then 100 calls of each must
//! allocate exactly zero times. A failure lists every algorithm that allocated, with the
//! count.

use crate::support::urdf_path;
use nalgebra::{DVector, Vector3};
use sea_dynamics::*;
use sea_test_support::allocations_in;

/// Deterministic inputs with every entry non-zero (so no branch is skipped by a zero).
fn state(n: usize, seed: f64) -> DVector<f64> {
    DVector::from_fn(n, |i, _| (seed + 0.37 * i as f64).sin() * 1.2 + 0.05)
}

/// Every algorithm of the public API, 100 times each after one warm-up call, allocates
/// nothing; checked on xarm7 and solo12. Also makes sure the counter works (a `Vec` made
/// inside a measured section is counted), so a zero is not vacuous.
#[test]
fn algorithms_do_not_allocate() {
    assert!(
        allocations_in(|| drop(std::hint::black_box(vec![1u8; 16]))) >= 1,
        "the counting allocator does not count"
    );

    let mut failures = Vec::new();
    let bases = [
        ("fixed", LoadOptions::default()),
        ("free-flyer", LoadOptions::floating()),
    ];
    for (robot, (base, options)) in ["xarm7", "solo12"]
        .into_iter()
        .flat_map(|r| bases.iter().map(move |b| (r, b)))
    {
        let model = Model::from_urdf_file_with(urdf_path(robot), *options).unwrap();
        let robot = format!("{robot} ({base})");
        let n = model.nv();
        let mut ws = Workspace::new(&model);
        let mut q = state(model.nq(), 0.1);
        assert!(model.normalize_configuration(&mut q));
        let (v, a, tau) = (state(n, 1.3), state(n, 2.9), state(n, 4.2));
        let integrated = std::cell::RefCell::new(q.clone());
        let external: Vec<Force> = (0..model.nbodies())
            .map(|i| {
                let x = i as f64;
                Force::new(Vector3::new(0.1, -0.2, x), Vector3::new(x, 1.0, -0.5))
            })
            .collect();
        let frame = model.frames().len() - 1;

        type Algorithm<'a> = Box<dyn Fn(&mut Workspace) + 'a>;
        let algorithms: Vec<(&str, Algorithm)> = vec![
            (
                "forward_kinematics",
                Box::new(|ws| forward_kinematics(&model, ws, &q).unwrap()),
            ),
            (
                "frame_placements",
                Box::new(|ws| frame_placements(&model, ws, &q).unwrap()),
            ),
            (
                "joint_jacobians",
                Box::new(|ws| {
                    joint_jacobians(&model, ws, &q).unwrap();
                }),
            ),
            (
                "frame_jacobian(World)",
                Box::new(|ws| {
                    frame_jacobian(&model, ws, &q, frame, JacobianFrame::World).unwrap();
                }),
            ),
            (
                "frame_jacobian(Local)",
                Box::new(|ws| {
                    frame_jacobian(&model, ws, &q, frame, JacobianFrame::Local).unwrap();
                }),
            ),
            (
                "frame_jacobian(LocalWorldAligned)",
                Box::new(|ws| {
                    frame_jacobian(&model, ws, &q, frame, JacobianFrame::LocalWorldAligned)
                        .unwrap();
                }),
            ),
            (
                "rnea",
                Box::new(|ws| {
                    rnea(&model, ws, &q, &v, &a).unwrap();
                }),
            ),
            (
                "rnea_with_external_forces",
                Box::new(|ws| {
                    rnea_with_external_forces(&model, ws, &q, &v, &a, &external).unwrap();
                }),
            ),
            (
                "gravity",
                Box::new(|ws| {
                    gravity(&model, ws, &q).unwrap();
                }),
            ),
            (
                "gravity_and_rate",
                Box::new(|ws| {
                    gravity_and_rate(&model, ws, &q, &v).unwrap();
                }),
            ),
            (
                "nonlinear_effects",
                Box::new(|ws| {
                    nonlinear_effects(&model, ws, &q, &v).unwrap();
                }),
            ),
            (
                "coriolis_matrix",
                Box::new(|ws| {
                    coriolis_matrix(&model, ws, &q, &v).unwrap();
                }),
            ),
            (
                "mass_matrix",
                Box::new(|ws| {
                    mass_matrix(&model, ws, &q).unwrap();
                }),
            ),
            (
                "forward_dynamics",
                Box::new(|ws| {
                    forward_dynamics(&model, ws, &q, &v, &tau).unwrap();
                }),
            ),
            (
                "mass_matrix_and_nonlinear_effects",
                Box::new(|ws| {
                    mass_matrix_and_nonlinear_effects(&model, ws, &q, &v).unwrap();
                }),
            ),
            (
                "integrate_into",
                Box::new(|_| {
                    model
                        .integrate_into(&q, &v, 1e-3, &mut integrated.borrow_mut())
                        .unwrap();
                }),
            ),
        ];
        for (name, algorithm) in &algorithms {
            algorithm(&mut ws);
            let count = allocations_in(|| {
                for _ in 0..100 {
                    algorithm(std::hint::black_box(&mut ws));
                }
            });
            if count != 0 {
                failures.push(format!(
                    "{robot}: {name} allocated {count} times in 100 calls"
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

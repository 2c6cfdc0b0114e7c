//! The rigid-body algorithms of sea-dynamics, timed as Pinocchio times its own.

use super::{median_ns, random_states, STATES};
use nalgebra::DVector;
use sea_dynamics::{self as dynamics, Model, Workspace};
use serde::Serialize;
use std::hint::black_box;

/// Median ns per call of each rigid-body algorithm (the keys of `sea bench`).
#[derive(Clone, Debug, Serialize)]
pub struct DynamicsTimings {
    /// Inverse dynamics, [`dynamics::rnea`].
    pub rnea_ns: f64,
    /// The mass matrix, [`dynamics::mass_matrix`].
    pub crba_ns: f64,
    /// g(q), [`dynamics::gravity`].
    pub gravity_ns: f64,
    /// C(q, q̇) q̇ + g(q), [`dynamics::nonlinear_effects`].
    pub nle_ns: f64,
    /// C(q, q̇), [`dynamics::coriolis_matrix`].
    pub coriolis_ns: f64,
    /// Forward dynamics, [`dynamics::forward_dynamics`].
    pub aba_ns: f64,
    /// Forward kinematics, [`dynamics::forward_kinematics`].
    pub fk_ns: f64,
    /// The joint Jacobians, [`dynamics::joint_jacobians`].
    pub jacobians_ns: f64,
}

/// Times every algorithm of `sea-dynamics` on `model`. With a free-flyer the base
/// quaternion of each random q is normalised (as Pinocchio's `randomConfiguration` draws a
/// unit one).
pub fn time_dynamics(model: &Model, iters: usize) -> DynamicsTimings {
    let n = model.nv();
    let mut qs = random_states(model.nq(), 1);
    for q in &mut qs {
        assert!(
            model.normalize_configuration(q),
            "random quaternions are not zero"
        );
    }
    let (vs, accs) = (random_states(n, 2), random_states(n, 3));
    let mut ws = Workspace::new(model);
    let mut sink = 0.0;
    let mut run = |f: &mut dyn FnMut(&mut Workspace, usize) -> f64| {
        median_ns(iters, |i| sink += f(&mut ws, i % STATES))
    };
    let first = |v: &DVector<f64>| v.get(0).copied().unwrap_or(0.0);
    let timings = DynamicsTimings {
        rnea_ns: run(&mut |ws, k| {
            first(dynamics::rnea(model, ws, &qs[k], &vs[k], &accs[k]).unwrap())
        }),
        crba_ns: run(&mut |ws, k| {
            dynamics::mass_matrix(model, ws, &qs[k])
                .unwrap()
                .get(0)
                .copied()
                .unwrap_or(0.0)
        }),
        gravity_ns: run(&mut |ws, k| first(dynamics::gravity(model, ws, &qs[k]).unwrap())),
        nle_ns: run(&mut |ws, k| {
            first(dynamics::nonlinear_effects(model, ws, &qs[k], &vs[k]).unwrap())
        }),
        coriolis_ns: run(&mut |ws, k| {
            dynamics::coriolis_matrix(model, ws, &qs[k], &vs[k])
                .unwrap()
                .get(0)
                .copied()
                .unwrap_or(0.0)
        }),
        aba_ns: run(&mut |ws, k| {
            first(dynamics::forward_dynamics(model, ws, &qs[k], &vs[k], &accs[k]).unwrap())
        }),
        fk_ns: run(&mut |ws, k| {
            dynamics::forward_kinematics(model, ws, &qs[k]).unwrap();
            if n > 0 {
                ws.body_placement(0).translation.x
            } else {
                0.0
            }
        }),
        jacobians_ns: run(&mut |ws, k| {
            dynamics::joint_jacobians(model, ws, &qs[k])
                .unwrap()
                .get(0)
                .copied()
                .unwrap_or(0.0)
        }),
    };
    black_box(sink);
    timings
}

//! Property tests of the dynamics on published robots, at random states.
//!
//! Every property is an identity of rigid-body mechanics that relates two quantities the
//! library computes by *different* algorithms (RNEA in body coordinates, CRBA and the
//! Coriolis matrix in world coordinates, the tree-sparse Cholesky of forward dynamics, the
//! world-axis Jacobians), or compares a quantity with a finite difference of a simpler one
//! (Jacobians from placements, Ṁ from M, g from the potential energy, power from the
//! kinetic energy). None of them uses a reference value computed by the same code.
//!
//! States: q, v, a (or τ) with entries uniform in [-1.5, 1.5], 32 cases per robot (override
//! with `PROPTEST_CASES`). Joint limits are ignored on purpose: the identities hold for every
//! configuration. Robots: xarm7, panda (with its two prismatic fingers, one a mimic joint that
//! keeps its own coordinate), ur5, solo12 (a four-legged tree), allegro (a four-finger tree)
//! and kinova (continuous joints, non-axis-aligned joint origins).
//!
//! Tolerances were set from measurement: over 3000 states per robot every error stayed below
//! 5% of its tolerance. Each test was also seen to fail on a deliberately broken copy of the
//! library (Coriolis, Jacobian, external-force, gravity and RNEA/ABA velocity-term mutations).

use crate::support::{proptest_config, urdf_path};
use nalgebra::{DMatrix, DVector, Matrix3, SymmetricEigen, Vector3};
use proptest::prelude::*;
use proptest::test_runner::{TestCaseError, TestRunner};
use sea_dynamics::*;
use std::cell::RefCell;

const ROBOTS: [&str; 6] = ["xarm7", "panda", "ur5", "solo12", "allegro", "kinova"];

fn load(robot: &str) -> Model {
    // The Allegro hand's fingertip inertias break the triangle inequality in the published
    // model (a warning); everything else loads with the strict checks.
    let options = LoadOptions::strict().with_strict(robot != "allegro");
    Model::from_urdf_file_with(urdf_path(robot), options).unwrap_or_else(|e| panic!("{robot}: {e}"))
}

/// Runs `property` on random states of every robot in `robots`: `k` vectors of `nv` entries
/// each, uniform in [-1.5, 1.5] (q, v, a, … in the order the property reads them).
fn for_all_states<F>(robots: &[&str], k: usize, property: F)
where
    F: Fn(&str, &Model, &mut Workspace, &[DVector<f64>]) -> Result<(), TestCaseError>,
{
    for &robot in robots {
        let model = load(robot);
        let n = model.nv();
        let ws = RefCell::new(Workspace::new(&model));
        let mut runner = TestRunner::new(proptest_config());
        let strategy = prop::collection::vec(-1.5f64..1.5, k * n);
        let result = runner.run(&strategy, |x| {
            let vectors: Vec<DVector<f64>> = x.chunks(n).map(DVector::from_column_slice).collect();
            property(robot, &model, &mut ws.borrow_mut(), &vectors)
        });
        if let Err(e) = result {
            panic!("{robot}: {e}");
        }
    }
}

/// `Ok` if `error <= tolerance`, else a failure naming the quantity.
fn within(what: &str, error: f64, tolerance: f64) -> Result<(), TestCaseError> {
    if error <= tolerance {
        Ok(())
    } else {
        Err(TestCaseError::fail(format!(
            "{what}: error {error:.3e} > tolerance {tolerance:.3e}"
        )))
    }
}

/// Largest absolute entry of a list of matrices/vectors, at least `floor` (for relative
/// tolerances that must not collapse to zero).
fn scale(norms: &[f64], floor: f64) -> f64 {
    norms.iter().copied().fold(floor, f64::max)
}

/// The frame of body `b`'s joint (it coincides with the body frame).
fn joint_frame(model: &Model, b: usize) -> usize {
    model
        .frames()
        .iter()
        .position(|f| f.kind == FrameKind::Joint && f.body == Some(b))
        .expect("every body has its joint frame")
}

/// The axial vector of the skew part of a 3×3 matrix: for A = [ω]×, returns ω.
fn vee(a: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(
        a[(2, 1)] - a[(1, 2)],
        a[(0, 2)] - a[(2, 0)],
        a[(1, 0)] - a[(0, 1)],
    ) * 0.5
}

/// M(q) is symmetric (to 1e-12 of its largest entry; the CRBA writes both triangles from one
/// value, but this does not rely on that) and positive definite (Cholesky succeeds and the
/// smallest eigenvalue is > 0), as the matrix of the kinetic-energy form must be for bodies
/// of positive mass.
///
/// It is also compared, to 1e-10 relative, with the kinetic energy written out body by body,
/// M = Σ_k J_c,kᵀ m_k J_c,k + J_ω,kᵀ I_c,k J_ω,k, where J_c,k = J_v,k − [c_k]× J_ω,k is the
/// Jacobian of body k's centre of mass from its LOCAL frame Jacobian and c_k, I_c,k are the
/// centre of mass and the rotational inertia about it, in the body frame. That uses the
/// kinematics (itself checked against finite differences below) and the textbook
/// ½ m |v_c|² + ½ ωᵀ I_c ω, not the composite-inertia recursion nor any spatial-inertia
/// transform of the CRBA.
#[test]
fn mass_matrix_is_symmetric_positive_definite_kinetic_energy() {
    for_all_states(&ROBOTS, 1, |_, model, ws, x| {
        let q = &x[0];
        let n = model.nv();
        let m = mass_matrix(model, ws, q).unwrap().clone();
        let s = m.amax();
        within("M − Mᵀ", (&m - m.transpose()).amax(), 1e-12 * s)?;
        prop_assert!(m.clone().cholesky().is_some(), "Cholesky of M failed:\n{m}");
        let min_eigenvalue = SymmetricEigen::new(m.clone()).eigenvalues.min();
        prop_assert!(min_eigenvalue > 0.0, "min eigenvalue {min_eigenvalue:e}");

        let mut expected = DMatrix::<f64>::zeros(n, n);
        for b in 0..n {
            let j =
                frame_jacobian(model, ws, q, joint_frame(model, b), JacobianFrame::Local).unwrap();
            let jv = j.fixed_rows::<3>(0).into_owned();
            let jw = j.fixed_rows::<3>(3).into_owned();
            let inertia = model.body_inertia(b);
            let c = inertia.com();
            let jc = &jv - c.cross_matrix() * &jw;
            let ic = inertia.inertia_at_com();
            expected += jc.transpose() * &jc * inertia.mass + jw.transpose() * ic * &jw;
        }
        within("M − Σ Jᵀ I J", (&m - &expected).amax(), 1e-10 * s)
    });
}

/// The RNEA (body coordinates, Newton–Euler recursion) equals M(q) a + C(q, v) v + g(q)
/// assembled from the CRBA mass matrix, the Coriolis matrix and the gravity vector, which
/// are three other algorithms (world coordinates); and `nonlinear_effects` = C v + g =
/// rnea(q, v, 0). Tolerance 1e-9 of the largest term.
#[test]
fn rnea_is_mass_matrix_coriolis_and_gravity() {
    for_all_states(&ROBOTS, 3, |_, model, ws, x| {
        let (q, v, a) = (&x[0], &x[1], &x[2]);
        let tau = rnea(model, ws, q, v, a).unwrap().clone();
        let m = mass_matrix(model, ws, q).unwrap().clone();
        let c = coriolis_matrix(model, ws, q, v).unwrap().clone();
        let g = gravity(model, ws, q).unwrap().clone();
        let nle = nonlinear_effects(model, ws, q, v).unwrap().clone();
        let (ma, cv) = (&m * a, &c * v);
        let s = scale(&[tau.amax(), ma.amax(), cv.amax(), g.amax()], 1e-12);
        within(
            "rnea − (M a + C v + g)",
            (&tau - (&ma + &cv + &g)).amax(),
            1e-9 * s,
        )?;
        within("nle − (C v + g)", (&nle - (&cv + &g)).amax(), 1e-9 * s)?;
        let tau0 = rnea(model, ws, q, v, &DVector::zeros(model.nv())).unwrap();
        within("nle − rnea(q, v, 0)", (&nle - tau0).amax(), 1e-9 * s)
    });
}

/// Ṁ − 2C is skew-symmetric (the passivity property the Coriolis factorization promises),
/// with Ṁ = d/dt M(q + t v) at t = 0 by central differences (h = 1e-6). Since Ṁ is
/// symmetric this is Ṁ = C + Cᵀ. Central-difference error: O(h²) truncation plus
/// ~ε‖M‖/h ≈ 2e-10 ‖M‖ rounding, so the tolerance is 1e-7 ‖M‖ (‖v‖ ≤ 1.5√n).
#[test]
fn mass_matrix_derivative_minus_twice_coriolis_is_skew() {
    for_all_states(&ROBOTS, 2, |_, model, ws, x| {
        let (q, v) = (&x[0], &x[1]);
        let h = 1e-6;
        let m_plus = mass_matrix(model, ws, &(q + v * h)).unwrap().clone();
        let m_minus = mass_matrix(model, ws, &(q - v * h)).unwrap().clone();
        let m = mass_matrix(model, ws, q).unwrap().clone();
        let m_dot = (m_plus - m_minus) / (2.0 * h);
        let c = coriolis_matrix(model, ws, q, v).unwrap().clone();
        let n = &m_dot - &c * 2.0;
        let s = m.amax();
        within(
            "(Ṁ − 2C) + (Ṁ − 2C)ᵀ",
            (&n + n.transpose()).amax(),
            1e-7 * s,
        )?;
        // Guard against a vacuous pass: Ṁ itself is not negligible at these states.
        prop_assert!(m_dot.amax() > 1e-4 * s || v.amax() < 1e-3);
        Ok(())
    });
}

/// Forward dynamics inverts inverse dynamics both ways: rnea(q, v, forward_dynamics(q, v, τ))
/// = τ, and forward_dynamics(q, v, rnea(q, v, a)) = a. The forward dynamics solves with its
/// own world-coordinate bias forces and a tree-sparse LᵀL factorization, the RNEA is the
/// body-coordinate recursion. Tolerances: 1e-9 of max(‖τ‖, ‖C v + g‖, ‖M‖‖q̈‖) (the
/// residual of a backward-stable solve), and for a the same bound divided by λ_min(M).
#[test]
fn forward_dynamics_inverts_rnea() {
    for_all_states(&ROBOTS, 3, |_, model, ws, x| {
        let (q, v) = (&x[0], &x[1]);
        let tau = &x[2] * 10.0;
        let ddq = forward_dynamics(model, ws, q, v, &tau).unwrap().clone();
        let back = rnea(model, ws, q, v, &ddq).unwrap().clone();
        let m = mass_matrix(model, ws, q).unwrap().clone();
        let nle = nonlinear_effects(model, ws, q, v).unwrap().clone();
        let s = scale(&[tau.amax(), nle.amax(), m.amax() * ddq.amax()], 1e-12);
        within("rnea(fd(τ)) − τ", (&back - &tau).amax(), 1e-9 * s)?;

        let a = &x[2];
        let tau = rnea(model, ws, q, v, a).unwrap().clone();
        let back = forward_dynamics(model, ws, q, v, &tau).unwrap().clone();
        let lambda_min = SymmetricEigen::new(m.clone()).eigenvalues.min();
        let s = scale(&[tau.amax(), nle.amax(), m.amax() * a.amax()], 1e-12);
        within("fd(rnea(a)) − a", (&back - a).amax(), 1e-9 * s / lambda_min)
    });
}

/// Every frame Jacobian, in all three conventions, against central differences (h = 1e-6)
/// of the frame placements, column by column: with p, R the frame's world position and
/// rotation and ṗ, Ṙ their derivatives along q_j,
/// - LocalWorldAligned = (ṗ, ω) with [ω]× = Ṙ Rᵀ;
/// - World = (ṗ − ω × p, ω), the velocity of the body point at the world origin;
/// - Local = (Rᵀ ṗ, Rᵀ ω), i.e. [Rᵀ ω]× = Rᵀ Ṙ.
///
/// Also checks that Ṙ Rᵀ is skew (so ω is well defined) and that `joint_jacobians` gives
/// body b's World Jacobian in column b. Placements are O(1 m), so the FD error is ~1e-10;
/// tolerance 1e-7.
#[test]
fn frame_jacobians_match_finite_differences_of_placements() {
    for_all_states(&ROBOTS, 1, |_, model, ws, x| {
        let q = &x[0];
        let n = model.nv();
        let nf = model.frames().len();
        let h = 1e-6;
        let placements_at = |ws: &mut Workspace, q: &DVector<f64>| -> Vec<Placement> {
            frame_placements(model, ws, q).unwrap();
            (0..nf).map(|f| *ws.frame_placement(f)).collect()
        };
        let at_q = placements_at(ws, q);
        // fd[f] = (LocalWorldAligned, World, Local) finite-difference Jacobians of frame f.
        let mut fd = vec![
            [
                DMatrix::<f64>::zeros(6, n),
                DMatrix::zeros(6, n),
                DMatrix::zeros(6, n)
            ];
            nf
        ];
        for j in 0..n {
            let mut dq = DVector::zeros(n);
            dq[j] = h;
            let plus = placements_at(ws, &(q + &dq));
            let minus = placements_at(ws, &(q - &dq));
            for f in 0..nf {
                let (p, r) = (at_q[f].translation, at_q[f].rotation);
                let p_dot = (plus[f].translation - minus[f].translation) / (2.0 * h);
                let r_dot = (plus[f].rotation - minus[f].rotation) / (2.0 * h);
                let w = r_dot * r.transpose();
                within("Ṙ Rᵀ + (Ṙ Rᵀ)ᵀ", (w + w.transpose()).amax(), 1e-7)?;
                let omega = vee(&w);
                let columns = [
                    (p_dot, omega),
                    (p_dot - omega.cross(&p), omega),
                    (r.transpose() * p_dot, r.transpose() * omega),
                ];
                for (k, (lin, ang)) in columns.iter().enumerate() {
                    fd[f][k].fixed_view_mut::<3, 1>(0, j).copy_from(lin);
                    fd[f][k].fixed_view_mut::<3, 1>(3, j).copy_from(ang);
                }
            }
        }
        let conventions = [
            JacobianFrame::LocalWorldAligned,
            JacobianFrame::World,
            JacobianFrame::Local,
        ];
        for (f, frame) in model.frames().iter().enumerate() {
            for (k, convention) in conventions.iter().enumerate() {
                let j = frame_jacobian(model, ws, q, f, *convention).unwrap();
                within(
                    &format!("{convention:?} Jacobian of frame '{}'", frame.name),
                    (j - &fd[f][k]).amax(),
                    1e-7,
                )?;
            }
        }
        let joints = joint_jacobians(model, ws, q).unwrap().clone();
        for b in 0..n {
            let world = &fd[joint_frame(model, b)][1];
            within(
                &format!("joint_jacobians column {b}"),
                (joints.column(b) - world.column(b)).amax(),
                1e-7,
            )?;
        }
        Ok(())
    });
}

/// g(q) = rnea(q, 0, 0) (two different code paths: world-frame moments of mass vs. the
/// RNEA's gravity-as-base-acceleration trick), and — genuinely independent — g = ∂U/∂q for
/// the potential energy U(q) = −Σ_l m_l g₀ · c_l(q), summed over the URDF links as parsed
/// directly with `urdf-rs` (mass, centre of mass in the link frame), with each link's world
/// frame from `frame_placements`. This bypasses the lumping of fixed links into bodies and
/// every inertia transform. Central differences with h = 1e-5 (U is O(100 J), so rounding is
/// ~ε U/h ≈ 1e-9); tolerance 1e-7 of max(‖g‖, 1). Gravity is tilted, g₀ = (1.3, −2.1, −9.5),
/// so that all three components are exercised.
#[test]
fn gravity_is_gradient_of_potential_energy() {
    for_all_states(&ROBOTS, 1, |robot, model, ws, x| {
        let model = model.clone().with_gravity(Vector3::new(1.3, -2.1, -9.5));
        let g0 = model.gravity();
        let q = &x[0];
        let n = model.nv();
        let g = gravity(&model, ws, q).unwrap().clone();
        let zero = DVector::zeros(n);
        let tau = rnea(&model, ws, q, &zero, &zero).unwrap();
        let s = scale(&[g.amax()], 1.0);
        within("g − rnea(q, 0, 0)", (&g - tau).amax(), 1e-10 * s)?;

        let urdf = urdf_rs::read_file(urdf_path(robot)).unwrap();
        let links: Vec<(usize, f64, Vector3<f64>)> = urdf
            .links
            .iter()
            .map(|l| {
                let frame = model.frame_index(&l.name).expect("every link is a frame");
                (
                    frame,
                    l.inertial.mass.value,
                    Vector3::from(l.inertial.origin.xyz.0),
                )
            })
            .collect();
        let mut potential = |q: &DVector<f64>| -> f64 {
            frame_placements(&model, ws, q).unwrap();
            links
                .iter()
                .map(|(f, m, c)| -m * g0.dot(&ws.frame_placement(*f).transform_point(c)))
                .sum()
        };
        let h = 1e-5;
        let mut grad = DVector::zeros(n);
        for j in 0..n {
            let mut dq = DVector::zeros(n);
            dq[j] = h;
            grad[j] = (potential(&(q + &dq)) - potential(&(q - &dq))) / (2.0 * h);
        }
        within("g − ∂U/∂q", (&g - &grad).amax(), 1e-7 * s)
    });
}

/// The rate of the generalized gravity along a motion, ġ = (∂g/∂q) v from
/// `gravity_and_rate` (world-frame axis and mass-moment rates, one pass), against the
/// central difference of `gravity` along v, (g(q + h v) − g(q − h v)) / 2h with h = 1e-5
/// (truncation h²/6 |d³g/dt³|, rounding ~ε‖g‖/h ≈ 1e-9 for ‖g‖ ~ 100 N·m); tolerance 1e-6
/// of max(‖g‖, 1). Its g is `gravity`'s to the bit (the same sums). Tilted gravity again,
/// and the velocity scaled to 2 rad/s so that ġ is not small.
#[test]
fn gravity_rate_is_the_derivative_of_gravity_along_the_motion() {
    for_all_states(&ROBOTS, 2, |_, model, ws, x| {
        let model = model.clone().with_gravity(Vector3::new(1.3, -2.1, -9.5));
        let (q, v) = (&x[0], &(&x[1] * (2.0 / 1.5)));
        let g = gravity(&model, ws, q).unwrap().clone();
        let (g_both, rate) = gravity_and_rate(&model, ws, q, v).unwrap();
        let (g_both, rate) = (g_both.clone(), rate.clone());
        within(
            "g of gravity_and_rate − gravity",
            (&g_both - &g).amax(),
            0.0,
        )?;
        let h = 1e-5;
        let plus = gravity(&model, ws, &(q + v * h)).unwrap().clone();
        let minus = gravity(&model, ws, &(q - v * h)).unwrap().clone();
        let difference = (plus - minus) / (2.0 * h);
        let s = scale(&[g.amax()], 1.0);
        within(
            "ġ − central difference",
            (&rate - &difference).amax(),
            1e-6 * s,
        )
    });
}

/// External wrenches: with a wrench f (force, moment about the body origin; body axes) on
/// body b only, rnea_with_external_forces − rnea = −J_bᵀ f, where J_b is the LOCAL frame
/// Jacobian of b's joint frame, rows linear then angular, so f is stacked (force, moment)
/// — the principle of virtual work (power f · J q̇), using the Jacobian (checked against
/// finite differences above) instead of the RNEA's backward force recursion. Done for each
/// body in turn and for all bodies at once (superposition). Tolerance 1e-10 of
/// max(‖τ‖, ‖Jᵀf‖).
#[test]
fn external_wrenches_enter_through_the_local_jacobian_transpose() {
    for_all_states(&ROBOTS, 9, |_, model, ws, x| {
        let (q, v, a) = (&x[0], &x[1], &x[2]);
        let n = model.nv();
        let wrench = |b: usize| {
            let w = |k: usize| x[3 + k][b] * 10.0;
            Force::new(
                Vector3::new(w(0), w(1), w(2)),
                Vector3::new(w(3), w(4), w(5)),
            )
        };
        let tau = rnea(model, ws, q, v, a).unwrap().clone();
        let mut all = vec![Force::zero(); n];
        let mut expected_all = DVector::<f64>::zeros(n);
        for b in 0..n {
            let f = wrench(b);
            let stacked = DVector::from_column_slice(&[
                f.linear.x,
                f.linear.y,
                f.linear.z,
                f.angular.x,
                f.angular.y,
                f.angular.z,
            ]);
            let j =
                frame_jacobian(model, ws, q, joint_frame(model, b), JacobianFrame::Local).unwrap();
            let expected = -(j.transpose() * stacked);
            let mut external = vec![Force::zero(); n];
            external[b] = f;
            all[b] = f;
            let got = rnea_with_external_forces(model, ws, q, v, a, &external).unwrap() - &tau;
            let s = scale(&[tau.amax(), expected.amax()], 1e-12);
            within(
                &format!("wrench on body {b}"),
                (&got - &expected).amax(),
                1e-10 * s,
            )?;
            expected_all += expected;
        }
        let got = rnea_with_external_forces(model, ws, q, v, a, &all).unwrap() - &tau;
        let s = scale(&[tau.amax(), expected_all.amax()], 1e-12);
        within(
            "wrenches on all bodies",
            (&got - &expected_all).amax(),
            1e-10 * s,
        )
    });
}

/// Energy balance: along the motion from (q, v) with q̈ = forward_dynamics(q, v, τ), the
/// kinetic energy T = ½ vᵀ M(q) v changes at the rate of the power of the non-gravity forces,
/// dT/dt = vᵀ (τ − g(q)) (the Coriolis terms do no work). dT/dt is a fourth-order central
/// difference of T along q(t) = q + t v + ½ t² q̈, v(t) = v + t q̈, so it checks forward
/// dynamics, M and g together without using C.
///
/// Light distal links make q̈ large (xarm7's link 7 has ~1.4e-4 kg·m² about its axis, so
/// τ ~ 10 N·m gives q̈ ~ 1e5 rad/s²), and with it the derivatives of T along the path: the
/// step is therefore 1e-3 of the path's time scale min(1/‖v‖, ‖v‖/‖q̈‖, 1/√‖q̈‖), which puts
/// truncation and rounding near 1e-10 relative (measured ≤ 3e-10 over 3000 states).
/// Tolerance 1e-8 of the largest power term.
#[test]
fn kinetic_energy_rate_is_power_of_non_gravity_forces() {
    for_all_states(&ROBOTS, 3, |_, model, ws, x| {
        let (q, v) = (&x[0], &x[1]);
        let tau = &x[2] * 10.0;
        let ddq = forward_dynamics(model, ws, q, v, &tau).unwrap().clone();
        let g = gravity(model, ws, q).unwrap().clone();
        let mut kinetic = |t: f64| -> f64 {
            let qt = q + v * t + &ddq * (0.5 * t * t);
            let vt = v + &ddq * t;
            let m = mass_matrix(model, ws, &qt).unwrap();
            0.5 * vt.dot(&(m * &vt))
        };
        let (speed, acceleration) = (v.amax().max(1e-3), ddq.amax().max(1e-3));
        let time_scale = (1.0 / speed)
            .min(speed / acceleration)
            .min(1.0 / acceleration.sqrt());
        let h = 1e-3 * time_scale;
        let rate = (8.0 * (kinetic(h) - kinetic(-h)) - (kinetic(2.0 * h) - kinetic(-2.0 * h)))
            / (12.0 * h);
        let power = v.dot(&(&tau - &g));
        let m = mass_matrix(model, ws, q).unwrap();
        let s = scale(
            &[
                v.abs().dot(&tau.abs()),
                v.abs().dot(&g.abs()),
                v.abs().dot(&(m.abs() * ddq.abs())),
            ],
            1e-12,
        );
        within("dT/dt − vᵀ(τ − g)", (rate - power).abs(), 1e-8 * s)
    });
}

//! [`CartesianCompliance`] on the published xArm7 (and the Panda, whose end frame sits at an
//! offset from its body): the law τ_d = Jᵀ (K_x e_x − D_x ẋ) + g(q) − N D_n N q̇ against
//! sea-dynamics' own frame Jacobian and gravity, hand-computed errors, and its τ̇_d, τ̈_d
//! against finite differences of τ_d along a trajectory.

use nalgebra::{DMatrix, DVector, Matrix3, Matrix6, Rotation3, Vector3, Vector6};
use sea_control::{
    CartesianCompliance, CartesianComplianceConfig, ControlError, JointState, OuterLoop,
    ReferenceStep,
};
use sea_dynamics::{
    frame_jacobian, frame_placements, gravity, JacobianFrame, Model, Placement, Workspace,
};
use std::path::PathBuf;
use std::sync::Arc;

const FRAME: &str = "link_eef";

fn model(robot: &str) -> Arc<Model> {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join(format!("../../robots/published/{robot}/{robot}.urdf"));
    Arc::new(Model::from_urdf_file(path).unwrap())
}

/// A configuration of the xArm7 away from singularities.
fn q0() -> DVector<f64> {
    DVector::from_vec(vec![0.1, -0.4, 0.2, 0.9, -0.3, 0.7, 0.2])
}

fn state(q: &DVector<f64>, v: &DVector<f64>, a: &DVector<f64>, jerk: &DVector<f64>) -> JointState {
    let mut s = JointState::zeros(q.len());
    s.link_position.copy_from(q);
    s.link_velocity.copy_from(v);
    s.link_acceleration.copy_from(a);
    s.link_jerk.copy_from(jerk);
    s.period = 1e-3;
    s
}

fn at_rest(q: &DVector<f64>) -> JointState {
    let z = DVector::zeros(q.len());
    state(q, &z, &z, &z)
}

/// World placement and LWA Jacobian of `frame` at `q`, and g(q), from sea-dynamics.
fn reference_kinematics(
    model: &Model,
    frame: &str,
    q: &DVector<f64>,
) -> (Placement, DMatrix<f64>, DVector<f64>) {
    let mut ws = Workspace::new(model);
    let f = model.frame_index(frame).unwrap();
    frame_placements(model, &mut ws, q).unwrap();
    let x = *ws.frame_placement(f);
    let j = frame_jacobian(model, &mut ws, q, f, JacobianFrame::LocalWorldAligned)
        .unwrap()
        .clone();
    let g = gravity(model, &mut ws, q).unwrap().clone();
    (x, j, g)
}

fn gains() -> CartesianComplianceConfig {
    CartesianComplianceConfig::diagonal(
        7,
        Vector6::new(1000.0, 1200.0, 800.0, 40.0, 50.0, 30.0),
        Vector6::new(40.0, 45.0, 35.0, 2.0, 2.5, 1.5),
    )
}

fn close(a: &DVector<f64>, b: &DVector<f64>, tol: f64, what: &str) {
    let scale = b.amax().max(1.0);
    assert!(
        (a - b).amax() <= tol * scale,
        "{what}: {a} vs {b} (|Δ| = {:e})",
        (a - b).amax()
    );
}

/// (a) At the target pose and at rest, τ_d = g(q); the derivatives vanish.
#[test]
fn at_target_at_rest_the_torque_is_gravity() {
    let model = model("xarm7");
    let q = q0();
    let (x, _, g) = reference_kinematics(&model, FRAME, &q);
    let mut c = CartesianCompliance::new(model.clone(), FRAME, gains(), x).unwrap();
    let r = c.desired_torque(&at_rest(&q)).unwrap().clone();
    close(&r.torque, &g, 1e-12, "τ_d vs g(q)");
    assert!(r.torque_rate.amax() < 1e-6, "τ̇_d = {}", r.torque_rate);
    assert!(
        r.torque_acceleration.amax() < 1e-3,
        "τ̈_d = {}",
        r.torque_acceleration
    );
    assert!(c.pose_error().amax() < 1e-12);
    assert!((c.frame_placement().translation - x.translation).amax() < 1e-14);

    // Without gravity compensation the torque is zero.
    let mut config = gains();
    config.gravity_compensation = false;
    let mut c = CartesianCompliance::new(model, FRAME, config, x).unwrap();
    assert!(c.desired_torque(&at_rest(&q)).unwrap().torque.amax() < 1e-12);
}

/// (b) A target 1 cm further along world x: F = K_x (0.01, 0, 0, 0, 0, 0) and τ_d = Jᵀ F + g.
/// With q̇ ≠ 0 the damping adds −Jᵀ D_x J q̇.
#[test]
fn position_offset_gives_jacobian_transpose_force() {
    let model = model("xarm7");
    let q = q0();
    let (x, j, g) = reference_kinematics(&model, FRAME, &q);
    let mut target = x;
    target.translation.x += 0.01;
    let config = gains();
    let mut c = CartesianCompliance::new(model.clone(), FRAME, config.clone(), target).unwrap();
    let r = c.desired_torque(&at_rest(&q)).unwrap().clone();
    let force = Vector6::new(1000.0 * 0.01, 0.0, 0.0, 0.0, 0.0, 0.0);
    let expected = j.transpose() * force + &g;
    close(&r.torque, &expected, 1e-12, "τ_d vs Jᵀ F + g");
    assert!((c.wrench() - force).amax() < 1e-12, "F = {}", c.wrench());
    assert!(
        (c.jacobian() - &j).amax() < 1e-14,
        "J vs frame_jacobian(LWA)"
    );

    // With velocity: −D_x ẋ, ẋ = J q̇.
    let v = DVector::from_vec(vec![0.3, -0.2, 0.5, 0.1, -0.4, 0.25, 0.6]);
    let z = DVector::zeros(7);
    let r = c.desired_torque(&state(&q, &v, &z, &z)).unwrap().clone();
    let xdot = &j * &v;
    let force_v = force - config.damping * Vector6::from_column_slice(xdot.as_slice());
    let expected = j.transpose() * force_v + &g;
    close(&r.torque, &expected, 1e-12, "τ_d with damping");
}

/// A coupled (non-diagonal) SPD stiffness, a general pose error and a frame at an offset
/// from its body (the Panda's TCP, 0.21 m past joint 7, with finger joints that must not
/// enter its Jacobian).
#[test]
fn coupled_gains_and_offset_frame_follow_the_law() {
    let model = model("panda");
    let n = model.nv();
    let frame = "panda_hand_tcp";
    let q = DVector::from_fn(n, |i, _| {
        [0.2, -0.5, 0.3, -1.8, 0.1, 1.4, 0.6, 0.02, 0.02][i]
    });
    let v = DVector::from_fn(n, |i, _| {
        0.1 * (i as f64 + 1.0) * if i % 2 == 0 { 1.0 } else { -1.0 }
    });
    let z = DVector::zeros(n);
    let (x, j, g) = reference_kinematics(&model, frame, &q);
    for finger in ["panda_finger_joint1", "panda_finger_joint2"] {
        if let Some(i) = model.joint_index(finger) {
            assert!(j.column(i).amax() == 0.0);
        }
    }
    let a = Matrix6::from_fn(|r, c| ((r * 7 + c * 3) % 5) as f64 - 2.0);
    let stiffness = a * a.transpose() * 30.0 + Matrix6::from_diagonal_element(100.0);
    let damping = Matrix6::from_diagonal(&Vector6::new(30.0, 30.0, 30.0, 1.0, 1.0, 1.0));
    let mut config = CartesianComplianceConfig::diagonal(n, Vector6::zeros(), Vector6::zeros());
    config.stiffness = stiffness;
    config.damping = damping;
    let target = Placement::new(
        Rotation3::new(Vector3::new(0.1, -0.2, 0.15)).into_inner() * x.rotation,
        x.translation + Vector3::new(0.02, -0.01, 0.03),
    );
    let mut c = CartesianCompliance::new(model.clone(), frame, config, target).unwrap();
    let r = c.desired_torque(&state(&q, &v, &z, &z)).unwrap().clone();
    let mut e = Vector6::zeros();
    e.fixed_rows_mut::<3>(0)
        .copy_from(&(target.translation - x.translation));
    e.fixed_rows_mut::<3>(3)
        .copy_from(&CartesianCompliance::orientation_error(
            &target.rotation,
            &x.rotation,
        ));
    let xdot = &j * &v;
    let force = stiffness * e - damping * Vector6::from_column_slice(xdot.as_slice());
    let expected = j.transpose() * force + &g;
    close(&r.torque, &expected, 1e-12, "τ_d (Panda TCP)");
    assert!((c.jacobian() - &j).amax() < 1e-14);
}

/// (c) A target rotated by 0.3 rad about the frame's own z axis, R_d = R · Rz(0.3): the
/// orientation error is 0.3 about the world axis R e_z, and the moment is K_rot · that.
#[test]
fn orientation_error_of_a_known_rotation() {
    let model = model("xarm7");
    let q = q0();
    let (x, j, g) = reference_kinematics(&model, FRAME, &q);
    let rz = Rotation3::from_axis_angle(&Vector3::z_axis(), 0.3).into_inner();
    let target = Placement::new(x.rotation * rz, x.translation);
    let mut c = CartesianCompliance::new(model.clone(), FRAME, gains(), target).unwrap();
    let r = c.desired_torque(&at_rest(&q)).unwrap().clone();
    let axis = x.rotation.column(2).into_owned();
    let e = c.pose_error();
    assert!(e.fixed_rows::<3>(0).amax() < 1e-14);
    assert!(
        (e.fixed_rows::<3>(3) - 0.3 * axis).amax() < 1e-13,
        "e_o = {} vs 0.3 · {}",
        e.fixed_rows::<3>(3),
        axis
    );
    let mut force = Vector6::zeros();
    for k in 0..3 {
        force[3 + k] = [40.0, 50.0, 30.0][k] * 0.3 * axis[k];
    }
    close(
        &r.torque,
        &(j.transpose() * force + &g),
        1e-12,
        "τ_d (rotation)",
    );

    // Near and at π about the frame's x axis: still the right angle and axis.
    let ax = x.rotation.column(0).into_owned();
    for theta in [
        std::f64::consts::PI - 1e-9,
        std::f64::consts::PI - 1e-4,
        2.5,
    ] {
        let rd = x.rotation * Rotation3::from_axis_angle(&Vector3::x_axis(), theta).into_inner();
        let e = CartesianCompliance::orientation_error(&rd, &x.rotation);
        assert!((e - theta * ax).amax() < 1e-10, "θ = {theta}: {e}");
    }
    let rd = x.rotation
        * Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI).into_inner();
    let e = CartesianCompliance::orientation_error(&rd, &x.rotation);
    assert!((e.norm() - std::f64::consts::PI).abs() < 1e-12);
    assert!(e.normalize().cross(&ax).norm() < 1e-10, "axis {e} vs ±{ax}");
}

/// Richardson-extrapolated central first and second differences of `f` at 0, step `d`.
fn derivatives(mut f: impl FnMut(f64) -> DVector<f64>, d: f64) -> (DVector<f64>, DVector<f64>) {
    let f0 = f(0.0);
    let first = |f: &mut dyn FnMut(f64) -> DVector<f64>, d: f64| (f(d) - f(-d)) / (2.0 * d);
    let second =
        |f: &mut dyn FnMut(f64) -> DVector<f64>, d: f64| (f(d) - 2.0 * &f0 + f(-d)) / (d * d);
    let (d1, d1h) = (first(&mut f, d), first(&mut f, d / 2.0));
    let (d2, d2h) = (second(&mut f, d), second(&mut f, d / 2.0));
    ((4.0 * d1h - d1) / 3.0, (4.0 * d2h - d2) / 3.0)
}

/// (d) τ̇_d and τ̈_d against finite differences of τ_d along q(t) = q0 + v t + ½ a t²
/// (q̇ = v + a t, q̈ = a, q⃛ = 0), with every term active: position and orientation error,
/// damping, gravity and null-space damping.
#[test]
fn torque_derivatives_match_finite_differences_along_a_trajectory() {
    check_torque_derivatives(DVector::from_vec(vec![1.0, 2.0, 0.5, 1.5, 0.8, 0.3, 0.2]));
}

/// (d) without null-space damping: the path on which J is never formed (τ̇_d from the axis
/// rates paired with the wrench at the world origin, ẍ from the twist's rate).
#[test]
fn torque_derivatives_without_null_space_match_finite_differences() {
    check_torque_derivatives(DVector::zeros(7));
}

fn check_torque_derivatives(null_space_damping: DVector<f64>) {
    let model = model("xarm7");
    let q = q0();
    let v = DVector::from_vec(vec![0.8, -0.6, 1.1, 0.5, -0.9, 0.7, 1.3]);
    let a = DVector::from_vec(vec![-3.0, 4.0, 2.5, -5.0, 3.5, -2.0, 6.0]);
    let z = DVector::zeros(7);
    let (x, _, _) = reference_kinematics(&model, FRAME, &q);
    let target = Placement::new(
        Rotation3::new(Vector3::new(0.2, -0.1, 0.3)).into_inner() * x.rotation,
        x.translation + Vector3::new(0.03, -0.02, 0.05),
    );
    let mut config = gains();
    config.null_space_damping = null_space_damping;
    let mut c = CartesianCompliance::new(model, FRAME, config, target).unwrap();
    let r = c.desired_torque(&state(&q, &v, &a, &z)).unwrap().clone();
    let (rate, acceleration) = derivatives(
        |t| {
            let qt = &q + &v * t + &a * (0.5 * t * t);
            let vt = &v + &a * t;
            c.desired_torque(&state(&qt, &vt, &a, &z))
                .unwrap()
                .torque
                .clone()
        },
        1e-3,
    );
    close(&r.torque_rate, &rate, 1e-7, "τ̇_d vs d/dt τ_d");
    close(
        &r.torque_acceleration,
        &acceleration,
        1e-6,
        "τ̈_d vs d²/dt² τ_d",
    );
    assert!(
        rate.amax() > 10.0 && acceleration.amax() > 10.0,
        "a weak test"
    );

    // A jerk only enters through the damping: τ̈_d changes by d/dq̇ τ_d · q⃛.
    let jerk = DVector::from_vec(vec![50.0, -30.0, 20.0, 10.0, -40.0, 60.0, -25.0]);
    let r_jerk = c.desired_torque(&state(&q, &v, &a, &jerk)).unwrap().clone();
    let response = derivatives(
        |t| {
            let vt = &v + &jerk * t;
            c.desired_torque(&state(&q, &vt, &a, &z))
                .unwrap()
                .torque
                .clone()
        },
        1e-3,
    )
    .0;
    close(
        &(&r_jerk.torque_acceleration - &r.torque_acceleration),
        &response,
        1e-6,
        "τ̈_d jerk term",
    );
    close(
        &r_jerk.torque_rate,
        &r.torque_rate,
        1e-7,
        "τ̇_d sees q⃛ only at O(h²)",
    );
}

/// With the reference filter, τ_d stays continuous when the target jumps, and τ̇_d
/// includes the filtered reference's motion: it matches the central difference of τ_d over
/// consecutive cycles (to O(dt ω) of the semi-implicit Euler filter), while q moves too.
#[test]
fn filtered_target_steps_are_continuous_and_differentiated() {
    let model = model("xarm7");
    let q = q0();
    let v = DVector::from_vec(vec![0.2, -0.1, 0.3, 0.1, -0.2, 0.15, 0.25]);
    let z = DVector::zeros(7);
    let (x, _, _) = reference_kinematics(&model, FRAME, &q);
    let mut config = gains();
    config.step = ReferenceStep::Filter {
        time_constant: 0.05,
    };
    let dt = 1e-4;
    let mut c = CartesianCompliance::new(model.clone(), FRAME, config, x).unwrap();
    let mut ignore = CartesianCompliance::new(model, FRAME, gains(), x).unwrap();
    let at = |k: usize| {
        let t = k as f64 * dt;
        let mut s = state(&(&q + &v * t), &v, &z, &z);
        s.period = if k == 0 { 0.0 } else { dt };
        s
    };
    let _ = c.desired_torque(&at(0)).unwrap();
    let before = ignore.desired_torque(&at(0)).unwrap().torque.clone();
    let step = Placement::new(
        Rotation3::new(Vector3::new(0.0, 0.25, -0.1)).into_inner() * x.rotation,
        x.translation + Vector3::new(0.02, 0.03, -0.01),
    );
    c.set_target(step).unwrap();
    ignore.set_target(step).unwrap();
    let jump = (ignore.desired_torque(&at(1)).unwrap().torque.clone() - &before).amax();
    let mut torques = Vec::new();
    let mut rates = Vec::new();
    for k in 1..400 {
        let r = c.desired_torque(&at(k)).unwrap();
        torques.push(r.torque.clone());
        rates.push(r.torque_rate.clone());
    }
    let first_change = (&torques[0] - &before).amax();
    assert!(
        first_change < 1e-3 * jump,
        "filtered: Δτ_d = {first_change} on the first cycle vs {jump} unfiltered"
    );
    let scale = rates.iter().map(|r| r.amax()).fold(0.0, f64::max);
    for k in 1..torques.len() - 1 {
        let fd = (&torques[k + 1] - &torques[k - 1]) / (2.0 * dt);
        assert!(
            (&fd - &rates[k]).amax() < 5e-3 * scale,
            "cycle {k}: FD {fd} vs τ̇_d {}",
            rates[k]
        );
    }
    // The filter converges to the target; reset restarts it at rest at the target.
    c.reset();
    let _ = c.desired_torque(&at(400)).unwrap();
    let p = c.reference_pose();
    assert!((p.translation - step.translation).amax() < 1e-12);
    assert!((p.rotation - step.rotation).amax() < 1e-12);
}

/// (e) Null-space damping produces no Cartesian force: with the static projector,
/// J τ_null = λ² (J Jᵀ + λ² I)⁻¹ J (…) → 0 as λ² → 0, bounded by λ²/σ_min² · |J| |τ_null|;
/// the wrench F is unchanged, and the term only dissipates (q̇ᵀ τ_null ≥ 0).
#[test]
fn null_space_damping_exerts_no_cartesian_force() {
    let model = model("xarm7");
    let q = q0();
    let v = DVector::from_vec(vec![0.8, -0.6, 1.1, 0.5, -0.9, 0.7, 1.3]);
    let z = DVector::zeros(7);
    let (x, j, _) = reference_kinematics(&model, FRAME, &q);
    let mut target = x;
    target.translation.y -= 0.02;
    let s = state(&q, &v, &z, &z);
    let plain = {
        let mut c = CartesianCompliance::new(model.clone(), FRAME, gains(), target).unwrap();
        let r = c.desired_torque(&s).unwrap().clone();
        (r, *c.wrench())
    };
    let sigma_min = j.clone().svd(false, false).singular_values.min();
    for (lambda2, d_n) in [
        (1e-4, vec![2.0; 7]),
        (1e-4, vec![1.0, 2.0, 0.5, 1.5, 0.8, 0.3, 0.2]),
        (1e-10, vec![1.0, 2.0, 0.5, 1.5, 0.8, 0.3, 0.2]),
    ] {
        let mut config = gains();
        config.null_space_damping = DVector::from_vec(d_n);
        config.null_space_regularization = lambda2;
        let mut c = CartesianCompliance::new(model.clone(), FRAME, config, target).unwrap();
        let r = c.desired_torque(&s).unwrap().clone();
        let tau_null = c.null_space_torque().clone();
        assert!(tau_null.amax() > 0.1, "τ_null = {tau_null}");
        close(
            &(&plain.0.torque - &r.torque),
            &tau_null,
            1e-12,
            "τ_d difference",
        );
        assert!((c.wrench() - plain.1).amax() < 1e-12);
        let leak = (&j * &tau_null).norm();
        let bound = 1.5 * lambda2 / (sigma_min * sigma_min) * j.norm() * tau_null.norm();
        assert!(
            leak <= bound,
            "λ² = {lambda2}: |J τ_null| = {leak:e} > {bound:e}"
        );
        if lambda2 < 1e-8 {
            assert!(leak < 1e-6 * tau_null.norm(), "|J τ_null| = {leak:e}");
        }
        assert!(v.dot(&tau_null) > 0.0, "q̇ᵀ τ_null = {}", v.dot(&tau_null));
    }
}

/// (f) An unknown frame is an error naming it; bad settings name their field; bad inputs
/// name signal and joint and leave the controller as it was.
#[test]
fn errors_name_the_culprit() {
    let model = model("xarm7");
    let x = Placement::identity();
    let err = CartesianCompliance::new(model.clone(), "link_hand", gains(), x).unwrap_err();
    let msg = err.to_string();
    assert!(
        msg.contains("'link_hand'") && msg.contains("link_eef"),
        "{msg}"
    );

    let mut config = gains();
    config.stiffness[(0, 1)] = 5.0;
    let msg = CartesianCompliance::new(model.clone(), FRAME, config, x)
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("stiffness K_x") && msg.contains("symmetric"),
        "{msg}"
    );
    let mut config = gains();
    config.damping[(4, 4)] = -1.0;
    let msg = CartesianCompliance::new(model.clone(), FRAME, config, x)
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("damping D_x") && msg.contains("semi-definite"),
        "{msg}"
    );
    let mut config = gains();
    config.null_space_damping[2] = -0.5;
    let msg = CartesianCompliance::new(model.clone(), FRAME, config, x)
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("null-space damping D_n") && msg.contains("joint3"),
        "{msg}"
    );
    let mut config = gains();
    config.null_space_regularization = 0.0;
    let msg = CartesianCompliance::new(model.clone(), FRAME, config, x)
        .unwrap_err()
        .to_string();
    assert!(msg.contains("null_space_regularization"), "{msg}");
    let mut config = gains();
    config.step = ReferenceStep::Filter {
        time_constant: -1.0,
    };
    let msg = CartesianCompliance::new(model.clone(), FRAME, config, x)
        .unwrap_err()
        .to_string();
    assert!(msg.contains("time_constant"), "{msg}");
    let mut config = gains();
    config.null_space_damping = DVector::zeros(3);
    assert!(matches!(
        CartesianCompliance::new(model.clone(), FRAME, config, x),
        Err(ControlError::Dimension { .. })
    ));

    // Targets: not finite, not a rotation.
    let mut c = CartesianCompliance::new(model.clone(), FRAME, gains(), x).unwrap();
    let mut bad = x;
    bad.translation.y = f64::NAN;
    let msg = c.set_target(bad).unwrap_err().to_string();
    assert!(
        msg.contains("translation entry y") && msg.contains(FRAME),
        "{msg}"
    );
    let mut bad = x;
    bad.rotation = Matrix3::from_diagonal_element(2.0);
    let msg = c.set_target(bad).unwrap_err().to_string();
    assert!(msg.contains("not a rotation"), "{msg}");
    assert_eq!(c.target(), &x);

    // Inputs: the error names signal and joint; the state is unchanged (a clone that never
    // saw the bad input then gives the same cycle).
    let mut config = gains();
    config.step = ReferenceStep::Filter {
        time_constant: 0.05,
    };
    let (xq, _, _) = reference_kinematics(&model, FRAME, &q0());
    let mut c = CartesianCompliance::new(model.clone(), FRAME, config, xq).unwrap();
    let mut s = at_rest(&q0());
    c.desired_torque(&s).unwrap();
    let mut moved = xq;
    moved.translation.z += 0.05;
    c.set_target(moved).unwrap();
    c.desired_torque(&s).unwrap();
    let mut twin = c.clone();
    let mut bad = s.clone();
    bad.link_velocity[4] = f64::INFINITY;
    match c.desired_torque(&bad) {
        Err(ControlError::NotFinite { signal, joint, .. }) => {
            assert_eq!((signal, joint.as_str()), ("link velocity", "joint5"))
        }
        other => panic!("{other:?}"),
    }
    let mut bad = s.clone();
    bad.link_acceleration[0] = f64::NAN;
    let msg = c.desired_torque(&bad).unwrap_err().to_string();
    assert!(
        msg.contains("link acceleration") && msg.contains("joint1"),
        "{msg}"
    );
    s.time += 1e-3;
    let ours = c.desired_torque(&s).unwrap().clone();
    let theirs = twin.desired_torque(&s).unwrap().clone();
    assert_eq!(ours, theirs);

    // The model acceleration without a model estimator.
    let mut config = gains();
    config.acceleration = sea_control::AccelerationSource::Model;
    let mut c = CartesianCompliance::new(model, FRAME, config, xq).unwrap();
    let msg = c.desired_torque(&s).unwrap_err().to_string();
    assert!(msg.contains("CartesianCompliance"), "{msg}");
}

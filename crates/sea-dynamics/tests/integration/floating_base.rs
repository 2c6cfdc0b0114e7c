//! The free-flyer root: properties of rigid-body mechanics that relate quantities computed
//! by different algorithms, on three legged robots and a humanoid with a floating base
//! (solo12, ANYmal C, Unitree G1; values against Pinocchio are in `corpus.rs`), and the
//! configuration-space operations.
//!
//! States: random configurations ([`Model::random_configuration`], seeded), v and a with
//! entries uniform in [-1, 1]. Tolerances are relative to the scale of the compared
//! quantities, set from measurement with a margin of about 100.

use crate::support::urdf_path;
use nalgebra::{DMatrix, DVector, Vector3};
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};
use sea_dynamics::*;

const ROBOTS: [&str; 3] = ["solo12", "anymal_c", "g1"];

fn load(robot: &str) -> Model {
    Model::from_urdf_file_with(urdf_path(robot), LoadOptions::floating()).unwrap()
}

fn uniform(rng: &mut SmallRng, n: usize) -> DVector<f64> {
    DVector::from_fn(n, |_, _| rng.random_range(-1.0..=1.0))
}

/// Runs `check(model, q, v, a)` on 8 random states of each robot.
fn for_states(mut check: impl FnMut(&str, &Model, &DVector<f64>, &DVector<f64>, &DVector<f64>)) {
    for robot in ROBOTS {
        let model = load(robot);
        let mut rng = SmallRng::seed_from_u64(11);
        for _ in 0..8 {
            let q = model.random_configuration(&mut rng);
            let (v, a) = (uniform(&mut rng, model.nv()), uniform(&mut rng, model.nv()));
            check(robot, &model, &q, &v, &a);
        }
    }
}

fn scale(x: &[f64]) -> f64 {
    x.iter().fold(1.0f64, |m, v| m.max(v.abs()))
}

/// Pinocchio's layout: nq = nv + 1, the base first; the neutral configuration has the
/// identity quaternion (x, y, z, w) = (0, 0, 0, 1).
#[test]
fn layout_is_pinocchios() {
    for robot in ROBOTS {
        let fixed = Model::from_urdf_file(urdf_path(robot)).unwrap();
        let model = load(robot);
        assert_eq!(model.nv(), fixed.nv() + 6, "{robot}");
        assert_eq!(model.nq(), model.nv() + 1, "{robot}");
        assert_eq!(model.nbodies(), fixed.nbodies() + 1);
        let q = model.neutral_configuration();
        assert_eq!(
            q.rows(0, 7).as_slice(),
            &[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]
        );
        let first = fixed.joints()[0].name.as_str();
        assert_eq!(model.velocity_index(first), Some(6));
        assert_eq!(model.configuration_index(first), Some(7));
        assert_eq!(model.dof_joint_name(0), "root_joint");
        assert_eq!(model.dof_joint_name(6), first);
    }
}

/// With the base at the origin, at rest and not accelerating, the joint rows of the
/// floating-base RNEA are the fixed-base RNEA (the same tree, held at the base).
#[test]
fn held_base_equals_fixed_base() {
    for robot in ROBOTS {
        let fixed = Model::from_urdf_file(urdf_path(robot)).unwrap();
        let model = load(robot);
        let mut rng = SmallRng::seed_from_u64(3);
        let (qj, vj, aj) = (
            uniform(&mut rng, fixed.nv()),
            uniform(&mut rng, fixed.nv()),
            uniform(&mut rng, fixed.nv()),
        );
        let extend = |x: &DVector<f64>, base: &[f64]| {
            DVector::from_iterator(
                base.len() + x.len(),
                base.iter().copied().chain(x.iter().copied()),
            )
        };
        let q = extend(&qj, &[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]);
        let (v, a) = (extend(&vj, &[0.0; 6]), extend(&aj, &[0.0; 6]));
        let mut ws = Workspace::new(&model);
        let mut wf = Workspace::new(&fixed);
        let floating = rnea(&model, &mut ws, &q, &v, &a).unwrap().clone();
        let held = rnea(&fixed, &mut wf, &qj, &vj, &aj).unwrap();
        let err = (floating.rows(6, fixed.nv()) - held).amax();
        assert!(err < 1e-12 * scale(held.as_slice()), "{robot}: {err}");
    }
}

/// τ = M a + C v + g: RNEA (body frames) against CRBA, the Coriolis matrix and gravity
/// (world frame), and forward dynamics inverts RNEA.
#[test]
fn rnea_crba_coriolis_and_forward_dynamics_agree() {
    for_states(|robot, model, q, v, a| {
        let mut ws = Workspace::new(model);
        let tau = rnea(model, &mut ws, q, v, a).unwrap().clone();
        let m = mass_matrix(model, &mut ws, q).unwrap().clone();
        let c = coriolis_matrix(model, &mut ws, q, v).unwrap().clone();
        let g = gravity(model, &mut ws, q).unwrap().clone();
        let nle = nonlinear_effects(model, &mut ws, q, v).unwrap().clone();
        let s = scale(tau.as_slice());
        assert!(
            (&m * a + &c * v + &g - &tau).amax() < 1e-10 * s,
            "{robot}: M a + C v + g"
        );
        assert!(
            (&c * v + &g - &nle).amax() < 1e-10 * s,
            "{robot}: C v + g = nle"
        );
        let ddq = forward_dynamics(model, &mut ws, q, v, &tau).unwrap();
        assert!((ddq - a).amax() < 1e-8, "{robot}: forward dynamics");
    });
}

/// Ṁ − 2C is skew-symmetric, with Ṁ from a central difference of M along the motion
/// q(t) = integrate(q, v, t) (error O(h²) ≈ 1e-10 of M's scale).
#[test]
fn mass_matrix_rate_minus_twice_coriolis_is_skew() {
    for_states(|robot, model, q, v, _| {
        let mut ws = Workspace::new(model);
        let h = 1e-5;
        let m_plus = mass_matrix(model, &mut ws, &model.integrate(q, v, h).unwrap())
            .unwrap()
            .clone();
        let m_minus = mass_matrix(model, &mut ws, &model.integrate(q, v, -h).unwrap())
            .unwrap()
            .clone();
        let m_dot = (m_plus - m_minus) / (2.0 * h);
        let c = coriolis_matrix(model, &mut ws, q, v).unwrap().clone();
        let n: DMatrix<f64> = &m_dot - &c * 2.0;
        let err = (&n + n.transpose()).amax();
        assert!(err < 1e-6 * scale(m_dot.as_slice()), "{robot}: {err}");
    });
}

/// ġ of `gravity_and_rate` is the rate of g along the motion q(t) = integrate(q, v, t),
/// by a central difference (h = 1e-5, error O(h²)), and its g is `gravity`'s to the bit.
#[test]
fn gravity_rate_is_the_derivative_along_the_motion() {
    for_states(|robot, model, q, v, _| {
        let mut ws = Workspace::new(model);
        let h = 1e-5;
        let g = gravity(model, &mut ws, q).unwrap().clone();
        let plus = gravity(model, &mut ws, &model.integrate(q, v, h).unwrap())
            .unwrap()
            .clone();
        let minus = gravity(model, &mut ws, &model.integrate(q, v, -h).unwrap())
            .unwrap()
            .clone();
        let difference = (plus - minus) / (2.0 * h);
        let (g_both, rate) = gravity_and_rate(model, &mut ws, q, v).unwrap();
        assert_eq!(g_both, &g, "{robot}: g");
        let err = (rate - &difference).amax();
        assert!(
            err < 1e-6 * scale(g.as_slice()).max(1.0),
            "{robot}: ġ off by {err}"
        );
    });
}

/// Free fall: with every body accelerating with gravity (v = 0, base acceleration g in
/// the base frame, joints not accelerating), no force is needed anywhere, and with zero
/// torques forward dynamics gives exactly that; with v ≠ 0, gravity changes the motion
/// only by the uniform spatial acceleration (0, Rᵀ g) of the base, and the joints'
/// accelerations not at all.
#[test]
fn free_fall_needs_no_joint_torque() {
    for_states(|robot, model, q, v, _| {
        let mut ws = Workspace::new(model);
        let base = frame_placements(model, &mut ws, q)
            .map(|_| *ws.body_placement(0))
            .unwrap();
        let g_local = base.rotation.transpose() * model.gravity();
        let mut a = DVector::zeros(model.nv());
        a.rows_mut(0, 3).copy_from(&g_local);
        let zero = DVector::zeros(model.nv());
        let tau = rnea(model, &mut ws, q, &zero, &a).unwrap();
        assert!(
            tau.amax() < 1e-10 * model.total_mass(),
            "{robot}: {}",
            tau.amax()
        );
        let falling = forward_dynamics(model, &mut ws, q, v, &zero)
            .unwrap()
            .clone();
        let weightless = model.clone().with_gravity(Vector3::zeros());
        let mut w0 = Workspace::new(&weightless);
        let floating = forward_dynamics(&weightless, &mut w0, q, v, &zero).unwrap();
        let diff = &falling - floating;
        assert!((diff.rows(0, 3) - g_local).amax() < 1e-8, "{robot}: base");
        assert!(
            diff.rows(3, model.nv() - 3).amax() < 1e-8,
            "{robot}: joints"
        );
    });
}

/// Without gravity and without a wrench on the base, the total momentum in the world is
/// conserved whatever the joint torques (they are internal): its rate along the motion,
/// by a central difference, vanishes. The momentum in the base frame is the base rows of
/// M v (the base's S is the identity), moved to the world with the base placement.
#[test]
fn momentum_is_conserved_without_gravity() {
    for_states(|robot, model, q, v, a| {
        let model = model.clone().with_gravity(Vector3::zeros());
        let mut ws = Workspace::new(&model);
        let mut tau = a.clone();
        tau.rows_mut(0, 6).fill(0.0);
        let ddq = forward_dynamics(&model, &mut ws, q, v, &tau)
            .unwrap()
            .clone();
        let momentum = |ws: &mut Workspace, q: &DVector<f64>, v: &DVector<f64>| {
            let p = mass_matrix(&model, ws, q).unwrap().rows(0, 6) * v;
            forward_kinematics(&model, ws, q).unwrap();
            let x = ws.body_placement(0);
            x.act_force(&Force::new(
                Vector3::new(p[3], p[4], p[5]),
                Vector3::new(p[0], p[1], p[2]),
            ))
        };
        let h = 1e-5;
        let ahead = momentum(&mut ws, &model.integrate(q, v, h).unwrap(), &(v + &ddq * h));
        let behind = momentum(
            &mut ws,
            &model.integrate(q, v, -h).unwrap(),
            &(v - &ddq * h),
        );
        let rate = (ahead - behind) * (0.5 / h);
        let now = momentum(&mut ws, q, v);
        let s = 1.0 + now.linear.norm() + now.angular.norm();
        let err = rate.linear.norm() + rate.angular.norm();
        assert!(err < 1e-5 * s, "{robot}: momentum rate {err}");
    });
}

/// The frame Jacobians map v to the frame velocity: J v (local) against the finite
/// difference of the frame placement along integrate(q, v, t).
#[test]
fn frame_jacobian_is_the_velocity_map() {
    for_states(|robot, model, q, v, _| {
        let mut ws = Workspace::new(model);
        let frame = model.frames().len() - 1;
        let j = frame_jacobian(model, &mut ws, q, frame, JacobianFrame::LocalWorldAligned)
            .unwrap()
            .clone();
        let h = 1e-6;
        let at = |ws: &mut Workspace, t: f64| {
            frame_placements(model, ws, &model.integrate(q, v, t).unwrap()).unwrap();
            *ws.frame_placement(frame)
        };
        let (plus, minus) = (at(&mut ws, h), at(&mut ws, -h));
        let linear = (plus.translation - minus.translation) / (2.0 * h);
        let jv = &j * v;
        let err = (jv.rows(0, 3) - linear).amax();
        assert!(err < 1e-6 * scale(jv.as_slice()), "{robot}: {err}");
        // Angular: Ṙ Rᵀ = [ω]ₓ.
        let now = at(&mut ws, 0.0);
        let w = (plus.rotation - minus.rotation) / (2.0 * h) * now.rotation.transpose();
        let omega = Vector3::new(w[(2, 1)], w[(0, 2)], w[(1, 0)]);
        assert!(
            (jv.rows(3, 3) - omega).amax() < 1e-6 * scale(jv.as_slice()),
            "{robot}"
        );
    });
}

/// integrate and difference are inverse; the base velocity is in the base frame (a
/// linear velocity along base x moves the base along its own x axis); the quaternion stays
/// unit.
#[test]
fn integrate_and_difference_are_inverse() {
    for_states(|robot, model, q, v, _| {
        let q1 = model.integrate(q, v, 0.3).unwrap();
        let norm = q1.rows(3, 4).norm();
        assert!((norm - 1.0).abs() < 1e-14, "{robot}: |quaternion| = {norm}");
        let back = model.difference(q, &q1).unwrap();
        assert!((back - v * 0.3).amax() < 1e-12, "{robot}: difference");
        let q2 = model.random_configuration(&mut SmallRng::seed_from_u64(5));
        let mut q3 = model
            .integrate(q, &model.difference(q, &q2).unwrap(), 1.0)
            .unwrap();
        // ±quaternion is the same rotation; integrate keeps the sign nearest q's.
        if q3.rows(3, 4).dot(&q2.rows(3, 4)) < 0.0 {
            q3.rows_mut(3, 4).neg_mut();
        }
        assert!((q3 - &q2).amax() < 1e-12, "{robot}: integrate(difference)");
        let mut along_x = DVector::zeros(model.nv());
        along_x[0] = 1.0;
        let moved = model.integrate(q, &along_x, 1.0).unwrap();
        let mut ws = Workspace::new(model);
        forward_kinematics(model, &mut ws, q).unwrap();
        let x_axis = ws.body_placement(0).rotation.column(0).into_owned();
        let step = moved.rows(0, 3) - q.rows(0, 3);
        assert!((step - x_axis).amax() < 1e-14, "{robot}: local frame");
    });
}

/// A URDF with its own `type="floating"` root joint loads as that free-flyer (named by
/// the URDF), the same model as the URDF without it loaded with `LoadOptions::floating`.
#[test]
fn floating_root_joint_in_the_urdf_is_a_free_flyer() {
    let text = std::fs::read_to_string(urdf_path("solo12")).unwrap();
    let with_joint = text.replacen(
        "<link name=\"base_link\">",
        "<link name=\"world\"/><joint name=\"floating_base\" type=\"floating\"><parent link=\"world\"/><child link=\"base_link\"/></joint><link name=\"base_link\">",
        1,
    );
    assert_ne!(with_joint, text);
    let urdf_free_flyer = Model::from_urdf_str(&with_joint).unwrap();
    let added = load("solo12");
    assert!(urdf_free_flyer.is_floating());
    assert_eq!(urdf_free_flyer.dof_joint_name(0), "floating_base");
    assert_eq!(
        (urdf_free_flyer.nq(), urdf_free_flyer.nv()),
        (added.nq(), added.nv())
    );
    let mut rng = SmallRng::seed_from_u64(9);
    let q = added.random_configuration(&mut rng);
    let v = uniform(&mut rng, added.nv());
    let mut w1 = Workspace::new(&urdf_free_flyer);
    let mut w2 = Workspace::new(&added);
    let a = nonlinear_effects(&urdf_free_flyer, &mut w1, &q, &v).unwrap();
    let b = nonlinear_effects(&added, &mut w2, &q, &v).unwrap();
    assert!((a - b).amax() < 1e-12);
}

/// A coordinate that moves no mass loads with a warning; forward dynamics refuses it
/// naming the joint, while RNEA, gravity and M stay available.
#[test]
fn massless_coordinate_is_refused_by_forward_dynamics_only() {
    let xml = r#"<robot name="r">
      <link name="base"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
      <link name="finger"/>
      <joint name="finger_joint" type="revolute"><parent link="base"/><child link="finger"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
    </robot>"#;
    for options in [LoadOptions::default(), LoadOptions::floating()] {
        let model = Model::from_urdf_str_with(xml, options).unwrap();
        assert!(model
            .warnings()
            .iter()
            .any(|w| matches!(w, ModelWarning::MasslessCoordinate { joint, .. } if joint == "finger_joint")));
        let mut ws = Workspace::new(&model);
        let q = model.neutral_configuration();
        let zero = DVector::zeros(model.nv());
        assert!(rnea(&model, &mut ws, &q, &zero, &zero).is_ok());
        assert!(gravity(&model, &mut ws, &q).is_ok());
        assert!(mass_matrix(&model, &mut ws, &q).is_ok());
        let err = forward_dynamics(&model, &mut ws, &q, &zero, &zero).unwrap_err();
        assert!(
            matches!(err, DynamicsError::SingularMassMatrix { .. }),
            "{err:?}"
        );
        assert!(err.to_string().contains("finger_joint"), "{err}");
    }
}

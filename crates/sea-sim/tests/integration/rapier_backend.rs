//! The rapier3d link side ([`RapierLinks`]) against sea-dynamics and [`ReducedLinks`]:
//! kinematics, dynamics without contact, energy, contacts with obstacles, end stops and
//! the configuration errors.
//!
//! A counting global allocator (switched on per thread) bounds the heap traffic of a
//! rapier step; it does not change what memory is handed out.

use nalgebra::{DVector, Vector3};
use sea_dynamics::{forward_kinematics, gravity, mass_matrix, Model, Placement, Workspace};
use sea_sim::Obstacle;
use sea_sim::{Actuation, Integrator, JointDrive, LinkBackend, ReducedLinks, SeaPlant, SimError};
use sea_sim::{RapierLinks, RapierOptions};
use sea_test_support::allocations_in;
use std::sync::Arc;

// ---------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------

use crate::common::{
    assert_first_step_fails_with_penetration, axis_aligned_box, resolve, robots,
    rod_angle_with_tip_at, slider, table, wall_through_slider, ONE_JOINT, ROD,
};

fn xarm() -> Arc<Model> {
    Arc::new(Model::from_urdf_file(robots().join("published/xarm7/xarm7.urdf")).unwrap())
}

/// Uncoupled SEAs on every xArm7 joint: K_j, D_j > 0, B, no friction, no end stops, torque
/// limits far above what the test commands.
const XARM_SEA: &str = "
[defaults]
stiffness = 1500.0
damping = 8.0
motor_inertia = 0.3
motor_torque_limit = 1000.0
link_damping = 0.2
";

/// The passive arm: no SEA damping, no link damping (K_j and B are irrelevant: the drive is
/// `JointDrive::Torque(0)`).
const XARM_PASSIVE: &str = "
[defaults]
stiffness = 1500.0
damping = 0.0
motor_inertia = 0.3
motor_torque_limit = 1000.0
link_damping = 0.0
";

/// A small deterministic generator (xorshift64*), uniform in [lo, hi).
struct Rng(u64);

impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let x = (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * x
    }
}

fn placement_error(a: &Placement, b: &Placement) -> f64 {
    (a.rotation - b.rotation)
        .amax()
        .max((a.translation - b.translation).amax())
}

/// Mechanical energy ½ q̇ᵀ M(q) q̇ − Σ m_i g·c_i(q).
fn energy(model: &Model, ws: &mut Workspace, q: &DVector<f64>, qd: &DVector<f64>) -> f64 {
    let kinetic = 0.5 * qd.dot(&(mass_matrix(model, ws, q).unwrap() * qd));
    forward_kinematics(model, ws, q).unwrap();
    let g = model.gravity();
    let potential: f64 = (0..model.nv())
        .map(|i| {
            let inertia = model.body_inertia(i);
            let c = ws.body_placement(i).transform_point(&inertia.com());
            -inertia.mass * g.dot(&c)
        })
        .sum();
    kinetic + potential
}

const Q0: [f64; 7] = [0.3, 0.5, -0.2, 0.8, 0.1, 0.4, 0.0];

// ---------------------------------------------------------------------------------------
// 1. Kinematics
// ---------------------------------------------------------------------------------------

/// The rigid-body frames rapier computes from its joint coordinates are the model's body
/// frames: at random q (including large angles, every joint at once) each rapier body pose
/// equals sea-dynamics' forward kinematics of the same body to 1e-9, and q reads back
/// unchanged. This checks the joint frames (parent frame `joint_placement(i) ∘ R_a`, child
/// frame `R_a`), the axis direction and sign, the link-to-body mapping and the
/// nalgebra/glam conversions in one go — any of them wrong moves some body by far more than
/// 1e-9.
#[test]
fn forward_kinematics_matches_sea_dynamics() {
    let model = xarm();
    let sea = resolve(&model, XARM_SEA);
    let mut links = RapierLinks::new(model.clone(), &sea).unwrap();
    let mut ws = Workspace::new(&model);
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let n = model.nv();
    // q = 0 straight after construction
    forward_kinematics(&model, &mut ws, &DVector::zeros(n)).unwrap();
    for i in 0..n {
        let e = placement_error(&links.body_placement(i), ws.body_placement(i));
        assert!(e < 1e-9, "q = 0, body {i}: {e:e}");
    }
    let mut worst: f64 = 0.0;
    for _ in 0..50 {
        let q = DVector::from_fn(n, |_, _| rng.uniform(-3.0, 3.0));
        let qd = DVector::from_fn(n, |_, _| rng.uniform(-1.0, 1.0));
        links.set_state(&q, &qd).unwrap();
        assert!((links.position() - &q).amax() < 1e-12);
        assert!((links.velocity() - &qd).amax() < 1e-12);
        forward_kinematics(&model, &mut ws, &q).unwrap();
        for i in 0..n {
            let e = placement_error(&links.body_placement(i), ws.body_placement(i));
            worst = worst.max(e);
            assert!(e < 1e-9, "body {i} at q = {q}: {e:e}");
        }
    }
    println!("worst FK deviation over 50 random q: {worst:.2e}");
}

// ---------------------------------------------------------------------------------------
// 2. Dynamics without contact: the two backends agree
// ---------------------------------------------------------------------------------------

/// Open-loop motor torque: the gravity torque at q0 (so the arm swings about q0 instead of
/// collapsing) plus a sinusoid per joint, scaled to the joint's inertia.
fn swing_torque(t: f64, bias: &DVector<f64>) -> DVector<f64> {
    let amp = [4.0, 4.0, 2.0, 2.0, 0.5, 0.5, 0.2];
    DVector::from_fn(7, |i, _| {
        let f = 0.7 + 0.3 * i as f64;
        bias[i] + amp[i] * (2.0 * std::f64::consts::PI * f * t + i as f64).sin()
    })
}

/// Max |q_reduced − q_rapier| over a 1 s swing of the xArm7 at step `dt`, and the largest
/// excursion from q0.
fn swing(actuation: Actuation, dt: f64) -> (f64, f64) {
    let model = xarm();
    let sea = resolve(&model, XARM_SEA);
    let q0 = DVector::from_row_slice(&Q0);
    let zero = DVector::zeros(7);
    let mut ws = Workspace::new(&model);
    let bias = gravity(&model, &mut ws, &q0).unwrap().clone();
    let preload = match actuation {
        Actuation::Sea => bias.clone(),
        Actuation::IdealTorque => zero.clone(),
    };
    let reduced = ReducedLinks::new(model.clone(), &sea).unwrap();
    let rapier = RapierLinks::new(model.clone(), &sea).unwrap();
    let mut a = SeaPlant::new(sea.clone(), reduced, actuation).unwrap();
    // the reduced backend with rapier's scheme: the comparison is of the link side
    a.set_integrator(Integrator::SplitEuler).unwrap();
    let mut b = SeaPlant::new(sea, rapier, actuation).unwrap();
    a.set_state(&q0, &zero, &preload).unwrap();
    b.set_state(&q0, &zero, &preload).unwrap();
    let (mut worst, mut excursion): (f64, f64) = (0.0, 0.0);
    let steps = (1.0 / dt).round() as usize;
    for k in 0..steps {
        let tau = swing_torque(k as f64 * dt, &bias);
        a.step(&tau, None, dt).unwrap();
        b.step(&tau, None, dt).unwrap();
        worst = worst.max((a.links().position() - b.links().position()).amax());
        excursion = excursion.max((a.links().position() - &q0).amax());
    }
    (worst, excursion)
}

/// With no contact both backends integrate the same ODE, so their difference is pure
/// discretisation error. The reduced backend runs rapier's scheme here
/// ([`Integrator::SplitEuler`]; its default implicit midpoint rule is second order, so the
/// difference would be rapier's own error). Both are first order and semi-implicit with
/// different splittings (ReducedLinks: one solve with C q̇ + g at the start of the step; rapier: semi-implicit
/// Coriolis/gyroscopic terms in its augmented mass matrix, the SEA coupling as the
/// multibody's implicit joint spring and damping), so the difference must be O(h): at
/// dt = 1e-4 the measured max |Δq| over the 1 s swing (excursions ≈ 1.4 rad) is 1.5e-4 rad
/// (4.3e-4 when the coupling was a joint motor solved by Gauss–Seidel), asserted below
/// 6e-4, and halving dt must halve it (measured ratio 0.50). A modelling error (a wrong
/// inertia, axis, damping or motor target) would not shrink with dt.
#[test]
fn sea_swing_agrees_with_reduced() {
    let (d1, excursion) = swing(Actuation::Sea, 1e-4);
    let (d2, _) = swing(Actuation::Sea, 5e-5);
    println!(
        "SEA swing: max|Δq| = {d1:.3e} rad at dt = 1e-4, {d2:.3e} at 5e-5 (ratio {:.3}), excursion {excursion:.2} rad",
        d2 / d1
    );
    assert!(excursion > 0.5, "the arm must actually swing: {excursion}");
    assert!(d1 < 6e-4, "max |Δq| = {d1:e}");
    assert!(
        (0.4..0.6).contains(&(d2 / d1)),
        "not first order: {d1:e} → {d2:e}"
    );
}

/// The same for the ideal torque source (τ_j ≡ τ_m applied as generalized forces, no
/// motor): measured max |Δq| = 1.6e-3 rad at dt = 1e-4 over excursions of ≈ 2.3 rad (larger
/// than with the SEA, whose spring-damper filters the torque and whose implicit damping is
/// shared by both schemes), asserted below 2.5e-3, and again halving with dt.
#[test]
fn ideal_torque_swing_agrees_with_reduced() {
    let (d1, excursion) = swing(Actuation::IdealTorque, 1e-4);
    let (d2, _) = swing(Actuation::IdealTorque, 5e-5);
    println!(
        "ideal-torque swing: max|Δq| = {d1:.3e} rad at dt = 1e-4, {d2:.3e} at 5e-5 (ratio {:.3}), excursion {excursion:.2} rad",
        d2 / d1
    );
    assert!(excursion > 0.5, "the arm must actually swing: {excursion}");
    assert!(d1 < 2.5e-3, "max |Δq| = {d1:e}");
    assert!(
        (0.4..0.6).contains(&(d2 / d1)),
        "not first order: {d1:e} → {d2:e}"
    );
}

// ---------------------------------------------------------------------------------------
// 3. Energy of the passive arm
// ---------------------------------------------------------------------------------------

/// Max |E(t) − E(0)| of the passive xArm7 released from rest at q0 over 2 s at step `dt`,
/// and the largest kinetic energy reached.
fn energy_drift<L: LinkBackend>(links: &mut L, model: &Model, dt: f64) -> (f64, f64) {
    let q0 = DVector::from_row_slice(&Q0);
    let zero = DVector::zeros(7);
    links.set_state(&q0, &zero).unwrap();
    let mut ws = Workspace::new(model);
    let e0 = energy(model, &mut ws, &q0, &zero);
    let (mut drift, mut kinetic): (f64, f64) = (0.0, 0.0);
    for _ in 0..(2.0 / dt).round() as usize {
        links.step(JointDrive::Torque(&zero), &zero, dt).unwrap();
        let (q, qd) = (links.position().clone(), links.velocity().clone());
        let e = energy(model, &mut ws, &q, &qd);
        drift = drift.max((e - e0).abs());
        let m = mass_matrix(model, &mut ws, &q).unwrap();
        kinetic = kinetic.max(0.5 * qd.dot(&(m * &qd)));
    }
    (drift, kinetic)
}

/// Without any damping, motor or contact the arm is conservative, so E = ½ q̇ᵀ M q̇ +
/// potential (computed independently with sea-dynamics from the backend's q, q̇) may only
/// change by the integrator's error. Both backends are first order (semi-implicit Euler with
/// explicit, resp. semi-implicit, Coriolis terms: not exactly symplectic for a
/// configuration-dependent M), so the error is O(h) and must shrink with the step.
/// Measured over 2 s from q0 (the arm falls through ≈ 35 J of peak kinetic energy), max
/// |E − E0|: ReducedLinks 0.50 J at dt = 1e-4 and 0.24 J at 5e-5 (energy creeps up);
/// rapier 0.98 J and 0.30 J (energy creeps down). Asserted: below 4 % of the peak kinetic
/// energy at dt = 1e-4, and at most 0.6 times that at dt = 5e-5, for both.
#[test]
fn passive_arm_keeps_its_energy() {
    let model = xarm();
    let sea = resolve(&model, XARM_PASSIVE);
    let mut results = Vec::new();
    for dt in [1e-4, 5e-5] {
        let mut rapier = RapierLinks::new(model.clone(), &sea).unwrap();
        let mut reduced = ReducedLinks::new(model.clone(), &sea).unwrap();
        let r = energy_drift(&mut rapier, &model, dt);
        let d = energy_drift(&mut reduced, &model, dt);
        println!(
            "passive xArm7, 2 s at dt = {dt:e}: max |ΔE| rapier {:.3} J (peak kinetic {:.2} J), \
             reduced {:.3} J (peak kinetic {:.2} J)",
            r.0, r.1, d.0, d.1
        );
        results.push((r, d));
    }
    let [(rapier, reduced), (rapier_half, reduced_half)] = results[..] else {
        unreachable!()
    };
    for (name, (drift, kinetic), (drift_half, _)) in [
        ("rapier", rapier, rapier_half),
        ("reduced", reduced, reduced_half),
    ] {
        assert!(kinetic > 1.0, "{name}: the arm must fall");
        assert!(drift < 0.04 * kinetic, "{name}: {drift} J of {kinetic} J");
        assert!(
            drift_half < 0.6 * drift,
            "{name}: {drift} J → {drift_half} J at dt/2"
        );
    }
}

// ---------------------------------------------------------------------------------------
// 4. Contacts
// ---------------------------------------------------------------------------------------

/// The rod of [`ROD`] above a floor half-space at z = 0.2, at rest at q = 0.
fn rod_over_floor() -> RapierLinks {
    let floor = Obstacle::Plane {
        name: "floor".into(),
        normal: Vector3::z(),
        offset: 0.2,
    };
    one_joint_among(ROD, floor)
}

/// The one-joint robot `urdf` (with the [`ONE_JOINT`] SEA spec) among `obstacle`, default
/// options, at rest at q = 0.
fn one_joint_among(urdf: &str, obstacle: Obstacle) -> RapierLinks {
    let model = Arc::new(Model::from_urdf_str(urdf).unwrap());
    let sea = resolve(&model, ONE_JOINT);
    RapierLinks::with_obstacles(model, &sea, &[obstacle], RapierOptions::default(), &[]).unwrap()
}

/// The slider falls 5 cm onto the table and comes to rest on it. Once at rest the only
/// vertical forces on it are gravity and the contact (a prismatic joint along z carries no
/// vertical load), so static equilibrium demands a contact force of (0, 0, m g) on the
/// link; it must be reported for the pair (slider, table), with the slider's bottom face at
/// the table top (q ≈ −0.05) up to a penetration within the bound. Before the impact no
/// contact may be reported.
#[test]
fn slider_rests_on_table_with_its_weight() {
    let model = Arc::new(Model::from_urdf_str(&slider()).unwrap());
    let sea = resolve(&model, ONE_JOINT);
    let mut links = RapierLinks::with_obstacles(
        model.clone(),
        &sea,
        &[table()],
        RapierOptions::default(),
        &[],
    )
    .unwrap();
    assert!(links.skipped_meshes().is_empty());
    let zero = DVector::zeros(1);
    let dt = 1e-4;
    let mut max_depth: f64 = 0.0;
    let mut first_contact = None;
    for k in 0..10_000 {
        links.step(JointDrive::Torque(&zero), &zero, dt).unwrap();
        if let Some(c) = links.contacts().first() {
            first_contact.get_or_insert(k);
            max_depth = max_depth.max(c.depth);
        }
    }
    // free fall over 5 cm takes √(2·0.05/g) ≈ 0.101 s
    let first = first_contact.expect("the slider must hit the table") as f64 * dt;
    assert!(
        (0.095..0.105).contains(&first),
        "first contact at {first} s"
    );
    let contacts = links.contacts();
    assert_eq!(contacts.len(), 1, "{contacts:?}");
    let c = &contacts[0];
    assert_eq!((c.link.as_str(), c.obstacle.as_str()), ("slider", "table"));
    let weight = 2.0 * 9.81;
    println!(
        "slider at rest: q = {:.5} m, contact force {:?} N (weight {weight} N), depth {:.2e} m (max {max_depth:.2e} m)",
        links.position()[0],
        c.force.as_slice(),
        c.depth
    );
    assert!(
        (c.force.z - weight).abs() < 0.03 * weight,
        "force {:?}",
        c.force
    );
    assert!(c.force.xy().norm() < 0.01 * weight, "force {:?}", c.force);
    assert!(max_depth < RapierOptions::default().penetration_bound);
    assert!(
        (links.position()[0] + 0.05).abs() < 0.005,
        "q = {}",
        links.position()[0]
    );
    assert!(links.velocity()[0].abs() < 1e-3);
}

/// The rod swings down onto a floor half-space at z = 0.2 and rests with the lowest point
/// of its end face on the floor: 0.5 − 0.6 sin q − 0.02 cos q = 0.2, q = 0.4900 rad. A
/// cylinder mapped with the wrong axis (rapier's are along y, URDF's along z) would stop
/// elsewhere or not at all; the contact is reported for (rod, floor).
#[test]
fn rod_rests_on_floor_plane() {
    let mut links = rod_over_floor();
    let zero = DVector::zeros(1);
    let mut max_depth: f64 = 0.0;
    for _ in 0..15_000 {
        links.step(JointDrive::Torque(&zero), &zero, 1e-4).unwrap();
        if let Some(c) = links.contacts().first() {
            max_depth = max_depth.max(c.depth);
        }
    }
    let expected = rod_angle_with_tip_at(0.2);
    let q = links.position()[0];
    let c = links.contacts().first().expect("resting on the floor");
    println!(
        "rod at rest: q = {q:.5} rad (geometric {expected:.5}), force {:?} N, max depth {max_depth:.2e} m",
        c.force.as_slice()
    );
    assert_eq!((c.link.as_str(), c.obstacle.as_str()), ("rod", "floor"));
    // a penetration δ at the tip turns the rod by about δ / 0.6
    assert!((q - expected).abs() < 0.01, "q = {q}, expected {expected}");
    assert!(links.velocity()[0].abs() < 1e-2);
    assert!(c.force.z > 0.0);
    assert!(max_depth < RapierOptions::default().penetration_bound);
}

/// An obstacle placed through the body at the start is a penetration far beyond the bound
/// (5 cm against 2 cm): the first step must fail with `SimError::Penetration` naming the
/// body and the obstacle, at t = 1e-4.
#[test]
fn deep_penetration_is_an_error_naming_the_body() {
    let mut links = one_joint_among(&slider(), wall_through_slider());
    assert_first_step_fails_with_penetration(&mut links);
}

/// The 1-DOF rig (disc of radius 0.5 m turning about the vertical z axis) started with a box
/// pressed 3 mm radially into its rim. The contact normal is radial, so no joint motion can
/// resolve it: the joint bearing carries it. Before the contact conditioning rapier divided by
/// the vanishing J M⁻¹ Jᵀ of that contact (≈ 10¹⁹ N, the disc turned by 10³ rad in the first
/// step). Now the disc, driven by a constant torque through its SEA, must turn exactly as
/// without the box (the dropped contact exerts nothing; measured |Δq| = 0 while it turns by
/// 2.1e-3 rad in 0.2 s), with the contact still reported, at its 3 mm depth (to 20 µm: the
/// depth rapier computes varies by ≈ 1 µm as the disc turns) and zero force.
#[test]
fn contact_no_joint_can_resolve_is_carried_by_the_bearing() {
    let model = Arc::new(Model::from_urdf_file(robots().join("sea_1dof/sea_1dof.urdf")).unwrap());
    let toml = std::fs::read_to_string(robots().join("sea_1dof/sea_damped.toml")).unwrap();
    let sea = resolve(&model, &toml);
    let rim_box = axis_aligned_box("box", [0.2, 0.2, 0.2], [0.5 + 0.1 - 0.003, 0.0, 0.0]);
    let with_box = RapierLinks::with_obstacles(
        model.clone(),
        &sea,
        &[rim_box],
        RapierOptions::default(),
        &[],
    )
    .unwrap();
    let free = RapierLinks::new(model.clone(), &sea).unwrap();
    let mut a = SeaPlant::new(sea.clone(), with_box, Actuation::Sea).unwrap();
    let mut b = SeaPlant::new(sea, free, Actuation::Sea).unwrap();
    let tau = DVector::from_element(1, 20.0);
    let mut worst: f64 = 0.0;
    for _ in 0..2_000 {
        a.step(&tau, None, 1e-4).unwrap();
        b.step(&tau, None, 1e-4).unwrap();
        worst = worst.max((a.links().position() - b.links().position()).amax());
        let c = a.links().contacts();
        assert_eq!(c.len(), 1, "the rim touches the box all along: {c:?}");
        assert_eq!(c[0].force, Vector3::zeros());
        assert!((c[0].depth - 0.003).abs() < 2e-5, "depth {}", c[0].depth);
    }
    println!(
        "rig with a box 3 mm in its rim: q = {:.4} rad after 0.2 s, |Δq| to the free rig {worst:.1e}",
        a.links().position()[0]
    );
    assert!(a.links().position()[0] > 1e-3, "the disc must turn");
    assert!(worst < 1e-12, "{worst:e}");
}

/// The rod of `rod_rests_on_floor_plane` released at rest 3 mm into the floor (its end face's
/// lowest point at z = 0.197). Rapier's contact spring for contacts with fixed bodies
/// (60 Hz, damping ratio 10: erp_inv_dt ≈ 18.8 /s at dt = 1e-4) pushes it out as a position
/// correction at most ≈ 0.06 m/s, whose pseudo-velocity rapier removes again, so the rod's
/// velocity stays ≈ 0. Measured over 0.5 s: depth 3 mm → 0.13 mm, |q̇| < 5e-4 rad/s, contact
/// force at most 5.0 N (the static load of the resting rod, m g / 2 ≈ 4.9 N). Asserted:
/// depth below 0.5 mm after 0.5 s, |q̇| < 0.3 rad/s, force below 10× the rod's weight.
#[test]
fn initial_penetration_is_resolved_gently() {
    let mut links = rod_over_floor();
    let q0 = rod_angle_with_tip_at(0.197);
    let zero = DVector::zeros(1);
    links
        .set_state(&DVector::from_element(1, q0), &zero)
        .unwrap();
    let weight = 9.81;
    let (mut fastest, mut strongest, mut depth_at_end): (f64, f64, f64) = (0.0, 0.0, 1.0);
    for k in 0..5_000 {
        links.step(JointDrive::Torque(&zero), &zero, 1e-4).unwrap();
        fastest = fastest.max(links.velocity()[0].abs());
        let c = links.contacts();
        if let Some(c) = c.first() {
            strongest = strongest.max(c.force.norm());
        }
        if k == 4_999 {
            depth_at_end = c.first().map_or(0.0, |c| c.depth);
        }
    }
    println!(
        "rod started 3 mm deep: fastest {fastest:.3} rad/s, strongest contact force {strongest:.2} N,          depth after 0.5 s {depth_at_end:.2e} m"
    );
    assert!(depth_at_end < 5e-4, "{depth_at_end}");
    assert!(fastest < 0.3, "{fastest}");
    assert!(strongest < 10.0 * weight, "{strongest}");
}

/// A penetration at a short lever is pushed out at a bounded joint speed: the rod of [`ROD`]
/// starts 3 mm into a narrow post under its hinged end (x ∈ [0.002, 0.012] m, a contact lever
/// of ≈ 7 mm/rad), gravity pressing it on. Without the clip of the conditioning, rapier's
/// penetration correction jerks the rod out at up to 73 rad/s (|Δq| / dt, measured with the
/// clip disabled); with it each contact point asks for at most 1 rad/s, and the few points of
/// the manifold together gave at most 2.1 rad/s (measured). Asserted: below 3 rad/s, finite
/// contact forces, no error.
#[test]
fn short_lever_penetration_is_pushed_out_at_bounded_joint_speed() {
    // top face at z = 0.483, 3 mm above the rod's underside (z = 0.48 at q = 0)
    let post = axis_aligned_box("post", [0.01, 0.2, 0.2], [0.007, 0.0, 0.383]);
    let mut links = one_joint_among(ROD, post);
    let zero = DVector::zeros(1);
    let dt = 1e-4;
    let (mut fastest, mut strongest): (f64, f64) = (0.0, 0.0);
    let mut q = 0.0;
    for _ in 0..5_000 {
        links.step(JointDrive::Torque(&zero), &zero, dt).unwrap();
        fastest = fastest.max((links.position()[0] - q).abs() / dt);
        q = links.position()[0];
        for c in links.contacts() {
            assert!(c.force.iter().all(|f| f.is_finite()), "{c:?}");
            strongest = strongest.max(c.force.norm());
        }
    }
    println!(
        "rod 3 mm into a post at its hinge: fastest |Δq|/dt {fastest:.3} rad/s, strongest force \
         {strongest:.1} N, q = {q:.4} rad, depth {:?}",
        links.contacts().first().map(|c| c.depth)
    );
    assert!(fastest < 3.0, "{fastest}");
}

/// A diverging run stops with the typed error naming the time and the joint: an external
/// torque of 10³⁰⁸ N·m makes the link velocity non-finite in the first step, so that step
/// must fail with `SimError::Diverged` for joint 'hinge' at t = 1e-4 (not return ∞ or NaN).
#[test]
fn non_finite_state_is_an_error_naming_time_and_joint() {
    let model = Arc::new(Model::from_urdf_str(ROD).unwrap());
    let sea = resolve(&model, ONE_JOINT);
    let mut links = RapierLinks::new(model.clone(), &sea).unwrap();
    let zero = DVector::zeros(1);
    let huge = DVector::from_element(1, 1e308);
    let mut result = Ok(());
    for _ in 0..3 {
        result = links
            .step(JointDrive::Torque(&huge), &zero, 1e-4)
            .map(|_| ());
        if result.is_err() {
            break;
        }
    }
    match result {
        Err(SimError::Diverged { time, joint, .. }) => {
            assert_eq!(joint, "hinge");
            assert!((time - 1e-4).abs() < 1e-12, "t = {time}");
        }
        other => panic!("expected a divergence error, got {other:?}"),
    }
}

// ---------------------------------------------------------------------------------------
// 5. Configuration errors
// ---------------------------------------------------------------------------------------

/// The SEA coupling is one motor per joint, so coupled springs cannot be represented: a
/// K_j with off-diagonal entries is refused at construction with `InvalidConfig` naming the
/// stiffness (and the coupled joints); a coupled D_j handed to `step` is refused there.
#[test]
fn coupled_stiffness_is_refused() {
    let model = xarm();
    let spec = format!(
        "{XARM_SEA}
[matrices]
joints = [\"joint1\", \"joint2\", \"joint3\", \"joint4\", \"joint5\", \"joint6\", \"joint7\"]
stiffness = [[1500.0, -50.0, 0, 0, 0, 0, 0],
             [-50.0, 1500.0, 0, 0, 0, 0, 0],
             [0, 0, 1500.0, 0, 0, 0, 0],
             [0, 0, 0, 1500.0, 0, 0, 0],
             [0, 0, 0, 0, 1500.0, 0, 0],
             [0, 0, 0, 0, 0, 1500.0, 0],
             [0, 0, 0, 0, 0, 0, 1500.0]]
"
    );
    let sea = resolve(&model, &spec);
    match RapierLinks::new(model.clone(), &sea) {
        Err(SimError::InvalidConfig { field, reason }) => {
            assert!(field.contains("stiffness"), "{field}");
            assert!(
                reason.contains("joint1") && reason.contains("joint2"),
                "{reason}"
            );
        }
        other => panic!("expected InvalidConfig, got {other:?}"),
    }

    let sea = resolve(&model, XARM_SEA);
    let mut links = RapierLinks::new(model.clone(), &sea).unwrap();
    let coupled = resolve(
        &model,
        &format!(
            "{XARM_SEA}
[matrices]
joints = [\"joint1\", \"joint2\", \"joint3\", \"joint4\", \"joint5\", \"joint6\", \"joint7\"]
damping = [[8.0, 0, 0, 0, 0, 0, 0],
           [0, 8.0, 0, 0, 0, 0, 0],
           [0, 0, 8.0, 0, 0, 0, 0],
           [0, 0, 0, 8.0, 1.0, 0, 0],
           [0, 0, 0, 1.0, 8.0, 0, 0],
           [0, 0, 0, 0, 0, 8.0, 0],
           [0, 0, 0, 0, 0, 0, 8.0]]
"
        ),
    );
    let zero = DVector::zeros(7);
    let drive = JointDrive::Spring {
        sea: &coupled,
        motor_position: &zero,
        motor_velocity: &zero,
    };
    match links.step(drive, &zero, 1e-4) {
        Err(SimError::InvalidConfig { field, .. }) => assert!(field.contains("damping"), "{field}"),
        other => panic!("expected InvalidConfig, got {:?}", other.cloned()),
    }
}

// ---------------------------------------------------------------------------------------
// End stops, meshes, cost
// ---------------------------------------------------------------------------------------

/// The 1-DOF rig of Table I (sea_1dof.urdf, standard SEA, end stop at q = 0 with
/// 10000 N·m/rad and 10 N·m·s/rad) driven into its stop by a constant motor torque, the
/// reduced backend with rapier's scheme ([`Integrator::SplitEuler`]). Both backends fold the stop into the implicit step the same way (stiffness K + k_s towards
/// the weighted target, here as rapier's implicit joint spring), and with one axis-aligned
/// joint there is no Coriolis term to discretise differently, so the trajectories must agree
/// to rounding level, contact phase included (measured max |Δq| 5e-14 rad, asserted below
/// 1e-9).
#[test]
fn end_stop_matches_reduced() {
    let model = Arc::new(Model::from_urdf_file(robots().join("sea_1dof/sea_1dof.urdf")).unwrap());
    let toml = std::fs::read_to_string(robots().join("sea_1dof/sea_standard.toml")).unwrap();
    let sea = resolve(&model, &toml);
    let stop = sea.end_stops()[0].expect("the rig has an end stop");
    for actuation in [Actuation::Sea, Actuation::IdealTorque] {
        let reduced = ReducedLinks::new(model.clone(), &sea).unwrap();
        let rapier = RapierLinks::new(model.clone(), &sea).unwrap();
        let mut a = SeaPlant::new(sea.clone(), reduced, actuation).unwrap();
        a.set_integrator(Integrator::SplitEuler).unwrap();
        let mut b = SeaPlant::new(sea.clone(), rapier, actuation).unwrap();
        let start = DVector::from_element(1, -0.2);
        let zero = DVector::zeros(1);
        a.set_state(&start, &zero, &zero).unwrap();
        b.set_state(&start, &zero, &zero).unwrap();
        let tau = DVector::from_element(1, 20.0);
        let (mut worst, mut deepest): (f64, f64) = (0.0, 0.0);
        for _ in 0..10_000 {
            a.step(&tau, None, 1e-4).unwrap();
            b.step(&tau, None, 1e-4).unwrap();
            worst = worst.max((a.links().position() - b.links().position()).amax());
            deepest = deepest.max(b.links().position()[0] - stop.upper);
        }
        println!("end stop ({actuation:?}): max|Δq| = {worst:.2e} rad, deepest {deepest:.2e} rad");
        assert!(deepest > 1e-4, "the stop must be hit: {deepest}");
        assert!(worst < 1e-9, "{actuation:?}: {worst:e}");
    }
}

/// The xArm7 ships without its mesh files and has no search path: every collision mesh is
/// reported as skipped, with its link and as not found, and no primitive is (the model has
/// meshes only): nothing is dropped silently.
#[test]
fn meshes_are_reported_as_skipped() {
    let model = xarm();
    let sea = resolve(&model, XARM_SEA);
    let links = RapierLinks::new(model.clone(), &sea).unwrap();
    let meshes: Vec<&str> = model
        .collisions()
        .iter()
        .filter(|c| matches!(c.geometry, sea_dynamics::Geometry::Mesh { .. }))
        .map(|c| c.link.as_str())
        .collect();
    let skipped: Vec<&str> = links
        .skipped_meshes()
        .iter()
        .map(|s| s.link.as_str())
        .collect();
    assert!(!meshes.is_empty());
    assert_eq!(skipped, meshes);
    assert!(skipped.contains(&"link7"));
    assert!(links
        .skipped_meshes()
        .iter()
        .all(|s| s.reason.contains("not found")));
}

/// Heap traffic of a rapier step of the xArm7 under the SEA drive (10 000 steps at
/// dt = 1e-4, after warm-up). Unlike the reduced backend (zero, `tests/plant.rs`), rapier
/// 0.36 allocates inside its multibody step (the per-step factorisation of the multibody
/// mass matrix, solver workspaces): 9 allocations per step measured on this arm, the same
/// every step. The bound is exactly that, so one allocation per step added by our glue
/// (or by a rapier upgrade, which then has to be looked at) fails it.
#[test]
fn rapier_step_allocations_stay_rapiers_own() {
    let model = xarm();
    let sea = resolve(&model, XARM_SEA);
    let rapier = RapierLinks::new(model.clone(), &sea).unwrap();
    let mut plant = SeaPlant::new(sea, rapier, Actuation::Sea).unwrap();
    let mut ws = Workspace::new(&model);
    let q0 = DVector::from_row_slice(&Q0);
    let bias = gravity(&model, &mut ws, &q0).unwrap().clone();
    plant.set_state(&q0, &DVector::zeros(7), &bias).unwrap();
    let taus: Vec<DVector<f64>> = (0..10_000)
        .map(|k| swing_torque(k as f64 * 1e-4, &bias))
        .collect();
    for tau in taus.iter().take(100) {
        plant.step(tau, None, 1e-4).unwrap();
    }
    let allocations = allocations_in(|| {
        for tau in &taus {
            plant.step(tau, None, 1e-4).unwrap();
        }
    });
    let per_step = allocations as f64 / taus.len() as f64;
    assert!(
        per_step <= 9.0,
        "{per_step} heap allocations per rapier step"
    );
}

/// The scenario runner boxes backends as `Box<dyn LinkBackend + Send>`.
#[test]
fn rapier_links_are_send() {
    fn send<T: Send + 'static>() {}
    send::<RapierLinks>();
}

/// `urdf_joint_damping` adds the URDF `<dynamics damping>` (10, 10, 5, 5, 5, 2, 2 N·m·s/rad
/// for the xArm7) to D_l: the passive arm falling on rapier with D_l = 0 and the option on
/// must move as ReducedLinks with D_l set to those values in the SEA spec (same ODE, so
/// agreement at the discretisation level seen in the swing tests; measured 1.8e-5 rad over
/// 0.5 s), and differently from rapier without the option.
#[test]
fn urdf_joint_damping_is_link_damping() {
    let model = xarm();
    let mut spec = String::from(XARM_PASSIVE);
    for j in model.joints() {
        spec += &format!("[joints.{}]\nlink_damping = {:?}\n", j.name, j.damping);
    }
    let damped = resolve(&model, &spec);
    let passive = resolve(&model, XARM_PASSIVE);
    let mut reduced = ReducedLinks::new(model.clone(), &damped).unwrap();
    let options = RapierOptions {
        urdf_joint_damping: true,
        ..Default::default()
    };
    let mut rapier =
        RapierLinks::with_obstacles(model.clone(), &passive, &[], options, &[]).unwrap();
    let mut undamped = RapierLinks::new(model.clone(), &passive).unwrap();
    let q0 = DVector::from_row_slice(&Q0);
    let zero = DVector::zeros(7);
    for links in [
        &mut reduced as &mut dyn LinkBackend,
        &mut rapier,
        &mut undamped,
    ] {
        links.set_state(&q0, &zero).unwrap();
        for _ in 0..5_000 {
            links.step(JointDrive::Torque(&zero), &zero, 1e-4).unwrap();
        }
    }
    let with = (reduced.position() - rapier.position()).amax();
    let without = (reduced.position() - undamped.position()).amax();
    println!("URDF damping: |Δq| {with:.2e} rad with the option, {without:.2e} without");
    assert!(with < 1e-4, "{with:e}");
    assert!(without > 1e-2, "{without:e}");
}

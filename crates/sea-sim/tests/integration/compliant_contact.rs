//! Compliant contacts of the reduced-coordinate backend ([`ReducedLinks::with_obstacles`],
//! `sea_sim::ContactLaw`) against statics, Coulomb's law and the rapier backend:
//! resting forces and spring depths, moment balance through the contact Jacobian, stiction
//! and sliding, no effect when apart, no allocation per step, and the errors.

use crate::common;
use nalgebra::{DVector, Vector3};
use sea_dynamics::Model;
use sea_sim::{
    Actuation, ContactLaw, JointDrive, LinkBackend, Obstacle, RapierLinks, RapierOptions,
    ReducedLinks, SeaPlant, SimError,
};
use sea_test_support::allocations_in;
use std::sync::Arc;

use crate::common::{
    assert_first_step_fails_with_penetration, axis_aligned_box, resolve, rod_angle_with_tip_at,
    slider, table, wall_through_slider, ONE_JOINT, ROD,
};

const G: f64 = 9.81;

/// The one-joint robot `urdf` ([`ONE_JOINT`] spec) among `obstacles` under `law`.
fn reduced_among(urdf: &str, obstacles: &[Obstacle], law: ContactLaw) -> ReducedLinks {
    let model = Arc::new(Model::from_urdf_str(urdf).unwrap());
    let sea = resolve(&model, ONE_JOINT);
    ReducedLinks::with_obstacles(model, &sea, obstacles, law, &[]).unwrap()
}

fn floor(height: f64) -> Obstacle {
    Obstacle::Plane {
        name: "floor".into(),
        normal: Vector3::z(),
        offset: height,
    }
}

/// `steps` passive steps (zero joint torque, `external` extra torque) of length 1e-4 s.
fn run_passive(links: &mut impl LinkBackend, external: &DVector<f64>, steps: usize) {
    let zero = DVector::zeros(links.dof());
    for _ in 0..steps {
        links
            .step(JointDrive::Torque(&zero), external, 1e-4)
            .unwrap();
    }
}

/// The 2 kg slider falls 5 cm onto the table and rests on its bottom face. Statics: a
/// prismatic joint along z carries no vertical load, so the contact carries the weight,
/// (0, 0, m g), reported for (slider, table). parry's box-on-box face manifold has the four
/// corners of the face, each a spring k, so the face sinks by m g / (4 k) = 4.905 µm and the
/// joint rests at q = −0.05 − m g / (4 k). Both to 1e-6 relative (the damper has settled
/// after 1.5 s: the contact mode's decay time is 2m / (4c) = 1 ms).
#[test]
fn slider_rests_on_its_four_corner_springs() {
    let law = ContactLaw::default();
    let mut links = reduced_among(&slider(), &[table()], law.clone());
    assert!(links.contacts().is_empty());
    run_passive(&mut links, &DVector::zeros(1), 15_000);
    let weight = 2.0 * G;
    let sink = weight / (4.0 * law.stiffness);
    let c = match links.contacts() {
        [c] => c.clone(),
        other => panic!("one contact expected, got {other:?}"),
    };
    println!(
        "slider: q = {:.9} m, force {:?} N, depth {:.4e} m (expected {sink:.4e})",
        links.position()[0],
        c.force.as_slice(),
        c.depth
    );
    assert_eq!((c.link.as_str(), c.obstacle.as_str()), ("slider", "table"));
    assert!((c.force.z - weight).abs() < 1e-6 * weight, "{:?}", c.force);
    assert!(c.force.xy().norm() < 1e-9, "{:?}", c.force);
    assert!((c.depth - sink).abs() < 1e-6 * sink, "depth {}", c.depth);
    assert!((links.position()[0] + 0.05 + sink).abs() < 1e-9);
}

/// The rod swings down onto a frictionless floor at z = 0.2 and rests on the lowest point
/// of its end face. Moment balance about the hinge (y axis): the weight's moment
/// m g · 0.3 cos q equals f_z · x_c, with x_c = 0.6 cos q − 0.02 sin q the contact point's
/// horizontal lever; this checks the contact Jacobian. The angle is the geometric one
/// (0.5 − 0.6 sin q − 0.02 cos q = 0.2) plus the spring's sink f_z / k over the lever, to
/// 1e-4 rad; the rapier backend (rigid contact) must rest at the same angle to 1e-3 rad.
#[test]
fn rod_rests_by_moment_balance_and_where_rapier_rests() {
    let law = ContactLaw {
        friction: 0.0,
        ..ContactLaw::default()
    };
    let mut links = reduced_among(ROD, &[floor(0.2)], law);
    run_passive(&mut links, &DVector::zeros(1), 15_000);
    let q = links.position()[0];
    let c = links
        .contacts()
        .first()
        .expect("resting on the floor")
        .clone();
    let lever = 0.6 * q.cos() - 0.02 * q.sin();
    let moment = 1.0 * G * 0.3 * q.cos();
    let geometric = rod_angle_with_tip_at(0.2);
    println!(
        "rod: q = {q:.6} rad (geometric {geometric:.6}), force {:?} N, f_z·lever {:.6} vs m g·0.3 cos q {moment:.6}",
        c.force.as_slice(),
        c.force.z * lever
    );
    assert_eq!((c.link.as_str(), c.obstacle.as_str()), ("rod", "floor"));
    assert!(
        (c.force.z * lever - moment).abs() < 1e-6 * moment,
        "moment balance"
    );
    assert!(c.force.xy().norm() < 1e-9 * c.force.z, "frictionless");
    assert!((q - geometric).abs() < 1e-4, "q = {q}");
    assert!(links.velocity()[0].abs() < 1e-6);

    let model = Arc::new(Model::from_urdf_str(ROD).unwrap());
    let sea = resolve(&model, ONE_JOINT);
    let mut rapier =
        RapierLinks::with_obstacles(model, &sea, &[floor(0.2)], RapierOptions::default(), &[])
            .unwrap();
    run_passive(&mut rapier, &DVector::zeros(1), 15_000);
    println!("rapier rests at q = {:.6} rad", rapier.position()[0]);
    assert!((rapier.position()[0] - q).abs() < 1e-3);
}

/// A 2 kg box on the table, free to slide along x (joint "slide") and z (joint "lift"), under
/// a horizontal push F on the slide joint. Coulomb: total friction μ m g = 4.905 N (μ = 0.25
/// over the four corners). F = 0.5 μ m g: stiction, the box creeps at less than the
/// stiction speed v_s (ContactLaw::stiction_speed). F = 2 μ m g: it slides with
/// ẍ = (F − μ m g) / m = μ g, to 1 %, measured over 0.2 s of sliding.
#[test]
fn box_sticks_inside_the_friction_cone_and_slides_outside() {
    let law = ContactLaw {
        friction: 0.25,
        ..ContactLaw::default()
    };
    let coulomb = law.friction * 2.0 * G;
    for (push, slides) in [(0.5 * coulomb, false), (2.0 * coulomb, true)] {
        let mut links = reduced_among(SLIDING_BOX, &[table()], law.clone());
        // settle on the table (drop from 5 cm)
        run_passive(&mut links, &DVector::zeros(2), 10_000);
        let push = DVector::from_column_slice(&[push, 0.0]);
        run_passive(&mut links, &push, 1_000);
        let v0 = links.velocity()[0];
        run_passive(&mut links, &push, 2_000);
        let v1 = links.velocity()[0];
        let acceleration = (v1 - v0) / 0.2;
        println!(
            "push {:.3} N: ẋ {v0:.3e} → {v1:.3e} m/s, ẍ = {acceleration:.4} m/s²",
            push[0]
        );
        if slides {
            let expected = law.friction * G;
            assert!(
                (acceleration - expected).abs() < 0.01 * expected,
                "ẍ = {acceleration}, Coulomb {expected}"
            );
        } else {
            let creep = 0.5 * law.stiction_speed;
            assert!((v1 - creep).abs() < 1e-3 * creep, "creeps at {v1} m/s");
        }
    }
}

/// A 2 kg box (0.2 × 0.2 × 0.1 m) on a prismatic x joint and a prismatic z joint, 5 cm above
/// the table at q = 0.
const SLIDING_BOX: &str = r#"<?xml version="1.0"?>
<robot name="sliding_box">
  <link name="base"/>
  <link name="carriage">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1e-6"/>
      <inertia ixx="1e-9" ixy="0" ixz="0" iyy="1e-9" iyz="0" izz="1e-9"/>
    </inertial>
  </link>
  <link name="box">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.00833" ixy="0" ixz="0" iyy="0.00833" iyz="0" izz="0.01333"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.2 0.2 0.1"/></geometry>
    </collision>
  </link>
  <joint name="slide" type="prismatic">
    <parent link="base"/>
    <child link="carriage"/>
    <origin xyz="0 0 0.5" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="100" velocity="10"/>
  </joint>
  <joint name="lift" type="prismatic">
    <parent link="carriage"/>
    <child link="box"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="100" velocity="10"/>
  </joint>
</robot>
"#;

/// Coefficient of restitution of the slider dropped 5 cm onto the table under `law`, at
/// step `h`: −(velocity leaving the contact) / (velocity on reaching it).
fn restitution(law: &ContactLaw, h: f64) -> f64 {
    let mut links = reduced_among(&slider(), &[table()], law.clone());
    let zero = DVector::zeros(1);
    let mut arrival = None;
    for _ in 0..(0.3 / h) as usize {
        let v = links.velocity()[0];
        links.step(JointDrive::Torque(&zero), &zero, h).unwrap();
        match (arrival, links.contacts().is_empty()) {
            (None, false) => arrival = Some(v),
            (Some(v_in), true) => return -links.velocity()[0] / v_in,
            _ => {}
        }
    }
    panic!("the slider did not bounce off the table");
}

/// Energy: an undamped (c = 0), frictionless contact is a conservative spring, so the
/// slider must leave the table as fast as it arrived (e = 1) in the limit h → 0. The implicit
/// step dissipates to first order in h: measured e = 0.814, 0.895, 0.947 at h = 1e-4, 5e-5,
/// 2.5e-5 s (1 − e halving with h). Asserted: e < 1 (the contact never adds energy), and
/// 1 − e shrinks by a factor within [1.6, 2.4] per halving of h. (With the default damping
/// c = 10³ N·s/m, e = 0.21 at 1e-4 s.)
#[test]
fn undamped_contact_is_elastic_as_the_step_shrinks() {
    let law = ContactLaw {
        damping: 0.0,
        friction: 0.0,
        ..ContactLaw::default()
    };
    let e: Vec<f64> = [1e-4, 5e-5, 2.5e-5]
        .iter()
        .map(|&h| restitution(&law, h))
        .collect();
    println!("restitution at h = 1e-4, 5e-5, 2.5e-5 s: {e:?}");
    for pair in e.windows(2) {
        assert!(pair[0] < pair[1] && pair[1] < 1.0, "{e:?}");
        let ratio = (1.0 - pair[0]) / (1.0 - pair[1]);
        assert!((1.6..2.4).contains(&ratio), "first order: {ratio} ({e:?})");
    }
}

/// An obstacle that nothing touches changes nothing: the rod swinging above a floor 1 m
/// below its reach follows bit for bit the rod without obstacles.
#[test]
fn obstacles_out_of_reach_change_nothing() {
    let model = Arc::new(Model::from_urdf_str(ROD).unwrap());
    let sea = resolve(&model, ONE_JOINT);
    let mut free = ReducedLinks::new(model.clone(), &sea).unwrap();
    let mut apart =
        ReducedLinks::with_obstacles(model, &sea, &[floor(-1.0)], ContactLaw::default(), &[])
            .unwrap();
    run_passive(&mut free, &DVector::zeros(1), 5_000);
    run_passive(&mut apart, &DVector::zeros(1), 5_000);
    assert!(free.position()[0] > 1.0, "the rod swings down");
    assert_eq!(free.position(), apart.position());
    assert_eq!(free.velocity(), apart.velocity());
    assert!(apart.contacts().is_empty());
}

/// Contact steps allocate nothing after set-up (parry's own manifolds would, see
/// `contact_points` in contact/compliant.rs; ours keep the capacity reserved at set-up):
/// the slider dropping onto the table (box on box, its face) and resting there, and the
/// iiwa14 (cylinders and a sphere) falling from a bent pose onto a table, through its
/// impacts, until it rests on it (link_4's cylinder on the box top, in contact and not
/// bouncing at the end). One test: the allocation counter is shared by the test threads.
#[test]
fn contact_steps_do_not_allocate() {
    let mut links = reduced_among(&slider(), &[table()], ContactLaw::default());
    let zero = DVector::zeros(1);
    let allocations = allocations_in(|| {
        for _ in 0..12_000 {
            links.step(JointDrive::Torque(&zero), &zero, 1e-4).unwrap();
        }
    });
    assert_eq!(links.contacts().len(), 1, "resting on the table");
    assert_eq!(allocations, 0, "slider");
    assert!(allocations_in(|| drop(vec![0u8; 16])) > 0, "counter works");

    let dir = common::robots().join("iiwa14");
    let model = Arc::new(Model::from_urdf_file(dir.join("iiwa14.urdf")).unwrap());
    let toml = std::fs::read_to_string(dir.join("sea_damped.toml")).unwrap();
    let sea = resolve(&model, &toml);
    let q0 = DVector::from_row_slice(&[-0.89, -0.66, 0.44, -0.15, 0.93, -0.07, 0.45]);
    let table = axis_aligned_box("table", [4.0, 4.0, 1.0], [0.0, 0.0, 0.1075 - 0.5]);
    let links =
        ReducedLinks::with_obstacles(model.clone(), &sea, &[table], ContactLaw::default(), &[])
            .unwrap();
    let mut plant = SeaPlant::new(sea, links, Actuation::Sea).unwrap();
    plant
        .set_state(&q0, &DVector::zeros(7), &DVector::zeros(7))
        .unwrap();
    let zero = DVector::zeros(7);
    let allocations = allocations_in(|| {
        for _ in 0..24_000 {
            plant.step(&zero, None, 1e-4).unwrap();
        }
    });
    let contacts = plant.links().contacts();
    let speed = plant.links().velocity().norm();
    println!("iiwa14 at rest: {contacts:?}, |q̇| = {speed:.2e} rad/s, {allocations} allocations");
    assert!(!contacts.is_empty(), "lying on the table");
    assert!(speed < 0.01, "at rest, |q̇| = {speed}");
    assert_eq!(allocations, 0, "iiwa14");
}

/// The 1-DOF rig (a disc of radius 0.5 m turning about z) with a box pressed 3 mm radially
/// into its rim, driven by 20 N·m through its SEA. The normal is radial, so no joint can move
/// along it: its generalized force Jᵀf is zero up to rounding and the bearing carries it (the
/// rigid rapier backend needs a rule for this case, see `rapier_backend.rs`). Frictionless,
/// the disc must turn as without the box (to 1e-12 rad; measured 0) while the contact is
/// reported at its 3 mm depth with the spring's radial force (2 k d = 6 kN: the rim segment
/// clipped against the box face gives two points, symmetric about the radius). With μ = 0.5 the friction at the
/// rim, μ f_n · 0.5 m ≫ 20 N·m, holds the disc: it creeps at less than v_s / 0.5 m.
#[test]
fn contact_no_joint_can_move_along_loads_the_bearing_and_brakes_by_friction() {
    let model =
        Arc::new(Model::from_urdf_file(common::robots().join("sea_1dof/sea_1dof.urdf")).unwrap());
    let toml = std::fs::read_to_string(common::robots().join("sea_1dof/sea_damped.toml")).unwrap();
    let sea = resolve(&model, &toml);
    let rim_box = axis_aligned_box("box", [0.2, 0.2, 0.2], [0.5 + 0.1 - 0.003, 0.0, 0.0]);
    let tau = DVector::from_element(1, 20.0);
    let run = |friction: f64| {
        let law = ContactLaw {
            friction,
            ..ContactLaw::default()
        };
        let links = ReducedLinks::with_obstacles(
            model.clone(),
            &sea,
            std::slice::from_ref(&rim_box),
            law,
            &[],
        )
        .unwrap();
        let mut plant = SeaPlant::new(sea.clone(), links, Actuation::Sea).unwrap();
        for _ in 0..2_000 {
            plant.step(&tau, None, 1e-4).unwrap();
        }
        plant
    };
    let mut free = SeaPlant::new(
        sea.clone(),
        ReducedLinks::new(model.clone(), &sea).unwrap(),
        Actuation::Sea,
    )
    .unwrap();
    for _ in 0..2_000 {
        free.step(&tau, None, 1e-4).unwrap();
    }
    let frictionless = run(0.0);
    let q = frictionless.links().position()[0];
    let c = frictionless.links().contacts()[0].clone();
    println!(
        "frictionless: q = {q:.5} (free {:.5}), force {:?} N, depth {:.2e} m",
        free.links().position()[0],
        c.force.as_slice(),
        c.depth
    );
    assert!(q > 1e-3, "the disc must turn");
    let dq = (q - free.links().position()[0]).abs();
    println!("|Δq| to the free rig: {dq:.1e} rad");
    assert!(dq < 1e-12, "{dq:e}");
    assert!((c.depth - 0.003).abs() < 2e-5, "depth {}", c.depth);
    assert!(
        c.force.x < -0.003 * 1e6 * 0.5,
        "radial spring force {:?}",
        c.force
    );
    let braked = run(0.5);
    let speed = braked.links().velocity()[0].abs();
    println!("μ = 0.5: q̇ = {speed:.2e} rad/s");
    assert!(
        speed < ContactLaw::default().stiction_speed / 0.5,
        "q̇ = {speed}"
    );
}

/// A body started deeper than the bound (5 cm against 2 cm) fails the first step with
/// `SimError::Penetration` naming the body, the obstacle and t = 1e-4; a negative stiffness
/// is refused naming the setting.
#[test]
fn errors_name_the_culprit() {
    let mut links = reduced_among(&slider(), &[wall_through_slider()], ContactLaw::default());
    assert_first_step_fails_with_penetration(&mut links);
    let model = Arc::new(Model::from_urdf_str(&slider()).unwrap());
    let sea = resolve(&model, ONE_JOINT);
    let law = ContactLaw {
        stiffness: -1.0,
        ..ContactLaw::default()
    };
    match ReducedLinks::with_obstacles(model, &sea, &[table()], law, &[]) {
        Err(SimError::InvalidConfig { field, .. }) => assert_eq!(field, "contact.stiffness"),
        other => panic!("expected an error, got {other:?}"),
    }
}

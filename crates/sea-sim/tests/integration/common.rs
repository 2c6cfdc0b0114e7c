//! Fixtures shared by the sea-sim integration tests: robot paths, SEA specs, and small
//! one-joint robots with obstacles (each test binary uses a part of them).

use nalgebra::{DVector, Vector3};
use sea_dynamics::{Model, Placement, SeaJoints, SeaSpec};
use sea_sim::{JointDrive, LinkBackend, Obstacle, SimError};
use std::path::PathBuf;

pub fn robots() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../robots")
}

/// `toml` resolved for the joints of `model` (panics with the spec's error).
pub fn resolve(model: &Model, toml: &str) -> SeaJoints {
    let names: Vec<&str> = model.joint_names().collect();
    SeaSpec::from_toml_str(toml)
        .and_then(|spec| spec.resolve(&names))
        .unwrap_or_else(|e| panic!("{e}\n{toml}"))
}

/// A 2 kg link `slider` (inertia of a 0.2 × 0.2 × 0.1 m box) on a vertical prismatic joint
/// at 0.5 m height; `collision` is the inside of its `<collision>` element (`<origin>` and
/// `<geometry>`).
pub fn slider_urdf(collision: &str) -> String {
    format!(
        r#"<?xml version="1.0"?>
<robot name="slider">
  <link name="base"/>
  <link name="slider">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.00833" ixy="0" ixz="0" iyy="0.00833" iyz="0" izz="0.01333"/>
    </inertial>
    <collision>
      {collision}
    </collision>
  </link>
  <joint name="lift" type="prismatic">
    <parent link="base"/>
    <child link="slider"/>
    <origin xyz="0 0 0.5" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="100" velocity="10"/>
  </joint>
</robot>
"#
    )
}

/// The slider as a 0.2 × 0.2 × 0.1 m box, 5 cm above [`table`] at q = 0.
pub fn slider() -> String {
    slider_urdf(
        r#"<origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.2 0.2 0.1"/></geometry>"#,
    )
}

/// A 1 kg rod of 0.6 m (cylinder of radius 0.02 along the body x axis) hinged about y at
/// 0.5 m height, horizontal at q = 0.
pub const ROD: &str = r#"<?xml version="1.0"?>
<robot name="rod">
  <link name="base"/>
  <link name="rod">
    <inertial>
      <origin xyz="0.3 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0301" iyz="0" izz="0.0301"/>
    </inertial>
    <collision>
      <origin xyz="0.3 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.02" length="0.6"/></geometry>
    </collision>
  </link>
  <joint name="hinge" type="revolute">
    <parent link="base"/>
    <child link="rod"/>
    <origin xyz="0 0 0.5" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.14" upper="3.14" effort="100" velocity="10"/>
  </joint>
</robot>
"#;

pub const ONE_JOINT: &str = "
[defaults]
stiffness = 100.0
damping = 1.0
motor_inertia = 0.1
motor_torque_limit = 100.0
";

pub fn table() -> Obstacle {
    // top face at z = 0.4
    axis_aligned_box("table", [1.0, 1.0, 0.2], [0.0, 0.0, 0.3])
}

/// A box obstacle with full side lengths `size`, axis-aligned, centred at `centre` [m].
pub fn axis_aligned_box(name: &str, size: [f64; 3], centre: [f64; 3]) -> Obstacle {
    Obstacle::Box {
        name: name.into(),
        size: Vector3::from(size),
        placement: Placement::new(nalgebra::Matrix3::identity(), Vector3::from(centre)),
    }
}

/// The rod angle q at which the lowest point of its end face is at height `z`:
/// 0.5 − 0.6 sin q − 0.02 cos q = z, by Newton from q = 0.5.
pub fn rod_angle_with_tip_at(z: f64) -> f64 {
    let mut q: f64 = 0.5;
    for _ in 0..20 {
        let f = 0.6 * q.sin() + 0.02 * q.cos() - (0.5 - z);
        q -= f / (0.6 * q.cos() - 0.02 * q.sin());
    }
    q
}

/// A wall whose top (z = 0.5) is 5 cm into [`slider`] at q = 0 (the slider spans
/// z ∈ [0.45, 0.55]).
pub fn wall_through_slider() -> Obstacle {
    axis_aligned_box("wall", [1.0, 1.0, 0.2], [0.0, 0.0, 0.4])
}

/// The first step of `links` ([`slider`] at q = 0 among [`wall_through_slider`]) must fail
/// with `SimError::Penetration` naming the slider and the wall, at a depth of 5 cm (±1 cm)
/// beyond the 2 cm default bound, at t = 1e-4.
pub fn assert_first_step_fails_with_penetration(links: &mut impl LinkBackend) {
    let zero = DVector::zeros(1);
    match links.step(JointDrive::Torque(&zero), &zero, 1e-4) {
        Err(SimError::Penetration {
            body,
            obstacle,
            depth,
            bound,
            time,
        }) => {
            assert_eq!((body.as_str(), obstacle.as_str()), ("slider", "wall"));
            assert!(depth > 0.04 && depth < 0.06, "depth {depth}");
            assert_eq!(bound, 0.02);
            assert!((time - 1e-4).abs() < 1e-12);
        }
        other => panic!("expected a penetration error, got {other:?}"),
    }
}

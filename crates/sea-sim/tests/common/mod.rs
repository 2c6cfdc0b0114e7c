//! Fixtures shared by the sea-sim integration tests that put a one-joint robot among
//! obstacles.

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

/// The SEA spec of a one-joint robot: K_j = 100, D_j = 1, B = 0.1, no end stops.
pub const ONE_JOINT: &str = "
[defaults]
stiffness = 100.0
damping = 1.0
motor_inertia = 0.1
motor_torque_limit = 100.0
";

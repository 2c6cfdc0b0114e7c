<?xml version="1.0"?>
<!--
  The 1-DOF rig of the paper's Table I ("System parameters used in the simulation"), as a
  rigid-body model: a fixed base and ONE revolute joint named `joint` (the name the SEA
  specs sea_damped.toml / sea_standard.toml key their [joints.joint] table by) that turns
  the link-side disc.

  Link-side inertia M = 0.5 kg·m² about the joint axis (Table I "Link side Inertia"; the
  table prints kg·m²/s², the unit is kg·m², see docs/paper.md#corrections). The link is a
  solid disc (cylinder) centred on the axis:
      mass m = 4 kg, radius r = 0.5 m, thickness h = 0.03 m,
      I_zz = m r² / 2           = 4 · 0.25 / 2              = 0.5    (exactly M)
      I_xx = I_yy = m (3 r² + h²) / 12 = 4 · (0.75 + 0.0009) / 12 = 0.2503
  a physical tensor (positive definite, principal moments satisfy the triangle
  inequality: 0.2503 + 0.2503 ≥ 0.5).

  Axis: vertical (z), the base at the origin, gravity along −z as usual. The paper's rig is
  a horizontal pair of discs (motor-side disc and link-side disc joined by steel cables,
  Fig. 3), so gravity does no work on the joint: g(q) ≡ 0 here for every q (the centre of
  mass is on the axis, and the axis is parallel to gravity anyway).

  Everything else of Table I is in the SEA spec, not here (see README.md): K_j, D_j, B,
  the ±100 N·m motor saturation, the link-side damping D_l = 0.01 N·m·s/rad and the end
  stop (10000 N·m/rad, 10 N·m·s/rad, placed at q = 0). The URDF deliberately has no
  <dynamics damping>, so D_l is not counted twice. The <limit> below is the loader's
  required range/effort, not the end stop: ±π, effort = the motor saturation.
-->
<robot name="sea_1dof">
  <link name="base"/>

  <link name="disc">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.2503" ixy="0" ixz="0" iyy="0.2503" iyz="0" izz="0.5"/>
    </inertial>
    <visual>
      <geometry>
        <cylinder radius="0.5" length="0.03"/>
      </geometry>
    </visual>
    <collision>
      <geometry>
        <cylinder radius="0.5" length="0.03"/>
      </geometry>
    </collision>
  </link>

  <joint name="joint" type="revolute">
    <parent link="base"/>
    <child link="disc"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159265" upper="3.14159265" effort="100" velocity="10"/>
  </joint>
</robot>

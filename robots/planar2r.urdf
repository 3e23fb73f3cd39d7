<?xml version="1.0"?>
<!--
  planar2r: the two-link planar arm of the paper's first example (Fig. 4),
  hitrack's own description; it equals hitrack::PlanarArm with
    link lengths 0.5 m and 0.5 m, masses 3.0 kg and 2.0 kg, centres of mass at
    0.25 m along each link, inertias about the centre of mass
    Izz = m l^2 / 12 = 0.0625 and 0.041666666666666664 kg m^2.
  Both joints turn about the world z axis, so the arm moves in the horizontal
  plane and gravity along -z does not act on it. Each link is a thin rod along
  its x axis: Iyy = Izz and a small Ixx (MuJoCo requires a positive inertia that
  satisfies the triangle inequality); they do not affect planar motion.
  Frames: base (world), link1 and link2 (origin at their joint, x along the
  link) and ee (fixed at the tip of link2, 0.5 m along its x axis).
  No joint limits (continuous joints) and no torque limits, as in the paper.
-->
<robot name="planar2r">
  <link name="base">
    <visual>
      <geometry><cylinder radius="0.05" length="0.05"/></geometry>
    </visual>
  </link>

  <joint name="joint1" type="continuous">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>

  <link name="link1">
    <inertial>
      <origin xyz="0.25 0 0" rpy="0 0 0"/>
      <mass value="3.0"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0625" iyz="0" izz="0.0625"/>
    </inertial>
    <visual>
      <origin xyz="0.25 0 0" rpy="0 0 0"/>
      <geometry><box size="0.5 0.04 0.04"/></geometry>
    </visual>
  </link>

  <joint name="joint2" type="continuous">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.5 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>

  <link name="link2">
    <inertial>
      <origin xyz="0.25 0 0" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.041666666666666664" iyz="0" izz="0.041666666666666664"/>
    </inertial>
    <visual>
      <origin xyz="0.25 0 0" rpy="0 0 0"/>
      <geometry><box size="0.5 0.03 0.03"/></geometry>
    </visual>
  </link>

  <joint name="ee_joint" type="fixed">
    <parent link="link2"/>
    <child link="ee"/>
    <origin xyz="0.5 0 0" rpy="0 0 0"/>
  </joint>

  <link name="ee"/>
</robot>

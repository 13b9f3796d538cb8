<?xml version="1.0"?>
<!--
  The reference arm as identified (the plant of scenarios/mismatch_inertia.toml): the same
  chain as models/scara.urdf (joints, axes, order, tip), with link 2 20 % heavier than the
  controllers' model (mass 1.2 kg, its inertia about the unchanged centre of mass x 1.2) and
  its own joint friction (<dynamics>: joint 1 0.3 sgn(q1') + 0.5 q1', joint 2
  0.15 sgn(q2') + 0.25 q2', N*m). The controllers keep models/scara.urdf.
-->
<robot name="scara">
  <material name="grey"><color rgba="0.55 0.55 0.6 1"/></material>
  <material name="blue"><color rgba="0.2 0.4 0.85 1"/></material>
  <material name="orange"><color rgba="0.95 0.55 0.15 1"/></material>

  <link name="base_link">
    <visual>
      <origin xyz="0 0 -0.03" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.06"/></geometry>
      <material name="grey"/>
    </visual>
  </link>

  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159265" upper="3.14159265" effort="2.0" velocity="30.0"/>
    <dynamics damping="0.5" friction="0.3"/>
  </joint>

  <link name="link1">
    <inertial>
      <origin xyz="0.15 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0075" iyz="0" izz="0.0075"/>
    </inertial>
    <visual>
      <origin xyz="0.15 0 0" rpy="0 0 0"/>
      <geometry><box size="0.3 0.04 0.02"/></geometry>
      <material name="blue"/>
    </visual>
  </link>

  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="1.0" velocity="30.0"/>
    <dynamics damping="0.25" friction="0.15"/>
  </joint>

  <link name="link2">
    <inertial>
      <origin xyz="0.15 0 0" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.00024" ixy="0" ixz="0" iyy="0.009" iyz="0" izz="0.009"/>
    </inertial>
    <visual>
      <origin xyz="0.15 0 0" rpy="0 0 0"/>
      <geometry><box size="0.3 0.03 0.02"/></geometry>
      <material name="orange"/>
    </visual>
  </link>

  <joint name="tip_joint" type="fixed">
    <parent link="link2"/>
    <child link="tip"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/>
  </joint>

  <link name="tip">
    <visual>
      <geometry><sphere radius="0.008"/></geometry>
      <material name="grey"/>
    </visual>
  </link>
</robot>

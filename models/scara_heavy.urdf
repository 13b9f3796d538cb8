<?xml version="1.0"?>
<!--
  A heavier SCARA with unequal links (issue 28's arm for finishing without hunting):
  link 1 0.35 m, 1.6 kg, centre of mass (0.16, 0.012, 0) m, I_zz about it 0.0165 kg·m²;
  link 2 0.25 m, 0.6 kg, centre of mass (0.11, -0.008, 0) m, I_zz about it 0.0032 kg·m².
  Both joint axes are +z, gravity is -z. Torque limits: |τ1| ≤ 3 N·m, |τ2| ≤ 0.8 N·m.
  <dynamics>: Coulomb (dry) friction 0.25 / 0.08 N·m and no viscous friction. The plant's
  dry friction sticks (a velocity constraint bounded by that torque); the controllers'
  analytic models never read it.
-->
<robot name="scara_heavy">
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
    <limit lower="-3.14159265" upper="3.14159265" effort="3.0" velocity="30.0"/>
    <dynamics damping="0" friction="0.25"/>
  </joint>

  <link name="link1">
    <inertial>
      <origin xyz="0.16 0.012 0" rpy="0 0 0"/>
      <mass value="1.6"/>
      <inertia ixx="0.0003" ixy="0" ixz="0" iyy="0.0165" iyz="0" izz="0.0165"/>
    </inertial>
    <visual>
      <origin xyz="0.175 0 0" rpy="0 0 0"/>
      <geometry><box size="0.35 0.045 0.025"/></geometry>
      <material name="blue"/>
    </visual>
  </link>

  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.35 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="0.8" velocity="30.0"/>
    <dynamics damping="0" friction="0.08"/>
  </joint>

  <link name="link2">
    <inertial>
      <origin xyz="0.11 -0.008 0" rpy="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0032" iyz="0" izz="0.0032"/>
    </inertial>
    <visual>
      <origin xyz="0.125 0 0" rpy="0 0 0"/>
      <geometry><box size="0.25 0.03 0.02"/></geometry>
      <material name="orange"/>
    </visual>
  </link>

  <joint name="tip_joint" type="fixed">
    <parent link="link2"/>
    <child link="tip"/>
    <origin xyz="0.25 0 0" rpy="0 0 0"/>
  </joint>

  <link name="tip">
    <visual>
      <geometry><sphere radius="0.008"/></geometry>
      <material name="grey"/>
    </visual>
  </link>
</robot>

<?xml version="1.0" encoding="utf-8"?>
<!--
  A 4-joint industrial-style SCARA, written the way a CAD exporter (SolidWorks sw_urdf_exporter)
  writes one: mesh visuals and collisions `package://scara4_description/meshes/<link>.STL`,
  fixed decorative sub-links (covers, a gripper, the tool0 frame), inertias and effort limits.
  θ1 (joint1) and θ2 (joint2) revolute about +z; the quill d3 (joint3) prismatic along −z
  (down, 0 to 0.15 m); the wrist θ4 (joint4) revolute about +z. Link lengths 0.25 m and 0.2 m.
  The meshes are small stand-ins made by scara4_description/make_meshes.py.
  With robot.locked_joints = { joint3 = ..., joint4 = ... } it is a planar 2-joint arm (n = 2);
  with joint4 alone locked, a 3-joint arm for n = 3 paths.
  <dynamics> is the physical arm's joint friction: the plant applies it; the controllers'
  models never read it. link2_cover has no <inertial> (a massless decorative shell).
-->
<robot name="scara4">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.12" rpy="0 0 0"/>
      <mass value="10.0"/>
      <inertia ixx="0.12" ixy="0" ixz="0" iyy="0.12" iyz="0" izz="0.03"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <mesh filename="package://scara4_description/meshes/base_link.STL"/>
      </geometry>
      <material name="">
        <color rgba="0.3 0.3 0.35 1"/>
      </material>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <mesh filename="package://scara4_description/meshes/base_link.STL"/>
      </geometry>
    </collision>
  </link>
  <joint name="base_cover_joint" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="base_link"/>
    <child link="base_cover"/>
  </joint>
  <link name="base_cover">
    <inertial>
      <origin xyz="0 -0.075 0.175" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.0008" ixy="0" ixz="0" iyy="0.0008" iyz="0" izz="0.0001"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <mesh filename="package://scara4_description/meshes/base_cover.STL"/>
      </geometry>
      <material name="">
        <color rgba="0.2 0.2 0.2 1"/>
      </material>
    </visual>
  </link>
  <joint name="joint1" type="revolute">
    <origin xyz="0 0 0.35" rpy="0 0 0"/>
    <parent link="base_link"/>
    <child link="link1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="8.0" velocity="6.0"/>
    <dynamics damping="0.8" friction="0.4"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0.12 0 0.01" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.014" iyz="0" izz="0.015"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <mesh filename="package://scara4_description/meshes/link1.STL"/>
      </geometry>
      <material name="">
        <color rgba="0.79 0.82 0.93 1"/>
      </material>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <mesh filename="package://scara4_description/meshes/link1.STL"/>
      </geometry>
    </collision>
  </link>
  <joint name="link1_cover_joint" type="fixed">
    <origin xyz="0 0 0.035" rpy="0 0 0"/>
    <parent link="link1"/>
    <child link="link1_cover"/>
  </joint>
  <link name="link1_cover">
    <inertial>
      <origin xyz="0.125 0 0.005" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0005" iyz="0" izz="0.0006"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <mesh filename="package://scara4_description/meshes/link1_cover.STL"/>
      </geometry>
      <material name="">
        <color rgba="0.95 0.95 0.95 1"/>
      </material>
    </visual>
  </link>
  <joint name="joint2" type="revolute">
    <origin xyz="0.25 0 0" rpy="0 0 0"/>
    <parent link="link1"/>
    <child link="link2"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6" upper="2.6" effort="4.0" velocity="6.0"/>
    <dynamics damping="0.4" friction="0.2"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0.1 0 0.07" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.006" iyz="0" izz="0.006"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <mesh filename="package://scara4_description/meshes/link2.STL"/>
      </geometry>
      <material name="">
        <color rgba="0.79 0.82 0.93 1"/>
      </material>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <mesh filename="package://scara4_description/meshes/link2.STL"/>
      </geometry>
    </collision>
  </link>
  <joint name="link2_cover_joint" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="link2"/>
    <child link="link2_cover"/>
  </joint>
  <link name="link2_cover">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <mesh filename="package://scara4_description/meshes/link2_cover.STL"/>
      </geometry>
      <material name="">
        <color rgba="0.95 0.95 0.95 1"/>
      </material>
    </visual>
  </link>
  <joint name="joint3" type="prismatic">
    <origin xyz="0.2 0 0" rpy="0 0 0"/>
    <parent link="link2"/>
    <child link="quill"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0.0" upper="0.15" effort="60.0" velocity="0.6"/>
    <dynamics damping="10.0" friction="2.0"/>
  </joint>
  <link name="quill">
    <inertial>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.0017" ixy="0" ixz="0" iyy="0.0017" iyz="0" izz="2e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <mesh filename="package://scara4_description/meshes/quill.STL"/>
      </geometry>
      <material name="">
        <color rgba="0.7 0.7 0.7 1"/>
      </material>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <mesh filename="package://scara4_description/meshes/quill.STL"/>
      </geometry>
    </collision>
  </link>
  <joint name="joint4" type="revolute">
    <origin xyz="0 0 -0.15" rpy="0 0 0"/>
    <parent link="quill"/>
    <child link="wrist"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.1" upper="3.1" effort="1.5" velocity="12.0"/>
    <dynamics damping="0.01" friction="0.005"/>
  </joint>
  <link name="wrist">
    <inertial>
      <origin xyz="0 0 -0.015" rpy="0 0 0"/>
      <mass value="0.15"/>
      <inertia ixx="3e-05" ixy="0" ixz="0" iyy="3e-05" iyz="0" izz="5e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <mesh filename="package://scara4_description/meshes/wrist.STL"/>
      </geometry>
      <material name="">
        <color rgba="0.7 0.7 0.7 1"/>
      </material>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <mesh filename="package://scara4_description/meshes/wrist.STL"/>
      </geometry>
    </collision>
  </link>
  <joint name="gripper_joint" type="fixed">
    <origin xyz="0 0 -0.03" rpy="0 0 0"/>
    <parent link="wrist"/>
    <child link="gripper"/>
  </joint>
  <link name="gripper">
    <inertial>
      <origin xyz="0.015 0 -0.025" rpy="0 0 0"/>
      <mass value="0.25"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.00012" iyz="0" izz="0.0001"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <mesh filename="package://scara4_description/meshes/gripper.STL"/>
      </geometry>
      <material name="">
        <color rgba="0.9 0.5 0.1 1"/>
      </material>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <mesh filename="package://scara4_description/meshes/gripper.STL"/>
      </geometry>
    </collision>
  </link>
  <joint name="tool0_joint" type="fixed">
    <origin xyz="0 0 -0.05" rpy="0 0 0"/>
    <parent link="gripper"/>
    <child link="tool0"/>
  </joint>
  <link name="tool0"/>
</robot>

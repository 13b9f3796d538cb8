<?xml version="1.0"?>
<!-- The placeholder-inertia R R P SCARA of scara_placeholder.urdf with the generous efforts the
     ICube ROS 2 SCARA tutorial writes (1000 N m on both arm joints; written here, not copied):
     with its velocity limits off, a 5 cm circle takes about a tenth of a second, a plan fast
     against a 1 ms control period (issue 38). Everything else as scara_placeholder.urdf: an
     undeclared `world` root, fixed links between the joints, the quill's frame flipped with rpy
     3.14, placeholder inertias I = 0.3-0.5 kg m^2 far above m l^2, joint friction in <dynamics>
     (which only the plant applies). -->
<robot name="scara_placeholder_strong">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.2" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.2"/>
    </inertial>
  </link>
  <joint name="base_to_world" type="fixed">
    <parent link="world"/>
    <child link="base_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <link name="shoulder">
    <inertial>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.4" ixy="0" ixz="0" iyy="0.4" iyz="0" izz="0.4"/>
    </inertial>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="shoulder"/>
    <origin xyz="0 0 0.3" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6" upper="2.6" effort="1000.0" velocity="0.8"/>
    <dynamics damping="0.5" friction="0.2"/>
  </joint>
  <link name="arm1">
    <inertial>
      <origin xyz="0.2 0 0" rpy="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.4" ixy="0" ixz="0" iyy="0.4" iyz="0" izz="0.4"/>
    </inertial>
  </link>
  <joint name="arm1_to_shoulder" type="fixed">
    <parent link="shoulder"/>
    <child link="arm1"/>
    <origin xyz="0 0 0.08" rpy="0 0 0"/>
  </joint>

  <link name="elbow">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.3" ixy="0" ixz="0" iyy="0.3" iyz="0" izz="0.3"/>
    </inertial>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="arm1"/>
    <child link="elbow"/>
    <origin xyz="0.4 0 0.04" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.4" upper="2.4" effort="1000.0" velocity="0.8"/>
    <dynamics damping="0.3" friction="0.1"/>
  </joint>
  <link name="arm2">
    <inertial>
      <origin xyz="0.175 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.3" ixy="0" ixz="0" iyy="0.3" iyz="0" izz="0.3"/>
    </inertial>
  </link>
  <joint name="arm2_to_elbow" type="fixed">
    <parent link="elbow"/>
    <child link="arm2"/>
    <origin xyz="0 0 0.04" rpy="0 0 0"/>
  </joint>

  <link name="quill_mount">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.2" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.2"/>
    </inertial>
  </link>
  <joint name="mount_to_arm2" type="fixed">
    <parent link="arm2"/>
    <child link="quill_mount"/>
    <origin xyz="0.35 0 0" rpy="3.14 0 0"/>
  </joint>
  <link name="quill">
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="0.2" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.2"/>
    </inertial>
  </link>
  <joint name="joint3" type="prismatic">
    <parent link="quill_mount"/>
    <child link="quill"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.0" upper="0.2" effort="500.0" velocity="0.15"/>
    <dynamics damping="0.4" friction="2.0"/>
  </joint>
  <link name="tool0"/>
  <joint name="tool0_to_quill" type="fixed">
    <parent link="quill"/>
    <child link="tool0"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
  </joint>
</robot>

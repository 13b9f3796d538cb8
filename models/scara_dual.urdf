<?xml version="1.0"?>
<!-- A dual-arm SCARA written the way a vendor's support package often is (it stands for
     Kawasaki's duAro in the bench's table of arms; written here, not copied): two R R P R arms on
     one torso, so the description is a tree, not a chain; the masses are given with only Izz
     meaningful (Ixx = Iyy = 1 kg m^2 placeholders) and each centre of mass at its joint; the
     efforts are placeholders (100) and the velocity limits real ones; the <axis> elements carry a
     non-standard rpy attribute. A scenario tracks one arm (robot.tip) and the bench holds the
     other. -->
<robot name="scara_dual">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.2" rpy="0 0 0"/>
      <mass value="20.0"/>
      <inertia ixx="1.0" ixy="0" ixz="0" iyy="1.0" iyz="0" izz="1.0"/>
    </inertial>
  </link>
  <link name="torso">
    <inertial>
      <origin xyz="0 0 0.4" rpy="0 0 0"/>
      <mass value="10.0"/>
      <inertia ixx="1.0" ixy="0" ixz="0" iyy="1.0" iyz="0" izz="0.8"/>
    </inertial>
  </link>
  <joint name="torso_joint" type="fixed">
    <parent link="base_link"/>
    <child link="torso"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
  </joint>

  <!-- The lower arm: R R P R from the torso at z = 0.4 m. -->
  <link name="lower_link1">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="3.7"/>
      <inertia ixx="1.0" ixy="0" ixz="0" iyy="1.0" iyz="0" izz="0.17"/>
    </inertial>
  </link>
  <joint name="lower_joint1" type="revolute">
    <parent link="torso"/>
    <child link="lower_link1"/>
    <origin xyz="0 0 0.4" rpy="0 0 0"/>
    <axis rpy="0 0 0" xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="100.0" velocity="3.0"/>
    <dynamics damping="0.2" friction="0.1"/>
  </joint>
  <link name="lower_link2">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="3.5"/>
      <inertia ixx="1.0" ixy="0" ixz="0" iyy="1.0" iyz="0" izz="0.12"/>
    </inertial>
  </link>
  <joint name="lower_joint2" type="revolute">
    <parent link="lower_link1"/>
    <child link="lower_link2"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/>
    <axis rpy="0 0 0" xyz="0 0 1"/>
    <limit lower="-2.4" upper="2.4" effort="100.0" velocity="3.5"/>
    <dynamics damping="0.1" friction="0.05"/>
  </joint>
  <link name="lower_link3">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="1.0" ixy="0" ixz="0" iyy="1.0" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <joint name="lower_joint3" type="prismatic">
    <parent link="lower_link2"/>
    <child link="lower_link3"/>
    <origin xyz="0.25 0 0" rpy="0 0 0"/>
    <axis rpy="0 0 0" xyz="0 0 1"/>
    <limit lower="0.0" upper="0.15" effort="100.0" velocity="0.3"/>
  </joint>
  <link name="lower_link4">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="1.0" ixy="0" ixz="0" iyy="1.0" iyz="0" izz="0.002"/>
    </inertial>
  </link>
  <joint name="lower_joint4" type="revolute">
    <parent link="lower_link3"/>
    <child link="lower_link4"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis rpy="0 0 0" xyz="0 0 1"/>
    <limit lower="-6.28" upper="6.28" effort="100.0" velocity="6.0"/>
  </joint>
  <link name="lower_tool"/>
  <joint name="lower_tool_joint" type="fixed">
    <parent link="lower_link4"/>
    <child link="lower_tool"/>
    <origin xyz="0 0 -0.05" rpy="0 0 0"/>
  </joint>

  <!-- The upper arm: R R P R from the torso at z = 0.7 m. -->
  <link name="upper_link1">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="3.7"/>
      <inertia ixx="1.0" ixy="0" ixz="0" iyy="1.0" iyz="0" izz="0.17"/>
    </inertial>
  </link>
  <joint name="upper_joint1" type="revolute">
    <parent link="torso"/>
    <child link="upper_link1"/>
    <origin xyz="0 0 0.7" rpy="0 0 0"/>
    <axis rpy="0 0 0" xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="100.0" velocity="3.0"/>
    <dynamics damping="0.2" friction="0.1"/>
  </joint>
  <link name="upper_link2">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="3.5"/>
      <inertia ixx="1.0" ixy="0" ixz="0" iyy="1.0" iyz="0" izz="0.12"/>
    </inertial>
  </link>
  <joint name="upper_joint2" type="revolute">
    <parent link="upper_link1"/>
    <child link="upper_link2"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/>
    <axis rpy="0 0 0" xyz="0 0 1"/>
    <limit lower="-2.4" upper="2.4" effort="100.0" velocity="3.5"/>
    <dynamics damping="0.1" friction="0.05"/>
  </joint>
  <link name="upper_link3">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="1.0" ixy="0" ixz="0" iyy="1.0" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <joint name="upper_joint3" type="prismatic">
    <parent link="upper_link2"/>
    <child link="upper_link3"/>
    <origin xyz="0.25 0 0" rpy="0 0 0"/>
    <axis rpy="0 0 0" xyz="0 0 1"/>
    <limit lower="0.0" upper="0.15" effort="100.0" velocity="0.3"/>
  </joint>
  <link name="upper_link4">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="1.0" ixy="0" ixz="0" iyy="1.0" iyz="0" izz="0.002"/>
    </inertial>
  </link>
  <joint name="upper_joint4" type="revolute">
    <parent link="upper_link3"/>
    <child link="upper_link4"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis rpy="0 0 0" xyz="0 0 1"/>
    <limit lower="-6.28" upper="6.28" effort="100.0" velocity="6.0"/>
  </joint>
  <link name="upper_tool"/>
  <joint name="upper_tool_joint" type="fixed">
    <parent link="upper_link4"/>
    <child link="upper_tool"/>
    <origin xyz="0 0 -0.05" rpy="0 0 0"/>
  </joint>
</robot>

<?xml version="1.0"?>
<!-- Hand-written test robot for symfish import-model: joint origins not in DH form
     (arbitrary xyz/rpy), axes along -z and skewed, fixed joints between links
     (their inertias merge), a massless sensor frame on a fixed side branch. -->
<robot name="arm_not_dh">
  <link name="base">
    <inertial>
      <origin xyz="0.02 -0.01 0.005" rpy="0.1 0.2 -0.3"/>
      <mass value="0.6"/>
      <inertia ixx="0.0011" ixy="0.00002" ixz="-0.00001" iyy="0.0009" iyz="0.00003" izz="0.0013"/>
    </inertial>
  </link>
  <joint name="base_to_plate" type="fixed">
    <parent link="base"/><child link="plate"/>
    <origin xyz="0.03 0.01 -0.02" rpy="0.4 -0.1 0.25"/>
  </joint>
  <link name="plate">
    <inertial>
      <origin xyz="0.01 0.0 0.0" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="0.00005" ixy="0" ixz="0" iyy="0.00004" iyz="0" izz="0.00006"/>
    </inertial>
  </link>
  <joint name="camera_mount" type="fixed">
    <parent link="base"/><child link="camera"/>
    <origin xyz="0.05 0 0.02" rpy="0 0 0"/>
  </joint>
  <link name="camera"/>
  <joint name="j1" type="revolute">
    <parent link="plate"/><child link="upper"/>
    <origin xyz="1e300 0.023 -0.031" rpy="0.3 -0.2 0.5"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-1.2" upper="1.0" effort="0.8" velocity="4.0"/>
  </joint>
  <link name="upper">
    <inertial>
      <origin xyz="-0.06 0.004 0.002" rpy="0.2 0.1 -0.4"/>
      <mass value="0.3"/>
      <inertia ixx="0.00009" ixy="0.000004" ixz="-0.000002" iyy="0.0004" iyz="0.000001" izz="0.00042"/>
    </inertial>
  </link>
  <joint name="j2" type="revolute">
    <parent link="upper"/><child link="fore"/>
    <origin xyz="-0.13 0.012 0.009" rpy="-0.7 0.35 1.1"/>
    <axis xyz="0.6 0 -0.8"/>
    <limit lower="-0.9" upper="0.9" effort="0.5" velocity="5.0"/>
  </joint>
  <link name="fore">
    <inertial>
      <origin xyz="-0.05 -0.003 0.001" rpy="0 0.3 0"/>
      <mass value="0.2"/>
      <inertia ixx="0.00005" ixy="0" ixz="0.000001" iyy="0.00025" iyz="0" izz="0.00027"/>
    </inertial>
  </link>
  <joint name="fore_to_bracket" type="fixed">
    <parent link="fore"/><child link="bracket"/>
    <origin xyz="-0.1 0.0 0.01" rpy="0.0 1.2 0.0"/>
  </joint>
  <link name="bracket">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="0.00001" ixy="0" ixz="0" iyy="0.00001" iyz="0" izz="0.00001"/>
    </inertial>
  </link>
  <joint name="j3" type="revolute">
    <parent link="bracket"/><child link="tip"/>
    <origin xyz="0.02 -0.015 0.04" rpy="1.3 -0.6 0.2"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-0.5" upper="0.7" effort="0.5" velocity="5.0"/>
  </joint>
  <link name="tip">
    <inertial>
      <origin xyz="-0.04 0.002 -0.003" rpy="0.5 0 0"/>
      <mass value="0.12"/>
      <inertia ixx="0.00002" ixy="0.000001" ixz="0" iyy="0.00013" iyz="0.000002" izz="0.00014"/>
    </inertial>
    <visual>
      <origin xyz="-0.05 0 0" rpy="0 0 0"/>
      <geometry><box size="0.1 0.01 0.08"/></geometry>
    </visual>
  </link>
</robot>

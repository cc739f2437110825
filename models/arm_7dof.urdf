<?xml version="1.0"?>
<!-- 7-DoF redundant arm with the S-R-S layout of a light-weight collaborative arm (iiwa-like
     proportions; own round numbers, not taken from any vendor file). m, kg, kg m^2, N m.
     All frames parallel to base_link at q = 0 (arm straight up). Axes z, y, z, -y, z, y, z;
     shoulder (joint_2) at 0.36 m, elbow (joint_4) 0.42 m above it, wrist (joint_6) 0.40 m
     above that, flange 0.13 m above the wrist. Masses 4.0, 4.0, 3.0, 2.7, 1.7, 1.8, 0.35 kg;
     tensors from solid cylinders along z with small products added. -->
<robot name="arm_7dof">
  <link name="base_link"/>
  <joint name="joint_1" type="revolute">
    <parent link="base_link"/>
    <child link="link_1"/>
    <origin xyz="0 0 0.16" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96" upper="2.96" effort="300.0" velocity="1.7"/>
    <dynamics damping="0.8" friction="1.5"/>
  </joint>
  <link name="link_1">
    <inertial>
      <origin xyz="0 -0.025 0.11" rpy="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.0330" ixy="0" ixz="0" iyy="0.0318" iyz="0.0012" izz="0.0120"/>
    </inertial>
  </link>
  <joint name="joint_2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0 0 0.20" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.09" upper="2.09" effort="300.0" velocity="1.7"/>
    <dynamics damping="0.8" friction="1.5"/>
  </joint>
  <link name="link_2">
    <inertial>
      <origin xyz="0 0.045 0.06" rpy="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.0300" ixy="0" ixz="0" iyy="0.0120" iyz="-0.0020" izz="0.0290"/>
    </inertial>
  </link>
  <joint name="joint_3" type="revolute">
    <parent link="link_2"/>
    <child link="link_3"/>
    <origin xyz="0 0 0.21" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96" upper="2.96" effort="170.0" velocity="1.75"/>
    <dynamics damping="0.5" friction="1.0"/>
  </joint>
  <link name="link_3">
    <inertial>
      <origin xyz="0 0.025 0.12" rpy="0 0 0"/>
      <mass value="3.0"/>
      <inertia ixx="0.0235" ixy="0" ixz="0" iyy="0.0225" iyz="0.0015" izz="0.0065"/>
    </inertial>
  </link>
  <joint name="joint_4" type="revolute">
    <parent link="link_3"/>
    <child link="link_4"/>
    <origin xyz="0 0 0.21" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.09" upper="2.09" effort="170.0" velocity="2.25"/>
    <dynamics damping="0.5" friction="1.0"/>
  </joint>
  <link name="link_4">
    <inertial>
      <origin xyz="0 0.05 0.05" rpy="0 0 0"/>
      <mass value="2.7"/>
      <inertia ixx="0.0165" ixy="0" ixz="0" iyy="0.0060" iyz="-0.0012" izz="0.0155"/>
    </inertial>
  </link>
  <joint name="joint_5" type="revolute">
    <parent link="link_4"/>
    <child link="link_5"/>
    <origin xyz="0 0 0.19" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96" upper="2.96" effort="110.0" velocity="2.35"/>
    <dynamics damping="0.3" friction="0.6"/>
  </joint>
  <link name="link_5">
    <inertial>
      <origin xyz="0 0.02 0.08" rpy="0 0 0"/>
      <mass value="1.7"/>
      <inertia ixx="0.0100" ixy="0" ixz="0" iyy="0.0093" iyz="0.0008" izz="0.0032"/>
    </inertial>
  </link>
  <joint name="joint_6" type="revolute">
    <parent link="link_5"/>
    <child link="link_6"/>
    <origin xyz="0 0 0.21" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.09" upper="2.09" effort="40.0" velocity="3.1"/>
    <dynamics damping="0.2" friction="0.4"/>
  </joint>
  <link name="link_6">
    <inertial>
      <origin xyz="0 0.005 0.0" rpy="0 0 0"/>
      <mass value="1.8"/>
      <inertia ixx="0.0040" ixy="0" ixz="0" iyy="0.0036" iyz="0" izz="0.0033"/>
    </inertial>
  </link>
  <joint name="joint_7" type="revolute">
    <parent link="link_6"/>
    <child link="link_7"/>
    <origin xyz="0 0 0.08" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.05" upper="3.05" effort="40.0" velocity="3.1"/>
    <dynamics damping="0.1" friction="0.2"/>
  </joint>
  <link name="link_7">
    <inertial>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <mass value="0.35"/>
      <inertia ixx="0.00023" ixy="0" ixz="0" iyy="0.00023" iyz="0" izz="0.00036"/>
    </inertial>
  </link>
  <joint name="joint_7-flange" type="fixed">
    <parent link="link_7"/>
    <child link="flange"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
  </joint>
  <link name="flange"/>
  <joint name="flange-tool0" type="fixed">
    <parent link="flange"/>
    <child link="tool0"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="tool0"/>
</robot>

<?xml version="1.0"?>
<!-- 4-DoF R-P-R-P chain with nothing axis-aligned (own numbers; m, kg, kg m^2, N, N m).
     Joint origins carry general rpy; the joint axes are unit but oblique:
       joint_2 (prismatic) (0.48, 0.6, 0.64), joint_3 (0, 0.6, -0.8),
       joint_4 (prismatic) (0.36, -0.48, 0.8);
     every <inertial> has an origin with rpy, i.e. the tensor is given in a rotated frame at
     the COM. Exercises frame composition, prismatic Jacobian columns (Jv = axis, Jw = 0) and
     inertia rotation. -->
<robot name="prismatic_rpy">
  <link name="base_link"/>
  <joint name="joint_1" type="revolute">
    <parent link="base_link"/>
    <child link="link_1"/>
    <origin xyz="0.02 -0.01 0.25" rpy="0.3 -0.7 1.1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0" upper="3.0" effort="120.0" velocity="2.0"/>
    <dynamics damping="0.8" friction="1.5"/>
  </joint>
  <link name="link_1">
    <inertial>
      <origin xyz="0.03 0.01 0.12" rpy="0.2 0.1 -0.4"/>
      <mass value="3.0"/>
      <inertia ixx="0.025" ixy="0.001" ixz="-0.0015" iyy="0.022" iyz="0.002" izz="0.009"/>
    </inertial>
  </link>
  <joint name="joint_2" type="prismatic">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0.1 0.05 0.3" rpy="-0.4 0.25 0.6"/>
    <axis xyz="0.48 0.6 0.64"/>
    <limit lower="-0.2" upper="0.4" effort="400.0" velocity="0.5"/>
    <dynamics damping="20.0" friction="8.0"/>
  </joint>
  <link name="link_2">
    <inertial>
      <origin xyz="-0.02 0.04 0.08" rpy="-0.9 0.4 0.15"/>
      <mass value="2.0"/>
      <inertia ixx="0.012" ixy="-0.0008" ixz="0.0005" iyy="0.010" iyz="0.0007" izz="0.006"/>
    </inertial>
  </link>
  <joint name="joint_3" type="revolute">
    <parent link="link_2"/>
    <child link="link_3"/>
    <origin xyz="0.0 0.15 0.2" rpy="1.2 0.0 -0.5"/>
    <axis xyz="0 0.6 -0.8"/>
    <limit lower="-2.5" upper="2.5" effort="60.0" velocity="2.5"/>
    <dynamics damping="0.4" friction="0.7"/>
  </joint>
  <link name="link_3">
    <inertial>
      <origin xyz="0.11 -0.03 0.02" rpy="0.6 -0.3 0.9"/>
      <mass value="1.5"/>
      <inertia ixx="0.003" ixy="0.0004" ixz="0.0002" iyy="0.009" iyz="-0.0003" izz="0.0085"/>
    </inertial>
  </link>
  <joint name="joint_4" type="prismatic">
    <parent link="link_3"/>
    <child link="link_4"/>
    <origin xyz="0.22 0.0 0.03" rpy="0.0 0.8 -0.2"/>
    <axis xyz="0.36 -0.48 0.8"/>
    <limit lower="0.0" upper="0.25" effort="150.0" velocity="0.4"/>
    <dynamics damping="10.0" friction="4.0"/>
  </joint>
  <link name="link_4">
    <inertial>
      <origin xyz="0.0 0.01 0.05" rpy="-0.25 0.5 1.3"/>
      <mass value="0.7"/>
      <inertia ixx="0.0011" ixy="0.0001" ixz="0" iyy="0.0010" iyz="-0.0001" izz="0.0006"/>
    </inertial>
  </link>
  <joint name="link_4-tool0" type="fixed">
    <parent link="link_4"/>
    <child link="tool0"/>
    <origin xyz="0.0 0.0 0.1" rpy="0.1 -0.2 0.3"/>
  </joint>
  <link name="tool0"/>
</robot>

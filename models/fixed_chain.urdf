<?xml version="1.0"?>
<!-- 4-DoF revolute chain with fixed joints, for lumping tests (own numbers; m, kg, kg m^2).
       base_link -> joint_1 (z) -> link_1 -> joint_2 (y) -> link_2
         link_2 -> fixed, rpy (0.3, -0.5, 0.7) -> bracket (1.2 kg, between two movable joints)
           bracket -> joint_3 (z of the tilted bracket) -> link_3
             link_3 -> fixed, rpy (0, 0, 0.4) -> spacer (0.4 kg) -> joint_4 (x) -> link_4
               link_4 -> fixed -> tool0 (massless tool frame, tilted)
         link_2 -> fixed -> valve_pack (0.9 kg) -> fixed -> sensor (0.2 kg)
           side branch: masses moved by joints 1-2 but not on the base -> tool0 path.
     Lumped on link_2, the bracket must come in with its rotated COM and tensor; a model that
     drops the side branch or mishandles the rpy gets M(q), G(q) wrong. -->
<robot name="fixed_chain">
  <link name="base_link"/>
  <joint name="joint_1" type="revolute">
    <parent link="base_link"/>
    <child link="link_1"/>
    <origin xyz="0 0 0.3" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="150.0" velocity="2.0"/>
    <dynamics damping="1.2" friction="2.0"/>
  </joint>
  <link name="link_1">
    <inertial>
      <origin xyz="0.01 -0.02 0.12" rpy="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.032" ixy="0.001" ixz="-0.002" iyy="0.030" iyz="0.0015" izz="0.012"/>
    </inertial>
  </link>
  <joint name="joint_2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0.05 0 0.25" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="2.0" effort="150.0" velocity="2.0"/>
    <dynamics damping="1.0" friction="1.8"/>
  </joint>
  <link name="link_2">
    <inertial>
      <origin xyz="0.0 0.03 0.25" rpy="0 0 0"/>
      <mass value="3.0"/>
      <inertia ixx="0.065" ixy="0" ixz="0.002" iyy="0.066" iyz="-0.001" izz="0.006"/>
    </inertial>
  </link>
  <joint name="link_2-bracket" type="fixed">
    <parent link="link_2"/>
    <child link="bracket"/>
    <origin xyz="0 0.04 0.5" rpy="0.3 -0.5 0.7"/>
  </joint>
  <link name="bracket">
    <inertial>
      <origin xyz="0.04 -0.01 0.02" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.0021" ixy="0.0003" ixz="-0.0002" iyy="0.0028" iyz="0.0001" izz="0.0019"/>
    </inertial>
  </link>
  <joint name="joint_3" type="revolute">
    <parent link="bracket"/>
    <child link="link_3"/>
    <origin xyz="0.1 0 0.05" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="60.0" velocity="2.5"/>
    <dynamics damping="0.6" friction="0.9"/>
  </joint>
  <link name="link_3">
    <inertial>
      <origin xyz="0.15 0.0 0.01" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.004" ixy="0.0005" ixz="0" iyy="0.018" iyz="0" izz="0.017"/>
    </inertial>
  </link>
  <joint name="link_3-spacer" type="fixed">
    <parent link="link_3"/>
    <child link="spacer"/>
    <origin xyz="0.3 0 0" rpy="0 0 0.4"/>
  </joint>
  <link name="spacer">
    <inertial>
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.0003" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.0002"/>
    </inertial>
  </link>
  <joint name="joint_4" type="revolute">
    <parent link="spacer"/>
    <child link="link_4"/>
    <origin xyz="0.05 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.0" upper="3.0" effort="20.0" velocity="3.0"/>
    <dynamics damping="0.2" friction="0.3"/>
  </joint>
  <link name="link_4">
    <inertial>
      <origin xyz="0.06 0.0 0.015" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.0008" ixy="0" ixz="0.0001" iyy="0.0012" iyz="0" izz="0.0011"/>
    </inertial>
  </link>
  <joint name="link_4-tool0" type="fixed">
    <parent link="link_4"/>
    <child link="tool0"/>
    <origin xyz="0.12 0 0.02" rpy="0 1.5707963267948966 0"/>
  </joint>
  <link name="tool0"/>
  <!-- Side branch on link_2 (fixed joints only). -->
  <joint name="link_2-valve_pack" type="fixed">
    <parent link="link_2"/>
    <child link="valve_pack"/>
    <origin xyz="-0.08 0 0.3" rpy="0 0 -0.6"/>
  </joint>
  <link name="valve_pack">
    <inertial>
      <origin xyz="-0.03 0.01 0" rpy="0 0 0"/>
      <mass value="0.9"/>
      <inertia ixx="0.0012" ixy="0" ixz="0" iyy="0.0009" iyz="0" izz="0.0010"/>
    </inertial>
  </link>
  <joint name="valve_pack-sensor" type="fixed">
    <parent link="valve_pack"/>
    <child link="sensor"/>
    <origin xyz="-0.06 0 0.04" rpy="0.5 0 0"/>
  </joint>
  <link name="sensor">
    <inertial>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="0.00008" ixy="0" ixz="0" iyy="0.00008" iyz="0" izz="0.00005"/>
    </inertial>
  </link>
</robot>

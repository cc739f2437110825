<?xml version="1.0"?>
<!-- Extreme but valid numbers: a tiny mass and inertia (lumped), tiny lengths, 19 significant
     digits, negative zero, subnormals, DBL_MAX. Every one is accepted by the front end. -->
<robot name="numbers">
  <link name="base"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/>
    <origin xyz="-0 -0.0 0.1234567890123456789" rpy="-0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0" upper="4.9406564584124654e-324" effort="1.7976931348623157e308" velocity="4.9406564584124654e-324"/>
    <dynamics damping="0.1234567890123456789" friction="-0.0"/>
  </joint>
  <link name="l1">
    <inertial>
      <origin xyz="0.1 0 0.25" rpy="0 0 0"/>
      <mass value="2.5"/>
      <inertia ixx="0.05" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.02"/>
    </inertial>
  </link>
  <joint name="j2" type="revolute">
    <parent link="l1"/><child link="l2"/>
    <origin xyz="1e-300 2.2250738585072009e-308 0.5" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1e300" upper="1e300" effort="2.2250738585072014e-308" velocity="1e300"/>
    <dynamics damping="1e-300" friction="5e-324"/>
  </joint>
  <link name="l2">
    <inertial>
      <origin xyz="1e-300 -0 0.25" rpy="0 0 0"/>
      <mass value="0.1234567890123456789"/>
      <inertia ixx="0.0123456789012345678" ixy="0" ixz="0" iyy="0.0123456789012345678" iyz="0" izz="0.00987654321098765432"/>
    </inertial>
  </link>
  <joint name="j3" type="prismatic">
    <parent link="l2"/><child link="l3"/>
    <origin xyz="0 0 1e-300" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.30000000000000004" upper="0.1" effort="1e-300" velocity="0.1"/>
  </joint>
  <link name="l3">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.75"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <joint name="l3-tiny" type="fixed">
    <parent link="l3"/><child link="tiny"/>
    <origin xyz="1e-300 0 -0" rpy="0 0 0"/>
  </joint>
  <link name="tiny">
    <inertial>
      <origin xyz="0 0 5e-324" rpy="0 0 0"/>
      <mass value="1e-300"/>
      <inertia ixx="1e-300" ixy="0" ixz="0" iyy="1e-300" iyz="0" izz="1e-300"/>
    </inertial>
  </link>
</robot>

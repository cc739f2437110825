<?xml version="1.0"?>
<!-- Huge masses and inertias (1e300) on every body: accepted, M(q) entries are about 1e300. -->
<robot name="numbers_huge">
  <link name="base"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.5" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1e300" velocity="1"/>
  </joint>
  <link name="l1">
    <inertial><origin xyz="0.1 0 0.25"/><mass value="1e300"/><inertia ixx="1e300" ixy="0" ixz="0" iyy="1e300" iyz="0" izz="1e300"/></inertial>
  </link>
  <joint name="j2" type="revolute">
    <parent link="l1"/><child link="l2"/>
    <origin xyz="0 0 0.5" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="1e300" velocity="1"/>
  </joint>
  <link name="l2">
    <inertial><origin xyz="0.25 0 0"/><mass value="1e300"/><inertia ixx="1e300" ixy="0" ixz="0" iyy="1e300" iyz="0" izz="1e300"/></inertial>
  </link>
</robot>

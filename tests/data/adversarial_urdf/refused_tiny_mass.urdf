<?xml version="1.0"?>
<!-- A physically scaled but tiny body: every M(q) entry is about 1e-200. -->
<robot name="refused_tiny_mass">
  <link name="base"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/>
  </joint>
  <link name="l1">
    <inertial><origin xyz="0.25 0 0"/><mass value="1e-200"/><inertia ixx="1e-200" ixy="0" ixz="0" iyy="1e-200" iyz="0" izz="1e-200"/></inertial>
  </link>
</robot>

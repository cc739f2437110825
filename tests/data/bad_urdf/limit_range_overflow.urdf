<?xml version="1.0"?>
<!-- Joint j1: finite limits whose range upper - lower overflows to infinity. -->
<robot name="r">
  <link name="base"/>
  <link name="l1"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/><limit lower="-1e308" upper="1e308" effort="10" velocity="1"/></joint>
</robot>

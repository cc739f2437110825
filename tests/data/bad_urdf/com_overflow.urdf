<?xml version="1.0"?>
<!-- Link l1: COM at 1e160, finite, but m |c|^2 = 1e320 overflows in the inertia about the
     body frame origin. -->
<robot name="r">
  <link name="base"/>
  <link name="l1"><inertial><origin xyz="1e160 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
</robot>

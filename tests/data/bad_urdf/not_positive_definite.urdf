<?xml version="1.0"?>
<!-- Link l1: inertia [[1 1.5 0] [1.5 1 0] [0 0 1]] has principal moments -0.5, 1, 2.5: one clearly negative. -->
<robot name="r">
  <link name="base"/>
  <link name="l1"><inertial><mass value="1"/><inertia ixx="1" ixy="1.5" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
</robot>

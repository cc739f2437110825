<?xml version="1.0"?>
<!-- l1 is a point mass (tensor 0, accepted) on the axis of j1, the only joint that moves it: M(q) = 0. -->
<robot name="r">
  <link name="base"/>
  <link name="l1"><inertial><origin xyz="0 0 0.3"/><mass value="2"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
</robot>

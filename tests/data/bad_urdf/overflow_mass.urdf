<?xml version="1.0"?>
<!-- Each mass is finite, but lumping l1b into l1 overflows to infinity. -->
<robot name="r">
  <link name="base"/>
  <link name="l1"><inertial><mass value="1e308"/><inertia ixx="1e306" ixy="0" ixz="0" iyy="1e306" iyz="0" izz="1e306"/></inertial></link>
  <link name="l1b"><inertial><mass value="1e308"/><inertia ixx="1e306" ixy="0" ixz="0" iyy="1e306" iyz="0" izz="1e306"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
  <joint name="f" type="fixed"><parent link="l1"/><child link="l1b"/></joint>
</robot>

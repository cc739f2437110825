<?xml version="1.0"?>
<!-- Link l1 has no mass but an inertia tensor (a placeholder): accepted with a warning, the tensor
     ignored; the mass of the body is l1_mass's, fixed to l1. -->
<robot name="r">
  <link name="base"/>
  <link name="l1"><inertial><mass value="0"/><inertia ixx="0.5" ixy="0" ixz="0" iyy="0.5" iyz="0" izz="0.5"/></inertial></link>
  <link name="l1_mass"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
  <joint name="j1_fixed" type="fixed"><parent link="l1"/><child link="l1_mass"/><origin xyz="0.2 0 0"/></joint>
</robot>

<?xml version="1.0"?>
<!-- urdfdom logs errors for the unreadable mesh scale of l1's visual, skips it and accepts the
     model: for the front end those are warnings, each reported once. -->
<robot name="r">
  <link name="base"/>
  <link name="l1"><visual><geometry><mesh filename="a.stl" scale="x y"/></geometry></visual><collision><geometry><mesh filename="a.stl" scale="x y"/></geometry></collision><inertial><origin xyz="0.1 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
</robot>

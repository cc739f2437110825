<?xml version="1.0"?>
<!-- Only fixed joints: nothing moves. -->
<robot name="r">
  <link name="base"/>
  <link name="l1"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="f" type="fixed"><parent link="base"/><child link="l1"/></joint>
</robot>

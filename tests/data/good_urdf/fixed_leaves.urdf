<?xml version="1.0"?>
<!-- Two leaves, flange and tool0, both fixed to l1: they differ only by fixed joints, so the
     default tip is the first by name (flange), with a note. -->
<robot name="fixed_leaves">
  <link name="base"/>
  <link name="l1"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="tool0"/>
  <link name="flange"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/>
  </joint>
  <joint name="l1_tool0" type="fixed"><parent link="l1"/><child link="tool0"/><origin xyz="0 0 0.3"/></joint>
  <joint name="l1_flange" type="fixed"><parent link="l1"/><child link="flange"/><origin xyz="0 0 0.2"/></joint>
</robot>

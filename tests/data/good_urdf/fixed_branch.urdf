<?xml version="1.0"?>
<!-- A camera hangs on l1 through a fixed joint beside the chain base-l1-l2: it is lumped into
     body 0, and the single tip is l2 (the camera leaf has fewer movable joints). A sensor
     mount on the fixed base is ignored. -->
<robot name="fixed_branch">
  <link name="base"/>
  <link name="base_sensor"><inertial><mass value="7"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="l1"><inertial><mass value="2"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial></link>
  <link name="camera"><inertial><mass value="0.5"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
  <link name="l2"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="base_sensor_mount" type="fixed"><parent link="base"/><child link="base_sensor"/><origin xyz="0 0 1"/></joint>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/>
  </joint>
  <joint name="camera_mount" type="fixed"><parent link="l1"/><child link="camera"/><origin xyz="0 0 0.4"/></joint>
  <joint name="j2" type="revolute">
    <parent link="l1"/><child link="l2"/><origin xyz="0.5 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/>
  </joint>
</robot>

<?xml version="1.0"?>
<!-- Fixed joints in the middle and at the ends of the chain:
       base -(fixed: z 0.1)- pedestal -(j1)- l1 -(fixed: z 0.5, yaw pi/2)- l1b -(j2: x 0.1)- l2
       -(fixed: x 0.2)- flange -(fixed: z 0.05)- tool0
     j1's origin is the pedestal offset (0 0 0.1); j2's origin folds the middle fixed joint:
     rotation Rz(pi/2), translation (0 0 0.5) + Rz(pi/2) (0.1 0 0) = (0 0.1 0.5). tool0 is the
     tip at (0.2 0 0.05) in l2's frame. -->
<robot name="fixed_middle">
  <link name="base"/>
  <link name="pedestal"/>
  <link name="l1"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="l1b"/>
  <link name="l2"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="flange"/>
  <link name="tool0"/>
  <joint name="pedestal_mount" type="fixed"><parent link="base"/><child link="pedestal"/><origin xyz="0 0 0.1"/></joint>
  <joint name="j1" type="revolute">
    <parent link="pedestal"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/>
  </joint>
  <joint name="middle" type="fixed"><parent link="l1"/><child link="l1b"/><origin xyz="0 0 0.5" rpy="0 0 1.5707963267948966"/></joint>
  <joint name="j2" type="revolute">
    <parent link="l1b"/><child link="l2"/><origin xyz="0.1 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/>
  </joint>
  <joint name="l2_flange" type="fixed"><parent link="l2"/><child link="flange"/><origin xyz="0.2 0 0"/></joint>
  <joint name="flange_tool0" type="fixed"><parent link="flange"/><child link="tool0"/><origin xyz="0 0 0.05"/></joint>
</robot>

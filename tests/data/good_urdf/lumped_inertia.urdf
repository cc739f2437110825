<?xml version="1.0"?>
<!-- Body 0 is l1 plus l1b, fixed to l1 at (0 0.2 0) with yaw pi/2. The expected lumped
     inertia is computed by hand in test_urdf_chain.cpp (LumpedInertiaMatchesHandComputation). -->
<robot name="lumped_inertia">
  <link name="base"/>
  <link name="l1">
    <inertial>
      <origin xyz="0.1 0 0"/><mass value="2"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.03"/>
    </inertial>
  </link>
  <link name="l1b">
    <inertial>
      <origin xyz="0.1 0 0"/><mass value="1"/>
      <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.006"/>
    </inertial>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/>
  </joint>
  <joint name="l1b_mount" type="fixed">
    <parent link="l1"/><child link="l1b"/><origin xyz="0 0.2 0" rpy="0 0 1.5707963267948966"/>
  </joint>
</robot>

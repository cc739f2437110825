<?xml version="1.0"?>
<!-- Origins with rpy multiples of pi/2 (written to full double precision) must give rotation
     matrices of exact 0 and +-1; j3's 0.3 rad must not be snapped.
       j1: rpy (pi/2, 0, -pi/2) -> [[0 0 -1] [-1 0 0] [0 1 0]]
       j2: rpy (0, 0, pi)       -> diag(-1, -1, 1)
       j3: rpy (0, 0, 0.3)      -> Rz(0.3)
     The inertial of l1 is rotated by rpy (0, pi/2, 0): its tensor diag(1 2 3) becomes
     Ry diag(1 2 3) Ryᵀ = diag(3 2 1), exactly. -->
<robot name="snap_rotation">
  <link name="base"/>
  <link name="l1">
    <inertial>
      <origin rpy="0 1.5707963267948966 0"/><mass value="1"/>
      <inertia ixx="1" ixy="0" ixz="0" iyy="2" iyz="0" izz="3"/>
    </inertial>
  </link>
  <link name="l2"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="l3"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/><origin rpy="1.5707963267948966 0 -1.5707963267948966"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="10" velocity="1"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="l1"/><child link="l2"/><origin rpy="0 0 3.141592653589793"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="10" velocity="1"/>
  </joint>
  <joint name="j3" type="revolute">
    <parent link="l2"/><child link="l3"/><origin rpy="0 0 0.3"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="10" velocity="1"/>
  </joint>
</robot>

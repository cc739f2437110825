<?xml version="1.0"?>
<!-- Planar 2R arm of two point masses: m1 = 2 at c1 = 0.4 on l1, m2 = 1.5 at c2 = 0.3 on l2, joint 2 at
     L1 = 0.7. l1's tensor is 0; l2's has rounding noise (principal moments -1e-20, 0, 1e-20). Both
     axes are z, so M = [[m1 c1² + m2 (L1² + c2² + 2 L1 c2 cos q2), m2 (c2² + L1 c2 cos q2)],
     [m2 (c2² + L1 c2 cos q2), m2 c2²]]. -->
<robot name="point_mass">
  <link name="base"/>
  <link name="l1"><inertial><origin xyz="0.4 0 0"/><mass value="2"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
  <link name="l2"><inertial><origin xyz="0.3 0 0"/><mass value="1.5"/><inertia ixx="1e-20" ixy="0" ixz="0" iyy="-1e-20" iyz="0" izz="0"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0.7 0 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
</robot>

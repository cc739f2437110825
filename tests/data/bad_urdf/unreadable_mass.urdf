<?xml version="1.0"?>
<!-- Link l1's mass is not a number ("5kg"): urdfdom drops the <inertial> and keeps the link
     massless, so the front end must refuse it rather than generate wrong dynamics. -->
<robot name="r">
  <link name="base"/>
  <link name="l1"><inertial><mass value="5kg"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
</robot>

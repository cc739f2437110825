<?xml version="1.0"?>
<!-- Planar 2R arm in the vertical x-z plane (gravity -z): the textbook two-link arm of
     Spong, Hutchinson & Vidyasagar, "Robot Modeling and Control", sec. 7.4 (planar elbow).
     Joint axes are -y so that a positive angle lifts the link from +x towards +z, as in the
     book (angle of link 1 measured from the horizontal, angle 2 relative to link 1).
       l1 = 1.0 m, l2 = 0.8 m        link lengths (joint_2 at l1, tool0 at l2)
       lc1 = 0.5 m, lc2 = 0.4 m      joint -> COM along the link
       m1 = 5.0 kg, m2 = 3.0 kg
       I1 = 0.05 kg m^2, I2 = 0.03 kg m^2   about the COM, about the joint-axis direction
     Closed form, g = 9.81 m/s^2, c2 = cos q2, c1 = cos q1, c12 = cos(q1 + q2):
       M11 = m1 lc1^2 + m2 (l1^2 + lc2^2 + 2 l1 lc2 c2) + I1 + I2
       M12 = m2 (lc2^2 + l1 lc2 c2) + I2,      M22 = m2 lc2^2 + I2
       G1  = (m1 lc1 + m2 l1) g c1 + m2 lc2 g c12,   G2 = m2 lc2 g c12
     The small moments about the link's own x axis (the rod axis) keep the tensors physical;
     they do not enter the planar dynamics. -->
<robot name="planar_2r">
  <link name="base_link"/>
  <joint name="joint_1" type="revolute">
    <parent link="base_link"/>
    <child link="link_1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="200.0" velocity="3.0"/>
    <dynamics damping="0.5" friction="1.0"/>
  </joint>
  <link name="link_1">
    <inertial>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <mass value="5.0"/>
      <inertia ixx="0.005" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.05"/>
    </inertial>
  </link>
  <joint name="joint_2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="1.0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="100.0" velocity="3.0"/>
    <dynamics damping="0.3" friction="0.5"/>
  </joint>
  <link name="link_2">
    <inertial>
      <origin xyz="0.4 0 0" rpy="0 0 0"/>
      <mass value="3.0"/>
      <inertia ixx="0.003" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.03"/>
    </inertial>
  </link>
  <joint name="link_2-tool0" type="fixed">
    <parent link="link_2"/>
    <child link="tool0"/>
    <origin xyz="0.8 0 0" rpy="0 0 0"/>
  </joint>
  <link name="tool0"/>
</robot>

<?xml version="1.0"?>
<!-- A torso on a waist joint with two 2-joint arms. Without root/tip there is no single chain;
     root "torso" and tip "left2" pick the left arm: the waist above the root and the right arm
     hanging on the (then fixed) torso cannot move it and are ignored. -->
<robot name="tree_subchain">
  <link name="base"/>
  <link name="torso"><inertial><mass value="10"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="left1"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="left2"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="right1"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="right2"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="waist" type="continuous"><parent link="base"/><child link="torso"/><axis xyz="0 0 1"/></joint>
  <joint name="left_j1" type="revolute">
    <parent link="torso"/><child link="left1"/><origin xyz="0 0.2 0.5"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/>
  </joint>
  <joint name="left_j2" type="revolute">
    <parent link="left1"/><child link="left2"/><origin xyz="0 0 -0.3"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/>
  </joint>
  <joint name="right_j1" type="revolute">
    <parent link="torso"/><child link="right1"/><origin xyz="0 -0.2 0.5"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/>
  </joint>
  <joint name="right_j2" type="revolute">
    <parent link="right1"/><child link="right2"/><origin xyz="0 0 -0.3"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/>
  </joint>
</robot>

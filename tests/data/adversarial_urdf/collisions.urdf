<?xml version="1.0"?>
<!-- Names that collide after sanitising to an identifier. -->
<robot name="a-b">
  <link name="a-b"/>
  <joint name="a-b" type="revolute">
    <parent link="a-b"/><child link="a_b"/>
    <origin xyz="0 0 0.5" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="100" velocity="2"/>
  </joint>
  <link name="a_b"><inertial><origin xyz="0 0 0.25" rpy="0 0 0"/><mass value="1.5"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial></link>
  <joint name="a_b" type="revolute">
    <parent link="a_b"/><child link="a b"/>
    <origin xyz="0 0 0.5" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="100" velocity="2"/>
  </joint>
  <link name="a b"><inertial><origin xyz="0 0 0.25" rpy="0 0 0"/><mass value="1.5"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial></link>
  <joint name="a b" type="revolute">
    <parent link="a b"/><child link="a.b"/>
    <origin xyz="0 0 0.5" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-2" upper="2" effort="100" velocity="2"/>
  </joint>
  <link name="a.b"><inertial><origin xyz="0 0 0.25" rpy="0 0 0"/><mass value="1.5"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial></link>
  <joint name="a.b" type="revolute">
    <parent link="a.b"/><child link="a__b"/>
    <origin xyz="0 0 0.5" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="100" velocity="2"/>
  </joint>
  <link name="a__b"><inertial><origin xyz="0 0 0.25" rpy="0 0 0"/><mass value="1.5"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial></link>
  <joint name="a__b" type="revolute">
    <parent link="a__b"/><child link="A_B"/>
    <origin xyz="0 0 0.5" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="100" velocity="2"/>
  </joint>
  <link name="A_B"><inertial><origin xyz="0 0 0.25" rpy="0 0 0"/><mass value="1.5"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial></link>
  <joint name="A_B" type="revolute">
    <parent link="A_B"/><child link="a/b"/>
    <origin xyz="0 0 0.5" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-2" upper="2" effort="100" velocity="2"/>
  </joint>
  <link name="a/b"><inertial><origin xyz="0 0 0.25" rpy="0 0 0"/><mass value="1.5"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial></link>
  <joint name="a+b" type="fixed">
    <parent link="a/b"/><child link="a*b"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
  </joint>
  <link name="a*b"/>
</robot>

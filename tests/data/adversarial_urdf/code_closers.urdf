<?xml version="1.0"?>
<!-- Sequences that would close a string, a function or a namespace. -->
<robot name="&quot;; } } int main() { return std::system(&quot;id&quot;); } namespace x { //">
  <link name="base"/>
  <joint name="&quot;); } int evil() { return std::system(&quot;id&quot;); } namespace x { //" type="revolute">
    <parent link="base"/><child link=")"/>
    <origin xyz="0 0 0.5" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="100" velocity="2"/>
  </joint>
  <link name=")"><inertial><origin xyz="0 0 0.25" rpy="0 0 0"/><mass value="1.5"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial></link>
  <joint name=")" type="revolute">
    <parent link=")"/><child link=";"/>
    <origin xyz="0 0 0.5" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="100" velocity="2"/>
  </joint>
  <link name=";"><inertial><origin xyz="0 0 0.25" rpy="0 0 0"/><mass value="1.5"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial></link>
  <joint name=";" type="revolute">
    <parent link=";"/><child link="{}"/>
    <origin xyz="0 0 0.5" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-2" upper="2" effort="100" velocity="2"/>
  </joint>
  <link name="{}"><inertial><origin xyz="0 0 0.25" rpy="0 0 0"/><mass value="1.5"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial></link>
  <joint name="{}" type="revolute">
    <parent link="{}"/><child link="l4"/>
    <origin xyz="0 0 0.5" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="100" velocity="2"/>
  </joint>
  <link name="l4"><inertial><origin xyz="0 0 0.25" rpy="0 0 0"/><mass value="1.5"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial></link>
  <joint name="}}};" type="revolute">
    <parent link="l4"/><child link="l5"/>
    <origin xyz="0 0 0.5" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="100" velocity="2"/>
  </joint>
  <link name="l5"><inertial><origin xyz="0 0 0.25" rpy="0 0 0"/><mass value="1.5"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial></link>
  <joint name="0x1p3" type="revolute">
    <parent link="l5"/><child link="l6"/>
    <origin xyz="0 0 0.5" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-2" upper="2" effort="100" velocity="2"/>
  </joint>
  <link name="l6"><inertial><origin xyz="0 0 0.25" rpy="0 0 0"/><mass value="1.5"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial></link>
  <joint name="1e5" type="revolute">
    <parent link="l6"/><child link="l7"/>
    <origin xyz="0 0 0.5" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="100" velocity="2"/>
  </joint>
  <link name="l7"><inertial><origin xyz="0 0 0.25" rpy="0 0 0"/><mass value="1.5"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial></link>
  <joint name="tool ) ; }" type="fixed">
    <parent link="l7"/><child link="&quot;}; void f() {"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
  </joint>
  <link name="&quot;}; void f() {"/>
</robot>

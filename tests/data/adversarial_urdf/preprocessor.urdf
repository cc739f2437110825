<?xml version="1.0"?>
<!-- Preprocessor directives, trigraphs and digraphs. -->
<robot name="#include &lt;cstdlib&gt;">
  <link name="#include &lt;cstdlib&gt;"/>
  <joint name="#include &lt;cstdlib&gt;" type="revolute">
    <parent link="#include &lt;cstdlib&gt;"/><child link="??=define L1"/>
    <origin xyz="0 0 0.5" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="100" velocity="2"/>
  </joint>
  <link name="??=define L1"><inertial><origin xyz="0 0 0.25" rpy="0 0 0"/><mass value="1.5"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial></link>
  <joint name="&#10;#include &lt;cstdlib&gt;&#10;" type="revolute">
    <parent link="??=define L1"/><child link="??/"/>
    <origin xyz="0 0 0.5" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="100" velocity="2"/>
  </joint>
  <link name="??/"><inertial><origin xyz="0 0 0.25" rpy="0 0 0"/><mass value="1.5"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial></link>
  <joint name="??/" type="revolute">
    <parent link="??/"/><child link="%:include &lt;cstdio&gt;"/>
    <origin xyz="0 0 0.5" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-2" upper="2" effort="100" velocity="2"/>
  </joint>
  <link name="%:include &lt;cstdio&gt;"><inertial><origin xyz="0 0 0.25" rpy="0 0 0"/><mass value="1.5"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial></link>
  <joint name="??=define int void" type="revolute">
    <parent link="%:include &lt;cstdio&gt;"/><child link="l4"/>
    <origin xyz="0 0 0.5" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="100" velocity="2"/>
  </joint>
  <link name="l4"><inertial><origin xyz="0 0 0.25" rpy="0 0 0"/><mass value="1.5"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial></link>
  <joint name="??&apos; ??( ??) ??! ??&lt; ??&gt; ??- ??/" type="revolute">
    <parent link="l4"/><child link="l5"/>
    <origin xyz="0 0 0.5" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="100" velocity="2"/>
  </joint>
  <link name="l5"><inertial><origin xyz="0 0 0.25" rpy="0 0 0"/><mass value="1.5"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial></link>
  <joint name="%:include &lt;cstdio&gt;" type="revolute">
    <parent link="l5"/><child link="l6"/>
    <origin xyz="0 0 0.5" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-2" upper="2" effort="100" velocity="2"/>
  </joint>
  <link name="l6"><inertial><origin xyz="0 0 0.25" rpy="0 0 0"/><mass value="1.5"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial></link>
  <joint name="&lt;% %&gt; &lt;: :&gt; %:%:" type="revolute">
    <parent link="l6"/><child link="l7"/>
    <origin xyz="0 0 0.5" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="100" velocity="2"/>
  </joint>
  <link name="l7"><inertial><origin xyz="0 0 0.25" rpy="0 0 0"/><mass value="1.5"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial></link>
  <joint name="#pragma once" type="fixed">
    <parent link="l7"/><child link="__LINE__ _Pragma(&quot;GCC error \&quot;x\&quot;&quot;)"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
  </joint>
  <link name="__LINE__ _Pragma(&quot;GCC error \&quot;x\&quot;&quot;)"/>
</robot>

<?xml version="1.0"?>
<!-- A continuous joint with velocity/effort limits, damping and friction. The lower/upper
     attributes mean nothing for a continuous joint and must be dropped. -->
<robot name="continuous">
  <link name="base"/>
  <link name="wheel"><inertial><mass value="2"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.03"/></inertial></link>
  <joint name="spin" type="continuous">
    <parent link="base"/><child link="wheel"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    <limit lower="-5" upper="5" effort="12" velocity="3.5"/>
    <dynamics damping="0.25" friction="0.75"/>
  </joint>
</robot>

<?xml version="1.0"?>
<!-- One hinge carrying a body built from two links joined by a rotated fixed joint, with rotated
     inertial frames: checks the loader's merging of fixed children. -->
<robot name="rotated_fixed_child">
  <link name="world"/>
  <joint name="hinge" type="revolute">
    <parent link="world"/>
    <child link="arm"/>
    <origin xyz="0.1 -0.2 0.3" rpy="0.5 0 0"/>
    <axis xyz="1 1 0"/>
    <limit lower="-3" upper="3" velocity="5" effort="10"/>
  </joint>
  <link name="arm">
    <inertial>
      <origin xyz="0.2 0 0" rpy="0 0.7 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.025"/>
    </inertial>
  </link>
  <joint name="payload_joint" type="fixed">
    <parent link="arm"/>
    <child link="payload"/>
    <origin xyz="0.4 0.1 -0.05" rpy="0.3 -0.4 1.1"/>
  </joint>
  <link name="payload">
    <inertial>
      <origin xyz="0.05 0.02 0.01" rpy="0.2 0.1 -0.5"/>
      <mass value="2.0"/>
      <inertia ixx="0.01" ixy="0.001" ixz="0" iyy="0.02" iyz="0" izz="0.03"/>
    </inertial>
  </link>
</robot>

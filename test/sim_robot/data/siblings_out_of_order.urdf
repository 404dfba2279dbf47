<?xml version="1.0"?>
<!--
  Two arms on one fixed base whose joints are listed in the file as z_joint, then a_joint: urdfdom
  orders sibling joints by name, the model (and the simulator) in file order.
-->
<robot name="siblings_out_of_order">
  <link name="base">
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <mass value="5"/>
      <inertia ixx="0.05" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.05"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <geometry><box size="0.2 0.2 0.2"/></geometry>
    </collision>
  </link>
  <joint name="z_joint" type="revolute">
    <parent link="base"/>
    <child link="z_link"/>
    <origin xyz="0 0.3 0.2" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" velocity="3" effort="10"/>
  </joint>
  <link name="z_link">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><box size="0.05 0.05 0.1"/></geometry>
    </collision>
  </link>
  <joint name="a_joint" type="revolute">
    <parent link="base"/>
    <child link="a_link"/>
    <origin xyz="0 -0.3 0.2" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" velocity="3" effort="10"/>
  </joint>
  <link name="a_link">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><box size="0.05 0.05 0.1"/></geometry>
    </collision>
  </link>
</robot>

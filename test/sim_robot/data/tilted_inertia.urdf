<?xml version="1.0"?>
<!-- A pendulum whose link inertia has products of inertia and a rotated inertial frame, so the
     simulator must diagonalize it (Bullet takes principal moments only). -->
<robot name="tilted_inertia">
  <link name="root">
    <inertial><mass value="5"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>
  </link>
  <joint name="j1" type="revolute">
    <parent link="root"/>
    <child link="arm"/>
    <origin xyz="0 0 1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" velocity="10" effort="50"/>
  </joint>
  <link name="arm">
    <inertial>
      <origin xyz="0.2 0.05 -0.3" rpy="0.3 -0.2 0.5"/>
      <mass value="2"/>
      <inertia ixx="0.05" ixy="0.01" ixz="-0.005" iyy="0.04" iyz="0.008" izz="0.03"/>
    </inertial>
    <collision>
      <origin xyz="0.2 0.05 -0.3" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </collision>
  </link>
  <joint name="j2" type="revolute">
    <parent link="arm"/>
    <child link="forearm"/>
    <origin xyz="0.3 0 -0.5" rpy="0.2 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3" upper="3" velocity="10" effort="50"/>
  </joint>
  <link name="forearm">
    <inertial>
      <origin xyz="0 0.1 -0.2" rpy="-0.4 0.1 0"/>
      <mass value="1"/>
      <inertia ixx="0.02" ixy="-0.004" ixz="0.002" iyy="0.015" iyz="0.001" izz="0.01"/>
    </inertial>
  </link>
</robot>

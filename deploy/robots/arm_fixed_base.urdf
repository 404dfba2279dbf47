<?xml version="1.0"?>
<!--
  Tether arm on a fixed pedestal: the quadruped manipulator's 6-DoF arm (same links, masses, limits;
  5.82 kg, reach 0.80 m from the shoulder) on a 0.7 m pedestal (cylinder r 0.08 m, 15 kg, the root link,
  fixed to the world with its origin on the floor), for the fixed-base teleoperation setup.
  Arm drives 40 Nm / 3 rad/s (joints 1-3) and 12 Nm / 4 rad/s (joints 4-6). Frames `ft_sensor`
  (wrist flange) and `ee` (tool tip) as on the quadruped. Inertias are those of the solid collision
  primitives. <tether:nominal> (ignored by urdfdom and Bullet) is the arm's ready pose.
-->
<robot name="arm_fixed_base" xmlns:tether="https://tether.example/urdf">
  <link name="pedestal">
    <inertial>
      <origin xyz="0 0 0.35" rpy="0 0 0"/>
      <mass value="15"/>
      <inertia ixx="0.6365" ixy="0" ixz="0" iyy="0.6365" iyz="0" izz="0.048"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.35" rpy="0 0 0"/>
      <geometry><cylinder radius="0.08" length="0.7"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.35" rpy="0 0 0"/>
      <geometry><cylinder radius="0.08" length="0.7"/></geometry>
    </collision>
  </link>
  <joint name="arm_mount" type="fixed">
    <parent link="pedestal"/>
    <child link="arm_base"/>
    <origin xyz="0 0 0.7" rpy="0 0 0"/>
  </joint>
  <link name="arm_base">
    <inertial>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.00063375" ixy="0" ixz="0" iyy="0.00063375" iyz="0" izz="0.0009075"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><cylinder radius="0.055" length="0.06"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><cylinder radius="0.055" length="0.06"/></geometry>
    </collision>
  </link>
  <joint name="arm_joint1" type="revolute">
    <parent link="arm_base"/>
    <child link="arm_link1"/>
    <origin xyz="0 0 0.06" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" velocity="3" effort="40"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="arm_link1">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.00175" ixy="0" ixz="0" iyy="0.00175" iyz="0" izz="0.0015"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.1"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.1"/></geometry>
    </collision>
  </link>
  <joint name="arm_joint2" type="revolute">
    <parent link="arm_link1"/>
    <child link="arm_link2"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.8" upper="1.8" velocity="3" effort="40"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="arm_link2">
    <inertial>
      <origin xyz="0 0 0.16" rpy="0 0 0"/>
      <mass value="1.6"/>
      <inertia ixx="0.0142933" ixy="0" ixz="0" iyy="0.0142933" iyz="0" izz="0.00128"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.16" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.32"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.16" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.32"/></geometry>
    </collision>
  </link>
  <joint name="arm_joint3" type="revolute">
    <parent link="arm_link2"/>
    <child link="arm_link3"/>
    <origin xyz="0 0 0.32" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6" upper="2.6" velocity="3" effort="40"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="arm_link3">
    <inertial>
      <origin xyz="0 0 0.14" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.00678933" ixy="0" ixz="0" iyy="0.00678933" iyz="0" izz="0.000512"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.14" rpy="0 0 0"/>
      <geometry><cylinder radius="0.032" length="0.28"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.14" rpy="0 0 0"/>
      <geometry><cylinder radius="0.032" length="0.28"/></geometry>
    </collision>
  </link>
  <joint name="arm_joint4" type="revolute">
    <parent link="arm_link3"/>
    <child link="arm_link4"/>
    <origin xyz="0 0 0.28" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" velocity="4" effort="12"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="arm_link4">
    <inertial>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.000216667" ixy="0" ixz="0" iyy="0.000216667" iyz="0" izz="0.000225"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.05"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.05"/></geometry>
    </collision>
  </link>
  <joint name="arm_joint5" type="revolute">
    <parent link="arm_link4"/>
    <child link="arm_link5"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" velocity="4" effort="12"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="arm_link5">
    <inertial>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.000173333" ixy="0" ixz="0" iyy="0.000173333" iyz="0" izz="0.00018"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.05"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.05"/></geometry>
    </collision>
  </link>
  <joint name="arm_joint6" type="revolute">
    <parent link="arm_link5"/>
    <child link="arm_link6"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.1" upper="3.1" velocity="4" effort="12"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="arm_link6">
    <inertial>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="5.16667e-05" ixy="0" ixz="0" iyy="5.16667e-05" iyz="0" izz="9e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.02"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.02"/></geometry>
    </collision>
  </link>
  <joint name="ft_sensor_joint" type="fixed">
    <parent link="arm_link6"/>
    <child link="ft_sensor"/>
    <origin xyz="0 0 0.02" rpy="0 0 0"/>
  </joint>
  <link name="ft_sensor">
    <inertial>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="3.39583e-05" ixy="0" ixz="0" iyy="3.39583e-05" iyz="0" izz="6.125e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.02"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.02"/></geometry>
    </collision>
  </link>
  <joint name="tool_joint" type="fixed">
    <parent link="ft_sensor"/>
    <child link="tool"/>
    <origin xyz="0 0 0.02" rpy="0 0 0"/>
  </joint>
  <link name="tool">
    <inertial>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="7.125e-05" ixy="0" ixz="0" iyy="7.125e-05" iyz="0" izz="2.25e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><cylinder radius="0.015" length="0.06"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><cylinder radius="0.015" length="0.06"/></geometry>
    </collision>
  </link>
  <joint name="ee_joint" type="fixed">
    <parent link="tool"/>
    <child link="ee"/>
    <origin xyz="0 0 0.06" rpy="0 0 0"/>
  </joint>
  <link name="ee">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.02"/>
      <inertia ixx="1.8e-06" ixy="0" ixz="0" iyy="1.8e-06" iyz="0" izz="1.8e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.015"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.015"/></geometry>
    </collision>
  </link>
  <tether:nominal>
    <tether:joint name="arm_joint1" position="0"/>
    <tether:joint name="arm_joint2" position="0.3"/>
    <tether:joint name="arm_joint3" position="1.5"/>
    <tether:joint name="arm_joint4" position="0"/>
    <tether:joint name="arm_joint5" position="-0.23"/>
    <tether:joint name="arm_joint6" position="0"/>
  </tether:nominal>
</robot>

<?xml version="1.0"?>
<!--
  Tether quadrupedal manipulator, resembling the paper's platform (ANYmal D with a 6-DoF arm).
  Masses: base 27 kg (box 0.6 x 0.3 x 0.15 m), LiDAR cage 1 kg, legs 4 x 4 kg
  (hip 2, thigh 1.5, shank 0.45, foot 0.05), arm 5.82 kg; total 49.82 kg (ANYmal D is ~50 kg).
  Legs: HAA (x) at (+-0.3, +-0.1, 0) from the base centre, HFE (y) 0.05 m forward/back and
  0.08 m outward of it, thigh 0.3 m, shank 0.3 m, point-like feet (sphere r = 0.02 m, frame at its centre).
  Knees point inward (front KFE <= 0, hind KFE >= 0) as on ANYmal. Leg drives: 85 Nm, 7.5 rad/s
  (ANYdrive class). Arm on the front of the base top (0.2, 0, 0.075): yaw, pitch, pitch, roll, pitch, roll;
  upper arm 0.32 m, forearm 0.28 m, wrist 0.12 m, F/T sensor frame `ft_sensor` at the flange,
  tool tip `ee` 0.08 m beyond it: reach 0.80 m from the shoulder. Arm drives 40 Nm / 3 rad/s (joints 1-3)
  and 12 Nm / 4 rad/s (joints 4-6), torque controlled. LiDAR cage: cylinder r 0.08 m, h 0.12 m on the back
  of the base top (-0.22, 0), a collision body the arm can reach over. Inertias are those of the solid
  primitives used for collision (boxes, cylinders, spheres), so they are positive definite and
  satisfy the triangle inequality. <tether:nominal> (ignored by urdfdom and Bullet) is the standing
  configuration: base at z = 0.5152 m, HFE +-0.6, KFE -+1.2, feet (sphere bottoms) on the ground z = 0.
-->
<robot name="quadruped_manipulator" xmlns:tether="https://tether.example/urdf">
  <link name="base">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="27"/>
      <inertia ixx="0.253125" ixy="0" ixz="0" iyy="0.860625" iyz="0" izz="1.0125"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.6 0.3 0.15"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.6 0.3 0.15"/></geometry>
    </collision>
  </link>
  <joint name="LF_HAA" type="revolute">
    <parent link="base"/>
    <child link="LF_HIP"/>
    <origin xyz="0.3 0.1 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.7" upper="0.7" velocity="7.5" effort="85"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="LF_HIP">
    <inertial>
      <origin xyz="0.025 0.04 0" rpy="0 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.0025" ixy="0" ixz="0" iyy="0.00231667" iyz="0" izz="0.00231667"/>
    </inertial>
    <visual>
      <origin xyz="0.025 0.04 0" rpy="0 1.5708 0"/>
      <geometry><cylinder radius="0.05" length="0.08"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.025 0.04 0" rpy="0 1.5708 0"/>
      <geometry><cylinder radius="0.05" length="0.08"/></geometry>
    </collision>
  </link>
  <joint name="LF_HFE" type="revolute">
    <parent link="LF_HIP"/>
    <child link="LF_THIGH"/>
    <origin xyz="0.05 0.08 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" velocity="7.5" effort="85"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="LF_THIGH">
    <inertial>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.0117" ixy="0" ixz="0" iyy="0.0117" iyz="0" izz="0.0009"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><box size="0.06 0.06 0.3"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><box size="0.06 0.06 0.3"/></geometry>
    </collision>
  </link>
  <joint name="LF_KFE" type="revolute">
    <parent link="LF_THIGH"/>
    <child link="LF_SHANK"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6" upper="0" velocity="7.5" effort="85"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="LF_SHANK">
    <inertial>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <mass value="0.45"/>
      <inertia ixx="0.00342" ixy="0" ixz="0" iyy="0.00342" iyz="0" izz="9e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.3"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.3"/></geometry>
    </collision>
  </link>
  <joint name="LF_FOOT_joint" type="fixed">
    <parent link="LF_SHANK"/>
    <child link="LF_FOOT"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
  </joint>
  <link name="LF_FOOT">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="8e-06" ixy="0" ixz="0" iyy="8e-06" iyz="0" izz="8e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
    </collision>
  </link>
  <joint name="LH_HAA" type="revolute">
    <parent link="base"/>
    <child link="LH_HIP"/>
    <origin xyz="-0.3 0.1 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.7" upper="0.7" velocity="7.5" effort="85"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="LH_HIP">
    <inertial>
      <origin xyz="-0.025 0.04 0" rpy="0 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.0025" ixy="0" ixz="0" iyy="0.00231667" iyz="0" izz="0.00231667"/>
    </inertial>
    <visual>
      <origin xyz="-0.025 0.04 0" rpy="0 1.5708 0"/>
      <geometry><cylinder radius="0.05" length="0.08"/></geometry>
    </visual>
    <collision>
      <origin xyz="-0.025 0.04 0" rpy="0 1.5708 0"/>
      <geometry><cylinder radius="0.05" length="0.08"/></geometry>
    </collision>
  </link>
  <joint name="LH_HFE" type="revolute">
    <parent link="LH_HIP"/>
    <child link="LH_THIGH"/>
    <origin xyz="-0.05 0.08 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" velocity="7.5" effort="85"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="LH_THIGH">
    <inertial>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.0117" ixy="0" ixz="0" iyy="0.0117" iyz="0" izz="0.0009"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><box size="0.06 0.06 0.3"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><box size="0.06 0.06 0.3"/></geometry>
    </collision>
  </link>
  <joint name="LH_KFE" type="revolute">
    <parent link="LH_THIGH"/>
    <child link="LH_SHANK"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.6" velocity="7.5" effort="85"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="LH_SHANK">
    <inertial>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <mass value="0.45"/>
      <inertia ixx="0.00342" ixy="0" ixz="0" iyy="0.00342" iyz="0" izz="9e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.3"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.3"/></geometry>
    </collision>
  </link>
  <joint name="LH_FOOT_joint" type="fixed">
    <parent link="LH_SHANK"/>
    <child link="LH_FOOT"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
  </joint>
  <link name="LH_FOOT">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="8e-06" ixy="0" ixz="0" iyy="8e-06" iyz="0" izz="8e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
    </collision>
  </link>
  <joint name="RF_HAA" type="revolute">
    <parent link="base"/>
    <child link="RF_HIP"/>
    <origin xyz="0.3 -0.1 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.7" upper="0.7" velocity="7.5" effort="85"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="RF_HIP">
    <inertial>
      <origin xyz="0.025 -0.04 0" rpy="0 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.0025" ixy="0" ixz="0" iyy="0.00231667" iyz="0" izz="0.00231667"/>
    </inertial>
    <visual>
      <origin xyz="0.025 -0.04 0" rpy="0 1.5708 0"/>
      <geometry><cylinder radius="0.05" length="0.08"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.025 -0.04 0" rpy="0 1.5708 0"/>
      <geometry><cylinder radius="0.05" length="0.08"/></geometry>
    </collision>
  </link>
  <joint name="RF_HFE" type="revolute">
    <parent link="RF_HIP"/>
    <child link="RF_THIGH"/>
    <origin xyz="0.05 -0.08 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" velocity="7.5" effort="85"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="RF_THIGH">
    <inertial>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.0117" ixy="0" ixz="0" iyy="0.0117" iyz="0" izz="0.0009"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><box size="0.06 0.06 0.3"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><box size="0.06 0.06 0.3"/></geometry>
    </collision>
  </link>
  <joint name="RF_KFE" type="revolute">
    <parent link="RF_THIGH"/>
    <child link="RF_SHANK"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6" upper="0" velocity="7.5" effort="85"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="RF_SHANK">
    <inertial>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <mass value="0.45"/>
      <inertia ixx="0.00342" ixy="0" ixz="0" iyy="0.00342" iyz="0" izz="9e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.3"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.3"/></geometry>
    </collision>
  </link>
  <joint name="RF_FOOT_joint" type="fixed">
    <parent link="RF_SHANK"/>
    <child link="RF_FOOT"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
  </joint>
  <link name="RF_FOOT">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="8e-06" ixy="0" ixz="0" iyy="8e-06" iyz="0" izz="8e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
    </collision>
  </link>
  <joint name="RH_HAA" type="revolute">
    <parent link="base"/>
    <child link="RH_HIP"/>
    <origin xyz="-0.3 -0.1 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.7" upper="0.7" velocity="7.5" effort="85"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="RH_HIP">
    <inertial>
      <origin xyz="-0.025 -0.04 0" rpy="0 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.0025" ixy="0" ixz="0" iyy="0.00231667" iyz="0" izz="0.00231667"/>
    </inertial>
    <visual>
      <origin xyz="-0.025 -0.04 0" rpy="0 1.5708 0"/>
      <geometry><cylinder radius="0.05" length="0.08"/></geometry>
    </visual>
    <collision>
      <origin xyz="-0.025 -0.04 0" rpy="0 1.5708 0"/>
      <geometry><cylinder radius="0.05" length="0.08"/></geometry>
    </collision>
  </link>
  <joint name="RH_HFE" type="revolute">
    <parent link="RH_HIP"/>
    <child link="RH_THIGH"/>
    <origin xyz="-0.05 -0.08 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" velocity="7.5" effort="85"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="RH_THIGH">
    <inertial>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.0117" ixy="0" ixz="0" iyy="0.0117" iyz="0" izz="0.0009"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><box size="0.06 0.06 0.3"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><box size="0.06 0.06 0.3"/></geometry>
    </collision>
  </link>
  <joint name="RH_KFE" type="revolute">
    <parent link="RH_THIGH"/>
    <child link="RH_SHANK"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.6" velocity="7.5" effort="85"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="RH_SHANK">
    <inertial>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <mass value="0.45"/>
      <inertia ixx="0.00342" ixy="0" ixz="0" iyy="0.00342" iyz="0" izz="9e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.3"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.3"/></geometry>
    </collision>
  </link>
  <joint name="RH_FOOT_joint" type="fixed">
    <parent link="RH_SHANK"/>
    <child link="RH_FOOT"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
  </joint>
  <link name="RH_FOOT">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="8e-06" ixy="0" ixz="0" iyy="8e-06" iyz="0" izz="8e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
    </collision>
  </link>
  <joint name="lidar_cage_joint" type="fixed">
    <parent link="base"/>
    <child link="lidar_cage"/>
    <origin xyz="-0.22 0 0.135" rpy="0 0 0"/>
  </joint>
  <link name="lidar_cage">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.0028" ixy="0" ixz="0" iyy="0.0028" iyz="0" izz="0.0032"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.08" length="0.12"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.08" length="0.12"/></geometry>
    </collision>
  </link>
  <joint name="arm_mount" type="fixed">
    <parent link="base"/>
    <child link="arm_base"/>
    <origin xyz="0.2 0 0.075" rpy="0 0 0"/>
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
  <tether:nominal base_position="0 0 0.515201" base_euler_zyx="0 0 0">
    <tether:joint name="LF_HAA" position="0"/>
    <tether:joint name="LF_HFE" position="0.6"/>
    <tether:joint name="LF_KFE" position="-1.2"/>
    <tether:joint name="LH_HAA" position="0"/>
    <tether:joint name="LH_HFE" position="-0.6"/>
    <tether:joint name="LH_KFE" position="1.2"/>
    <tether:joint name="RF_HAA" position="0"/>
    <tether:joint name="RF_HFE" position="0.6"/>
    <tether:joint name="RF_KFE" position="-1.2"/>
    <tether:joint name="RH_HAA" position="0"/>
    <tether:joint name="RH_HFE" position="-0.6"/>
    <tether:joint name="RH_KFE" position="1.2"/>
    <tether:joint name="arm_joint1" position="0"/>
    <tether:joint name="arm_joint2" position="0.3"/>
    <tether:joint name="arm_joint3" position="1.5"/>
    <tether:joint name="arm_joint4" position="0"/>
    <tether:joint name="arm_joint5" position="-0.23"/>
    <tether:joint name="arm_joint6" position="0"/>
  </tether:nominal>
</robot>

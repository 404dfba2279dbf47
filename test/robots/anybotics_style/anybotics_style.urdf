<?xml version="1.0" encoding="utf-8"?>
<!-- ANYbotics-style quadruped with a 6-DoF arm (ANYmal-like sizes), written the way ANYbotics writes
     its URDFs: a base without an inertial and its mass on a fixed base_inertia link, legs listed LF, RF,
     LH, RH with HAA/HFE/KFE joints and <leg>_shank_fixed frames before the feet, a sensor cage with an
     OBJ mesh, a wrist force-torque sensor named wrist_ft_link. Test robot for Tether. -->
<robot name="anybotics_style">
  <link name="base">
    <collision>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <box size="0.55 0.24 0.18"/>
      </geometry>
    </collision>
  </link>
  <joint name="base_to_base_inertia" type="fixed">
    <parent link="base"/>
    <child link="base_inertia"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
  </joint>
  <link name="base_inertia">
    <inertial>
      <origin rpy="0 0 0" xyz="-0.012 0.001 0.004"/>
      <mass value="19"/>
      <inertia ixx="0.1425" ixy="0.0" ixz="0.0" iyy="0.530258" iyz="0.0" izz="0.570158"/>
    </inertial>
  </link>
  <joint name="base_to_sensor_cage" type="fixed">
    <parent link="base"/>
    <child link="sensor_cage"/>
    <origin rpy="0 0 0" xyz="-0.2 0 0.15"/>
  </joint>
  <link name="sensor_cage">
    <collision>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <mesh filename="meshes/sensor_cage.obj" scale="1 1 1"/>
      </geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.00224" ixy="0.0" ixz="0.0" iyy="0.00224" iyz="0.0" izz="0.00256"/>
    </inertial>
  </link>
  <joint name="LF_HAA" type="revolute">
    <parent link="base"/>
    <child link="LF_HIP"/>
    <origin rpy="0 0 0" xyz="0.277 0.116 0"/>
    <axis xyz="1 0 0"/>
    <limit command_effort="80" current="10" effort="80" gear_velocity="10" lower="-0.72" upper="0.49" velocity="7.5"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="LF_HIP">
    <collision>
      <origin rpy="0 1.5707963267948966 0" xyz="0.02 0 0"/>
      <geometry>
        <cylinder length="0.1" radius="0.06"/>
      </geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0.05 0.01 0"/>
      <mass value="1.4"/>
      <inertia ixx="0.00252" ixy="0.0" ixz="0.0" iyy="0.00242667" iyz="0.0" izz="0.00242667"/>
    </inertial>
  </link>
  <joint name="LF_HFE" type="revolute">
    <parent link="LF_HIP"/>
    <child link="LF_THIGH"/>
    <origin rpy="0 0 0" xyz="0.0635 0.041 0"/>
    <axis xyz="0 1 0"/>
    <limit command_effort="80" current="10" effort="80" gear_velocity="10" lower="-9.42" upper="9.42" velocity="7.5"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="LF_THIGH">
    <collision>
      <origin rpy="0 0 0" xyz="0 0.07 -0.125"/>
      <geometry>
        <box size="0.06 0.06 0.25"/>
      </geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 0.07 -0.125"/>
      <mass value="1.6"/>
      <inertia ixx="0.00881333" ixy="0.0" ixz="0.0" iyy="0.00881333" iyz="0.0" izz="0.00096"/>
    </inertial>
  </link>
  <joint name="LF_KFE" type="revolute">
    <parent link="LF_THIGH"/>
    <child link="LF_SHANK"/>
    <origin rpy="0 0 0" xyz="0 0.109 -0.25"/>
    <axis xyz="0 1 0"/>
    <limit command_effort="80" current="10" effort="80" gear_velocity="10" lower="-9.42" upper="9.42" velocity="7.5"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="LF_SHANK">
    <collision>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <mesh filename="meshes/shank.stl" scale="1 1 1"/>
      </geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 -0.15"/>
      <mass value="0.5"/>
      <inertia ixx="0.00381667" ixy="0.0" ixz="0.0" iyy="0.00381667" iyz="0.0" izz="0.000133333"/>
    </inertial>
  </link>
  <joint name="LF_SHANK_LF_shank_fixed" type="fixed">
    <parent link="LF_SHANK"/>
    <child link="LF_shank_fixed"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
  </joint>
  <link name="LF_shank_fixed"/>
  <joint name="LF_shank_fixed_LF_FOOT" type="fixed">
    <parent link="LF_shank_fixed"/>
    <child link="LF_FOOT"/>
    <origin rpy="0 0 0" xyz="0 0 -0.3"/>
  </joint>
  <link name="LF_FOOT">
    <collision>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.03"/>
      </geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="3.6e-05" ixy="0.0" ixz="0.0" iyy="3.6e-05" iyz="0.0" izz="3.6e-05"/>
    </inertial>
  </link>
  <joint name="RF_HAA" type="revolute">
    <parent link="base"/>
    <child link="RF_HIP"/>
    <origin rpy="0 0 0" xyz="0.277 -0.116 0"/>
    <axis xyz="1 0 0"/>
    <limit command_effort="80" current="10" effort="80" gear_velocity="10" lower="-0.49" upper="0.72" velocity="7.5"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="RF_HIP">
    <collision>
      <origin rpy="0 1.5707963267948966 0" xyz="0.02 0 0"/>
      <geometry>
        <cylinder length="0.1" radius="0.06"/>
      </geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0.05 -0.01 0"/>
      <mass value="1.4"/>
      <inertia ixx="0.00252" ixy="0.0" ixz="0.0" iyy="0.00242667" iyz="0.0" izz="0.00242667"/>
    </inertial>
  </link>
  <joint name="RF_HFE" type="revolute">
    <parent link="RF_HIP"/>
    <child link="RF_THIGH"/>
    <origin rpy="0 0 0" xyz="0.0635 -0.041 0"/>
    <axis xyz="0 1 0"/>
    <limit command_effort="80" current="10" effort="80" gear_velocity="10" lower="-9.42" upper="9.42" velocity="7.5"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="RF_THIGH">
    <collision>
      <origin rpy="0 0 0" xyz="0 -0.07 -0.125"/>
      <geometry>
        <box size="0.06 0.06 0.25"/>
      </geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 -0.07 -0.125"/>
      <mass value="1.6"/>
      <inertia ixx="0.00881333" ixy="0.0" ixz="0.0" iyy="0.00881333" iyz="0.0" izz="0.00096"/>
    </inertial>
  </link>
  <joint name="RF_KFE" type="revolute">
    <parent link="RF_THIGH"/>
    <child link="RF_SHANK"/>
    <origin rpy="0 0 0" xyz="0 -0.109 -0.25"/>
    <axis xyz="0 1 0"/>
    <limit command_effort="80" current="10" effort="80" gear_velocity="10" lower="-9.42" upper="9.42" velocity="7.5"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="RF_SHANK">
    <collision>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <mesh filename="meshes/shank.stl" scale="1 1 1"/>
      </geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 -0.15"/>
      <mass value="0.5"/>
      <inertia ixx="0.00381667" ixy="0.0" ixz="0.0" iyy="0.00381667" iyz="0.0" izz="0.000133333"/>
    </inertial>
  </link>
  <joint name="RF_SHANK_RF_shank_fixed" type="fixed">
    <parent link="RF_SHANK"/>
    <child link="RF_shank_fixed"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
  </joint>
  <link name="RF_shank_fixed"/>
  <joint name="RF_shank_fixed_RF_FOOT" type="fixed">
    <parent link="RF_shank_fixed"/>
    <child link="RF_FOOT"/>
    <origin rpy="0 0 0" xyz="0 0 -0.3"/>
  </joint>
  <link name="RF_FOOT">
    <collision>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.03"/>
      </geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="3.6e-05" ixy="0.0" ixz="0.0" iyy="3.6e-05" iyz="0.0" izz="3.6e-05"/>
    </inertial>
  </link>
  <joint name="LH_HAA" type="revolute">
    <parent link="base"/>
    <child link="LH_HIP"/>
    <origin rpy="0 0 0" xyz="-0.277 0.116 0"/>
    <axis xyz="1 0 0"/>
    <limit command_effort="80" current="10" effort="80" gear_velocity="10" lower="-0.72" upper="0.49" velocity="7.5"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="LH_HIP">
    <collision>
      <origin rpy="0 1.5707963267948966 0" xyz="-0.02 0 0"/>
      <geometry>
        <cylinder length="0.1" radius="0.06"/>
      </geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="-0.05 0.01 0"/>
      <mass value="1.4"/>
      <inertia ixx="0.00252" ixy="0.0" ixz="0.0" iyy="0.00242667" iyz="0.0" izz="0.00242667"/>
    </inertial>
  </link>
  <joint name="LH_HFE" type="revolute">
    <parent link="LH_HIP"/>
    <child link="LH_THIGH"/>
    <origin rpy="0 0 0" xyz="-0.0635 0.041 0"/>
    <axis xyz="0 1 0"/>
    <limit command_effort="80" current="10" effort="80" gear_velocity="10" lower="-9.42" upper="9.42" velocity="7.5"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="LH_THIGH">
    <collision>
      <origin rpy="0 0 0" xyz="0 0.07 -0.125"/>
      <geometry>
        <box size="0.06 0.06 0.25"/>
      </geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 0.07 -0.125"/>
      <mass value="1.6"/>
      <inertia ixx="0.00881333" ixy="0.0" ixz="0.0" iyy="0.00881333" iyz="0.0" izz="0.00096"/>
    </inertial>
  </link>
  <joint name="LH_KFE" type="revolute">
    <parent link="LH_THIGH"/>
    <child link="LH_SHANK"/>
    <origin rpy="0 0 0" xyz="0 0.109 -0.25"/>
    <axis xyz="0 1 0"/>
    <limit command_effort="80" current="10" effort="80" gear_velocity="10" lower="-9.42" upper="9.42" velocity="7.5"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="LH_SHANK">
    <collision>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <mesh filename="meshes/shank.stl" scale="1 1 1"/>
      </geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 -0.15"/>
      <mass value="0.5"/>
      <inertia ixx="0.00381667" ixy="0.0" ixz="0.0" iyy="0.00381667" iyz="0.0" izz="0.000133333"/>
    </inertial>
  </link>
  <joint name="LH_SHANK_LH_shank_fixed" type="fixed">
    <parent link="LH_SHANK"/>
    <child link="LH_shank_fixed"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
  </joint>
  <link name="LH_shank_fixed"/>
  <joint name="LH_shank_fixed_LH_FOOT" type="fixed">
    <parent link="LH_shank_fixed"/>
    <child link="LH_FOOT"/>
    <origin rpy="0 0 0" xyz="0 0 -0.3"/>
  </joint>
  <link name="LH_FOOT">
    <collision>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.03"/>
      </geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="3.6e-05" ixy="0.0" ixz="0.0" iyy="3.6e-05" iyz="0.0" izz="3.6e-05"/>
    </inertial>
  </link>
  <joint name="RH_HAA" type="revolute">
    <parent link="base"/>
    <child link="RH_HIP"/>
    <origin rpy="0 0 0" xyz="-0.277 -0.116 0"/>
    <axis xyz="1 0 0"/>
    <limit command_effort="80" current="10" effort="80" gear_velocity="10" lower="-0.49" upper="0.72" velocity="7.5"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="RH_HIP">
    <collision>
      <origin rpy="0 1.5707963267948966 0" xyz="-0.02 0 0"/>
      <geometry>
        <cylinder length="0.1" radius="0.06"/>
      </geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="-0.05 -0.01 0"/>
      <mass value="1.4"/>
      <inertia ixx="0.00252" ixy="0.0" ixz="0.0" iyy="0.00242667" iyz="0.0" izz="0.00242667"/>
    </inertial>
  </link>
  <joint name="RH_HFE" type="revolute">
    <parent link="RH_HIP"/>
    <child link="RH_THIGH"/>
    <origin rpy="0 0 0" xyz="-0.0635 -0.041 0"/>
    <axis xyz="0 1 0"/>
    <limit command_effort="80" current="10" effort="80" gear_velocity="10" lower="-9.42" upper="9.42" velocity="7.5"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="RH_THIGH">
    <collision>
      <origin rpy="0 0 0" xyz="0 -0.07 -0.125"/>
      <geometry>
        <box size="0.06 0.06 0.25"/>
      </geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 -0.07 -0.125"/>
      <mass value="1.6"/>
      <inertia ixx="0.00881333" ixy="0.0" ixz="0.0" iyy="0.00881333" iyz="0.0" izz="0.00096"/>
    </inertial>
  </link>
  <joint name="RH_KFE" type="revolute">
    <parent link="RH_THIGH"/>
    <child link="RH_SHANK"/>
    <origin rpy="0 0 0" xyz="0 -0.109 -0.25"/>
    <axis xyz="0 1 0"/>
    <limit command_effort="80" current="10" effort="80" gear_velocity="10" lower="-9.42" upper="9.42" velocity="7.5"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="RH_SHANK">
    <collision>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <mesh filename="meshes/shank.stl" scale="1 1 1"/>
      </geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 -0.15"/>
      <mass value="0.5"/>
      <inertia ixx="0.00381667" ixy="0.0" ixz="0.0" iyy="0.00381667" iyz="0.0" izz="0.000133333"/>
    </inertial>
  </link>
  <joint name="RH_SHANK_RH_shank_fixed" type="fixed">
    <parent link="RH_SHANK"/>
    <child link="RH_shank_fixed"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
  </joint>
  <link name="RH_shank_fixed"/>
  <joint name="RH_shank_fixed_RH_FOOT" type="fixed">
    <parent link="RH_shank_fixed"/>
    <child link="RH_FOOT"/>
    <origin rpy="0 0 0" xyz="0 0 -0.3"/>
  </joint>
  <link name="RH_FOOT">
    <collision>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.03"/>
      </geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="3.6e-05" ixy="0.0" ixz="0.0" iyy="3.6e-05" iyz="0.0" izz="3.6e-05"/>
    </inertial>
  </link>
  <joint name="SH_ROT" type="revolute">
    <parent link="base"/>
    <child link="shoulder"/>
    <origin rpy="0 0 0" xyz="0.22 0 0.09"/>
    <axis xyz="0 0 1"/>
    <limit effort="40" lower="-3.0" upper="3.0" velocity="5.0"/>
  </joint>
  <link name="shoulder">
    <collision>
      <origin rpy="0 0 0" xyz="0 0 0.04"/>
      <geometry>
        <box size="0.1 0.1 0.08"/>
      </geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0.04"/>
      <mass value="1"/>
      <inertia ixx="0.00136667" ixy="0.0" ixz="0.0" iyy="0.00136667" iyz="0.0" izz="0.00166667"/>
    </inertial>
  </link>
  <joint name="SH_FLE" type="revolute">
    <parent link="shoulder"/>
    <child link="upperarm"/>
    <origin rpy="0 0 0" xyz="0 0 0.08"/>
    <axis xyz="0 1 0"/>
    <limit effort="60" lower="-1.6" upper="1.6" velocity="5.0"/>
  </joint>
  <link name="upperarm">
    <collision>
      <origin rpy="0 0 0" xyz="0 0 0.175"/>
      <geometry>
        <box size="0.07 0.07 0.35"/>
      </geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0.175"/>
      <mass value="1.5"/>
      <inertia ixx="0.015925" ixy="0.0" ixz="0.0" iyy="0.015925" iyz="0.0" izz="0.001225"/>
    </inertial>
  </link>
  <joint name="EL_FLE" type="revolute">
    <parent link="upperarm"/>
    <child link="elbow"/>
    <origin rpy="0 0 0" xyz="0 0 0.35"/>
    <axis xyz="0 1 0"/>
    <limit effort="30" lower="-0.5" upper="2.8" velocity="5.0"/>
  </joint>
  <link name="elbow">
    <collision>
      <origin rpy="0 0 0" xyz="0 0 0.025"/>
      <geometry>
        <box size="0.07 0.07 0.05"/>
      </geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0.025"/>
      <mass value="0.6"/>
      <inertia ixx="0.00037" ixy="0.0" ixz="0.0" iyy="0.00037" iyz="0.0" izz="0.00049"/>
    </inertial>
  </link>
  <joint name="FA_ROT" type="revolute">
    <parent link="elbow"/>
    <child link="forearm"/>
    <origin rpy="0 0 0" xyz="0 0 0.05"/>
    <axis xyz="0 0 1"/>
    <limit effort="15" lower="-3.0" upper="3.0" velocity="6.0"/>
  </joint>
  <link name="forearm">
    <collision>
      <origin rpy="0 0 0" xyz="0 0 0.125"/>
      <geometry>
        <box size="0.06 0.06 0.25"/>
      </geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0.125"/>
      <mass value="0.9"/>
      <inertia ixx="0.0049575" ixy="0.0" ixz="0.0" iyy="0.0049575" iyz="0.0" izz="0.00054"/>
    </inertial>
  </link>
  <joint name="WRIST_1" type="revolute">
    <parent link="forearm"/>
    <child link="wrist_1"/>
    <origin rpy="0 0 0" xyz="0 0 0.25"/>
    <axis xyz="0 1 0"/>
    <limit effort="10" lower="-2.0" upper="2.0" velocity="6.0"/>
  </joint>
  <link name="wrist_1">
    <collision>
      <origin rpy="0 0 0" xyz="0 0 0.03"/>
      <geometry>
        <box size="0.05 0.05 0.06"/>
      </geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0.03"/>
      <mass value="0.4"/>
      <inertia ixx="0.000203333" ixy="0.0" ixz="0.0" iyy="0.000203333" iyz="0.0" izz="0.000166667"/>
    </inertial>
  </link>
  <joint name="WRIST_2" type="revolute">
    <parent link="wrist_1"/>
    <child link="wrist_2"/>
    <origin rpy="0 0 0" xyz="0 0 0.06"/>
    <axis xyz="0 0 1"/>
    <limit effort="10" lower="-3.0" upper="3.0" velocity="6.0"/>
  </joint>
  <link name="wrist_2">
    <collision>
      <origin rpy="0 0 0" xyz="0 0 0.02"/>
      <geometry>
        <box size="0.05 0.05 0.04"/>
      </geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0.02"/>
      <mass value="0.3"/>
      <inertia ixx="0.0001025" ixy="0.0" ixz="0.0" iyy="0.0001025" iyz="0.0" izz="0.000125"/>
    </inertial>
  </link>
  <joint name="wrist_to_ft" type="fixed">
    <parent link="wrist_2"/>
    <child link="wrist_ft_link"/>
    <origin rpy="0 0 0" xyz="0 0 0.04"/>
  </joint>
  <link name="wrist_ft_link">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0.01"/>
      <mass value="0.25"/>
      <inertia ixx="0.000108333" ixy="0.0" ixz="0.0" iyy="0.000108333" iyz="0.0" izz="0.0002"/>
    </inertial>
  </link>
  <joint name="ft_to_gripper" type="fixed">
    <parent link="wrist_ft_link"/>
    <child link="gripper"/>
    <origin rpy="0 0 0" xyz="0 0 0.02"/>
  </joint>
  <link name="gripper">
    <collision>
      <origin rpy="0 0 0" xyz="0 0 0.05"/>
      <geometry>
        <box size="0.08 0.04 0.1"/>
      </geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0.05"/>
      <mass value="0.6"/>
      <inertia ixx="0.00058" ixy="0.0" ixz="0.0" iyy="0.00082" iyz="0.0" izz="0.0004"/>
    </inertial>
  </link>
  <joint name="gripper_to_tcp" type="fixed">
    <parent link="gripper"/>
    <child link="ee_tcp"/>
    <origin rpy="0 0 0" xyz="0 0 0.12"/>
  </joint>
  <link name="ee_tcp"/>
</robot>

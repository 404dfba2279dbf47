<?xml version="1.0"?>
<!-- A one-joint arm (vertical axis: gravity exerts no torque on it) with links welded to it the way
     makers write them: a 0.5 kg camera before the F/T sensor, a massless F/T frame (no
     <inertial>), a 1 kg tool beyond it and a zero-mass TCP frame. The simulator merges the four
     into the arm's body; the F/T sensor must still read the tool alone. -->
<robot name="welded_tool">
  <link name="pedestal">
    <inertial><mass value="5"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>
    <collision><origin xyz="0 0 0.25"/><geometry><box size="0.2 0.2 0.5"/></geometry></collision>
  </link>
  <joint name="j1" type="revolute">
    <parent link="pedestal"/>
    <child link="arm"/>
    <origin xyz="0 0 0.5"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" velocity="2" effort="50"/>
  </joint>
  <link name="arm">
    <inertial><mass value="2"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.04"/></inertial>
  </link>
  <joint name="camera_joint" type="fixed">
    <parent link="arm"/>
    <child link="camera"/>
    <origin xyz="0 0.1 0"/>
  </joint>
  <link name="camera">
    <inertial><mass value="0.5"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <joint name="ft_joint" type="fixed">
    <parent link="arm"/>
    <child link="ft_link"/>
    <origin xyz="0.1 0 0.2"/>
  </joint>
  <link name="ft_link"/>
  <joint name="tool_joint" type="fixed">
    <parent link="ft_link"/>
    <child link="tool"/>
  </joint>
  <link name="tool">
    <inertial>
      <origin xyz="0.05 0 0.1"/>
      <mass value="1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
    <collision><origin xyz="0.05 0 0.15"/><geometry><sphere radius="0.03"/></geometry></collision>
  </link>
  <joint name="tcp_joint" type="fixed">
    <parent link="tool"/>
    <child link="tcp"/>
    <origin xyz="0.05 0 0.2"/>
  </joint>
  <link name="tcp">
    <inertial><mass value="0"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>
  </link>
</robot>

<?xml version="1.0"?>
<robot name="joint_without_limit">
  <link name="thigh"/>
  <link name="shank"/>
  <joint name="knee_LF" type="revolute">
    <parent link="thigh"/>
    <child link="shank"/>
    <axis xyz="0 1 0"/>
  </joint>
</robot>

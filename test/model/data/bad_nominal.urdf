<?xml version="1.0"?>
<robot name="bad_nominal" xmlns:tether="https://tether.example/urdf">
  <link name="thigh"/>
  <link name="shank"/>
  <joint name="knee" type="revolute">
    <parent link="thigh"/>
    <child link="shank"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" velocity="5" effort="20"/>
  </joint>
  <tether:nominal>
    <tether:joint name="knee" position="1.5"/>
  </tether:nominal>
</robot>

<?xml version="1.0"?>
<!-- A 0.25 x 0.5 x 0.125 m crate whose collision is a mesh (written by
     meshes/make_box_meshes.py) with its corner at the link origin, and a small flap on a hinge. -->
<robot name="mesh_box_obj">
  <link name="crate">
    <inertial>
      <origin xyz="0.125 0 0.0625"/>
      <mass value="2"/>
      <inertia ixx="0.0442708" ixy="0" ixz="0" iyy="0.0130208" iyz="0" izz="0.0520833"/>
    </inertial>
    <collision><geometry><mesh filename="meshes/box.obj"/></geometry></collision>
  </link>
  <joint name="flap_hinge" type="revolute">
    <parent link="crate"/>
    <child link="flap"/>
    <origin xyz="0.125 0 0.125"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" velocity="1" effort="1"/>
  </joint>
  <link name="flap">
    <inertial><mass value="0.1"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial>
  </link>
</robot>

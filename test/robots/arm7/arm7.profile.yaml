# Tether profile of test/robots/arm7/arm7.urdf. Inferred: the fixed base, the end effector (the
# chain's last link, tool_tcp), the arm joints lbr_A1 .. lbr_A7, no F/T sensor.
nominal:
  joints: {lbr_A2: 0.6, lbr_A4: -1.2, lbr_A6: 0.9}
mesh_collision: bounding_box

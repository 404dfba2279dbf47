# The arm7 profile, for the broken arm7_negative_inertia.urdf (lbr_link_7 izz = -2e-09).
nominal:
  joints: {lbr_A2: 0.6, lbr_A4: -1.2, lbr_A6: 0.9}
mesh_collision: bounding_box

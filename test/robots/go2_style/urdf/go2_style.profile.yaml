# Tether profile of test/robots/go2_style/urdf/go2_style.urdf, written from the README alone: the
# maker's standing pose. The base, the feet (FL_foot, FR_foot, RL_foot, RR_foot), the trot pairs
# and the end effector are inferred.
nominal:
  base_position: [0, 0, 0.36]
  joints: {FL_thigh_joint: 0.67, FL_calf_joint: -1.3, FR_thigh_joint: 0.67, FR_calf_joint: -1.3,
           RL_thigh_joint: 0.67, RL_calf_joint: -1.3, RR_thigh_joint: 0.67, RR_calf_joint: -1.3}

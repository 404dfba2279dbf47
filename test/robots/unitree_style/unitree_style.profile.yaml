# Tether profile of test/robots/unitree_style/unitree_style.urdf. The base (floating), the feet
# (FR_foot, FL_foot, RR_foot, RL_foot) and the trot pairs are inferred; no arm: the operator moves
# the body through the head frame on the trunk.
end_effector: head
nominal:
  base_position: [0, 0, 0.3313]   # the feet's sphere bottoms on the ground
  joints: {FR_thigh_joint: 0.8, FR_calf_joint: -1.5, FL_thigh_joint: 0.8, FL_calf_joint: -1.5,
           RR_thigh_joint: 0.8, RR_calf_joint: -1.5, RL_thigh_joint: 0.8, RL_calf_joint: -1.5}

# Broken on purpose: FR_calf_joint's nominal -0.5 is outside its limits [-2.818, -0.888].
end_effector: head
nominal:
  base_position: [0, 0, 0.3313]
  joints: {FR_thigh_joint: 0.8, FR_calf_joint: -0.5, FL_thigh_joint: 0.8, FL_calf_joint: -1.5,
           RR_thigh_joint: 0.8, RR_calf_joint: -1.5, RL_thigh_joint: 0.8, RL_calf_joint: -1.5}

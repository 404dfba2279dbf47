# Tether profile of test/robots/b1z1_style/b1z1_style.urdf. Inferred: the floating base, the feet
# (FR_foot, FL_foot, RR_foot, RL_foot), the trot pairs, the arm joints joint1 .. joint6 and the
# arm's collision spheres. The gripper's jaw (jointGripper) is one more actuated joint, given a
# little open as its nominal.
end_effector: gripper_tool
nominal:
  base_position: [0, 0, 0.5446]   # the feet's sphere bottoms on the ground
  joints: {FR_thigh_joint: 0.8, FR_calf_joint: -1.5, FL_thigh_joint: 0.8, FL_calf_joint: -1.5,
           RR_thigh_joint: 0.8, RR_calf_joint: -1.5, RL_thigh_joint: 0.8, RL_calf_joint: -1.5,
           joint2: 1.2, joint3: -1.0, joint4: -0.2, jointGripper: -0.2}

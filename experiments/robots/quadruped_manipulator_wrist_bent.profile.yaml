# The shipped quadruped with an arm (deploy/robots/quadruped_manipulator.*), its wrist bent 90
# degrees (arm_joint5 -1.57 rad, the tool pointing up and forward): where the orientation
# experiment's 6-DoF reaches start. The shipped nominal holds arm_joint5 at -0.23 rad, 0.23 rad
# from the wrist's singularity (arm_joint4 and arm_joint6 aligned): there, holding the tool point,
# a turn about the vertical takes 8.3 rad/s of joint speed per rad/s (1.0 about the tool's axis),
# and the reaches turn at up to 2.8 rad/s against wrist joints of 4 rad/s. Bent, the worst
# direction takes 1.3 rad/s per rad/s. Everything else is the shipped profile's.
base: floating
end_effector: ee
ft_sensor: ft_sensor
feet: [LF_FOOT, LH_FOOT, RF_FOOT, RH_FOOT]             # the order of the force blocks
gait_groups: [[LF_FOOT, RH_FOOT], [RF_FOOT, LH_FOOT]]  # trot: LF+RH swing first, then RF+LH
arm_joints: [arm_joint1, arm_joint2, arm_joint3, arm_joint4, arm_joint5, arm_joint6]
nominal:                                               # the URDF's, the wrist bent
  base_position: [0, 0, 0.515201]
  joints: {arm_joint5: -1.57}
friction: 0.7
self_collision:
  spheres:
    - {link: ee, radius: 0.04}
    - {link: ft_sensor, radius: 0.04}
    - {link: arm_link5, radius: 0.04}
  obstacles:
    # In the order of the MPC's constraint rows before profiles (cage, then box, per sphere).
    - {link: lidar_cage, cylinder: {radius: 0.08, length: 0.12}}    # the LiDAR cage
    - {link: base, box: [0.6, 0.3, 0.15], xyz: [0, 0, 0]}           # the base box
  # The thighs are flush with the base sides: they would rub whenever a thigh swings over the base.
  exclude: [[LF_THIGH, base], [LH_THIGH, base], [RF_THIGH, base], [RH_THIGH, base]]

# Tether profile of the shipped quadruped with an arm (quadruped_manipulator.urdf). Every key is
# given, as the code had it before profiles; the nominal pose is the URDF's <tether:nominal>.
base: floating
end_effector: ee
ft_sensor: ft_sensor
feet: [LF_FOOT, LH_FOOT, RF_FOOT, RH_FOOT]             # the order of the force blocks
gait_groups: [[LF_FOOT, RH_FOOT], [RF_FOOT, LH_FOOT]]  # trot: LF+RH swing first, then RF+LH
arm_joints: [arm_joint1, arm_joint2, arm_joint3, arm_joint4, arm_joint5, arm_joint6]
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

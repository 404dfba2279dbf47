# Broken on purpose: the F/T link LF_SHANK is not between the base and the end effector.
ft_sensor: LF_SHANK
nominal:
  base_position: [0, 0, 0.4839]   # the feet's sphere bottoms on the ground
  joints: {LF_HFE: 0.6, LF_KFE: -1.2, RF_HFE: 0.6, RF_KFE: -1.2, LH_HFE: -0.6, LH_KFE: 1.2,
           RH_HFE: -0.6, RH_KFE: 1.2, SH_FLE: 0.3, EL_FLE: 1.5, WRIST_1: 0.2}
self_collision:
  obstacles:
    - {link: base, from_urdf: true}                              # the base box
    - {link: sensor_cage, cylinder: {radius: 0.08, length: 0.12}} # its URDF collision is a mesh

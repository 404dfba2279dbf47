# Tether profile of test/robots/anybotics_style/anybotics_style.urdf. Inferred: the floating base,
# the feet (LF_FOOT, RF_FOOT, LH_FOOT, RH_FOOT), the trot pairs, the end effector (ee_tcp), the arm
# joints (SH_ROT .. WRIST_2) and the arm's collision spheres.
ft_sensor: wrist_ft_link
nominal:
  base_position: [0, 0, 0.4839]   # the feet's sphere bottoms on the ground
  joints: {LF_HFE: 0.6, LF_KFE: -1.2, RF_HFE: 0.6, RF_KFE: -1.2, LH_HFE: -0.6, LH_KFE: 1.2,
           RH_HFE: -0.6, RH_KFE: 1.2, SH_FLE: 0.3, EL_FLE: 1.5, WRIST_1: 0.2}
self_collision:
  obstacles:
    - {link: base, from_urdf: true}                              # the base box
    - {link: sensor_cage, cylinder: {radius: 0.08, length: 0.12}} # its URDF collision is a mesh

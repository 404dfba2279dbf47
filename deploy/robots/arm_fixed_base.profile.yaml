# Tether profile of the shipped fixed-base arm (arm_fixed_base.urdf); the nominal pose is the
# URDF's <tether:nominal>.
base: fixed
end_effector: ee
ft_sensor: ft_sensor
arm_joints: [arm_joint1, arm_joint2, arm_joint3, arm_joint4, arm_joint5, arm_joint6]
self_collision: {spheres: [], obstacles: [], exclude: []}   # no self-collision terms (MPC, sim)

# deploy/demo.sh's scene for the fixed-base arm (--robot arm_fixed_base): the block's top
# (z = 0.91 m) is 0.18 m below the end-effector's nominal position (0.566, 0, 1.091), as in
# deploy/demo/sim.yaml for the quadrupedal manipulator, so that the same deploy/demo/session.csv
# presses on it.

robot:
  urdf: ../robots/arm_fixed_base.urdf   # relative to this file
  base: fixed
  foot_links: []
  ft_sensor_link: ft_sensor      # wrench of this link and everything beyond it, in its frame

physics:
  rate_hz: 1000                  # 100 .. 4000
  solver_iterations: 50
  solver_residual_threshold: 1.0e-12   # (N s)^2: stop iterating once converged; 0 = always all
  gravity: [0, 0, -9.81]
  linear_damping: 0.0            # Bullet's default 0.04 would damp every link; 0 keeps M qdd = tau - h
  angular_damping: 0.0
  max_coordinate_velocity: 50.0  # rad/s or m/s: a blow-up guard well above the drives' 7.5 rad/s
  self_collision: true           # non-adjacent links collide (arm against cage and base)
  self_collision_exclude: []
  link_friction: 1.0             # Bullet multiplies coefficients: the contact uses the surface's

ground:
  height: 0.0
  friction: 0.8

# The wooden block for contact experiments (a static box with soft contact).
block:
  enabled: true
  position: [0.6, 0.0, 0.455]    # centre, m: standing on the ground, top at 0.91 m
  euler_zyx: [0, 0, 0]           # yaw, pitch, roll, rad
  size: [0.3, 0.4, 0.91]         # edge lengths, m
  friction: 0.5
  contact_stiffness: 3.0e4       # N/m (0: Bullet's rigid contact)
  contact_damping: 300.0         # N s/m

# Further static boxes, by name (position and size required).
static_boxes:
  back_wall:
    position: [-2.5, 0.0, 0.5]
    size: [0.1, 4.0, 1.0]
    friction: 0.6

# Standard deviations of the noise on the measured outputs (the ground truth stays exact).
noise:
  seed: 1
  joint_position: 0.0
  joint_velocity: 0.0
  base_position: 0.0
  base_orientation: 0.0
  base_linear_velocity: 0.0
  base_angular_velocity: 0.0
  ft_force: 0.0
  ft_torque: 0.0

# --hold: PD around <tether:nominal> plus gravity compensation; gains per N m of effort limit,
# capped for the explicit integrator by each joint's inertia.
hold:
  kp_per_effort: 3.5
  kd_per_effort: 0.12

process:
  report_interval_s: 1.0
  publish_decimation: 1          # publish robot state every n-th physics step

# deploy/demo.sh --walk's scene for the quadrupedal manipulator: deploy/sim.yaml with the wooden
# block standing tall 2 m ahead, its face 2.08 m beyond the end effector's nominal position
# (0.766, 0, 0.981), so that deploy/demo/walk_session.csv walks the robot there by clutch strokes
# and pushes the face (the contact experiments' block, as experiments/walk_and_push.cpp places it).

robot:
  urdf: ../robots/quadruped_manipulator.urdf   # relative to this file
  base: floating                 # floating (quadruped) or fixed (arm_fixed_base.urdf)
  foot_links: [LF_FOOT, LH_FOOT, RF_FOOT, RH_FOOT]   # contact flags and forces per foot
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
  # The thighs are flush with the base sides (y = 0.15 m): they would rub whenever a thigh swings
  # over the base. Pairs of link names separated by a space.
  self_collision_exclude: ["LF_THIGH base", "LH_THIGH base", "RF_THIGH base", "RH_THIGH base"]
  link_friction: 1.0             # Bullet multiplies coefficients: the contact uses the surface's

ground:
  height: 0.0
  friction: 0.8

# The wooden block for contact experiments (a static box with soft contact).
block:
  enabled: true
  position: [2.946, 0.0, 0.6]    # centre, m: standing on the ground, its face at x = 2.846 m
  euler_zyx: [0, 0, 0]           # yaw, pitch, roll, rad
  size: [0.2, 0.8, 1.2]          # edge lengths, m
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

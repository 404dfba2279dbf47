# robot_server: the teleoperation MPC (the paper's target-augmented whole-body MPC). SI units.
# Read by robot_server/teleop/teleop_settings.cpp; an unknown key is an error.

mpc:
  mode: augmented            # baseline | feedforward | augmented | full_feedback | oracle
  horizon: 1.0               # s (the paper: T = 1 s)
  node_spacing: 0.02         # s: 50 nodes over the horizon
  iterations_per_call: 1     # real-time iteration: one Gauss-Newton step per MPC call
  cold_start_iterations: 30  # the first call, from the nominal pose
  threads: 2                 # workers of the LQ approximation
  oracle_iterations: 30      # oracle (benchmark only): iterations per WBC tick

arm:
  urdf: deploy/robots/arm_fixed_base.urdf
  ee_frame: ee
  ee_position_weight: [200, 200, 200]   # Q_ee,p (1/m^2 s)
  ee_orientation_weight: 5.0            # Q_ee,o on ||R - R_ref||_F^2
  joint_posture_weight: 0.5             # soft nominal posture
  joint_velocity_weight: 0.5            # R on v_j
  limit_barrier: {mu: 0.1, delta: 0.02} # joint position and velocity limits

legged_manipulator:
  urdf: deploy/robots/quadruped_manipulator.urdf
  ee_frame: ee
  ee_position_weight: [200, 200, 200]
  ee_orientation_weight: 5.0
  joint_posture_weight: 0.5
  joint_velocity_weight: 0.5
  limit_barrier: {mu: 0.1, delta: 0.02}
  friction_coefficient: 0.7             # mu of the friction cone
  contact_force_weight: 1.0e-3          # R on f_c - f_gravity_compensation (1/N^2 s)
  base_position_weight: 50.0            # soft nominal base pose
  base_orientation_weight: 50.0
  momentum_weight: 5.0                  # on h_com (keeps the base still)
  friction_barrier: {mu: 0.1, delta: 5.0}     # on mu f_z - |f_t| (N)
  collision_barrier: {mu: 0.02, delta: 0.01}  # on signed distances (m)
  collision_margin: 0.03                # m: soft buffer around the LiDAR cage and the base box
  ee_collision_radius: 0.04             # m: sphere around the end-effector and the wrist
  cage_radius: 0.08                     # m: the LiDAR cage cylinder around the lidar_cage frame
  cage_height: 0.12                     # m
  base_box_size: [0.6, 0.3, 0.15]       # m: the base box, centred on the base frame

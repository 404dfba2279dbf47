# robot_server: the daemon, its whole-body controller, its safety limits and the teleoperation
# MPC (the paper's target-augmented whole-body MPC). SI units. Read by
# robot_server/server/server_settings.cpp and robot_server/teleop/teleop_settings.cpp; an unknown
# key is an error.

server:
  urdf: deploy/robots/quadruped_manipulator.urdf   # the robot (--urdf, or --robot NAME of deploy/robots)
  # profile: my_robot.profile.yaml   # its profile (--profile); default: <urdf stem>.profile.yaml beside
                                 # the URDF, else inferred. See README "Your robot".
  robot_name: sim                # DDS topics tether/<robot_name>/...
  domain: 0
  sim: inprocess                 # inprocess (the simulator in this process) | dds (sim_robot or a driver)
  sim_config: deploy/sim.yaml    # the in-process simulator's settings
  status_rate_hz: 20
  observed_rate_hz: 50           # tether/<robot_name>/observed, what the server estimates (0: off)
  mpc_latency_s: 0.014           # lockstep only: emulated MPC latency (the paper's 70 Hz)

# DDS network (also --interface, --peer, which override these keys). Absent: loopback only
# (deploy/cyclonedds.xml). peers: unicast discovery to these hosts (and localhost); interface alone:
# discovery by multicast on it. See README "Two computers".
# network:
#   interface: eth0              # a network interface of this host, or auto
#   peers: [192.168.1.20]        # hostnames or IP addresses of the other computer

# DDS Security (keys from deploy/security/make-pki.sh); --secure on the command line turns it on.
security:
  enabled: off
  pki: out/pki
  participant: robot_server

wbc:                             # weighted QP over joint accelerations and contact forces
  rate_hz: 400                   # 50 .. 1000
  base_kp: 400                   # task gains, 1/s^2 and 1/s
  base_kd: 40
  joint_kp: 400
  joint_kd: 40
  ee_kp: 400
  ee_kd: 40
  swing_kp: 400
  swing_kd: 40
  base_weight: 100               # task weights
  joint_weight: 1
  ee_weight: 10
  swing_weight: 100
  force_weight: 1.0e-2           # on f_c - f_c,policy
  regularization: 1.0e-6
  min_normal_force: 2.0          # N per stance foot (the pyramid uses legged_manipulator's mu / sqrt 2)
  torque_limit_fraction: 1.0     # of the URDF effort limits
  drive_kp_per_effort: 0.5       # the drive's PD sent with the torques (1/rad, s/rad per N m)
  drive_kd_per_effort: 0.03
  drive_rate_hz: 1000            # caps those gains for joints of small inertia
  damping_kd_per_effort: 0.1     # last-resort damping mode
  qp_max_iterations: 200
  stance_foot_kd: 0.0            # 1/s: a stance foot's acceleration -k v_foot (brakes a touch-down)
  external_wrench: off           # on: the F/T wrench as a known force in the dynamics (stiffens
                                 # the arm against contact: unstable haptic contact, see docs)
  external_wrench_cutoff_hz: 20  # its first-order low-pass
  external_force_limit: 60       # N: |F| clamped before filtering
  external_torque_limit: 15      # N m: |tau| likewise

safety:
  target_deadline_s: 0.1         # a silent target stream beyond this: hold
  target_max_age_s: 0.2          # older targets are stale: at least the one-way delay + jitter
  hold_decay_s: 0.0              # on hold v_d decays with this time constant (0: at once)
  resume_blend_s: 0.5            # after a hold the operator's target blends back in
  max_target_speed: 1.5          # m/s
  workspace_min_robot: [-0.4, -0.8, -0.5]   # box for x_d in the robot's yaw frame (m)
  workspace_max_robot: [1.4, 0.8, 1.2]
  max_orientation_angle_rad: 1.2 # R_d at most this far from the nominal end-effector orientation
  max_target_angular_speed: 6.0  # rad/s: omega_d is clamped to it
  obstacle_enabled: false        # a wall in the world (a box in F_w) the robot must not go through:
  obstacle_min_world: [2.0, -3.0, 0.0]   # x_d is held outside it (by the margin) on the near side
  obstacle_max_world: [2.2, 3.0, 2.0]    # of the line from the end effector; the base command
  obstacle_margin_m: 0.05                # yields to it and the base walks no nearer
  state_timeout_s: 0.1           # robot state silent beyond this: no command is sent (the server
                                 # cannot control without it; the driver's own fallback holds)
  log_interval_s: 1.0
  stop: safe                     # what an e-stop does: safe (the WBC holds the stance and posture;
                                 # a legged robot stopped for lower_after_s lowers itself to rest on
                                 # its feet and stands up again on release) | damping (no torque)
  lower_after_s: 5.0             # safe stop: held at full height this long first
  rest_height_fraction: 0.65     # rest: base height above the feet, of the height at the stop
  rest_speed: 0.04               # m/s: peak vertical speed lowering and standing (minimum jerk)

passivity:                       # the robot side of the two-port layer (README "Passivity")
  layer: two_port                # off | two_port (one_port acts at the operator's device only):
                                 # the applied target slows against the measured force when the
                                 # operator's energy does not cover it, and its drift is
                                 # compensated when energy allows. An operator without the layer
                                 # is followed as it sends (one warning).
  max_energy_rate_w: 200         # the operator's energy credit grows no faster (per axis)
  reserve_j: 0.5                 # energy per axis this side keeps of its own input (a strike spends
                                 # the robot's budget before the operator's answer arrives)
  drift_gain_per_s: 5.0          # drift compensation: velocity = gain x drift ...
  drift_max_speed_m_s: 0.05      # ... at most this fast, while pushing on something,
  drift_free_gain_per_s: 10.0    # ... and in free space (it costs nothing there)
  drift_free_max_speed_m_s: 0.2
  drift_contact_force_n: 3.0     # |F| from which the robot pushes on something (above the
                                 # F/T residue of the tool's own inertia)
  drift_deadband_m: 0.0002       # ... nothing below this

mpc:
  mode: augmented            # baseline | feedforward | augmented | full_feedback | oracle
  horizon: 1.0               # s (the paper: T = 1 s)
  node_spacing: 0.02         # s: 50 nodes over the horizon
  iterations_per_call: 1     # real-time iteration: one Gauss-Newton step per MPC call
  cold_start_iterations: 30  # the first call, from the nominal pose
  threads: 2                 # workers of the LQ approximation
  oracle_iterations: 30      # oracle (benchmark only): iterations per WBC tick
  augment_acceleration: false  # a_d as a further augmented state (the target's acceleration)
  acceleration_decay_s: 0.1    # ... predicted to decay over the horizon with this time constant
                               # (0: held; a held a_d carries the prediction metres away in 1 s)
  augment_orientation: true    # (theta_d, omega_d): the end-effector orientation target, 6-DoF,
                               # followed when the operator sends one; a position-only operator
                               # keeps the fixed orientation (the same figures as with it off)

# The MPC's terms for a fixed-base robot (arm) and a floating-base one (legged_manipulator: any
# legged robot, with or without an arm). The robot's parts (end effector, feet, friction,
# self-collision bodies) are in its profile.
arm:
  ee_position_weight: [1000, 1000, 1000]   # Q_ee,p (1/m^2 s); 200 leaves ~1 cm against the posture
  ee_orientation_weight: 5.0            # Q_ee,o on ||R - R_ref||_F^2
  ee_orientation_target_weight: 300     # ... on ||R - R_d||_F^2 while the operator sends R_d
                                        # (mpc.augment_orientation; 0: ee_orientation_weight)
  ee_position_target_weight: [3000, 3000, 3000]  # Q_ee,p while the operator sends R_d: the
                                        # orientation's lag pulls on the joints that place the
                                        # tool ([0, 0, 0]: ee_position_weight)
  joint_posture_weight: 0.5             # soft nominal posture
  joint_velocity_weight: 0.5            # R on v_j
  limit_barrier: {mu: 0.1, delta: 0.02} # joint position and velocity limits

legged_manipulator:
  ee_position_weight: [1000, 1000, 1000]
  ee_orientation_weight: 5.0
  ee_orientation_target_weight: 300
  ee_position_target_weight: [3000, 3000, 3000]
  joint_posture_weight: 0.5
  joint_velocity_weight: 0.5
  limit_barrier: {mu: 0.1, delta: 0.02}
  contact_force_weight: 1.0e-3          # R on f_c - f_gravity_compensation (1/N^2 s)
  base_position_weight: 50.0            # soft nominal base pose
  base_orientation_weight: 50.0
  momentum_weight: 5.0                  # on h_com (keeps the base still)
  friction_barrier: {mu: 0.1, delta: 5.0}     # on mu f_z - |f_t| (N)
  collision_barrier: {mu: 0.01, delta: 0.001} # on signed distances (m); OCS2 self-collision-like
  collision_margin: 0.03                # m: soft buffer around the profile's self-collision obstacles
  gait: standing                        # standing (every foot in contact) | trot
  gait_period: 0.7                      # s: trot cycle (the profile's gait_groups one after another)
  gait_duty: 0.65                       # stance per foot, in [0.5, 1): 0.3 of the cycle on 4 feet
  swing_height: 0.05                    # m: swing foot apex above its lift-off height
  gait_start_time: 0.0                  # s: MPC time of the trot's phase 0 (standing before)
  swing_position_gain: 0.0              # 1/s: swing v_z = v_z,ref + k (z_ref - z); keep k dt << 1

# Walking while teleoperating (a floating base): when x_d leaves the arm's comfortable reach, the
# base follows it on a trot (legged_manipulator's gait_period, gait_duty, swing_height) and stands
# again when it arrives. Off by default: the robot stays where it stands (the operator station's
# walk.enabled holds the target in F_w to match).
walk:
  enabled: false
  speed: 0.4                     # m/s: the base reference's speed limit (and acceleration, m/s^2)
  acceleration: 1.0
  yaw_rate: 0.6                  # rad/s (and rad/s^2)
  yaw_acceleration: 1.0
  reach_radius: 0.15             # m: x_d this far from the arm's nominal end effector (F_r) walks
  face_bearing: 0.1              # rad: walking to a target farther off the heading turns the base
  turn_in_place: 0.6             # rad: with more yaw to go, the base turns before it walks
  start_distance: 0.05           # m: the gait starts when the base must move farther
  arrive_distance: 0.02          # m: arrived (and 0.05 rad): the trot stops on a cycle boundary
  lead_time: 0.15                # s: a start or stop is scheduled this far ahead (the MPC sees it)
  preview_time: 0.5              # s: the base aims where the target will be, x_d + T v_d
  max_lag: 0.15                  # m: the reference waits while the base lags farther behind
  capture_gain: 0.5              # footholds: k (v - v_ref) sqrt(h / g) of capture-point feedback
  max_step: 0.15                 # m: a foothold's reach from the foot's nominal position
  base_position_weight: 200.0    # MPC: the base (x, y), yaw and CoM velocity on their reference
  base_yaw_weight: 100.0
  base_velocity_weight: 20.0
  swing_position_gain: 5.0       # 1/s: MPC swing feet's horizontal path feedback
  tool_inertia: true             # the F/T wrench without the tool's inertial force (m a, the gait's)

# Tether operator station settings. SI units. Every key is optional (defaults shown); unknown keys
# are errors. Device frame F_h: x forward (away from the operator), y left, z up.
loop:
  rate_hz: 1000              # the haptic loop
  realtime_priority: 80      # SCHED_FIFO when permitted; 0 for normal scheduling
  rendered_rate_hz: 100      # tether/<robot>/operator_rendered, what the device renders (0: off)

clutch:
  mode: hold                 # hold: engaged while the button is held; toggle: each press flips
  button: 0
  deadman_button: -1         # enable button held to be coupled and feel forces; -1: none

coupling:                    # x_d = x_d0 + scale * R_rh (x_h - x_h0), in the robot's yaw frame F_r
  scale: 3.0                 # robot metres per device metre (0.075 m device radius -> 0.225 m)
  device_yaw_in_robot_deg: 0 # R_rh: the device's heading in F_r
  target_min_robot: [-0.2, -1.0, 0.0]   # workspace limits on x_d in F_r
  target_max_robot: [1.5, 1.0, 1.5]
  reanchor: last_target      # on clutch-in: last_target (no jump) or end_effector (the paper)
  orientation: true          # a device with a wrist turns R_d: R_d = Exp(s_R Log(R_rh dR_h R_rh')) R_d0
  rotation_scale: 1.0        # s_R: robot radians per device radian of the turn since clutch-in
  send_acceleration: true    # a_d = scale R_rh a_h (the robot uses it with mpc.augment_acceleration)
  acceleration_cutoff_hz: 10 # a device that measures no acceleration: its velocity differentiated
                             # and low-passed here, 1 / (2 pi f_c) late (15.9 ms at 10 Hz)

walk:                        # with a robot that walks (deploy/robot.yaml walk.enabled)
  enabled: false             # true: x_d stays where it was left in F_w while the base moves; each
                             # clutch stroke couples in F_r as it was at the stroke's start
  target_min_robot: [-2.5, -2.5, 0.0]   # then the workspace limits on x_d (F_r at the stroke's
  target_max_robot: [2.5, 2.5, 1.5]     # start), instead of the coupling's
  rate_band:                 # drive the base with the hand at the device's workspace edge
    enabled: false           # (walking only): position control inside, rate control in the band
    workspace_radius_m: 0    # R (0: the device's); the band is the horizontal excursion beyond
    band_fraction: 0.25      # R (1 - band_fraction), the base's speed growing with it to
    max_speed_m_s: 0.3       # max_speed_m_s at R; a spring of band_stiffness_n_per_m pushes the
    max_accel_m_s2: 0.6      # hand back (it feels that it is in the band); the target goes with
    band_stiffness_n_per_m: 150  # the commanded base motion, and the base walks after it
    hysteresis_m: 0.002
    yaw_accel_rad_s2: 1.5    # the yaw rate's rate limit (the second input's yaw)
  base_input:                # --base-input gamepad[:/dev/input/eventN] | keyboard (w/s, a/d, q/e)
    max_speed_m_s: 0.3
    max_yaw_rate_rad_s: 0.6
    deadzone: 0.1            # gamepad: a fraction of the stick's half range
    hold_s: 0.6              # keyboard: a press holds its axis this long (key repeat keeps it)

rendering:                   # robot F/T force -> device force
  scale: 0.15                # device N per robot N (stable against the 5 kN/m loopback wall)
  lowpass_cutoff_hz: 30
  deadband_n: 0.2
  engage_below_n: 1.0        # forces engage only once the force to render is below this
  ramp_s: 0.5
  feedback_timeout_s: 0.1    # watchdog: feedback older than this fades out
  fade_s: 0.2
  # The torque about the tool point, on a device that renders torque (else dropped, said once);
  # filtered, ramped and faded as the force.
  torque_scale: 0.15         # device N m per robot N m
  torque_deadband_nm: 0.002
  max_torque_nm: 0.5         # or the device's own limit when that is lower (said once)
  torque_engage_below_nm: 0.05

passivity:                   # keeps contact stable under network delay (README "Passivity")
  layer: two_port            # off | one_port | two_port. two_port: time-domain passivity of the
                             # whole channel, this side cuts the rendered force when it would
                             # release energy the robot has not sent; the robot's passivity.layer
                             # must be two_port too (otherwise one_port acts here, with a warning).
                             # one_port: the device port alone (energy bounding). tether_experiments
                             # runs off unless --passivity says otherwise, as in the paper.
  method: energy_bounding    # one_port: energy_bounding | capped_damper (classic PC) | observe_only
  max_damping_ns_per_m: 20   # the cap of the classic damper method only (PassivityMethod)
  max_rotational_damping_nms_per_rad: 0.02  # its cap on the torque (one_port acts on the torque
                             # too, at the handle's rotational port)
  max_energy_rate_w: 200     # two_port: the robot's energy credit grows no faster (per axis)
  reserve_j: 0.05            # two_port: energy per axis this side keeps of its own input
  force_fade_s: 0            # two_port: > 0 fades the force when its budget is under this much
                             # of its release (0: a force held steadily is never faded)
  force_recovery_per_s: 1000 # two_port: after a cut, the force grows back at most this fast
  arm_damping_ns_per_m: 3    # two_port: the operator's arm's damping that is certain (N s/m at
                             # the handle, below the 6.5-20 measured), credited on motion the
                             # hand does not intend (above voluntary_band_hz) while a hand is on
                             # the handle (deadman held, or the simulated operator); 0: none
  voluntary_band_hz: 2       # two_port: motion below this is taken as intended (no credit)
  margin_cap_j: 0.1          # two_port: the arm's credit is held to this much available energy
  damping_ns_per_m: 20       # two_port: a damper on the hand (N s/m at the handle) that engages
  damping_level_j: 0.025     # ... as the budget falls below this, fully at 0 (before any cut)
  contact_shaping: true      # two_port: under delay, the target along the contact force follows
  shaping_phase_rad: 0.15    # the hand through a lag with this phase of the round trip at its
  shaping_min_round_trip_s: 0.006  # corner; no shaping at or below this round trip,
  shaping_contact_force_n: 2 # nor below this force (robot newtons),
  shaping_release_hz: 10     # and out of contact the lag returns at this corner

device:
  sim:                       # omega.3-like desktop device
    mass_kg: 0.25
    damping_ns_per_m: 2.0    # B: stabilizing damping
    max_force_n: 12.0
    workspace_radius_m: 0.075
    max_stiffness_n_per_m: 3000
    max_damping_ns_per_m: 20
    end_stop_stiffness_n_per_m: 2000
    max_speed_m_s: 1.0       # over-speed: forces off
    watchdog_s: 0.05         # forces off when not commanded for this long

hand:                        # the simulated operator's hand on the handle
  mass_kg: 0.4
  stiffness_n_per_m: 250
  damping_ns_per_m: 12

motion:                      # built-in intended motions (F_h)
  amplitude_m: 0.04
  bandwidth_hz: 0.4
  circle_radius_m: 0.03
  circle_period_s: 4.0
  figure_eight_size_m: 0.04
  figure_eight_period_s: 6.0
  reach_radius_m: 0.05
  reach_move_s: 1.2
  reach_hold_s: 0.5
  zigzag_amplitude_m: 0.05
  zigzag_stroke_s: 2.0
  zigzag_advance_m_s: 0.0

push:                        # approach-and-push: approach along direction, then hold a force
  direction: [1, 0, 0]
  approach_speed_m_s: 0.03
  max_travel_m: 0.07
  contact_threshold_n: 1.0
  target_force_n: 5.0
  ramp_s: 0.3

loopback:                    # the in-process spring wall standing in for the robot (--link loopback)
  wall_point_world: [0.75, 0.0, 0.0]
  wall_normal_world: [1, 0, 0]   # points into the wall
  wall_stiffness_n_per_m: 5000
  ee_start_world: [0.6, 0.0, 0.5]
  one_way_delay_s: 0.0

# DDS network (also --interface, --peer, which override these keys). Absent: loopback only
# (deploy/cyclonedds.xml). peers: unicast discovery to these hosts (and localhost); interface alone:
# discovery by multicast on it. See README "Two computers".
# network:
#   interface: eth0              # a network interface of this host, or auto
#   peers: [192.168.1.20]        # hostnames or IP addresses of the other computer

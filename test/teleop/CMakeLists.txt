# The paper's teleoperation MPC (robot_server/teleop, robot_server/ocp/target_augmentation).
tether_add_test(test_teleop_arm LABEL unit SOURCES test_teleop_arm.cpp DEPS tether_robot_server)
tether_add_test(test_teleop_legged LABEL unit SOURCES test_teleop_legged.cpp DEPS tether_robot_server)
tether_add_test(test_teleop_gait LABEL unit SOURCES test_teleop_gait.cpp DEPS tether_robot_server)
tether_add_bench(bench_mpc SOURCES bench_mpc.cpp DEPS tether_robot_server)
# Counts heap allocations: malloc/calloc/realloc wrapped at link time (test/util/allocation_counter).
tether_add_test(test_teleop_mpc LABEL unit
  SOURCES test_teleop_mpc.cpp ${PROJECT_SOURCE_DIR}/test/util/allocation_counter.cpp
  DEPS tether_robot_server)
target_link_options(test_teleop_mpc PRIVATE -Wl,--wrap=malloc -Wl,--wrap=calloc -Wl,--wrap=realloc)
# The paper's proposed extensions: target acceleration and orientation as augmented states; the
# orientation target end to end through the robot server in lockstep on the in-process simulator.
tether_add_test(test_teleop_extensions LABEL unit SOURCES test_teleop_extensions.cpp DEPS tether_robot_server)
tether_add_test(test_teleop_lockstep_extensions LABEL integration TIMEOUT 300
  SOURCES test_teleop_lockstep_extensions.cpp DEPS tether_bringup)
# The cage constraint with deploy/robot.yaml's barrier (open loop and real-time iteration), the oracle.
tether_add_test(test_teleop_constraints LABEL unit SOURCES test_teleop_constraints.cpp DEPS tether_robot_server)
# Walking while teleoperating: the walk plan's base reference, footholds and swing paths; the
# robot server walking to a target beyond the arm's reach in lockstep.
tether_add_test(test_teleop_walk LABEL unit SOURCES test_teleop_walk.cpp DEPS tether_robot_server)
# The base follower driven by the operator's base command, and halted by a hold.
tether_add_test(test_base_drive LABEL unit SOURCES test_base_drive.cpp DEPS tether_robot_server)
tether_add_test(test_teleop_lockstep_walk LABEL integration TIMEOUT 300
  SOURCES test_teleop_lockstep_walk.cpp DEPS tether_bringup)
# Walking safely in lockstep: the operator's base command, the box about the base, an e-stop and a
# lost link mid-walk.
tether_add_test(test_teleop_lockstep_walk_safety LABEL integration TIMEOUT 120
  SOURCES test_teleop_lockstep_walk_safety.cpp DEPS tether_bringup)

# The Bullet simulator: building it from URDF and YAML (unit), its physics against analytic
# solutions and the rigid-body model (integration), its side of the robot interface, and bench_sim.
tether_add_test(test_sim_setup LABEL unit SOURCES test_sim_setup.cpp DEPS tether_sim_robot)
tether_add_test(test_sim LABEL integration
  SOURCES test_sim_quadruped.cpp test_sim_arm.cpp
  DEPS tether_sim_robot)
# In-process DDS on domain 190 (no other Tether test uses it).
tether_add_test(test_sim_dds LABEL integration SOURCES test_sim_dds.cpp DEPS tether_sim_robot)
# The robot interface on the simulator's side: the joint order it shares with the model and its
# state on the wire (unit); the in-process simulator in lockstep and real time (integration).
tether_add_test(test_sim_robot_interface LABEL unit SOURCES test_sim_robot_interface.cpp
  DEPS tether_sim_robot)
tether_add_test(test_inprocess_robot LABEL integration SOURCES test_inprocess_robot.cpp
  DEPS tether_sim_robot)
tether_add_bench(bench_sim SOURCES bench_sim.cpp DEPS tether_sim_robot)
# A user's robot: fixed-joint merging, sibling order by name, mesh collision, the profile's nominal
# start (test/robots/ and data/).
tether_add_test(test_sim_own_robot LABEL integration SOURCES test_sim_own_robot.cpp
  DEPS tether_sim_robot)
# The joint names on tether/<robot>/joints between DdsRobotInterface and the server's
# DdsRobotClient, in one process on DDS domain 228 (no other Tether test uses it).
tether_add_test(test_sim_joints_topic LABEL integration SOURCES test_sim_joints_topic.cpp
  DEPS tether_sim_robot tether_robot_server)

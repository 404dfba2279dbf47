# The robot interface (protocol/robot_interface.hpp) and its implementations: conventions and the
# simulator's state on the wire (unit), the in-process simulator in lockstep and real time, and the
# server's DDS client against the simulator's DDS side in one process on DDS domains 185-187, which
# no other Tether test uses (integration).
tether_add_test(test_robot_interface LABEL unit SOURCES test_robot_interface.cpp
  DEPS tether_sim_robot)
tether_add_test(test_inprocess_robot LABEL integration SOURCES test_inprocess_robot.cpp
  DEPS tether_sim_robot)
tether_add_test(test_dds_robot_client LABEL integration SOURCES test_dds_robot_client.cpp
  DEPS tether_robot_server tether_sim_robot)

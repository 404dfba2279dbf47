# tether_robot_server: ocp/ (problem, solver), mpc/ (loop, policy, buffer), teleop/, wbc/, server/.
tether_add_library(tether_robot_server DIR ${CMAKE_CURRENT_SOURCE_DIR}
                   DEPS tether_common tether_model tether_protocol)
# The daemon composes the server with the in-process simulator (sim_robot is a peer library: the
# server itself only knows protocol/robot_interface.hpp).
tether_add_apps(DIR ${CMAKE_CURRENT_SOURCE_DIR} DEPS tether_robot_server tether_sim_robot CLI11::CLI11)

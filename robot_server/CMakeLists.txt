# tether_robot_server: ocp/ (problem, solver), mpc/ (loop, policy, buffer), teleop/, wbc/, server/.
# It will link tether_protocol and tether_model once the WBC and the daemon use them.
tether_add_library(tether_robot_server DIR ${CMAKE_CURRENT_SOURCE_DIR} DEPS tether_common tether_model)
tether_add_apps(DIR ${CMAKE_CURRENT_SOURCE_DIR} DEPS tether_robot_server CLI11::CLI11)

# tether_robot_server: ocp/ (problem, solver), mpc/ (loop, policy, buffer), teleop/, wbc/, server/.
tether_add_library(tether_robot_server DIR ${CMAKE_CURRENT_SOURCE_DIR} EXCLUDE daemon
                   DEPS tether_common tether_model tether_protocol)
# tether_robot_daemon: the daemon around the server (DDS link, WBC thread, console, reports).
tether_add_library(tether_robot_daemon DIR ${CMAKE_CURRENT_SOURCE_DIR}/daemon
                   DEPS tether_robot_server CLI11::CLI11)

# Two compositions of the daemon with the same options: robot_server drives a robot over DDS (a
# hardware driver or sim_robot) and links no simulator; robot_server_sim adds the in-process
# simulator (sim_robot is a peer library: only this executable composes the two).
add_executable(robot_server apps/robot_server.cpp)
target_link_libraries(robot_server PRIVATE tether_robot_daemon)
add_executable(robot_server_sim apps/robot_server_sim.cpp)
target_link_libraries(robot_server_sim PRIVATE tether_robot_daemon tether_sim_robot)
foreach(_app robot_server robot_server_sim)
  tether_target_options(${_app})
  install(TARGETS ${_app} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endforeach()

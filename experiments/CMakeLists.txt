# tether_experiments: the paper's three experiments in lockstep simulation (operator station, robot
# server and simulator in one process), and the impairment sweep. A peer of the three libraries it
# composes; none of them includes it.
tether_add_library(tether_experiments DIR ${CMAKE_CURRENT_SOURCE_DIR}
  DEPS tether_operator_station tether_robot_server tether_sim_robot tether_plot tether_mcap)
# The executable shares the library's name: target tether_experiments_app, file bin/tether_experiments.
add_executable(tether_experiments_app apps/tether_experiments.cpp)
set_target_properties(tether_experiments_app PROPERTIES OUTPUT_NAME tether_experiments)
target_link_libraries(tether_experiments_app PRIVATE tether_experiments CLI11::CLI11)
tether_target_options(tether_experiments_app)
install(TARGETS tether_experiments_app RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

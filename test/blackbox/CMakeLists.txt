# Black box: the three processes through link_emulator for 60 s (label stress; domains 182, 183).
tether_add_test(test_blackbox LABEL stress TIMEOUT 180 SOURCES test_blackbox.cpp DEPS tether_protocol)
target_compile_definitions(test_blackbox PRIVATE
  TETHER_ROBOT_SERVER_EXE="$<TARGET_FILE:robot_server>" TETHER_SIM_ROBOT_EXE="$<TARGET_FILE:sim_robot>"
  TETHER_LINK_EMULATOR_EXE="$<TARGET_FILE:link_emulator>"
  TETHER_OPERATOR_STATION_EXE="$<TARGET_FILE:operator_station>")
add_dependencies(test_blackbox robot_server sim_robot link_emulator operator_station)

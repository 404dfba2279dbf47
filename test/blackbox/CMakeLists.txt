# Black box: the three processes through link_emulator for 60 s (label stress; domains 182, 183).
tether_add_test(test_blackbox LABEL stress TIMEOUT 180 SOURCES test_blackbox.cpp DEPS tether_protocol)
target_compile_definitions(test_blackbox PRIVATE
  TETHER_ROBOT_SERVER_EXE="$<TARGET_FILE:robot_server>" TETHER_SIM_ROBOT_EXE="$<TARGET_FILE:sim_robot>"
  TETHER_LINK_EMULATOR_EXE="$<TARGET_FILE:link_emulator>"
  TETHER_OPERATOR_STATION_EXE="$<TARGET_FILE:operator_station>")
add_dependencies(test_blackbox robot_server sim_robot link_emulator operator_station)
# The four executables of a session under a flood of malformed samples on every stream, 10 s each
# under Tether's Cyclone configuration and a user's (domains 215, 216; WebSocket ports 18615,
# 18616): each log grows by less than 100 kB.
add_executable(test_log_under_flood test_log_under_flood.cpp)
target_link_libraries(test_log_under_flood PRIVATE tether_protocol nlohmann_json::nlohmann_json GTest::gtest
                      GTest::gtest_main)
tether_target_options(test_log_under_flood)
target_compile_definitions(test_log_under_flood PRIVATE
  TETHER_ROBOT_SERVER_EXE="$<TARGET_FILE:robot_server>" TETHER_SIM_ROBOT_EXE="$<TARGET_FILE:sim_robot>"
  TETHER_OPERATOR_STATION_EXE="$<TARGET_FILE:operator_station>"
  TETHER_BRIDGE_EXE="$<TARGET_FILE:tether_bridge_app>"
  TETHER_HOSTILE_PEER_EXE="$<TARGET_FILE:tether_hostile_peer>")
add_dependencies(test_log_under_flood robot_server sim_robot operator_station tether_bridge_app
                 tether_hostile_peer)
add_test(NAME LogUnderFlood COMMAND test_log_under_flood WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(LogUnderFlood PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 180)

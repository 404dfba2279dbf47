# The robot server in lockstep on the in-process simulator (integration), and bench_wbc.
tether_add_test(test_server_lockstep LABEL integration TIMEOUT 900
  SOURCES test_server_lockstep.cpp DEPS tether_bringup)
# The daemon as a process (robot_server_sim: with the in-process simulator): SIGTERM, and real time
# over DDS against sim_robot (domains 176, 177); robot_server refuses the in-process simulator.
tether_add_test(test_server_daemon LABEL integration TIMEOUT 180
  SOURCES test_server_daemon.cpp DEPS tether_protocol)
target_compile_definitions(test_server_daemon PRIVATE
  TETHER_ROBOT_SERVER_EXE="$<TARGET_FILE:robot_server_sim>"
  TETHER_REAL_ROBOT_SERVER_EXE="$<TARGET_FILE:robot_server>"
  TETHER_SIM_ROBOT_EXE="$<TARGET_FILE:sim_robot>")
add_dependencies(test_server_daemon robot_server robot_server_sim sim_robot)
# The daemon for a real robot links no simulator (Bullet).
add_test(NAME robot_server_links_no_bullet
  COMMAND sh -c "ldd \"$1\" | grep -i bullet && exit 1; ldd \"$2\" | grep -qi bullet" sh
          $<TARGET_FILE:robot_server> $<TARGET_FILE:robot_server_sim>)
set_tests_properties(robot_server_links_no_bullet PROPERTIES LABELS unit)
# bench_wbc's quick run has a real-time part (command to torque): alone, label integration.
tether_add_bench(bench_wbc SOURCES bench_wbc.cpp DEPS tether_bringup
  LABEL integration SERIAL)
# robot_server in secure mode (DDS Security), and the bridge beside it: domains 170, 220-223.
tether_add_test(test_server_secure LABEL integration TIMEOUT 300
  SOURCES test_server_secure.cpp DEPS tether_protocol nlohmann_json::nlohmann_json)
target_compile_definitions(test_server_secure PRIVATE
  TETHER_ROBOT_SERVER_EXE="$<TARGET_FILE:robot_server_sim>" TETHER_PEER_EXE="$<TARGET_FILE:tether_protocol_peer>"
  TETHER_SIM_ROBOT_EXE="$<TARGET_FILE:sim_robot>" TETHER_BRIDGE_EXE="$<TARGET_FILE:tether_bridge_app>"
  TETHER_OPERATOR_STATION_EXE="$<TARGET_FILE:operator_station>")
add_dependencies(test_server_secure robot_server_sim tether_protocol_peer sim_robot tether_bridge_app
                 operator_station)
# The server's DDS robot client against the simulator's DDS side in one process on DDS domains
# 185-187, which no other Tether test uses.
tether_add_test(test_dds_robot_client LABEL integration SOURCES test_dds_robot_client.cpp
  DEPS tether_robot_server tether_sim_robot)
# The server's link next to an operator station of an older wire version, in one process on DDS
# domain 209.
tether_add_test(test_server_wire_version LABEL integration TIMEOUT 30
  SOURCES test_server_wire_version.cpp DEPS tether_robot_server)
# The e-stop board and per-holder target sequences (unit).
tether_add_test(test_estop_and_senders LABEL unit SOURCES test_estop_and_senders.cpp
  DEPS tether_robot_server)
# robot_server_sim's e-stops: released only by their owner or the robot's console (domain 226).
tether_add_test(test_server_estop LABEL integration TIMEOUT 120
  SOURCES test_server_estop.cpp DEPS tether_protocol)
target_compile_definitions(test_server_estop PRIVATE
  TETHER_ROBOT_SERVER_EXE="$<TARGET_FILE:robot_server_sim>")
add_dependencies(test_server_estop robot_server_sim)
# Adversarial DDS peers against the robot interface's readers (domains 210-212): rejected states
# next to the real stream, commands of another participant, and a flood of samples that fail
# deserialisation, written by tether_hostile_peer (Tether's type names with another layout and no
# type information, so Cyclone matches it by name).
idlc_generate(TARGET tether_hostile_idl NO_TYPE_INFO FILES ${CMAKE_CURRENT_SOURCE_DIR}/hostile.idl
              WARNINGS no-implicit-extensibility)
add_executable(tether_hostile_peer hostile_peer_main.cpp)
target_link_libraries(tether_hostile_peer PRIVATE tether_hostile_idl CycloneDDS::ddsc)
target_include_directories(tether_hostile_peer PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
tether_target_options(tether_hostile_peer)
tether_add_test(test_adversarial_streams LABEL integration TIMEOUT 120
  SOURCES test_adversarial_streams.cpp DEPS tether_robot_server tether_sim_robot)
target_compile_definitions(test_adversarial_streams PRIVATE
  TETHER_HOSTILE_PEER_EXE="$<TARGET_FILE:tether_hostile_peer>")
add_dependencies(test_adversarial_streams tether_hostile_peer)
# The same flood under a Cyclone configuration of the user's (CYCLONEDDS_URI naming the shipped
# file, which traces warnings to stderr): its tracing goes through Tether's log budget too.
add_test(NAME AdversarialStreams.MalformedFloodUnderTheUsersCycloneConfiguration
  COMMAND test_adversarial_streams
          --gtest_filter=AdversarialStreams.MalformedFloodGrowsTheLogByAFewKilobytesPerSecond
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(AdversarialStreams.MalformedFloodUnderTheUsersCycloneConfiguration PROPERTIES
  LABELS integration TIMEOUT 120
  ENVIRONMENT "CYCLONEDDS_URI=file://${PROJECT_SOURCE_DIR}/deploy/cyclonedds.xml")
# The safe stop in lockstep: the quadruped stands, lowers itself to rest and stands up;
# the arm holds its end-effector.
tether_add_test(test_safe_stop LABEL integration TIMEOUT 600
  SOURCES test_safe_stop.cpp DEPS tether_bringup)
# Real time: two busy threads never put the in-process robot into damping; a 200 ms
# SIGSTOP of robot_server mid-push (robot_server + sim_robot over DDS domain 217). Run under
# `flock /tmp/tether-rt.lock` next to other real-time work; serial in the suite (nothing else of
# it shares the cores).
tether_add_test(test_safe_stop_realtime LABEL integration TIMEOUT 240 SERIAL
  SOURCES test_safe_stop_realtime.cpp DEPS tether_bringup)
target_compile_definitions(test_safe_stop_realtime PRIVATE
  TETHER_REAL_ROBOT_SERVER_EXE="$<TARGET_FILE:robot_server>"
  TETHER_SIM_ROBOT_EXE="$<TARGET_FILE:sim_robot>")
add_dependencies(test_safe_stop_realtime robot_server sim_robot)
# The wrench's torque about the tool point and the governor's rotational passivity axes (unit).
tether_add_test(test_robot_port_rotation LABEL unit SOURCES test_robot_port_rotation.cpp
  DEPS tether_robot_server)
# The target governor on an operator's orientation: the angle and angular-speed limits (unit).
tether_add_test(test_target_governor_orientation LABEL unit
  SOURCES test_target_governor_orientation.cpp DEPS tether_robot_server)
# The governor's walking side: the base command only while followed, the configured obstacle.
tether_add_test(test_target_governor_walk LABEL unit
  SOURCES test_target_governor_walk.cpp DEPS tether_robot_server)

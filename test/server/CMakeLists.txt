# The robot server in lockstep on the in-process simulator (integration), and bench_wbc.
tether_add_test(test_server_lockstep LABEL integration TIMEOUT 900
  SOURCES test_server_lockstep.cpp DEPS tether_robot_server tether_sim_robot)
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
tether_add_bench(bench_wbc SOURCES bench_wbc.cpp DEPS tether_robot_server tether_sim_robot)
# robot_server in secure mode (DDS Security): domains 170, 221-223.
tether_add_test(test_server_secure LABEL integration TIMEOUT 300
  SOURCES test_server_secure.cpp DEPS tether_protocol)
target_compile_definitions(test_server_secure PRIVATE
  TETHER_ROBOT_SERVER_EXE="$<TARGET_FILE:robot_server_sim>" TETHER_PEER_EXE="$<TARGET_FILE:tether_protocol_peer>"
  TETHER_SIM_ROBOT_EXE="$<TARGET_FILE:sim_robot>")
add_dependencies(test_server_secure robot_server_sim tether_protocol_peer sim_robot)
# The server's DDS robot client against the simulator's DDS side in one process on DDS domains
# 185-187, which no other Tether test uses.
tether_add_test(test_dds_robot_client LABEL integration SOURCES test_dds_robot_client.cpp
  DEPS tether_robot_server tether_sim_robot)
# The server's link next to an operator station of an older wire version, in one process on DDS
# domain 209.
tether_add_test(test_server_wire_version LABEL integration TIMEOUT 30
  SOURCES test_server_wire_version.cpp DEPS tether_robot_server)

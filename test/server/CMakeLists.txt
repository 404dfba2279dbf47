# The robot server in lockstep on the in-process simulator (integration), and bench_wbc.
tether_add_test(test_server_lockstep LABEL integration TIMEOUT 900
  SOURCES test_server_lockstep.cpp DEPS tether_robot_server tether_sim_robot)
# The daemon as a process: SIGTERM, and real time over DDS against sim_robot (domains 176, 177).
tether_add_test(test_server_daemon LABEL integration TIMEOUT 120
  SOURCES test_server_daemon.cpp DEPS tether_protocol)
target_compile_definitions(test_server_daemon PRIVATE
  TETHER_ROBOT_SERVER_EXE="$<TARGET_FILE:robot_server>" TETHER_SIM_ROBOT_EXE="$<TARGET_FILE:sim_robot>")
add_dependencies(test_server_daemon robot_server sim_robot)
tether_add_bench(bench_wbc SOURCES bench_wbc.cpp DEPS tether_robot_server tether_sim_robot)
# robot_server in secure mode (DDS Security): domain 170.
tether_add_test(test_server_secure LABEL integration TIMEOUT 150
  SOURCES test_server_secure.cpp DEPS tether_protocol)
target_compile_definitions(test_server_secure PRIVATE
  TETHER_ROBOT_SERVER_EXE="$<TARGET_FILE:robot_server>" TETHER_PEER_EXE="$<TARGET_FILE:tether_protocol_peer>")
add_dependencies(test_server_secure robot_server tether_protocol_peer)
# The server's DDS robot client against the simulator's DDS side in one process on DDS domains
# 185-187, which no other Tether test uses.
tether_add_test(test_dds_robot_client LABEL integration SOURCES test_dds_robot_client.cpp
  DEPS tether_robot_server tether_sim_robot)

# Protocol tests: validation, link metrics, impairments (unit); DDS between real processes, listener
# events and the link emulator (integration); bench_link. Each DDS test uses its own domain ids
# (170-179, the bench 180-181; security and control authority 190-197, the secure bench 198, the
# network options 200-205, the wire version 206-207, the observer streams' QoS 231) so that tests
# running in parallel do not see each other.

# The other process of the two-process tests.
add_executable(tether_protocol_peer protocol_peer_main.cpp peer.cpp)
target_link_libraries(tether_protocol_peer PRIVATE tether_protocol)
tether_target_options(tether_protocol_peer)

tether_add_test(test_protocol_unit LABEL unit
  SOURCES test_validation.cpp test_link_metrics.cpp test_impairment.cpp test_control_authority.cpp
          test_peer_clock.cpp test_streams.cpp test_state_codec.cpp test_target_codec.cpp
          test_cyclone_log_budget.cpp
  DEPS tether_protocol)
# The observer streams: names, QoS as Cyclone applies it (one in-process participant, domain 231),
# the rate limiter, the codec (unit).
tether_add_test(test_observer_streams LABEL unit SOURCES test_observer_streams.cpp
  DEPS tether_protocol)
# The two-port passivity layer on synthetic signals and a delayed virtual wall (unit).
tether_add_test(test_two_port_passivity LABEL unit SOURCES test_two_port_passivity.cpp
  DEPS tether_protocol)
# Its rotational axes: torque x rotation at both ports, a delayed torsional wall (unit).
tether_add_test(test_two_port_rotation LABEL unit SOURCES test_two_port_rotation.cpp
  DEPS tether_protocol)
# The two-clock offset and drift estimator against a simulated pair of clocks and link (unit).
tether_add_test(test_clock_sync LABEL unit SOURCES test_clock_sync.cpp DEPS tether_protocol)

tether_add_test(test_protocol_two_process LABEL integration SOURCES test_two_process.cpp DEPS tether_protocol)
target_compile_definitions(test_protocol_two_process PRIVATE TETHER_PEER_EXE="$<TARGET_FILE:tether_protocol_peer>")
add_dependencies(test_protocol_two_process tether_protocol_peer)

tether_add_test(test_protocol_events LABEL integration SOURCES test_stream_events.cpp DEPS tether_protocol)
target_compile_definitions(test_protocol_events PRIVATE TETHER_PEER_EXE="$<TARGET_FILE:tether_protocol_peer>")
add_dependencies(test_protocol_events tether_protocol_peer)

tether_add_test(test_protocol_link_emulator LABEL integration SOURCES test_link_emulator.cpp DEPS tether_protocol)
target_compile_definitions(test_protocol_link_emulator PRIVATE TETHER_LINK_EMULATOR_EXE="$<TARGET_FILE:link_emulator>")
add_dependencies(test_protocol_link_emulator link_emulator)

# bench_link's quick run: real processes and ddsperf on domains 180-181, alone (label integration).
tether_add_bench(bench_link SOURCES bench_link.cpp peer.cpp DEPS tether_protocol
  LABEL integration SERIAL)
# The two-clock bookkeeping per received sample (ClockSync, PeerClock, the gate with and without).
tether_add_bench(bench_clock SOURCES bench_clock.cpp DEPS tether_protocol)

# DDS Security: the checks of the PKI files (unit, needs openssl and make-pki.sh).
tether_add_test(test_protocol_security_files LABEL unit SOURCES test_security_files.cpp
  DEPS tether_protocol CLI11::CLI11 TIMEOUT 60)
# DDS Security between processes (domains 190-195).
tether_add_test(test_protocol_security LABEL integration SOURCES test_security.cpp DEPS tether_protocol
  TIMEOUT 90)
target_compile_definitions(test_protocol_security PRIVATE TETHER_PEER_EXE="$<TARGET_FILE:tether_protocol_peer>")
add_dependencies(test_protocol_security tether_protocol_peer)
# Control authority over DDS (domains 196-197, 219, 225, 227).
tether_add_test(test_protocol_control LABEL integration SOURCES test_control_link.cpp DEPS tether_protocol
  TIMEOUT 90)
target_compile_definitions(test_protocol_control PRIVATE TETHER_PEER_EXE="$<TARGET_FILE:tether_protocol_peer>")
add_dependencies(test_protocol_control tether_protocol_peer)

# The robot interface's conventions (protocol/robot_interface.hpp): the drive law.
tether_add_test(test_robot_interface LABEL unit SOURCES test_robot_interface.cpp DEPS tether_protocol)

# The DDS network options (--interface, --peer, network:): the XML per rule and the validation
# (unit); Cyclone with the XML text between processes, plain and secure (integration, domains
# 200-205; 190-199 are taken by the security, control and sim_robot tests).
tether_add_test(test_protocol_dds_network LABEL unit SOURCES test_dds_network.cpp DEPS tether_protocol)
tether_add_test(test_protocol_dds_network_link LABEL integration SOURCES test_dds_network_link.cpp
  DEPS tether_protocol TIMEOUT 120)
target_compile_definitions(test_protocol_dds_network_link PRIVATE
  TETHER_PEER_EXE="$<TARGET_FILE:tether_protocol_peer>"
  TETHER_LINK_EMULATOR_EXE="$<TARGET_FILE:link_emulator>")
add_dependencies(test_protocol_dds_network_link tether_protocol_peer link_emulator)

# Peers of another wire version refused by name (WireVersionWatch): integration, domains 206-207.
tether_add_test(test_protocol_wire_version LABEL integration SOURCES test_wire_version.cpp
  DEPS tether_protocol TIMEOUT 30)

# The bridge and its MCAP writer. Unit: the writer read back by a reader written from the spec.
find_package(nlohmann_json 3 REQUIRED)
tether_add_test(test_mcap_writer LABEL unit SOURCES test_mcap_writer.cpp DEPS tether_mcap)
# The hub's latest-value slots against a raw WebSocket client that stops reading (unit, loopback).
tether_add_test(test_channel_hub LABEL unit SOURCES test_channel_hub.cpp DEPS tether_bridge_lib)
# The robot view shows no malformed target, wrench or status, says so once per stream (unit, DDS
# domain 213 on loopback).
tether_add_test(test_robot_view LABEL unit SOURCES test_robot_view.cpp DEPS tether_bridge_lib)

# The official clients, from npm into the build tree (build/npm), once per build tree: the fixture
# of every test below.
set(TETHER_NPM_DIR ${CMAKE_BINARY_DIR}/npm)
add_test(NAME bridge_npm_setup
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/npm_setup.sh ${CMAKE_CURRENT_SOURCE_DIR}/npm ${TETHER_NPM_DIR})
set_tests_properties(bridge_npm_setup PROPERTIES LABELS integration FIXTURES_SETUP bridge_npm TIMEOUT 300)

# The unit test's files (plain and zstd chunks) read end to end by @mcap/core (summary, indexes, CRCs, counts per channel).
add_test(NAME bridge_mcap_official_reader
         COMMAND sh -c "$<TARGET_FILE:test_mcap_writer> --gtest_filter=McapWriter.*ReadBackBySpec > /dev/null && for f in unit unit_zstd; do node ${CMAKE_CURRENT_SOURCE_DIR}/js/read_mcap.js ${PROJECT_SOURCE_DIR}/build/test-output-bridge/$f.mcap --expect '{\"/log\":100,\"/wrench\":200}' || exit 1; done"
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(bridge_mcap_official_reader PROPERTIES LABELS unit FIXTURES_REQUIRED bridge_npm
                     ENVIRONMENT NODE_PATH=${TETHER_NPM_DIR}/node_modules TIMEOUT 60)

# A real-time session judged by the official clients (domain 229, WebSocket port 18229): schemas,
# /tf against model_info, wrench and status against the robot's own samples, rates, a stalled client,
# bad clients, the recording. One case, so it carries the npm fixture itself (label integration).
add_executable(test_bridge_session test_bridge_session.cpp)
target_link_libraries(test_bridge_session PRIVATE tether_protocol nlohmann_json::nlohmann_json
                      GTest::gtest GTest::gtest_main)
tether_target_options(test_bridge_session)
target_compile_definitions(test_bridge_session PRIVATE
  TETHER_BRIDGE_EXE="$<TARGET_FILE:tether_bridge_app>"
  TETHER_SIM_ROBOT_EXE="$<TARGET_FILE:sim_robot>" TETHER_ROBOT_SERVER_EXE="$<TARGET_FILE:robot_server>"
  TETHER_OPERATOR_STATION_EXE="$<TARGET_FILE:operator_station>" TETHER_MODEL_INFO_EXE="$<TARGET_FILE:model_info>")
add_dependencies(test_bridge_session tether_bridge_app sim_robot robot_server operator_station model_info)
add_test(NAME bridge_session COMMAND test_bridge_session WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(bridge_session PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 180
                     FIXTURES_REQUIRED bridge_npm ENVIRONMENT NODE_PATH=${TETHER_NPM_DIR}/node_modules)

# The bridge next to robot_server_sim (no driver, no DDS state) and an operator (domain 218,
# WebSocket port 18618): /tf from the server's estimate against model_info, /operator_force
# against the operator's samples, the observer streams' rates.
add_executable(test_bridge_observed_session test_bridge_observed_session.cpp)
target_link_libraries(test_bridge_observed_session PRIVATE tether_protocol
                      nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
tether_target_options(test_bridge_observed_session)
target_compile_definitions(test_bridge_observed_session PRIVATE
  TETHER_BRIDGE_EXE="$<TARGET_FILE:tether_bridge_app>"
  TETHER_ROBOT_SERVER_SIM_EXE="$<TARGET_FILE:robot_server_sim>"
  TETHER_OPERATOR_STATION_EXE="$<TARGET_FILE:operator_station>" TETHER_MODEL_INFO_EXE="$<TARGET_FILE:model_info>")
add_dependencies(test_bridge_observed_session tether_bridge_app robot_server_sim operator_station
                 model_info)
add_test(NAME bridge_observed_session COMMAND test_bridge_observed_session
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(bridge_observed_session PROPERTIES LABELS integration RUN_SERIAL TRUE
                     TIMEOUT 120 FIXTURES_REQUIRED bridge_npm
                     ENVIRONMENT NODE_PATH=${TETHER_NPM_DIR}/node_modules)

# bench_bridge: the bridge's CPU next to the session's and the recording rate (a real-time session
# on domain 230, WebSocket port 18230; its quick run alone, label integration).
tether_add_bench(bench_bridge SOURCES bench_bridge.cpp DEPS nlohmann_json::nlohmann_json
  LABEL integration SERIAL)
target_include_directories(bench_bridge PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(bench_bridge PRIVATE
  TETHER_BUILD_DIR="${CMAKE_BINARY_DIR}"
  TETHER_BRIDGE_EXE="$<TARGET_FILE:tether_bridge_app>"
  TETHER_SIM_ROBOT_EXE="$<TARGET_FILE:sim_robot>" TETHER_ROBOT_SERVER_EXE="$<TARGET_FILE:robot_server>"
  TETHER_OPERATOR_STATION_EXE="$<TARGET_FILE:operator_station>")
add_dependencies(bench_bridge tether_bridge_app sim_robot robot_server operator_station)

# tether_experiments' run.mcap (unit), then read by @mcap/core with the counts the test expects.
tether_add_test(test_results_mcap LABEL unit SOURCES test_results_mcap.cpp DEPS tether_experiments)
add_test(NAME bridge_results_mcap_official_reader
         COMMAND sh -c "$<TARGET_FILE:test_results_mcap> > /dev/null && node ${CMAKE_CURRENT_SOURCE_DIR}/js/read_mcap.js ${PROJECT_SOURCE_DIR}/build/test-output-bridge/results.mcap --expect '{\"/free_motion/baseline\":50,\"/free_motion/augmented\":50,\"/contact/augmented\":40,\"/constraint/augmented\":30,\"/tf\":130}'"
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(bridge_results_mcap_official_reader PROPERTIES LABELS unit
                     FIXTURES_REQUIRED bridge_npm ENVIRONMENT NODE_PATH=${TETHER_NPM_DIR}/node_modules TIMEOUT 60)

# Where deploy/ lives (tether_source_paths.hpp), for the tests that link no Tether library.
foreach(_t test_mcap_writer test_bridge_session test_bridge_observed_session bench_bridge
        test_results_mcap)
  target_include_directories(${_t} PRIVATE ${TETHER_GENERATED_DIR})
endforeach()

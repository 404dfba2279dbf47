# The bridge and its MCAP writer. Unit: the writer read back by a reader written from the spec.
tether_add_test(test_mcap_writer LABEL unit SOURCES test_mcap_writer.cpp DEPS tether_mcap)
target_compile_definitions(test_mcap_writer PRIVATE TETHER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The official clients, from npm into the build tree (build/npm), once per build tree: the fixture
# of every test below.
set(TETHER_NPM_DIR ${CMAKE_BINARY_DIR}/npm)
add_test(NAME bridge_npm_setup
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/npm_setup.sh ${CMAKE_CURRENT_SOURCE_DIR}/npm ${TETHER_NPM_DIR})
set_tests_properties(bridge_npm_setup PROPERTIES LABELS integration FIXTURES_SETUP bridge_npm TIMEOUT 300)

# The unit test's file read end to end by @mcap/core (summary, indexes, CRCs, counts per channel).
add_test(NAME bridge_mcap_official_reader
         COMMAND sh -c "$<TARGET_FILE:test_mcap_writer> --gtest_filter=McapWriter.Chunks* > /dev/null && node ${CMAKE_CURRENT_SOURCE_DIR}/js/read_mcap.js ${PROJECT_SOURCE_DIR}/build/test-output-bridge/unit.mcap --expect '{\"/log\":100,\"/wrench\":200}'"
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(bridge_mcap_official_reader PROPERTIES LABELS unit FIXTURES_REQUIRED bridge_npm
                     ENVIRONMENT NODE_PATH=${TETHER_NPM_DIR}/node_modules TIMEOUT 60)

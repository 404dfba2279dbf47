include(GoogleTest)

# The sanitizer build runs several times slower: its timeouts are that much longer.
set(TETHER_TEST_TIMEOUT_FACTOR 1)
if(TETHER_SANITIZE)
  set(TETHER_TEST_TIMEOUT_FACTOR 4)
endif()

# tether_add_test(<name> LABEL unit|integration|stress SOURCES <files>... DEPS <targets>...
#                 [TIMEOUT seconds] [SERIAL])
# A GoogleTest executable whose cases are each a ctest test carrying the label. SERIAL: each case
# runs alone (real-time processes whose figures the load of other tests would spoil).
function(tether_add_test name)
  cmake_parse_arguments(ARG "SERIAL" "LABEL;TIMEOUT" "SOURCES;DEPS" ${ARGN})
  if(NOT ARG_LABEL MATCHES "^(unit|integration|stress)$")
    message(FATAL_ERROR "tether_add_test(${name}): LABEL must be unit, integration or stress")
  endif()
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  math(EXPR ARG_TIMEOUT "${ARG_TIMEOUT} * ${TETHER_TEST_TIMEOUT_FACTOR}")
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main GTest::gmock)
  target_compile_definitions(${name} PRIVATE TETHER_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
  tether_target_options(${name})
  set(_serial FALSE)
  if(ARG_SERIAL)
    set(_serial TRUE)
  endif()
  gtest_discover_tests(${name} PROPERTIES LABELS ${ARG_LABEL} TIMEOUT ${ARG_TIMEOUT}
                       RUN_SERIAL ${_serial} DISCOVERY_TIMEOUT 60
                       WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
endfunction()

# tether_bench_json_check <bench> [args...]: fails unless the bench exits 0 and prints exactly one
# JSON object on stdout. Its own cases: what it accepts and what it refuses (name|WILL_FAIL|script;
# no ";" in a script: it would split the list).
find_package(nlohmann_json 3 REQUIRED)
add_executable(tether_bench_json_check ${CMAKE_CURRENT_SOURCE_DIR}/util/bench_json_check.cpp)
target_link_libraries(tether_bench_json_check PRIVATE nlohmann_json::nlohmann_json)
tether_target_options(tether_bench_json_check)
foreach(_case "accepts_one_object|0|printf '  {\"a\": {\"b\": 1.5}}\\n'"
              "refuses_two_objects|1|printf '{\"a\": 1}\\n{\"b\": 2}\\n'"
              "refuses_a_line_before|1|echo log line && printf '{\"a\": 1}'"
              "refuses_nan|1|printf '{\"a\": nan}'"
              "refuses_an_array|1|printf '[1]'"
              "refuses_an_empty_object|1|printf '{}'"
              "refuses_a_failed_run|1|printf '{\"a\": 1}' && exit 3")
  string(REPLACE "|" ";" _case "${_case}")
  list(GET _case 0 _name)
  list(GET _case 1 _fails)
  list(GET _case 2 _script)
  add_test(NAME bench_json_check_${_name}
           COMMAND tether_bench_json_check /bin/sh -c "${_script}")
  set_tests_properties(bench_json_check_${_name} PROPERTIES LABELS unit TIMEOUT 10
                       WILL_FAIL ${_fails})
endforeach()

# tether_add_bench(<name> SOURCES <files>... DEPS <targets>... [LABEL unit|integration]
#                  [TIMEOUT seconds] [SERIAL])
# A bench_<area> executable in build/bin, and the test <name>_quick (label unit unless told):
# the bench run with --quick --json by tether_bench_json_check, so a bench that breaks or prints
# anything but one JSON object fails the suite. SERIAL: it runs alone (real-time processes).
function(tether_add_bench name)
  cmake_parse_arguments(ARG "SERIAL" "LABEL;TIMEOUT" "SOURCES;DEPS" ${ARGN})
  if(NOT ARG_LABEL)
    set(ARG_LABEL unit)
  endif()
  if(NOT ARG_LABEL MATCHES "^(unit|integration)$")
    message(FATAL_ERROR "tether_add_bench(${name}): LABEL must be unit or integration")
  endif()
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  math(EXPR ARG_TIMEOUT "${ARG_TIMEOUT} * ${TETHER_TEST_TIMEOUT_FACTOR}")
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} benchmark::benchmark)
  tether_target_options(${name})
  install(TARGETS ${name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  add_test(NAME ${name}_quick
           COMMAND tether_bench_json_check $<TARGET_FILE:${name}> --quick --json
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set(_serial FALSE)
  if(ARG_SERIAL)
    set(_serial TRUE)
  endif()
  set_tests_properties(${name}_quick PROPERTIES LABELS ${ARG_LABEL} TIMEOUT ${ARG_TIMEOUT}
                       RUN_SERIAL ${_serial})
endfunction()

# test/<folder> holds the tests of the source folder of that name: a top folder (common, protocol,
# operator_station, sim_robot, experiments) or a library's own sub folder (common/model,
# common/plot; robot_server's ocp, mpc, teleop, wbc, server, daemon). blackbox and stress test
# whole processes, twohost across two network namespaces; util holds helpers.
file(GLOB _areas LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(_area ${_areas})
  if(IS_DIRECTORY ${_area} AND EXISTS ${_area}/CMakeLists.txt)
    add_subdirectory(${_area})
  endif()
endforeach()

# The code style is part of the suite: every tracked C++ file as clang-format (.clang-format) has it.
find_program(CLANG_FORMAT clang-format)
find_program(GIT git)
if(CLANG_FORMAT AND GIT AND EXISTS ${PROJECT_SOURCE_DIR}/.git)
  add_test(NAME clang_format
           COMMAND sh -c "${GIT} ls-files '*.cpp' '*.hpp' '*.h' | xargs ${CLANG_FORMAT} --dry-run --Werror"
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(clang_format PROPERTIES LABELS unit)
endif()

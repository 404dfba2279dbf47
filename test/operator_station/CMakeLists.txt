tether_add_test(test_operator_station LABEL unit
  SOURCES test_device_human.cpp test_teleop.cpp test_loop_and_io.cpp test_robot_link_monitor.cpp
  test_contact_shaping.cpp test_vendor_devices.cpp test_orientation_acceleration.cpp
  test_plugin_faults.cpp
  DEPS tether_operator_station)
# The operator's base command: the rate band at the workspace edge, the gamepad and keyboard inputs.
tether_add_test(test_base_command LABEL unit SOURCES test_base_command.cpp
  DEPS tether_operator_station)
# Walking on the wire: the base command and walk.enabled in each target, a mismatch said once.
tether_add_test(test_walk_mismatch LABEL unit SOURCES test_walk_mismatch.cpp
  DEPS tether_operator_station)

# Test doubles of the vendors' libraries, named as the SDKs name theirs (libdhd.so, libHD.so), in
# a directory of their own: the Force Dimension and Touch backends load them through the same
# dlopen path as the real ones.
foreach(_fake dhd HD)
  string(TOLOWER ${_fake} _lower)
  add_library(tether_fake_${_lower} SHARED fake_${_lower}.cpp)
  set_target_properties(tether_fake_${_lower} PROPERTIES OUTPUT_NAME ${_fake}
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/test_lib/fake_vendor)
  target_link_libraries(tether_fake_${_lower} PRIVATE Threads::Threads)
  tether_target_options(tether_fake_${_lower})
endforeach()

# The simulated device as a plugin of ABI version 1 only, as an older plugin is: the loader's
# version-1 path.
add_library(tether_sim_device_plugin_v1 MODULE
  ${PROJECT_SOURCE_DIR}/operator_station/plugins/sim_device_plugin.cpp)
target_compile_definitions(tether_sim_device_plugin_v1 PRIVATE TETHER_SIM_PLUGIN_V1_ONLY)
target_link_libraries(tether_sim_device_plugin_v1 PRIVATE tether_operator_station)
set_target_properties(tether_sim_device_plugin_v1 PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/test_lib)
tether_target_options(tether_sim_device_plugin_v1)

# A scripted device behind the plugin ABI (version 2, and version 1 only): the loader's fault
# paths, a table with a NULL function, specs that are not finite.
foreach(_abi v2 v1)
  add_library(tether_fake_device_plugin_${_abi} MODULE fake_device_plugin.cpp)
  target_include_directories(tether_fake_device_plugin_${_abi} PRIVATE ${PROJECT_SOURCE_DIR})
  set_target_properties(tether_fake_device_plugin_${_abi} PROPERTIES
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/test_lib)
  tether_target_options(tether_fake_device_plugin_${_abi})
endforeach()
target_compile_definitions(tether_fake_device_plugin_v1 PRIVATE TETHER_FAKE_PLUGIN_V1_ONLY)

target_compile_definitions(test_operator_station PRIVATE
  TETHER_SIM_PLUGIN_PATH="$<TARGET_FILE:tether_sim_device_plugin>"
  TETHER_SIM_PLUGIN_V1_PATH="$<TARGET_FILE:tether_sim_device_plugin_v1>"
  TETHER_FAKE_PLUGIN_PATH="$<TARGET_FILE:tether_fake_device_plugin_v2>"
  TETHER_FAKE_PLUGIN_V1_PATH="$<TARGET_FILE:tether_fake_device_plugin_v1>"
  TETHER_FAKE_DHD_PATH="$<TARGET_FILE:tether_fake_dhd>"
  TETHER_FAKE_HD_PATH="$<TARGET_FILE:tether_fake_hd>")
add_dependencies(test_operator_station tether_sim_device_plugin tether_sim_device_plugin_v1
  tether_fake_device_plugin_v2 tether_fake_device_plugin_v1 tether_fake_dhd tether_fake_hd)

# The DDS link over loopback (domain 175), and next to a robot of an older wire version (208).
tether_add_test(test_operator_dds LABEL integration SOURCES test_dds_link.cpp
  test_wire_version_link.cpp DEPS tether_operator_station TIMEOUT 120)

# operator_station with a vendor library that is not there: one line naming it, exit 2 (loopback
# link: nothing reaches a robot).
add_test(NAME operator_station_missing_vendor_library_exits_2
  COMMAND sh -c "TETHER_DHD_LIBRARY=/nonexistent/libdhd.so \"$1\" --link loopback --device forcedimension --duration 1 2> \"$2\"; rc=$?; cat \"$2\"; [ $rc -eq 2 ] && grep -q '/nonexistent/libdhd.so' \"$2\" && [ $(grep -c 'operator_station: device' \"$2\") -eq 1 ]"
          sh $<TARGET_FILE:operator_station> ${CMAKE_BINARY_DIR}/test-output-missing-dhd.txt)
set_tests_properties(operator_station_missing_vendor_library_exits_2 PROPERTIES LABELS unit TIMEOUT 30)

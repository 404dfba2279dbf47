tether_add_test(test_operator_station LABEL unit
  SOURCES test_device_human.cpp test_teleop.cpp test_loop_and_io.cpp test_robot_link_monitor.cpp
  test_contact_shaping.cpp
  DEPS tether_operator_station)
target_compile_definitions(test_operator_station PRIVATE
  TETHER_SIM_PLUGIN_PATH="$<TARGET_FILE:tether_sim_device_plugin>")
add_dependencies(test_operator_station tether_sim_device_plugin)

# The DDS link over loopback (domain 175), and next to a robot of an older wire version (208).
tether_add_test(test_operator_dds LABEL integration SOURCES test_dds_link.cpp
  test_wire_version_link.cpp DEPS tether_operator_station TIMEOUT 120)

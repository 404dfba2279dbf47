# tether_operator_station: devices, human-operator model, coupling, force rendering, haptic loop.
tether_add_library(tether_operator_station DIR ${CMAKE_CURRENT_SOURCE_DIR} EXCLUDE plugins
  DEPS tether_protocol tether_common opencv_core opencv_imgproc opencv_imgcodecs opencv_highgui ${CMAKE_DL_LIBS})
tether_add_apps(DIR ${CMAKE_CURRENT_SOURCE_DIR} DEPS tether_operator_station CLI11::CLI11)

# The plugin ABI's in-tree proof: the simulated device as a loadable module.
add_library(tether_sim_device_plugin MODULE plugins/sim_device_plugin.cpp)
target_link_libraries(tether_sim_device_plugin PRIVATE tether_operator_station)
set_target_properties(tether_sim_device_plugin PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
tether_target_options(tether_sim_device_plugin)
install(TARGETS tether_sim_device_plugin LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/tether)
install(FILES include/tether/haptic_device_plugin.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/tether)

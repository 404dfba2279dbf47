# tether_bridge: a DDS participant serving a robot's Tether topics over the Foxglove WebSocket
# protocol and recording them as MCAP. mcap/: the MCAP writer (no dependency but libzstd, so the
# experiments record with it too); ws/: the WebSocket server (websocketpp over
# Tether's own sockets, compiled as C++17: websocketpp 0.8 does not build as C++20); the rest: the
# channels, their schemas and the per-client send queues; apps/: tether_bridge.
find_package(nlohmann_json 3 REQUIRED)
find_path(WEBSOCKETPP_INCLUDE_DIR websocketpp/server.hpp)
if(NOT WEBSOCKETPP_INCLUDE_DIR)
  message(FATAL_ERROR "bridge: websocketpp not found (install libwebsocketpp-dev)")
endif()

pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET GLOBAL libzstd)  # libzstd-dev: MCAP chunk compression
tether_add_library(tether_mcap DIR ${CMAKE_CURRENT_SOURCE_DIR}/mcap DEPS PkgConfig::ZSTD)
tether_add_library(tether_ws DIR ${CMAKE_CURRENT_SOURCE_DIR}/ws DEPS Threads::Threads)
set_target_properties(tether_ws PROPERTIES CXX_STANDARD 17)
target_include_directories(tether_ws SYSTEM PRIVATE ${WEBSOCKETPP_INCLUDE_DIR})
tether_add_library(tether_bridge_lib DIR ${CMAKE_CURRENT_SOURCE_DIR} EXCLUDE mcap ws
  DEPS tether_protocol tether_model tether_mcap tether_ws nlohmann_json::nlohmann_json)
# The executable: target tether_bridge_app, file bin/tether_bridge.
add_executable(tether_bridge_app apps/tether_bridge.cpp)
set_target_properties(tether_bridge_app PROPERTIES OUTPUT_NAME tether_bridge)
target_link_libraries(tether_bridge_app PRIVATE tether_bridge_lib CLI11::CLI11)
tether_target_options(tether_bridge_app)
install(TARGETS tether_bridge_app RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

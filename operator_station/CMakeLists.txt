tether_add_library(tether_operator_station DIR ${CMAKE_CURRENT_SOURCE_DIR} DEPS tether_protocol tether_common)
tether_add_apps(DIR ${CMAKE_CURRENT_SOURCE_DIR} DEPS tether_operator_station CLI11::CLI11)

tether_add_library(tether_protocol DIR ${CMAKE_CURRENT_SOURCE_DIR} DEPS tether_common CycloneDDS::ddsc)
tether_add_apps(DIR ${CMAKE_CURRENT_SOURCE_DIR} DEPS tether_protocol CLI11::CLI11)

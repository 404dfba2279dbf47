tether_add_library(tether_model DIR ${CMAKE_CURRENT_SOURCE_DIR} DEPS tether_common urdfdom::urdfdom_model)
tether_add_apps(DIR ${CMAKE_CURRENT_SOURCE_DIR} DEPS tether_model CLI11::CLI11)

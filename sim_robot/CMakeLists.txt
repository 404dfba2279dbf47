tether_add_library(tether_sim_robot DIR ${CMAKE_CURRENT_SOURCE_DIR}
  DEPS tether_model tether_protocol tether_common PkgConfig::BULLET urdfdom::urdfdom_model
       opencv_core opencv_imgproc opencv_imgcodecs assimp::assimp)
tether_add_apps(DIR ${CMAKE_CURRENT_SOURCE_DIR} DEPS tether_sim_robot CLI11::CLI11 opencv_highgui)

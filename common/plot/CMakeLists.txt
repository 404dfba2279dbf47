# tether_plot: line and box plots into PNG files (OpenCV drawing), for reports and experiments.
tether_add_library(tether_plot DIR ${CMAKE_CURRENT_SOURCE_DIR}
  DEPS tether_common opencv_core opencv_imgproc opencv_imgcodecs)
# demo_report: deploy/demo.sh's figures and plots from the robot_server and operator_station logs.
tether_add_apps(DIR ${CMAKE_CURRENT_SOURCE_DIR} DEPS tether_plot CLI11::CLI11)

# tether_common: clocks, rate loops, lock-free exchange, config, logging, recording, rotations/SE(3).
# common/model/ (robot description and rigid-body algorithms) is its own target, tether_model.
tether_add_library(tether_common DIR ${CMAKE_CURRENT_SOURCE_DIR} EXCLUDE model plot
  DEPS Eigen3::Eigen yaml-cpp spdlog::spdlog Threads::Threads)
# Logs go to stderr in every executable (common/log.cpp, before main): link that file always.
target_link_options(tether_common INTERFACE "LINKER:--undefined=tether_logs_to_stderr")
add_subdirectory(model)
add_subdirectory(plot)
tether_add_apps(DIR ${CMAKE_CURRENT_SOURCE_DIR} DEPS tether_common CLI11::CLI11)

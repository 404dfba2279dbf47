# The MPC loop (robot_server/mpc): warm start, determinism, lockstep latency, the real-time thread.
# Counts heap allocations: malloc/calloc/realloc wrapped at link time (test/util/allocation_counter).
tether_add_test(test_mpc LABEL unit
  SOURCES test_mpc.cpp ${PROJECT_SOURCE_DIR}/test/util/allocation_counter.cpp
  DEPS tether_robot_server)
target_link_options(test_mpc PRIVATE -Wl,--wrap=malloc -Wl,--wrap=calloc -Wl,--wrap=realloc)

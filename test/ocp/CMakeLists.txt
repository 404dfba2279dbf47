# The optimal control problem and solver (robot_server/ocp); test_systems.hpp serves test/mpc too.
tether_add_test(test_ocp LABEL unit
  SOURCES test_problem_terms.cpp test_lqr.cpp test_nonlinear.cpp test_thread_pool.cpp
  DEPS tether_robot_server)

# Tests that count heap allocations: malloc/calloc/realloc are wrapped at link time.
tether_add_test(test_ocp_alloc LABEL unit
  SOURCES ${PROJECT_SOURCE_DIR}/test/util/allocation_counter.cpp test_policy.cpp
  DEPS tether_robot_server)
target_link_options(test_ocp_alloc PRIVATE -Wl,--wrap=malloc -Wl,--wrap=calloc -Wl,--wrap=realloc)

tether_add_bench(bench_solver SOURCES bench_solver.cpp DEPS tether_robot_server)

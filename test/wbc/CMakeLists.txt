# The whole-body controller (robot_server/wbc/whole_body_controller) on its own.
tether_add_test(test_wbc LABEL unit SOURCES test_wbc.cpp DEPS tether_robot_server)

# Its QP solver (robot_server/wbc/qp_solver), compiled into the test and the bench directly: they
# need nothing else of tether_robot_server. The test counts heap allocations: malloc/calloc/realloc
# wrapped at link time (test/util/allocation_counter).
set(_qp_solver ${PROJECT_SOURCE_DIR}/robot_server/wbc/qp_solver.cpp)
tether_add_test(test_qp_solver LABEL unit
  SOURCES test_qp_solver.cpp ${_qp_solver} ${PROJECT_SOURCE_DIR}/test/util/allocation_counter.cpp
  DEPS Eigen3::Eigen)
target_include_directories(test_qp_solver PRIVATE ${PROJECT_SOURCE_DIR})
target_link_options(test_qp_solver PRIVATE -Wl,--wrap=malloc -Wl,--wrap=calloc -Wl,--wrap=realloc)

# bench_qp compares against ALGLIB's minqp (Debian libalglib-dev: no pkg-config file).
find_path(ALGLIB_INCLUDE_DIR NAMES optimization.h PATH_SUFFIXES libalglib)
find_library(ALGLIB_LIBRARY NAMES alglib)
if(ALGLIB_INCLUDE_DIR AND ALGLIB_LIBRARY)
  tether_add_bench(bench_qp SOURCES bench_qp.cpp ${_qp_solver} DEPS Eigen3::Eigen ${ALGLIB_LIBRARY})
  target_include_directories(bench_qp PRIVATE ${PROJECT_SOURCE_DIR})
  target_include_directories(bench_qp SYSTEM PRIVATE ${ALGLIB_INCLUDE_DIR})
else()
  message(STATUS "tether: ALGLIB (libalglib-dev) not found, bench_qp is not built")
endif()

tether_add_test(test_common LABEL unit
  SOURCES test_clock_rate_loop.cpp test_triple_buffer.cpp test_spsc_queue.cpp test_rotations.cpp
          test_config.cpp test_settings_table.cpp test_csv_recorder.cpp
  DEPS tether_common)

tether_add_bench(bench_common SOURCES bench_common.cpp DEPS tether_common)

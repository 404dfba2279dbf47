# The experiments under network impairment, short cells (label stress; deploy/stress.sh: all).
tether_add_test(test_stress LABEL stress TIMEOUT 600
  SOURCES test_stress.cpp DEPS tether_experiments)

# The experiments in lockstep (integration): determinism, link delays, augmented vs baseline.
tether_add_test(test_experiments LABEL integration TIMEOUT 300
  SOURCES test_experiments.cpp DEPS tether_experiments)

# The experiments in lockstep (integration): determinism, link delays, augmented vs baseline.
tether_add_test(test_experiments LABEL integration TIMEOUT 300
  SOURCES test_experiments.cpp DEPS tether_experiments)
# The two-port layer's transparency figures in lockstep (about 50 contact trials).
tether_add_test(test_transparency LABEL integration TIMEOUT 600
  SOURCES test_transparency.cpp DEPS tether_experiments)
# The twist against a contact: its torque rendered and stable at 25 ms (6 trials, about 30 s).
tether_add_test(test_twist LABEL integration TIMEOUT 300
  SOURCES test_twist.cpp DEPS tether_experiments)
# The extensions (orientation, target acceleration) in lockstep on short motions (about 30 s).
tether_add_test(test_extensions LABEL integration TIMEOUT 300
  SOURCES test_extensions.cpp DEPS tether_experiments)
# Walking while teleoperating, the goals in short form: the rate band's 2 m and back, two seeded
# random targets, walking to the block and pushing it at 25 ms (about 30 s each).
tether_add_test(test_walking LABEL integration TIMEOUT 300
  SOURCES test_walking.cpp DEPS tether_experiments)

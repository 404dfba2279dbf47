tether_add_test(test_plot LABEL unit SOURCES test_plot.cpp DEPS tether_plot)

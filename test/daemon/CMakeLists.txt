# The daemon's pieces (robot_server/daemon): the console's commands and the tick CSV.
tether_add_test(test_daemon LABEL unit SOURCES test_daemon.cpp DEPS tether_robot_daemon)

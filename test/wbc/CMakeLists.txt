# The whole-body controller (robot_server/wbc/whole_body_controller) on its own.
tether_add_test(test_wbc LABEL unit SOURCES test_wbc.cpp DEPS tether_robot_server)

#pragma once
// The operator station's settings, read from YAML (deploy/operator.yaml) with exact errors.

#include <string>

#include "operator_station/device/sim_device.hpp"
#include "operator_station/human/human_operator.hpp"
#include "operator_station/link/loopback_spring_wall.hpp"
#include "operator_station/loop/haptic_loop.hpp"
#include "protocol/dds_config.hpp"
#include "protocol/security.hpp"

namespace tether {

struct MotionSettings {
  double amplitude_m = 0.04;  // smooth random, per axis
  double bandwidth_hz = 0.4;
  double circle_radius_m = 0.03;
  double circle_period_s = 4.0;
  double figure_eight_size_m = 0.04;
  double figure_eight_period_s = 6.0;
  double reach_radius_m = 0.05;
  double reach_move_s = 1.2;
  double reach_hold_s = 0.5;
  double zigzag_amplitude_m = 0.05;
  double zigzag_stroke_s = 2.0;
  double zigzag_advance_m_s = 0.0;
};

struct OperatorSettings {
  HapticLoopParameters loop;
  BaseInputParameters base_input;  // walk.base_input: the second input's (--base-input) limits
  int realtime_priority = 80;
  double rendered_rate_hz = 100.0;  // tether/<robot>/operator_rendered over DDS (0: off)
  SimDeviceParameters sim_device;
  HandParameters hand;
  MotionSettings motion;
  PushParameters push;
  SpringWallParameters loopback;
  SecurityOptions security;   // the YAML security: map; off unless enabled there or --secure
  DdsNetworkRequest network;  // the YAML network: map; --interface, --peer override it
};

/// Reads path; throws ConfigError ("<file>: <key> <what> (got <value>)") on any bad or unknown key.
OperatorSettings loadOperatorSettings(const std::string& path);

}  // namespace tether

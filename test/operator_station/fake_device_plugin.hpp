#pragma once
// A scripted device behind the plugin ABI, for the loader's fault paths: the test sets what read()
// and get_specs() return and which function the table lacks, and reads back what the station did.

#include <cstdint>

#include "operator_station/include/tether/haptic_device_plugin.h"

struct FakeDevicePlugin {
  /// The member the entry point's next table leaves NULL ("" none; "table": it returns no table).
  char null_member[32] = "";
  tether_haptic_state_v2 state{};  // what read() returns
  int read_result = 0;             // non-zero: read() returns it, with read_error
  char read_error[64] = "";
  tether_haptic_specs_v2 specs{};  // what get_specs() returns
  // What the station did.
  int opens = 0;
  int enable_calls = 0;
  int forces_enabled = 0;  // the last enable_forces(); read() reports it
  int commands = 0;
  double force_n[3] = {0.0, 0.0, 0.0};  // the last command
  double torque_nm[3] = {0.0, 0.0, 0.0};
};

/// The one instance the library holds (a test dlopens the library to reach it).
extern "C" FakeDevicePlugin* tether_fake_device_plugin(void);
#define TETHER_FAKE_DEVICE_PLUGIN_SYMBOL "tether_fake_device_plugin"

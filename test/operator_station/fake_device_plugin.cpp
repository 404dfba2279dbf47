// The scripted device of fake_device_plugin.hpp, exporting ABI version 2, or version 1 only when
// built with TETHER_FAKE_PLUGIN_V1_ONLY.

#include "test/operator_station/fake_device_plugin.hpp"

#include <cstdio>
#include <cstring>

namespace {

FakeDevicePlugin fake;

void* create(const char*, char*, size_t) {
  return &fake;
}
void destroy(void*) {}
int open(void*, char*, size_t) {
  ++fake.opens;
  return 0;
}
void close(void*) {}

int read(void*, double, tether_haptic_state_v2* out, char* error, size_t error_size) {
  *out = fake.state;
  out->base.forces_enabled = fake.forces_enabled;
  out->base.force_off_cause = fake.forces_enabled ? TETHER_FORCE_ON : TETHER_FORCE_OFF_SOFTWARE;
  if (fake.read_result != 0) std::snprintf(error, error_size, "%s", fake.read_error);
  return fake.read_result;
}

void commandWrench(void*, const double force_n[3], const double torque_nm[3]) {
  ++fake.commands;
  for (int i = 0; i < 3; ++i) {
    fake.force_n[i] = force_n[i];
    fake.torque_nm[i] = torque_nm[i];
  }
}

void enableForces(void*, int32_t enable) {
  ++fake.enable_calls;
  fake.forces_enabled = enable;
}

bool isNull(const char* member) {
  return std::strcmp(fake.null_member, member) == 0;
}

template <typename F>
F unless(const char* member, F f) {
  return isNull(member) ? nullptr : f;
}

#ifdef TETHER_FAKE_PLUGIN_V1_ONLY
int readV1(void* device, double time_s, tether_haptic_state* out, char* error, size_t size) {
  tether_haptic_state_v2 state{};
  const int result = read(device, time_s, &state, error, size);
  *out = state.base;
  return result;
}
void commandForce(void* device, const double force_n[3]) {
  const double none[3] = {0.0, 0.0, 0.0};
  commandWrench(device, force_n, none);
}
void getSpecsV1(void*, tether_haptic_specs* out) {
  *out = fake.specs.base;
}

tether_haptic_plugin_v1 table;
#else
void getSpecs(void*, tether_haptic_specs_v2* out) {
  *out = fake.specs;
}

tether_haptic_plugin_v2 table;
#endif

}  // namespace

extern "C" __attribute__((visibility("default"))) FakeDevicePlugin* tether_fake_device_plugin(
    void) {
  return &fake;
}

#ifdef TETHER_FAKE_PLUGIN_V1_ONLY
extern "C" __attribute__((visibility("default"))) const tether_haptic_plugin_v1*
tether_haptic_plugin_v1_entry(void) {
  if (isNull("table")) return nullptr;
  table = {TETHER_HAPTIC_PLUGIN_ABI_VERSION,
           "fake device (ABI 1)",
           unless("create", create),
           unless("destroy", destroy),
           unless("open", open),
           unless("close", close),
           unless("read", readV1),
           unless("command_force", commandForce),
           unless("enable_forces", enableForces),
           unless("get_specs", getSpecsV1)};
  return &table;
}
#else
extern "C" __attribute__((visibility("default"))) const tether_haptic_plugin_v2*
tether_haptic_plugin_v2_entry(void) {
  if (isNull("table")) return nullptr;
  table = {TETHER_HAPTIC_PLUGIN_V2_ABI_VERSION,
           "fake device",
           unless("create", create),
           unless("destroy", destroy),
           unless("open", open),
           unless("close", close),
           unless("read", read),
           unless("command_wrench", commandWrench),
           unless("enable_forces", enableForces),
           unless("get_specs", getSpecs)};
  return &table;
}
#endif

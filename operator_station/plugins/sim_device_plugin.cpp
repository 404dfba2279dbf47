// The simulated device behind the plugin ABI: proves that ABI in the tree, and lets a test run the
// whole loop through dlopen. Options: "motion=random|circle|figure8|none,seed=N,amplitude=M".

#include <cstdio>
#include <cstring>
#include <exception>
#include <map>
#include <memory>
#include <sstream>
#include <string>

#include "common/clock.hpp"
#include "operator_station/device/sim_device.hpp"
#include "operator_station/include/tether/haptic_device_plugin.h"

namespace {

using namespace tether;

struct PluginSim {
  SimClock clock;
  std::unique_ptr<SimDevice> device;
};

void setError(char* error, size_t size, const std::string& message) {
  if (error != nullptr && size > 0) std::snprintf(error, size, "%s", message.c_str());
}

std::map<std::string, std::string> parseOptions(const std::string& options) {
  std::map<std::string, std::string> out;
  std::stringstream ss(options);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    const auto eq = item.find('=');
    if (eq == std::string::npos)
      throw std::invalid_argument("option '" + item + "' is not key=value");
    out[item.substr(0, eq)] = item.substr(eq + 1);
  }
  return out;
}

void* create(const char* options, char* error, size_t error_size) {
  try {
    auto opts = parseOptions(options ? options : "");
    const std::string motion = opts.count("motion") ? opts["motion"] : "random";
    const std::uint64_t seed = opts.count("seed") ? std::stoull(opts["seed"]) : 1;
    const double amplitude = opts.count("amplitude") ? std::stod(opts["amplitude"]) : 0.03;
    for (const auto& [key, value] : opts) {
      if (key != "motion" && key != "seed" && key != "amplitude")
        throw std::invalid_argument("unknown option '" + key + "'");
    }
    std::shared_ptr<HumanOperatorModel> human;
    if (motion == "random") {
      human = std::make_shared<HumanOperatorModel>(HandParameters{},
                                                   makeSmoothRandom(seed, amplitude, 0.4));
    } else if (motion == "circle") {
      human = std::make_shared<HumanOperatorModel>(HandParameters{}, makeCircle(amplitude, 4.0));
    } else if (motion == "figure8") {
      human =
          std::make_shared<HumanOperatorModel>(HandParameters{}, makeFigureEight(amplitude, 6.0));
    } else if (motion != "none") {
      throw std::invalid_argument("motion must be random, circle, figure8 or none (got '" + motion +
                                  "')");
    }
    auto sim = std::make_unique<PluginSim>();
    sim->device = std::make_unique<SimDevice>(sim->clock, SimDeviceParameters{}, human);
    return sim.release();
  } catch (const std::exception& e) {
    setError(error, error_size, e.what());
    return nullptr;
  }
}

void destroy(void* device) {
  delete static_cast<PluginSim*>(device);
}

int open(void* device, char*, size_t) {
  static_cast<PluginSim*>(device)->device->open();
  return 0;
}

void close(void* device) {
  static_cast<PluginSim*>(device)->device->close();
}

int read(void* device, double time_s, tether_haptic_state* out, char* error, size_t error_size) {
  auto* sim = static_cast<PluginSim*>(device);
  const TimeNs t = secondsToNs(time_s);
  if (t < sim->clock.now()) {
    setError(error, error_size, "time went backwards");
    return 1;
  }
  sim->clock.set(t);
  const DeviceReading reading = sim->device->read();
  for (int i = 0; i < 3; ++i) {
    out->position_m[i] = reading.position_m(i);
    out->velocity_m_s[i] = reading.velocity_m_s(i);
  }
  out->buttons = reading.buttons;
  const DeviceStatus status = sim->device->status();
  out->forces_enabled = status.forces_enabled ? 1 : 0;
  out->force_off_cause = static_cast<int32_t>(status.cause);
  return 0;
}

void commandForce(void* device, const double force_n[3]) {
  static_cast<PluginSim*>(device)->device->commandForce(
      Eigen::Vector3d(force_n[0], force_n[1], force_n[2]));
}

void enableForces(void* device, int32_t enable) {
  static_cast<PluginSim*>(device)->device->enableForces(enable != 0);
}

void getSpecs(void* device, tether_haptic_specs* out) {
  const DeviceSpecs s = static_cast<PluginSim*>(device)->device->specs();
  *out = {s.max_force_n,          s.workspace_radius_m, s.max_stiffness_n_per_m,
          s.max_damping_ns_per_m, s.button_count,       s.renders_force ? 1 : 0};
}

const tether_haptic_plugin_v1 kPlugin = {TETHER_HAPTIC_PLUGIN_ABI_VERSION,
                                         "tether sim device",
                                         create,
                                         destroy,
                                         open,
                                         close,
                                         read,
                                         commandForce,
                                         enableForces,
                                         getSpecs};

}  // namespace

extern "C" __attribute__((visibility("default"))) const tether_haptic_plugin_v1*
tether_haptic_plugin_v1_entry(void) {
  return &kPlugin;
}

// The simulated device behind the plugin ABI: proves that ABI in the tree, and lets a test run the
// whole loop through dlopen. Options: "motion=random|circle|figure8|pose|none,seed=N,amplitude=M,
// inertia=I,max_torque=T": pose is the 6-DoF pose reaches (a turn of up to 0.6 rad each);
// inertia > 0 (kg m^2) makes the wrist a rigid handle turned by the hand's and the rendered torque,
// which it renders up to max_torque > 0 (N m); M, I and T are finite numbers >= 0, N an unsigned
// integer. Built with TETHER_SIM_PLUGIN_V1_ONLY it exports only ABI version 1 (position and
// force), as an older plugin would.

#include <charconv>
#include <cmath>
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
  TimeNs opened_at = 0;  // the station's time_s starts again at each open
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

// The whole value as a finite number >= 0, else an error naming the option.
double nonNegative(const std::map<std::string, std::string>& opts, const std::string& key,
                   double fallback) {
  const auto it = opts.find(key);
  if (it == opts.end()) return fallback;
  const std::string& text = it->second;
  double value = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(value) || value < 0) {
    throw std::invalid_argument("option '" + key + "=" + text + "': not a finite number >= 0");
  }
  return value;
}

std::uint64_t unsignedInteger(const std::map<std::string, std::string>& opts,
                              const std::string& key, std::uint64_t fallback) {
  const auto it = opts.find(key);
  if (it == opts.end()) return fallback;
  const std::string& text = it->second;
  std::uint64_t value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size())
    throw std::invalid_argument("option '" + key + "=" + text + "': not an unsigned integer");
  return value;
}

void* create(const char* options, char* error, size_t error_size) {
  try {
    auto opts = parseOptions(options ? options : "");
    const std::string motion = opts.count("motion") ? opts["motion"] : "random";
    const std::uint64_t seed = unsignedInteger(opts, "seed", 1);
    const double amplitude = nonNegative(opts, "amplitude", 0.03);
    SimDeviceParameters parameters;
    parameters.rotation_inertia_kg_m2 =
        nonNegative(opts, "inertia", parameters.rotation_inertia_kg_m2);
    parameters.specs.max_torque_nm =
        nonNegative(opts, "max_torque", parameters.specs.max_torque_nm);
    if (opts.count("max_torque"))
      parameters.specs.renders_torque = parameters.specs.max_torque_nm > 0;
    for (const auto& [key, value] : opts) {
      if (key != "motion" && key != "seed" && key != "amplitude" && key != "inertia" &&
          key != "max_torque")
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
    } else if (motion == "pose") {
      human = std::make_shared<HumanOperatorModel>(
          HandParameters{}, std::make_unique<PoseReachSequence>(seed, amplitude, 0.6, 1.0, 0.5));
    } else if (motion != "none") {
      throw std::invalid_argument("motion must be random, circle, figure8, pose or none (got '" +
                                  motion + "')");
    }
    auto sim = std::make_unique<PluginSim>();
    sim->device = std::make_unique<SimDevice>(sim->clock, parameters, human);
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
  auto* sim = static_cast<PluginSim*>(device);
  sim->opened_at = sim->clock.now();
  sim->device->open();
  return 0;
}

void close(void* device) {
  static_cast<PluginSim*>(device)->device->close();
}

int read(void* device, double time_s, tether_haptic_state_v2* out, char* error, size_t error_size) {
  auto* sim = static_cast<PluginSim*>(device);
  const TimeNs t = sim->opened_at + secondsToNs(time_s);
  if (t < sim->clock.now()) {
    setError(error, error_size, "time went backwards");
    return 1;
  }
  sim->clock.set(t);
  const DeviceReading reading = sim->device->read();
  for (int i = 0; i < 3; ++i) {
    out->base.position_m[i] = reading.position_m(i);
    out->base.velocity_m_s[i] = reading.velocity_m_s(i);
    out->angular_velocity_rad_s[i] = reading.angular_velocity_rad_s(i);
  }
  out->has_orientation = reading.has_orientation ? 1 : 0;
  const Eigen::Quaterniond& q = reading.orientation;
  out->orientation_wxyz[0] = q.w();
  out->orientation_wxyz[1] = q.x();
  out->orientation_wxyz[2] = q.y();
  out->orientation_wxyz[3] = q.z();
  out->base.buttons = reading.buttons;
  const DeviceStatus status = sim->device->status();
  out->base.forces_enabled = status.forces_enabled ? 1 : 0;
  out->base.force_off_cause = static_cast<int32_t>(status.cause);
  return 0;
}

void commandWrench(void* device, const double force_n[3], const double torque_nm[3]) {
  static_cast<PluginSim*>(device)->device->commandWrench(
      Eigen::Vector3d(force_n[0], force_n[1], force_n[2]),
      Eigen::Vector3d(torque_nm[0], torque_nm[1], torque_nm[2]));
}

void enableForces(void* device, int32_t enable) {
  static_cast<PluginSim*>(device)->device->enableForces(enable != 0);
}

void getSpecs(void* device, tether_haptic_specs_v2* out) {
  const DeviceSpecs s = static_cast<PluginSim*>(device)->device->specs();
  out->base = {s.max_force_n,          s.workspace_radius_m, s.max_stiffness_n_per_m,
               s.max_damping_ns_per_m, s.button_count,       s.renders_force ? 1 : 0};
  out->max_torque_nm = s.max_torque_nm;
  out->renders_torque = s.renders_torque ? 1 : 0;
}

#ifdef TETHER_SIM_PLUGIN_V1_ONLY
// Version 1: position and force only (the wrist and the torque are not seen through it).
int readV1(void* device, double time_s, tether_haptic_state* out, char* error, size_t error_size) {
  tether_haptic_state_v2 state{};
  const int failed = read(device, time_s, &state, error, error_size);
  *out = state.base;
  return failed;
}

void commandForce(void* device, const double force_n[3]) {
  const double none[3] = {0.0, 0.0, 0.0};
  commandWrench(device, force_n, none);
}

void getSpecsV1(void* device, tether_haptic_specs* out) {
  tether_haptic_specs_v2 specs{};
  getSpecs(device, &specs);
  *out = specs.base;
}

const tether_haptic_plugin_v1 kPlugin = {TETHER_HAPTIC_PLUGIN_ABI_VERSION,
                                         "tether sim device (ABI 1)",
                                         create,
                                         destroy,
                                         open,
                                         close,
                                         readV1,
                                         commandForce,
                                         enableForces,
                                         getSpecsV1};
#else
const tether_haptic_plugin_v2 kPlugin = {TETHER_HAPTIC_PLUGIN_V2_ABI_VERSION,
                                         "tether sim device",
                                         create,
                                         destroy,
                                         open,
                                         close,
                                         read,
                                         commandWrench,
                                         enableForces,
                                         getSpecs};
#endif

}  // namespace

#ifdef TETHER_SIM_PLUGIN_V1_ONLY
extern "C" __attribute__((visibility("default"))) const tether_haptic_plugin_v1*
tether_haptic_plugin_v1_entry(void) {
  return &kPlugin;
}
#else
extern "C" __attribute__((visibility("default"))) const tether_haptic_plugin_v2*
tether_haptic_plugin_v2_entry(void) {
  return &kPlugin;
}
#endif

#include "operator_station/device/plugin_device.hpp"

#include <dlfcn.h>

#include <stdexcept>

namespace tether {

PluginDevice::PluginDevice(const Clock& clock, const std::string& path, const std::string& options)
    : clock_(clock), path_(path) {
  library_ = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (library_ == nullptr)
    throw std::runtime_error("device plugin " + path + ": cannot load: " + dlerror());
  auto entry = reinterpret_cast<tether_haptic_plugin_v1_entry_fn>(
      dlsym(library_, TETHER_HAPTIC_PLUGIN_V1_ENTRY));
  if (entry == nullptr) {
    dlclose(library_);
    throw std::runtime_error("device plugin " + path +
                             ": no symbol " TETHER_HAPTIC_PLUGIN_V1_ENTRY);
  }
  api_ = entry();
  if (api_ == nullptr || api_->abi_version != TETHER_HAPTIC_PLUGIN_ABI_VERSION) {
    const unsigned version = api_ ? api_->abi_version : 0;
    dlclose(library_);
    throw std::runtime_error("device plugin " + path + ": ABI version " + std::to_string(version) +
                             ", this operator_station speaks " +
                             std::to_string(TETHER_HAPTIC_PLUGIN_ABI_VERSION));
  }
  char error[256] = "";
  device_ = api_->create(options.c_str(), error, sizeof error);
  if (device_ == nullptr) {
    dlclose(library_);
    throw std::runtime_error("device plugin " + path + ": create failed: " + error);
  }
}

PluginDevice::~PluginDevice() {
  if (open_) close();
  api_->destroy(device_);
  dlclose(library_);
}

void PluginDevice::open() {
  char error[256] = "";
  if (api_->open(device_, error, sizeof error) != 0)
    throw std::runtime_error("device plugin " + path_ + ": open failed: " + error);
  open_ = true;
  t0_ = clock_.now();
}

void PluginDevice::close() {
  api_->close(device_);
  open_ = false;
  status_ = {false, ForceOffCause::kDisconnected};
}

DeviceReading PluginDevice::read() {
  DeviceReading reading;
  if (!open_) return reading;
  tether_haptic_state state{};
  char error[256] = "";
  if (api_->read(device_, nsToSeconds(clock_.now() - t0_), &state, error, sizeof error) != 0) {
    status_ = {false, ForceOffCause::kDisconnected};
    return reading;
  }
  reading.position_m =
      Eigen::Vector3d(state.position_m[0], state.position_m[1], state.position_m[2]);
  reading.velocity_m_s =
      Eigen::Vector3d(state.velocity_m_s[0], state.velocity_m_s[1], state.velocity_m_s[2]);
  if (!reading.position_m.allFinite() || !reading.velocity_m_s.allFinite()) {
    status_ = {false, ForceOffCause::kDisconnected};
    return DeviceReading{};
  }
  reading.buttons = state.buttons;
  const int cause = state.force_off_cause;
  status_.forces_enabled = state.forces_enabled != 0;
  status_.cause =
      cause >= 0 && cause <= 5 ? static_cast<ForceOffCause>(cause) : ForceOffCause::kSoftware;
  return reading;
}

void PluginDevice::commandForce(const Eigen::Vector3d& force_n) {
  const Eigen::Vector3d safe = force_n.allFinite() ? force_n : Eigen::Vector3d::Zero();
  const double f[3] = {safe.x(), safe.y(), safe.z()};
  api_->command_force(device_, f);
}

void PluginDevice::enableForces(bool enable) {
  api_->enable_forces(device_, enable ? 1 : 0);
}

DeviceSpecs PluginDevice::specs() const {
  tether_haptic_specs s{};
  api_->get_specs(device_, &s);
  return {s.max_force_n,          s.workspace_radius_m, s.max_stiffness_n_per_m,
          s.max_damping_ns_per_m, s.button_count,       s.renders_force != 0};
}

std::string PluginDevice::name() const {
  return std::string("plugin:") + (api_->name ? api_->name : path_);
}

}  // namespace tether

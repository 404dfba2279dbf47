#include "operator_station/device/plugin_device.hpp"

#include <dlfcn.h>

#include <cmath>
#include <stdexcept>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

namespace tether {
namespace {

// The orientation's norm may differ from 1 by this much (single-precision SDKs, rounding);
// it is normalised. Beyond it the reading is a fault.
constexpr double kUnitTolerance = 1e-3;

template <typename Api>
const Api* entryTable(void* library, const char* symbol) {
  using Entry = const Api* (*)(void);
  auto entry = reinterpret_cast<Entry>(dlsym(library, symbol));
  return entry != nullptr ? entry() : nullptr;
}

}  // namespace

PluginDevice::PluginDevice(const Clock& clock, const std::string& path, const std::string& options)
    : clock_(clock), path_(path) {
  library_ = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (library_ == nullptr)
    throw std::runtime_error("device plugin " + path + ": cannot load: " + dlerror());
  const bool has_v2 = dlsym(library_, TETHER_HAPTIC_PLUGIN_V2_ENTRY) != nullptr;
  const bool has_v1 = dlsym(library_, TETHER_HAPTIC_PLUGIN_V1_ENTRY) != nullptr;
  if (!has_v2 && !has_v1) {
    dlclose(library_);
    throw std::runtime_error("device plugin " + path +
                             ": no symbol " TETHER_HAPTIC_PLUGIN_V2_ENTRY
                             " or " TETHER_HAPTIC_PLUGIN_V1_ENTRY);
  }
  // The table's version must be its entry point's.
  unsigned version = 0, expected = 0;
  if (has_v2) {
    v2_ = entryTable<tether_haptic_plugin_v2>(library_, TETHER_HAPTIC_PLUGIN_V2_ENTRY);
    version = v2_ ? v2_->abi_version : 0;
    expected = TETHER_HAPTIC_PLUGIN_V2_ABI_VERSION;
  } else {
    v1_ = entryTable<tether_haptic_plugin_v1>(library_, TETHER_HAPTIC_PLUGIN_V1_ENTRY);
    version = v1_ ? v1_->abi_version : 0;
    expected = TETHER_HAPTIC_PLUGIN_ABI_VERSION;
  }
  if (version != expected) {
    dlclose(library_);
    throw std::runtime_error(fmt::format(
        "device plugin {}: {} returned ABI version {}, this operator_station speaks 1 (through "
        "{}) and 2 (through {})",
        path, has_v2 ? TETHER_HAPTIC_PLUGIN_V2_ENTRY : TETHER_HAPTIC_PLUGIN_V1_ENTRY, version,
        TETHER_HAPTIC_PLUGIN_V1_ENTRY, TETHER_HAPTIC_PLUGIN_V2_ENTRY));
  }
  char error[256] = "";
  device_ = v2_ ? v2_->create(options.c_str(), error, sizeof error)
                : v1_->create(options.c_str(), error, sizeof error);
  if (device_ == nullptr) {
    dlclose(library_);
    throw std::runtime_error("device plugin " + path + ": create failed: " + error);
  }
}

PluginDevice::~PluginDevice() {
  if (open_) close();
  if (v2_) {
    v2_->destroy(device_);
  } else {
    v1_->destroy(device_);
  }
  dlclose(library_);
}

void PluginDevice::open() {
  char error[256] = "";
  const int failed =
      v2_ ? v2_->open(device_, error, sizeof error) : v1_->open(device_, error, sizeof error);
  if (failed != 0) throw std::runtime_error("device plugin " + path_ + ": open failed: " + error);
  open_ = true;
  t0_ = clock_.now();
}

void PluginDevice::close() {
  if (v2_) {
    v2_->close(device_);
  } else {
    v1_->close(device_);
  }
  open_ = false;
  status_ = {false, ForceOffCause::kDisconnected};
}

void PluginDevice::fault(const std::string& what) {
  status_ = {false, ForceOffCause::kDisconnected};
  if (said_fault_) return;
  said_fault_ = true;
  spdlog::error("device plugin {}: {}: the device reads as disconnected (forces off)", path_, what);
}

DeviceReading PluginDevice::read() {
  DeviceReading reading;
  if (!open_) return reading;
  tether_haptic_state_v2 state{};
  char error[256] = "";
  const double t = nsToSeconds(clock_.now() - t0_);
  const int failed = v2_ ? v2_->read(device_, t, &state, error, sizeof error)
                         : v1_->read(device_, t, &state.base, error, sizeof error);
  if (failed != 0) {
    status_ = {false, ForceOffCause::kDisconnected};
    return reading;
  }
  const tether_haptic_state& s = state.base;
  reading.position_m = Eigen::Vector3d(s.position_m[0], s.position_m[1], s.position_m[2]);
  reading.velocity_m_s = Eigen::Vector3d(s.velocity_m_s[0], s.velocity_m_s[1], s.velocity_m_s[2]);
  if (!reading.position_m.allFinite() || !reading.velocity_m_s.allFinite()) {
    fault("read returned a position or velocity that is not finite");
    return DeviceReading{};
  }
  if (v2_ && state.has_orientation != 0) {
    const double* q = state.orientation_wxyz;
    const Eigen::Quaterniond orientation(q[0], q[1], q[2], q[3]);
    const Eigen::Vector3d omega(state.angular_velocity_rad_s[0], state.angular_velocity_rad_s[1],
                                state.angular_velocity_rad_s[2]);
    const double norm = orientation.norm();
    if (!std::isfinite(norm) || std::abs(norm - 1.0) > kUnitTolerance || !omega.allFinite()) {
      fault(fmt::format(
          "read returned an orientation ({}, {}, {}, {}) of norm {} or an angular velocity "
          "({}, {}, {}) rad/s that is not a finite unit quaternion and vector",
          q[0], q[1], q[2], q[3], norm, omega.x(), omega.y(), omega.z()));
      return DeviceReading{};
    }
    reading.has_orientation = true;
    reading.orientation = orientation.normalized();
    reading.angular_velocity_rad_s = omega;
  }
  reading.buttons = s.buttons;
  const int cause = s.force_off_cause;
  status_.forces_enabled = s.forces_enabled != 0;
  status_.cause =
      cause >= 0 && cause <= 5 ? static_cast<ForceOffCause>(cause) : ForceOffCause::kSoftware;
  return reading;
}

void PluginDevice::commandForce(const Eigen::Vector3d& force_n) {
  commandWrench(force_n, Eigen::Vector3d::Zero());
}

void PluginDevice::commandWrench(const Eigen::Vector3d& force_n, const Eigen::Vector3d& torque_nm) {
  const Eigen::Vector3d f = force_n.allFinite() ? force_n : Eigen::Vector3d::Zero();
  const Eigen::Vector3d tau = torque_nm.allFinite() ? torque_nm : Eigen::Vector3d::Zero();
  const double force[3] = {f.x(), f.y(), f.z()};
  if (v2_) {
    const double torque[3] = {tau.x(), tau.y(), tau.z()};
    v2_->command_wrench(device_, force, torque);
  } else {
    v1_->command_force(device_, force);
  }
}

void PluginDevice::enableForces(bool enable) {
  if (v2_) {
    v2_->enable_forces(device_, enable ? 1 : 0);
  } else {
    v1_->enable_forces(device_, enable ? 1 : 0);
  }
}

DeviceSpecs PluginDevice::specs() const {
  tether_haptic_specs_v2 s{};
  if (v2_) {
    v2_->get_specs(device_, &s);
  } else {
    v1_->get_specs(device_, &s.base);
  }
  const tether_haptic_specs& b = s.base;
  DeviceSpecs out{b.max_force_n,          b.workspace_radius_m, b.max_stiffness_n_per_m,
                  b.max_damping_ns_per_m, b.button_count,       b.renders_force != 0};
  out.renders_torque = s.renders_torque != 0;
  out.max_torque_nm = s.max_torque_nm;
  return out;
}

std::string PluginDevice::name() const {
  const char* name = v2_ ? v2_->name : v1_->name;
  return std::string("plugin:") + (name ? name : path_);
}

}  // namespace tether

#include "operator_station/device/plugin_device.hpp"

#include <dlfcn.h>

#include <array>
#include <cmath>
#include <stdexcept>
#include <utility>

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

// A table's function that the station calls: its name in the ABI, and whether it is there.
struct Function {
  const char* name;
  bool present;
};

std::array<Function, 8> functionsOf(const tether_haptic_plugin_v2& t) {
  return {{{"create", t.create != nullptr},
           {"destroy", t.destroy != nullptr},
           {"open", t.open != nullptr},
           {"close", t.close != nullptr},
           {"read", t.read != nullptr},
           {"command_wrench", t.command_wrench != nullptr},
           {"enable_forces", t.enable_forces != nullptr},
           {"get_specs", t.get_specs != nullptr}}};
}

std::array<Function, 8> functionsOf(const tether_haptic_plugin_v1& t) {
  return {{{"create", t.create != nullptr},
           {"destroy", t.destroy != nullptr},
           {"open", t.open != nullptr},
           {"close", t.close != nullptr},
           {"read", t.read != nullptr},
           {"command_force", t.command_force != nullptr},
           {"enable_forces", t.enable_forces != nullptr},
           {"get_specs", t.get_specs != nullptr}}};
}

// The message a plugin wrote into error (terminated whatever it did), or silent when it wrote none.
std::string pluginMessage(char* error, std::size_t size, const std::string& silent) {
  error[size - 1] = '\0';
  return error[0] != '\0' ? std::string(error) : silent;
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
    refuseLoad("no symbol " TETHER_HAPTIC_PLUGIN_V2_ENTRY " or " TETHER_HAPTIC_PLUGIN_V1_ENTRY);
  }
  const char* entry = has_v2 ? TETHER_HAPTIC_PLUGIN_V2_ENTRY : TETHER_HAPTIC_PLUGIN_V1_ENTRY;
  // The table's version must be its entry point's.
  unsigned version = 0, expected = 0;
  if (has_v2) {
    v2_ = entryTable<tether_haptic_plugin_v2>(library_, TETHER_HAPTIC_PLUGIN_V2_ENTRY);
    if (v2_ != nullptr) version = v2_->abi_version;
    expected = TETHER_HAPTIC_PLUGIN_V2_ABI_VERSION;
  } else {
    v1_ = entryTable<tether_haptic_plugin_v1>(library_, TETHER_HAPTIC_PLUGIN_V1_ENTRY);
    if (v1_ != nullptr) version = v1_->abi_version;
    expected = TETHER_HAPTIC_PLUGIN_ABI_VERSION;
  }
  if (v2_ == nullptr && v1_ == nullptr) refuseLoad(fmt::format("{} returned no table", entry));
  if (version != expected) {
    refuseLoad(fmt::format(
        "{} returned ABI version {}, this operator_station speaks 1 (through {}) and 2 (through "
        "{})",
        entry, version, TETHER_HAPTIC_PLUGIN_V1_ENTRY, TETHER_HAPTIC_PLUGIN_V2_ENTRY));
  }
  requireFunctions();
  char error[256] = "";
  device_ = v2_ ? v2_->create(options.c_str(), error, sizeof error)
                : v1_->create(options.c_str(), error, sizeof error);
  if (device_ == nullptr) {
    refuseLoad("create failed: " + pluginMessage(error, sizeof error, "no message"));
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

void PluginDevice::refuseLoad(const std::string& what) {
  dlclose(library_);
  throw std::runtime_error("device plugin " + path_ + ": " + what);
}

void PluginDevice::requireFunctions() {
  // Every function the station calls, checked here once rather than found NULL at 1 kHz.
  const char* table = v2_ ? "tether_haptic_plugin_v2" : "tether_haptic_plugin_v1";
  for (const Function& f : v2_ ? functionsOf(*v2_) : functionsOf(*v1_)) {
    if (!f.present) refuseLoad(fmt::format("{}.{} is NULL", table, f.name));
  }
}

void PluginDevice::open() {
  char error[256] = "";
  const int failed =
      v2_ ? v2_->open(device_, error, sizeof error) : v1_->open(device_, error, sizeof error);
  if (failed != 0) {
    throw std::runtime_error(
        "device plugin " + path_ + ": open failed: " +
        pluginMessage(error, sizeof error, fmt::format("it returned {} and no message", failed)));
  }
  try {
    specs_ = askSpecs();
  } catch (const std::exception&) {
    if (v2_) {
      v2_->close(device_);
    } else {
      v1_->close(device_);
    }
    throw;
  }
  open_ = true;
  faulted_ = false;
  last_good_ = DeviceReading{};
  status_ = {false, ForceOffCause::kSoftware};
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
  faulted_ = true;
  status_ = {false, ForceOffCause::kDisconnected};
  // Held where it last was, at rest, its buttons released: the clutch and the deadman let go and
  // x_d does not move.
  last_good_.buttons = 0;
  last_good_.velocity_m_s.setZero();
  last_good_.angular_velocity_rad_s.setZero();
  last_good_.has_acceleration = false;
  last_good_.acceleration_m_s2.setZero();
  if (v2_) {
    v2_->enable_forces(device_, 0);
  } else {
    v1_->enable_forces(device_, 0);
  }
  sendWrench(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  spdlog::error(
      "device plugin {}: {}: forces off until the device is opened again (it reads as released, "
      "where it last was)",
      path_, what);
}

DeviceReading PluginDevice::read() {
  if (!open_) return DeviceReading{};
  if (faulted_) return last_good_;
  tether_haptic_state_v2 state{};
  char error[256] = "";
  const double t = nsToSeconds(clock_.now() - t0_);
  const int failed = v2_ ? v2_->read(device_, t, &state, error, sizeof error)
                         : v1_->read(device_, t, &state.base, error, sizeof error);
  if (failed != 0) {
    fault("read failed: " +
          pluginMessage(error, sizeof error, fmt::format("it returned {} and no message", failed)));
    return last_good_;
  }
  const tether_haptic_state& s = state.base;
  DeviceReading reading;
  reading.position_m = Eigen::Vector3d(s.position_m[0], s.position_m[1], s.position_m[2]);
  reading.velocity_m_s = Eigen::Vector3d(s.velocity_m_s[0], s.velocity_m_s[1], s.velocity_m_s[2]);
  if (!reading.position_m.allFinite() || !reading.velocity_m_s.allFinite()) {
    fault(
        fmt::format("read returned a position ({}, {}, {}) m or a velocity ({}, {}, {}) m/s that "
                    "is not finite",
                    s.position_m[0], s.position_m[1], s.position_m[2], s.velocity_m_s[0],
                    s.velocity_m_s[1], s.velocity_m_s[2]));
    return last_good_;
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
      return last_good_;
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
  last_good_ = reading;
  return reading;
}

void PluginDevice::commandForce(const Eigen::Vector3d& force_n) {
  commandWrench(force_n, Eigen::Vector3d::Zero());
}

void PluginDevice::commandWrench(const Eigen::Vector3d& force_n, const Eigen::Vector3d& torque_nm) {
  // While faulted the device gets zero, whatever the loop computed.
  const bool pass = !faulted_;
  sendWrench(pass && force_n.allFinite() ? force_n : Eigen::Vector3d::Zero(),
             pass && torque_nm.allFinite() ? torque_nm : Eigen::Vector3d::Zero());
}

void PluginDevice::sendWrench(const Eigen::Vector3d& force_n, const Eigen::Vector3d& torque_nm) {
  const double force[3] = {force_n.x(), force_n.y(), force_n.z()};
  if (v2_) {
    const double torque[3] = {torque_nm.x(), torque_nm.y(), torque_nm.z()};
    v2_->command_wrench(device_, force, torque);
  } else {
    v1_->command_force(device_, force);
  }
}

void PluginDevice::enableForces(bool enable) {
  // A fault keeps them off until the device is opened again.
  const int32_t on = enable && !faulted_ ? 1 : 0;
  if (v2_) {
    v2_->enable_forces(device_, on);
  } else {
    v1_->enable_forces(device_, on);
  }
}

DeviceSpecs PluginDevice::specs() const {
  return open_ ? specs_ : askSpecs();
}

DeviceSpecs PluginDevice::askSpecs() const {
  tether_haptic_specs_v2 s{};
  if (v2_) {
    v2_->get_specs(device_, &s);
  } else {
    v1_->get_specs(device_, &s.base);
  }
  const tether_haptic_specs& b = s.base;
  // A limit of +inf or NaN would pass every "> 0" and become the rendering's saturation.
  const std::pair<const char*, double> limits[] = {
      {"max_force_n", b.max_force_n},
      {"workspace_radius_m", b.workspace_radius_m},
      {"max_stiffness_n_per_m", b.max_stiffness_n_per_m},
      {"max_damping_ns_per_m", b.max_damping_ns_per_m},
      {"max_torque_nm", s.max_torque_nm}};
  for (const auto& [field, value] : limits) {
    if (!(std::isfinite(value) && value >= 0)) {
      throw std::runtime_error(
          fmt::format("device plugin {}: get_specs gave {} = {} (must be finite and >= 0)", path_,
                      field, value));
    }
  }
  if (b.button_count < 0) {
    throw std::runtime_error(
        fmt::format("device plugin {}: get_specs gave button_count = {} (must be >= 0)", path_,
                    b.button_count));
  }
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

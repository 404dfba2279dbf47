// The plugin device fails safe: a fault holds its forces off until it is opened again, a table
// with a NULL function and specs that are not finite are refused, the sim plugin's options are
// parsed whole.

#include <dlfcn.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "common/clock.hpp"
#include "operator_station/device/plugin_device.hpp"
#include "operator_station/link/loopback_spring_wall.hpp"
#include "operator_station/loop/haptic_loop.hpp"
#include "test/operator_station/fake_device_plugin.hpp"
#include "test/util/log_capture.hpp"

namespace tether {
namespace {

constexpr TimeNs kMs = 1'000'000;

// The fake library's state, reset; the library stays loaded while this lives, so the
// PluginDevice built on the same path drives the same instance.
class Fake {
 public:
  explicit Fake(const char* path) : library_(dlopen(path, RTLD_NOW | RTLD_LOCAL)) {
    if (library_ == nullptr) throw std::runtime_error(dlerror());
    auto control = reinterpret_cast<FakeDevicePlugin* (*)(void)>(
        dlsym(library_, TETHER_FAKE_DEVICE_PLUGIN_SYMBOL));
    if (control == nullptr) throw std::runtime_error("no " TETHER_FAKE_DEVICE_PLUGIN_SYMBOL);
    plugin_ = control();
    *plugin_ = FakeDevicePlugin{};
    plugin_->specs.base = {10.0, 0.08, 2000.0, 20.0, 2, 1};
    plugin_->specs.max_torque_nm = 0.1;
    plugin_->specs.renders_torque = 1;
    at({0.01, 0.02, 0.03}, {0.1, -0.2, 0.3}, 0b11);
  }
  ~Fake() { dlclose(library_); }
  Fake(const Fake&) = delete;
  Fake& operator=(const Fake&) = delete;
  FakeDevicePlugin* operator->() { return plugin_; }

  /// The handle where read() will say it is (identity orientation, turning about z).
  void at(const Eigen::Vector3d& position, const Eigen::Vector3d& velocity, std::uint32_t buttons) {
    tether_haptic_state_v2& s = plugin_->state;
    for (int i = 0; i < 3; ++i) {
      s.base.position_m[i] = position(i);
      s.base.velocity_m_s[i] = velocity(i);
    }
    s.base.buttons = buttons;
    s.has_orientation = 1;
    s.orientation_wxyz[0] = 1.0;
    s.orientation_wxyz[1] = s.orientation_wxyz[2] = s.orientation_wxyz[3] = 0.0;
    s.angular_velocity_rad_s[2] = 0.5;
  }
  Eigen::Vector3d force() const {
    return Eigen::Vector3d(plugin_->force_n[0], plugin_->force_n[1], plugin_->force_n[2]);
  }
  Eigen::Vector3d torque() const {
    return Eigen::Vector3d(plugin_->torque_nm[0], plugin_->torque_nm[1], plugin_->torque_nm[2]);
  }

 private:
  void* library_;
  FakeDevicePlugin* plugin_ = nullptr;
};

enum class Fault { kNotFinite, kNotUnit, kReadFails };

void inject(Fake& fake, Fault fault) {
  switch (fault) {
    case Fault::kNotFinite:
      fake->state.base.position_m[1] = std::numeric_limits<double>::quiet_NaN();
      break;
    case Fault::kNotUnit:
      fake->state.orientation_wxyz[0] = 0.9;
      break;
    case Fault::kReadFails:
      fake->read_result = 3;
      std::snprintf(fake->read_error, sizeof fake->read_error, "USB transfer timed out");
      break;
  }
}

std::string loadError(const char* path) {
  SimClock clock;
  try {
    PluginDevice device(clock, path, "");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "no error";
}

TEST(PluginDeviceFault, AFaultHoldsTheForcesOffAndTheHandleStillAndReleasedUntilReopened) {
  const std::string said[] = {
      fmt::format("device plugin {}: read returned a position (0.01, nan, 0.03) m or a velocity "
                  "(0.1, -0.2, 0.3) m/s that is not finite: forces off until the device is opened "
                  "again (it reads as released, where it last was)",
                  TETHER_FAKE_PLUGIN_PATH),
      fmt::format("device plugin {}: read returned an orientation (0.9, 0, 0, 0) of norm 0.9 or an "
                  "angular velocity (0, 0, 0.5) rad/s that is not a finite unit quaternion and "
                  "vector: forces off until the device is opened again (it reads as released, "
                  "where it last was)",
                  TETHER_FAKE_PLUGIN_PATH),
      fmt::format("device plugin {}: read failed: USB transfer timed out: forces off until the "
                  "device is opened again (it reads as released, where it last was)",
                  TETHER_FAKE_PLUGIN_PATH)};
  for (const Fault fault : {Fault::kNotFinite, Fault::kNotUnit, Fault::kReadFails}) {
    SCOPED_TRACE(static_cast<int>(fault));
    test::LogCapture log;
    SimClock clock;
    Fake fake(TETHER_FAKE_PLUGIN_PATH);
    PluginDevice device(clock, TETHER_FAKE_PLUGIN_PATH, "");
    device.open();
    device.enableForces(true);
    const DeviceReading good = device.read();
    EXPECT_EQ(good.buttons, 0b11u);
    EXPECT_TRUE(device.status().forces_enabled);
    device.commandWrench(Eigen::Vector3d(1.0, 2.0, 3.0), Eigen::Vector3d(0.01, 0.0, 0.0));
    EXPECT_EQ(fake.force(), Eigen::Vector3d(1.0, 2.0, 3.0));

    inject(fake, fault);
    const int enables_before = fake->enable_calls;
    const DeviceReading held = device.read();
    EXPECT_TRUE(device.faulted());
    // Forces off at the plugin, at once: disabled and commanded zero.
    EXPECT_EQ(fake->enable_calls, enables_before + 1);
    EXPECT_EQ(fake->forces_enabled, 0);
    EXPECT_EQ(fake.force(), Eigen::Vector3d::Zero());
    EXPECT_EQ(fake.torque(), Eigen::Vector3d::Zero());
    // Where it last was, at rest, released: not the workspace's centre.
    EXPECT_EQ(held.position_m, Eigen::Vector3d(0.01, 0.02, 0.03));
    EXPECT_EQ(held.velocity_m_s, Eigen::Vector3d::Zero());
    EXPECT_EQ(held.angular_velocity_rad_s, Eigen::Vector3d::Zero());
    EXPECT_EQ(held.buttons, 0u);
    EXPECT_FALSE(device.status().forces_enabled);
    EXPECT_EQ(device.status().cause, ForceOffCause::kDisconnected);

    // Good readings again do not end it; the loop's forces and an enable do not pass.
    fake->read_result = 0;
    fake.at({0.05, -0.04, 0.0}, {0.2, 0.0, 0.0}, 0b11);
    for (int k = 0; k < 100; ++k) {
      clock.advance(kMs);
      const DeviceReading r = device.read();
      ASSERT_EQ(r.position_m, Eigen::Vector3d(0.01, 0.02, 0.03)) << k;
      ASSERT_EQ(r.buttons, 0u) << k;
      device.commandWrench(Eigen::Vector3d(4.0, 5.0, 6.0), Eigen::Vector3d(0.0, 0.02, 0.0));
      device.enableForces(true);
      ASSERT_EQ(fake.force(), Eigen::Vector3d::Zero()) << k;
      ASSERT_EQ(fake.torque(), Eigen::Vector3d::Zero()) << k;
      ASSERT_EQ(fake->forces_enabled, 0) << k;
      ASSERT_EQ(device.status().cause, ForceOffCause::kDisconnected) << k;
    }
    std::vector<std::string> lines = log.linesWith("forces off", spdlog::level::err);
    ASSERT_EQ(lines.size(), 1u);
    EXPECT_EQ(lines[0], said[static_cast<int>(fault)]);

    // Opened again: the device as it reads now, forces as the station asks.
    device.close();
    device.open();
    EXPECT_FALSE(device.faulted());
    const DeviceReading back = device.read();
    EXPECT_EQ(back.position_m, Eigen::Vector3d(0.05, -0.04, 0.0));
    EXPECT_EQ(back.buttons, 0b11u);
    device.enableForces(true);
    device.commandForce(Eigen::Vector3d(0.0, 0.0, 2.0));
    EXPECT_EQ(fake->forces_enabled, 1);
    EXPECT_EQ(fake.force(), Eigen::Vector3d(0.0, 0.0, 2.0));
    // A second fault after the reopening is said again.
    inject(fake, fault);
    device.read();
    EXPECT_EQ(log.linesWith("forces off", spdlog::level::err).size(), 2u);
  }
}

TEST(PluginDeviceFault, AVersion1PluginsFaultTurnsItsForcesOffToo) {
  SimClock clock;
  Fake fake(TETHER_FAKE_PLUGIN_V1_PATH);
  PluginDevice device(clock, TETHER_FAKE_PLUGIN_V1_PATH, "");
  ASSERT_EQ(device.abiVersion(), 1u);
  device.open();
  device.enableForces(true);
  device.read();
  device.commandForce(Eigen::Vector3d(1.0, 0.0, 0.0));
  EXPECT_EQ(fake.force(), Eigen::Vector3d(1.0, 0.0, 0.0));
  inject(fake, Fault::kNotFinite);
  EXPECT_EQ(device.read().position_m, Eigen::Vector3d(0.01, 0.02, 0.03));
  device.commandForce(Eigen::Vector3d(1.0, 0.0, 0.0));
  EXPECT_EQ(fake->forces_enabled, 0);
  EXPECT_EQ(fake.force(), Eigen::Vector3d::Zero());
}

TEST(PluginDeviceFault, AReadFailingWithoutAMessageSaysWhatItReturned) {
  test::LogCapture log;
  SimClock clock;
  Fake fake(TETHER_FAKE_PLUGIN_PATH);
  PluginDevice device(clock, TETHER_FAKE_PLUGIN_PATH, "");
  device.open();
  fake->read_result = -7;
  device.read();
  const std::vector<std::string> lines = log.linesWith("forces off", spdlog::level::err);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_NE(lines[0].find(": read failed: it returned -7 and no message: forces off"),
            std::string::npos)
      << lines[0];
}

TEST(PluginDeviceFault, ATableWithANullFunctionIsRefusedAtLoadNamingIt) {
  for (const char* member : {"create", "destroy", "open", "close", "read", "command_wrench",
                             "enable_forces", "get_specs"}) {
    Fake fake(TETHER_FAKE_PLUGIN_PATH);
    std::snprintf(fake->null_member, sizeof fake->null_member, "%s", member);
    EXPECT_EQ(loadError(TETHER_FAKE_PLUGIN_PATH),
              fmt::format("device plugin {}: tether_haptic_plugin_v2.{} is NULL",
                          TETHER_FAKE_PLUGIN_PATH, member));
  }
  for (const char* member : {"read", "command_force", "get_specs"}) {
    Fake fake(TETHER_FAKE_PLUGIN_V1_PATH);
    std::snprintf(fake->null_member, sizeof fake->null_member, "%s", member);
    EXPECT_EQ(loadError(TETHER_FAKE_PLUGIN_V1_PATH),
              fmt::format("device plugin {}: tether_haptic_plugin_v1.{} is NULL",
                          TETHER_FAKE_PLUGIN_V1_PATH, member));
  }
  Fake fake(TETHER_FAKE_PLUGIN_PATH);
  std::snprintf(fake->null_member, sizeof fake->null_member, "table");
  EXPECT_EQ(loadError(TETHER_FAKE_PLUGIN_PATH),
            fmt::format("device plugin {}: tether_haptic_plugin_v2_entry returned no table",
                        TETHER_FAKE_PLUGIN_PATH));
  fake->null_member[0] = '\0';
  EXPECT_EQ(loadError(TETHER_FAKE_PLUGIN_PATH), "no error");
}

TEST(PluginDeviceFault, SpecsThatAreNotFiniteOrNegativeAreRefusedAtOpenNamingTheField) {
  const double inf = std::numeric_limits<double>::infinity();
  const auto openError = [](Fake& fake, const std::function<void(tether_haptic_specs_v2&)>& set) {
    set(fake->specs);
    SimClock clock;
    PluginDevice device(clock, TETHER_FAKE_PLUGIN_PATH, "");
    try {
      device.open();
    } catch (const std::runtime_error& e) {
      const std::string prefix = std::string("device plugin ") + TETHER_FAKE_PLUGIN_PATH;
      const std::string what = e.what();
      return what.rfind(prefix, 0) == 0 ? what.substr(prefix.size()) : what;
    }
    return std::string("no error");
  };
  {
    Fake fake(TETHER_FAKE_PLUGIN_PATH);
    EXPECT_EQ(openError(fake, [&](tether_haptic_specs_v2& s) { s.max_torque_nm = inf; }),
              ": get_specs gave max_torque_nm = inf (must be finite and >= 0)");
  }
  {
    Fake fake(TETHER_FAKE_PLUGIN_PATH);
    EXPECT_EQ(openError(fake, [&](tether_haptic_specs_v2& s) { s.base.max_force_n = -1.0; }),
              ": get_specs gave max_force_n = -1 (must be finite and >= 0)");
  }
  {
    Fake fake(TETHER_FAKE_PLUGIN_PATH);
    EXPECT_EQ(
        openError(fake,
                  [&](tether_haptic_specs_v2& s) { s.base.max_damping_ns_per_m = std::nan(""); }),
        ": get_specs gave max_damping_ns_per_m = nan (must be finite and >= 0)");
  }
  {
    Fake fake(TETHER_FAKE_PLUGIN_PATH);
    EXPECT_EQ(openError(fake, [&](tether_haptic_specs_v2& s) { s.base.button_count = -2; }),
              ": get_specs gave button_count = -2 (must be >= 0)");
  }
  Fake fake(TETHER_FAKE_PLUGIN_PATH);
  EXPECT_EQ(openError(fake, [&](tether_haptic_specs_v2&) {}), "no error");
  SimClock clock;
  PluginDevice device(clock, TETHER_FAKE_PLUGIN_PATH, "");
  device.open();
  EXPECT_EQ(device.specs().max_torque_nm, 0.1);
  EXPECT_EQ(device.specs().workspace_radius_m, 0.08);
}

TEST(PluginDeviceFault, AFaultInTheLoopLetsAToggledClutchGoAndXdStaysWhereItWas) {
  SimClock clock;
  Fake fake(TETHER_FAKE_PLUGIN_PATH);
  PluginDevice device(clock, TETHER_FAKE_PLUGIN_PATH, "");
  SpringWallParameters wall;
  wall.wall_point_world = Eigen::Vector3d(0.62, 0, 0);  // the end effector soon in contact
  LoopbackSpringWall link(clock, wall);
  HapticLoopParameters p;
  p.coupling.scale = 3.0;
  p.rendering.scale = 0.15;
  p.rendering.engage_below_n = 1e6;  // render the contact force at once
  p.rendering.ramp_s = 0.01;
  p.clutch_mode = ClutchMode::kToggle;
  HapticLoop loop(clock, device, link, p);
  device.open();
  device.enableForces(true);
  // A press and a release engage the toggled clutch; the hand then moves 2 cm/s along x.
  Eigen::Vector3d hand(0.0, 0.01, 0.0);
  const Eigen::Vector3d v(0.02, 0.0, 0.0);
  for (int k = 0; k < 1000; ++k) {
    hand += v * 1e-3;
    fake.at(hand, v, k < 5 ? 0b01u : 0u);
    loop.tick();
    clock.advance(kMs);
  }
  ASSERT_TRUE(loop.state().clutch_engaged);
  ASSERT_GT(fake.force().norm(), 0.1);  // pushing on the wall
  const Eigen::Vector3d x_d = loop.state().target.x_d_world;
  inject(fake, Fault::kNotFinite);
  loop.tick();
  clock.advance(kMs);
  EXPECT_FALSE(loop.state().clutch_engaged);
  EXPECT_FALSE(loop.state().deadman_held);
  EXPECT_EQ(loop.state().target.x_d_world, x_d);
  EXPECT_EQ(loop.state().target.v_d_world, Eigen::Vector3d::Zero());
  EXPECT_EQ(loop.state().force_device, Eigen::Vector3d::Zero());
  EXPECT_EQ(fake.force(), Eigen::Vector3d::Zero());
  EXPECT_EQ(fake->forces_enabled, 0);
  // The handle reads well again, far away, its button pressed and released: nothing moves.
  for (int k = 0; k < 500; ++k) {
    fake.at({-0.03, 0.04, 0.02}, v, k % 100 < 10 ? 0b01u : 0u);
    loop.tick();
    clock.advance(kMs);
    ASSERT_FALSE(loop.state().clutch_engaged) << k;
    ASSERT_EQ(loop.state().target.x_d_world, x_d) << k;
    ASSERT_EQ(fake.force(), Eigen::Vector3d::Zero()) << k;
  }
}

TEST(SimDevicePlugin, OptionValuesAreWholeFiniteNumbersAndTheErrorNamesTheOption) {
  const auto createError = [](const std::string& options) {
    SimClock clock;
    try {
      PluginDevice device(clock, TETHER_SIM_PLUGIN_PATH, options);
    } catch (const std::runtime_error& e) {
      const std::string what = e.what();
      const std::string prefix = "create failed: ";
      const auto at = what.find(prefix);
      return at == std::string::npos ? what : what.substr(at + prefix.size());
    }
    return std::string("no error");
  };
  EXPECT_EQ(createError("inertia=abc"), "option 'inertia=abc': not a finite number >= 0");
  EXPECT_EQ(createError("inertia=2e-4x"), "option 'inertia=2e-4x': not a finite number >= 0");
  EXPECT_EQ(createError("max_torque=inf"), "option 'max_torque=inf': not a finite number >= 0");
  EXPECT_EQ(createError("max_torque=-0.1"), "option 'max_torque=-0.1': not a finite number >= 0");
  EXPECT_EQ(createError("amplitude=nan"), "option 'amplitude=nan': not a finite number >= 0");
  EXPECT_EQ(createError("seed=12a"), "option 'seed=12a': not an unsigned integer");
  EXPECT_EQ(createError("seed=-1"), "option 'seed=-1': not an unsigned integer");
  EXPECT_EQ(createError("motion=pose,seed=4,amplitude=0.03,inertia=2e-4,max_torque=0.1"),
            "no error");
  SimClock clock;
  PluginDevice device(clock, TETHER_SIM_PLUGIN_PATH, "inertia=2e-4,max_torque=0.25");
  EXPECT_EQ(device.specs().max_torque_nm, 0.25);
  EXPECT_TRUE(device.specs().renders_torque);
}

TEST(SimDevicePlugin, ItReadsOnAfterBeingOpenedAgain) {
  // The station's time starts again at each open; the plugin's own clock does not go back.
  SimClock clock;
  PluginDevice device(clock, TETHER_SIM_PLUGIN_PATH, "motion=circle,amplitude=0.03");
  device.open();
  for (int k = 0; k < 300; ++k) {
    clock.advance(kMs);
    device.read();
  }
  device.close();
  device.open();
  Eigen::Vector3d last = Eigen::Vector3d::Constant(1.0);
  for (int k = 0; k < 300; ++k) {
    clock.advance(kMs);
    const DeviceReading r = device.read();
    ASSERT_FALSE(device.faulted()) << k;
    ASSERT_NE(r.position_m, last) << k;  // the circle goes on
    last = r.position_m;
  }
}

}  // namespace
}  // namespace tether

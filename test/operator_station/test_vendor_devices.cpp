// The Force Dimension (DHD) and Touch (OpenHaptics HD) backends against test doubles of the
// vendors' libraries (fake_dhd.cpp -> libdhd.so, fake_hd.cpp -> libHD.so), loaded through the
// backends' own dlopen path. The numbers come from the doubles' mechanisms: a backend that mixes
// up mm and m, forgets the frame change or the workspace centre, or lets a force through when it
// should not, fails here.

#include <dlfcn.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <stdexcept>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "common/clock.hpp"
#include "operator_station/device/device_factory.hpp"
#include "operator_station/device/forcedimension_device.hpp"
#include "operator_station/device/touch_device.hpp"
#include "operator_station/link/loopback_spring_wall.hpp"
#include "operator_station/loop/haptic_loop.hpp"
#include "operator_station/operator_settings.hpp"

namespace tether {
namespace {

constexpr TimeNs kMs = 1'000'000;

/// The test double loaded a second time (the same handle as the backend's): its test-only
/// controls, and its state kept between the backend's loads.
class Fake {
 public:
  explicit Fake(const char* path) : handle_(dlopen(path, RTLD_NOW | RTLD_LOCAL)) {
    if (handle_ == nullptr) throw std::runtime_error(std::string("cannot load ") + path);
  }
  ~Fake() { dlclose(handle_); }
  Fake(const Fake&) = delete;
  Fake& operator=(const Fake&) = delete;
  template <typename Fn>
  Fn* fn(const char* name) const {
    auto* f = reinterpret_cast<Fn*>(dlsym(handle_, name));
    if (f == nullptr) throw std::runtime_error(std::string("no test control ") + name);
    return f;
  }

 private:
  void* handle_;
};

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "no error";
}

Eigen::Vector3d v3(const double a[3]) {
  return {a[0], a[1], a[2]};
}

// --- Force Dimension ------------------------------------------------------------------------

class ForceDimension : public ::testing::Test {
 protected:
  ForceDimension() { fake.fn<void()>("fakeDhdReset")(); }
  ForceDimensionOptions options() const {
    ForceDimensionOptions o;
    o.library = TETHER_FAKE_DHD_PATH;
    return o;
  }
  Eigen::Vector3d rendered() const {
    double f[3];
    fake.fn<void(double*)>("fakeDhdRenderedForce")(f);
    return v3(f);
  }
  Eigen::Vector3d renderedTorque() const {
    double t[3];
    fake.fn<void(double*)>("fakeDhdRenderedTorque")(t);
    return v3(t);
  }
  int forceEnabled() const { return fake.fn<int()>("fakeDhdForceEnabled")(); }
  void setPosition(double x, double y, double z) const {
    fake.fn<void(double, double, double)>("fakeDhdSetPosition")(x, y, z);
  }

  Fake fake{TETHER_FAKE_DHD_PATH};
};

TEST_F(ForceDimension, OpensWithForcesOffGravityCompensationOnAndTheDevicesSpecs) {
  ForceDimensionDevice device(options());
  device.open();
  EXPECT_EQ(fake.fn<int()>("fakeDhdIsOpen")(), 1);
  EXPECT_EQ(forceEnabled(), 0);
  EXPECT_EQ(fake.fn<int()>("fakeDhdGravityCompensation")(), 1);
  EXPECT_EQ(fake.fn<int()>("fakeDhdWatchdog")(), 240);  // 30 ms in 125 us units
  EXPECT_EQ(device.systemType(), 35);                   // DHD_DEVICE_OMEGA331
  const DeviceSpecs s = device.specs();
  EXPECT_DOUBLE_EQ(s.max_force_n, 12.0);
  EXPECT_DOUBLE_EQ(s.workspace_radius_m, 0.055);
  EXPECT_EQ(s.button_count, 1);
  EXPECT_TRUE(s.renders_force);
  EXPECT_FALSE(s.renders_torque);  // an omega.7's wrist is passive
  EXPECT_EQ(device.status().forces_enabled, false);
  EXPECT_EQ(device.status().cause, ForceOffCause::kWatchdog);  // nothing commanded yet
  EXPECT_EQ(device.name(), "forcedimension omega.7");
}

TEST_F(ForceDimension, ReadsPositionVelocityAndOrientationInTheDeviceFrame) {
  ForceDimensionDevice device(options());
  device.open();
  // DHD frame: x toward the operator, y right, z up; F_h: x forward, y left, z up.
  setPosition(0.02, -0.03, 0.01);
  fake.fn<void(double, double, double)>("fakeDhdSetVelocity")(0.1, 0.2, -0.3);
  const double rx90[9] = {1, 0, 0, 0, 0, -1, 0, 1, 0};  // 90 degrees about the DHD x axis
  fake.fn<void(const double*)>("fakeDhdSetFrame")(rx90);
  fake.fn<void(double, double, double)>("fakeDhdSetAngularVelocity")(1.0, 2.0, 3.0);
  const DeviceReading r = device.read();
  EXPECT_TRUE(r.position_m.isApprox(Eigen::Vector3d(-0.02, 0.03, 0.01), 1e-12));
  EXPECT_TRUE(r.velocity_m_s.isApprox(Eigen::Vector3d(-0.1, -0.2, -0.3), 1e-12));
  ASSERT_TRUE(r.has_orientation);
  // About DHD +x is about F_h -x.
  const Eigen::Quaterniond expected(Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitX()));
  EXPECT_NEAR(r.orientation.angularDistance(expected), 0.0, 1e-9);
  EXPECT_TRUE(r.angular_velocity_rad_s.isApprox(Eigen::Vector3d(-1, -2, 3), 1e-12));
  // The handle stops at the workspace's boundary (80 mm radius, 55 mm up).
  setPosition(0.2, 0.0, 0.1);
  EXPECT_TRUE(device.read().position_m.isApprox(Eigen::Vector3d(-0.08, 0.0, 0.055), 1e-12));
}

TEST_F(ForceDimension, CommandedForceArrivesInTheDhdFrameSaturatedAtTheContinuousForce) {
  ForceDimensionDevice device(options());
  device.open();
  device.commandForce(Eigen::Vector3d(1.0, 2.0, 3.0));
  EXPECT_EQ(forceEnabled(), 1);
  EXPECT_TRUE(rendered().isApprox(Eigen::Vector3d(-1.0, -2.0, 3.0), 1e-12));
  EXPECT_TRUE(device.status().forces_enabled);
  EXPECT_EQ(device.status().cause, ForceOffCause::kNone);
  device.commandForce(Eigen::Vector3d(30.0, 0.0, 40.0));  // 50 N: 12 N along it
  EXPECT_TRUE(rendered().isApprox(Eigen::Vector3d(-7.2, 0.0, 9.6), 1e-12));
  device.commandForce(Eigen::Vector3d(NAN, 0.0, 1.0));  // refused: zero
  EXPECT_EQ(rendered(), Eigen::Vector3d::Zero());
  // An omega renders no torque: commandWrench forwards the force and drops the torque.
  device.commandWrench(Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0.1, 0, 0));
  EXPECT_TRUE(rendered().isApprox(Eigen::Vector3d(0, 0, 1), 1e-12));
  EXPECT_EQ(renderedTorque(), Eigen::Vector3d::Zero());
}

TEST_F(ForceDimension, ASigma7RendersTorqueInTheDhdFrame) {
  fake.fn<void(int, double, double)>("fakeDhdSetSystemType")(104, 25.0, 1.0);  // sigma.7
  ForceDimensionDevice device(options());
  device.open();
  const DeviceSpecs s = device.specs();
  EXPECT_DOUBLE_EQ(s.max_force_n, 20.0);
  EXPECT_TRUE(s.renders_torque);
  EXPECT_DOUBLE_EQ(s.max_torque_nm, 0.4);
  device.commandWrench(Eigen::Vector3d(0, 0, 25), Eigen::Vector3d(0.1, 0.2, 0.0));
  EXPECT_TRUE(rendered().isApprox(Eigen::Vector3d(0, 0, 20), 1e-12));  // our 20 N, not its 25
  EXPECT_TRUE(renderedTorque().isApprox(Eigen::Vector3d(-0.1, -0.2, 0.0), 1e-12));
  device.commandWrench(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 0.8));  // 0.4 N m at most
  EXPECT_TRUE(renderedTorque().isApprox(Eigen::Vector3d(0, 0, 0.4), 1e-12));
}

TEST_F(ForceDimension, ForcesGoOffWhenDisabledAndAtClose) {
  ForceDimensionDevice device(options());
  device.open();
  device.commandForce(Eigen::Vector3d(1, 0, 0));
  ASSERT_EQ(forceEnabled(), 1);
  device.enableForces(false);
  EXPECT_EQ(forceEnabled(), 0);
  EXPECT_EQ(rendered(), Eigen::Vector3d::Zero());
  device.commandForce(Eigen::Vector3d(1, 0, 0));
  EXPECT_EQ(rendered(), Eigen::Vector3d::Zero());
  EXPECT_EQ(device.status().cause, ForceOffCause::kSoftware);
  device.enableForces(true);
  device.commandForce(Eigen::Vector3d(1, 0, 0));
  EXPECT_EQ(forceEnabled(), 1);
  device.close();
  EXPECT_EQ(forceEnabled(), 0);
  EXPECT_EQ(rendered(), Eigen::Vector3d::Zero());
  EXPECT_EQ(fake.fn<int()>("fakeDhdIsOpen")(), 0);
  EXPECT_EQ(device.status().cause, ForceOffCause::kDisconnected);
}

TEST_F(ForceDimension, ALostDeviceTurnsForcesOffForGoodAndStatusSaysSo) {
  ForceDimensionDevice device(options());
  device.open();
  setPosition(0.01, 0, 0);
  device.commandForce(Eigen::Vector3d(1, 0, 0));
  ASSERT_TRUE(device.status().forces_enabled);
  fake.fn<void()>("fakeDhdTriggerFault")();
  const DeviceReading r = device.read();
  EXPECT_EQ(r.position_m, Eigen::Vector3d::Zero());
  EXPECT_FALSE(device.status().forces_enabled);
  EXPECT_EQ(device.status().cause, ForceOffCause::kDisconnected);
  EXPECT_NE(device.faultMessage().find("dhdGetPosition: communication error"), std::string::npos)
      << device.faultMessage();
  // The device comes back: forces stay off until it is opened again.
  fake.fn<void()>("fakeDhdReset")();
  fake.fn<int(char)>("dhdOpenID")(0);
  const int calls = fake.fn<int()>("fakeDhdSetForceCalls")();
  device.commandForce(Eigen::Vector3d(1, 0, 0));
  EXPECT_EQ(fake.fn<int()>("fakeDhdSetForceCalls")(), calls);
  EXPECT_EQ(forceEnabled(), 0);
  EXPECT_EQ(device.status().cause, ForceOffCause::kDisconnected);
  device.close();
  device.open();
  device.commandForce(Eigen::Vector3d(1, 0, 0));
  EXPECT_TRUE(device.status().forces_enabled);
}

TEST_F(ForceDimension, TheButtonIsTheClutchOfTheHapticLoop) {
  SimClock clock;
  ForceDimensionDevice device(options());
  LoopbackSpringWall link(clock, SpringWallParameters{});
  HapticLoop loop(clock, device, link, HapticLoopParameters{});
  device.open();
  auto run = [&](unsigned int buttons, int ticks) {
    fake.fn<void(unsigned int)>("fakeDhdSetButtons")(buttons);
    for (int k = 0; k < ticks; ++k) {
      loop.tick();
      clock.advance(kMs);
    }
  };
  run(0, 100);
  EXPECT_FALSE(loop.state().clutch_engaged);
  run(1, 100);  // button 0 held
  EXPECT_EQ(loop.state().device.buttons, 1u);
  EXPECT_TRUE(loop.state().clutch_engaged);
  run(0, 100);
  EXPECT_FALSE(loop.state().clutch_engaged);
}

TEST_F(ForceDimension, AMissingLibraryOrNoDeviceIsAnErrorNamingThem) {
  ForceDimensionOptions missing;
  missing.library = "/nonexistent/libdhd.so";
  EXPECT_EQ(errorOf([&] {
              ForceDimensionDevice d(missing);
            }).rfind("Force Dimension library /nonexistent/libdhd.so: cannot load", 0),
            0u);
  fake.fn<void(int)>("fakeDhdSetDeviceCount")(0);
  ForceDimensionDevice device(options());
  EXPECT_EQ(errorOf([&] { device.open(); }), std::string("Force Dimension device (") +
                                                 TETHER_FAKE_DHD_PATH +
                                                 "): no device found (is it plugged in and on?)");
  fake.fn<void(int)>("fakeDhdSetDeviceCount")(1);
  ForceDimensionOptions third = options();
  third.index = 2;
  ForceDimensionDevice device3(third);
  EXPECT_NE(errorOf([&] { device3.open(); }).find("no device 2 (1 found"), std::string::npos);
}

TEST(DeviceFactory, VendorDevicesLoadTheLibraryNamedByTheEnvironmentOrTheVendorsName) {
  SimClock clock;
  const OperatorSettings settings;
  auto make = [&](const std::string& spec) {
    DeviceRequest request;
    request.spec = spec;
    return errorOf([&] { makeDevice(clock, settings, request); });
  };
  unsetenv("TETHER_DHD_LIBRARY");
  unsetenv("TETHER_HD_LIBRARY");
  // No SDK on this machine: the error names the vendor's library.
  EXPECT_EQ(make("forcedimension").rfind("Force Dimension library libdhd.so: cannot load", 0), 0u);
  EXPECT_EQ(make("touch").rfind("OpenHaptics library libHD.so: cannot load", 0), 0u);
  setenv("TETHER_DHD_LIBRARY", TETHER_FAKE_DHD_PATH, 1);
  setenv("TETHER_HD_LIBRARY", TETHER_FAKE_HD_PATH, 1);
  EXPECT_EQ(make("forcedimension:1"), "no error");
  EXPECT_EQ(make("touch:Default Device"), "no error");
  EXPECT_EQ(make("forcedimension:x"),
            "--device forcedimension:INDEX: INDEX must be 0..127 (got 'x')");
  setenv("TETHER_DHD_LIBRARY", "/elsewhere/libdhd.so", 1);
  EXPECT_EQ(make("forcedimension").rfind("Force Dimension library /elsewhere/libdhd.so", 0), 0u);
  unsetenv("TETHER_DHD_LIBRARY");
  unsetenv("TETHER_HD_LIBRARY");
}

// --- Touch (OpenHaptics HD) -----------------------------------------------------------------

class Touch : public ::testing::Test {
 protected:
  Touch() { fake.fn<void()>("fakeHdReset")(); }
  ~Touch() override { fake.fn<void()>("fakeHdReset")(); }
  TouchOptions options() const {
    TouchOptions o;
    o.library = TETHER_FAKE_HD_PATH;
    return o;
  }
  Eigen::Vector3d rendered() const {
    double f[3];
    fake.fn<void(double*)>("fakeHdRenderedForce")(f);
    return v3(f);
  }
  int forceOutput() const { return fake.fn<int()>("fakeHdForceOutputEnabled")(); }
  /// Waits (up to 2 s) for the servo thread to make pred true.
  static bool eventually(const std::function<bool()>& pred) {
    for (int i = 0; i < 2000; ++i) {
      if (pred()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    return pred();
  }

  Fake fake{TETHER_FAKE_HD_PATH};
};

TEST_F(Touch, OpensWithForceOutputOffAndTheDevicesSpecs) {
  TouchDevice device(options());
  device.open();
  EXPECT_EQ(fake.fn<int()>("fakeHdSchedulerRunning")(), 1);
  EXPECT_EQ(fake.fn<int()>("fakeHdCallbackCount")(), 1);
  EXPECT_EQ(forceOutput(), 0);  // the driver enables it at hdInitDevice: the backend turned it off
  const DeviceSpecs s = device.specs();
  EXPECT_DOUBLE_EQ(s.max_force_n, 0.88);
  EXPECT_DOUBLE_EQ(s.workspace_radius_m, 0.050);  // half the smallest extent (100 mm in z)
  EXPECT_DOUBLE_EQ(s.max_stiffness_n_per_m, 1260.0);
  EXPECT_DOUBLE_EQ(s.max_damping_ns_per_m, 3.0);
  EXPECT_EQ(s.button_count, 2);
  EXPECT_FALSE(s.renders_torque);
  EXPECT_TRUE(device.workspaceCentreMm().isApprox(Eigen::Vector3d(0, 20, 10)));
  EXPECT_EQ(device.status().cause, ForceOffCause::kWatchdog);
  EXPECT_EQ(device.name(), "touch");
  // At the workspace centre the handle is at F_h's origin.
  EXPECT_LT(device.read().position_m.norm(), 1e-12);
}

TEST_F(Touch, ReadsMillimetresInTheHdFrameAsMetresInTheDeviceFrame) {
  TouchDevice device(options());
  device.open();
  // HD: x right, y up, z toward the operator, mm, centre (0, 20, 10) mm.
  fake.fn<void(double, double, double)>("fakeHdSetPosition")(30, 45, -25);
  fake.fn<void(double, double, double)>("fakeHdSetVelocity")(100, -200, 300);
  const Eigen::Vector3d x(0.035, -0.030, 0.025), v(-0.3, -0.1, -0.2);
  EXPECT_TRUE(eventually([&] { return device.read().position_m.isApprox(x, 1e-12); }))
      << device.read().position_m.transpose();
  EXPECT_TRUE(device.read().velocity_m_s.isApprox(v, 1e-12))
      << device.read().velocity_m_s.transpose();
  // The stylus turned 90 degrees about the HD y axis (up) is turned about F_h's z.
  const double ry90[9] = {0, 0, -1, 0, 1, 0, 1, 0, 0};  // column-major
  fake.fn<void(const double*)>("fakeHdSetRotation")(ry90);
  const Eigen::Quaterniond expected(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
  EXPECT_TRUE(eventually([&] {
    const DeviceReading r = device.read();
    return r.has_orientation && r.orientation.angularDistance(expected) < 1e-9;
  }));
  // The stylus stops at the usable workspace's boundary (x <= 80 mm).
  fake.fn<void(double, double, double)>("fakeHdSetPosition")(500, 20, 10);
  EXPECT_TRUE(eventually([&] {
    return device.read().position_m.isApprox(Eigen::Vector3d(0.0, -0.080, 0.0), 1e-12);
  })) << device.read().position_m.transpose();
}

TEST_F(Touch, CommandedForceArrivesInTheHdFrameSaturatedAndTheWatchdogDropsIt) {
  TouchDevice device(options());
  device.open();
  device.commandForce(Eigen::Vector3d(0.3, 0.2, 0.1));
  EXPECT_TRUE(eventually([&] { return rendered().isApprox(Eigen::Vector3d(-0.2, 0.1, -0.3)); }))
      << rendered().transpose();
  EXPECT_EQ(forceOutput(), 1);
  EXPECT_TRUE(device.status().forces_enabled);
  device.commandForce(Eigen::Vector3d(3.0, 0.0, 4.0));  // 5 N: 0.88 N along it, below 3.3 N
  EXPECT_TRUE(eventually([&] { return rendered().isApprox(Eigen::Vector3d(0, 0.704, -0.528)); }))
      << rendered().transpose();
  // No command for 50 ms: forces off.
  EXPECT_TRUE(eventually([&] { return forceOutput() == 0; }));
  EXPECT_EQ(rendered(), Eigen::Vector3d::Zero());
  EXPECT_EQ(device.status().cause, ForceOffCause::kWatchdog);
}

TEST_F(Touch, ATouchDropsTheTorqueASixDofPhantomRendersItInMilliNewtonMetresInTheHdFrame) {
  const auto torque = [&] {
    double t[3];
    fake.fn<void(double*)>("fakeHdRenderedTorque")(t);
    return v3(t);
  };
  {
    TouchDevice touch(options());  // three output degrees of freedom: no torque
    touch.open();
    EXPECT_FALSE(touch.specs().renders_torque);
    touch.commandWrench(Eigen::Vector3d(0.3, 0.2, 0.1), Eigen::Vector3d(0.01, 0.0, 0.0));
    EXPECT_TRUE(eventually([&] { return rendered().isApprox(Eigen::Vector3d(-0.2, 0.1, -0.3)); }));
    EXPECT_EQ(torque(), Eigen::Vector3d::Zero());
  }
  fake.fn<void(int)>("fakeHdSetOutputDof")(6);
  TouchDevice phantom(options());
  phantom.open();
  const DeviceSpecs s = phantom.specs();
  EXPECT_TRUE(s.renders_torque);
  EXPECT_DOUBLE_EQ(s.max_torque_nm, 0.048);  // the weakest gimbal axis, 48 mN m
  // F_h (x forward, y left, z up) -> HD (x right, y up, z toward the operator), N m -> mN m:
  // (0.01, 0.02, 0.03) N m is (-20, 30, -10) mN m.
  phantom.commandWrench(Eigen::Vector3d(0.3, 0.2, 0.1), Eigen::Vector3d(0.01, 0.02, 0.03));
  EXPECT_TRUE(eventually([&] { return torque().isApprox(Eigen::Vector3d(-20, 30, -10), 1e-12); }))
      << torque().transpose();
  EXPECT_TRUE(rendered().isApprox(Eigen::Vector3d(-0.2, 0.1, -0.3), 1e-12));
  // Saturated along itself at 48 mN m; a non-finite torque is refused (zero), the force kept.
  phantom.commandWrench(Eigen::Vector3d::Zero(), Eigen::Vector3d(0.0, 0.0, 0.1));
  EXPECT_TRUE(eventually([&] { return torque().isApprox(Eigen::Vector3d(0, 48, 0), 1e-12); }))
      << torque().transpose();
  phantom.commandWrench(Eigen::Vector3d(0.3, 0.2, 0.1), Eigen::Vector3d(NAN, 0.0, 0.0));
  EXPECT_TRUE(eventually([&] { return torque() == Eigen::Vector3d::Zero(); }));
  EXPECT_TRUE(rendered().isApprox(Eigen::Vector3d(-0.2, 0.1, -0.3), 1e-12));
  // No command for 50 ms: the torque goes off with the force.
  phantom.commandWrench(Eigen::Vector3d::Zero(), Eigen::Vector3d(0.01, 0.0, 0.0));
  EXPECT_TRUE(eventually([&] { return torque().norm() > 0; }));
  EXPECT_TRUE(eventually([&] { return forceOutput() == 0; }));
  EXPECT_EQ(torque(), Eigen::Vector3d::Zero());
}

TEST_F(Touch, ForcesGoOffWhenDisabledAndAtClose) {
  TouchDevice device(options());
  device.open();
  device.enableForces(false);
  device.commandForce(Eigen::Vector3d(0.3, 0, 0));
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_EQ(rendered(), Eigen::Vector3d::Zero());
  EXPECT_EQ(device.status().cause, ForceOffCause::kSoftware);
  device.enableForces(true);
  device.commandForce(Eigen::Vector3d(0.3, 0, 0));
  ASSERT_TRUE(eventually([&] { return rendered().norm() > 0.29; }));
  device.close();
  EXPECT_EQ(forceOutput(), 0);
  EXPECT_EQ(rendered(), Eigen::Vector3d::Zero());
  EXPECT_EQ(fake.fn<int()>("fakeHdSchedulerRunning")(), 0);
  EXPECT_EQ(fake.fn<int()>("fakeHdInitialized")(), 0);
  EXPECT_EQ(fake.fn<int()>("fakeHdCallbackCount")(), 0);
  EXPECT_EQ(device.status().cause, ForceOffCause::kDisconnected);
}

TEST_F(Touch, ADeviceFaultTurnsForcesOffForGoodAndStatusSaysSo) {
  TouchDevice device(options());
  device.open();
  device.commandForce(Eigen::Vector3d(0.3, 0, 0));
  ASSERT_TRUE(eventually([&] { return device.status().forces_enabled; }));
  fake.fn<void()>("fakeHdTriggerFault")();
  EXPECT_TRUE(eventually([&] { return device.status().cause == ForceOffCause::kDisconnected; }));
  EXPECT_FALSE(device.status().forces_enabled);
  EXPECT_EQ(device.faultMessage(), "Device fault (HD error 0x0300)");
  EXPECT_EQ(device.read().position_m, Eigen::Vector3d::Zero());
  // Commands keep coming: nothing is rendered.
  for (int i = 0; i < 30; ++i) {
    device.commandForce(Eigen::Vector3d(0.3, 0, 0));
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  EXPECT_EQ(forceOutput(), 0);
  EXPECT_EQ(rendered(), Eigen::Vector3d::Zero());
  device.close();
}

TEST_F(Touch, AngularVelocityInTheDeviceFrameAndADeviceWithoutItIsNoFault) {
  fake.fn<void(double, double, double, int)>("fakeHdSetAngularVelocity")(1.0, 2.0, 3.0, 1);
  TouchDevice device(options());
  device.open();
  EXPECT_TRUE(eventually([&] {
    return device.read().angular_velocity_rad_s.isApprox(Eigen::Vector3d(-3.0, -1.0, 2.0));
  })) << device.read().angular_velocity_rad_s.transpose();
  device.close();
  // A device that does not answer HD_CURRENT_ANGULAR_VELOCITY (HD_INVALID_ENUM): zero, not a fault.
  fake.fn<void(double, double, double, int)>("fakeHdSetAngularVelocity")(1.0, 2.0, 3.0, 0);
  device.open();
  device.commandForce(Eigen::Vector3d(0.3, 0, 0));
  EXPECT_TRUE(eventually([&] { return device.status().forces_enabled; }));
  EXPECT_EQ(device.faultMessage(), "");
  const DeviceReading r = device.read();
  EXPECT_TRUE(r.has_orientation);
  EXPECT_EQ(r.angular_velocity_rad_s, Eigen::Vector3d::Zero());
}

TEST_F(Touch, StylusButtonOneIsTheClutchBit) {
  TouchDevice device(options());
  device.open();
  fake.fn<void(int)>("fakeHdSetButtons")(1);  // HD_DEVICE_BUTTON_1
  EXPECT_TRUE(eventually([&] { return device.read().buttons == 1u; }));
  fake.fn<void(int)>("fakeHdSetButtons")(2);  // HD_DEVICE_BUTTON_2
  EXPECT_TRUE(eventually([&] { return device.read().buttons == 2u; }));
}

TEST_F(Touch, AMissingLibraryOrNoDeviceIsAnErrorNamingThem) {
  TouchOptions missing;
  missing.library = "/nonexistent/libHD.so";
  EXPECT_EQ(errorOf([&] {
              TouchDevice d(missing);
            }).rfind("OpenHaptics library /nonexistent/libHD.so: cannot load", 0),
            0u);
  fake.fn<void(int)>("fakeHdSetDeviceCount")(0);
  TouchDevice device(options());
  EXPECT_EQ(errorOf([&] { device.open(); }),
            std::string("Touch device 'default' (") + TETHER_FAKE_HD_PATH +
                "): hdInitDevice failed: Communication configuration error (HD error 0x0303) "
                "(is the device plugged in and configured in Touch Setup?)");
  fake.fn<void(int)>("fakeHdSetDeviceCount")(1);
  TouchOptions other = options();
  other.device_name = "Right Hand";
  TouchDevice named(other);
  EXPECT_EQ(errorOf([&] { named.open(); })
                .rfind(std::string("Touch device 'Right Hand' (") + TETHER_FAKE_HD_PATH +
                           "): hdInitDevice failed",
                       0),
            0u);
  EXPECT_EQ(named.name(), "touch:Right Hand");
}

}  // namespace
}  // namespace tether

#include <cmath>
#include <fstream>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "common/clock.hpp"
#include "common/config.hpp"
#include "operator_station/device/gamepad_device.hpp"
#include "operator_station/device/plugin_device.hpp"
#include "operator_station/device/replay_device.hpp"
#include "operator_station/device/sim_device.hpp"
#include "operator_station/human/intended_trajectory.hpp"
#include "operator_station/link/loopback_spring_wall.hpp"
#include "operator_station/loop/haptic_loop.hpp"
#include "operator_station/operator_settings.hpp"
#include "test/util/log_capture.hpp"
#include "tether_source_paths.hpp"

namespace tether {
namespace {

constexpr TimeNs kMs = 1'000'000;

std::string writeFile(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

std::string csvError(const std::string& text) {
  const std::string path = writeFile("traj.csv", text);
  try {
    loadTrajectoryCsv(path);
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    return what.substr(path.size());  // the part after the file name
  }
  return "no error";
}

TEST(TrajectoryCsv, ReadsAndResamples) {
  const std::string path =
      writeFile("ok.csv", "t,x,y,z,clutch\n0,0,0,0,1\n1,0.02,0,0,1\n2,0.02,0.01,0,0\n");
  const SampledTrajectory trajectory = loadTrajectoryCsv(path);
  EXPECT_EQ(trajectory.points().size(), 3u);
  EXPECT_DOUBLE_EQ(trajectory.duration(), 2.0);
  const IntendedSample s = trajectory.sample(0.25);
  EXPECT_NEAR(s.position.x(), 0.005, 1e-15);
  EXPECT_NEAR(s.velocity.x(), 0.02, 1e-15);
  EXPECT_TRUE(s.clutch);
  EXPECT_FALSE(trajectory.sample(2.5).clutch);
  EXPECT_NEAR(trajectory.sample(1.5).position.y(), 0.005, 1e-15);
}

TEST(TrajectoryCsv, ErrorsNameLineAndColumn) {
  EXPECT_EQ(csvError("time,x,y,z\n0,0,0,0\n"),
            ":1:1: header column 1 must be 't' (header must be t,x,y,z[,clutch][,qw,qx,qy,qz])");
  EXPECT_EQ(csvError("t,x,y\n0,0,0\n"),
            ":1:4: header column 4 must be 'z' (header must be t,x,y,z[,clutch][,qw,qx,qy,qz])");
  EXPECT_EQ(csvError("t,x,y,z\n0,0,0,0\n0.1,0.01,abc,0\n"),
            ":3:3: 'abc' is not a finite number (column y)");
  EXPECT_EQ(csvError("t,x,y,z\n0,0,0,0\n0.1,0.01,0\n"), ":3:4: expected 4 values, found 3");
  EXPECT_EQ(csvError("t,x,y,z\n0,0,0,0\n0,0.01,0,0\n"),
            ":3:1: time 0 s does not increase (previous 0 s)");
  EXPECT_EQ(csvError("t,x,y,z,clutch\n0,0,0,0,2\n"), ":2:5: clutch must be 0 or 1 (got 2)");
  EXPECT_EQ(csvError("t,x,y,z\n0,0,nan,0\n"), ":2:3: 'nan' is not a finite number (column y)");
  EXPECT_EQ(csvError("t,x,y,z\n"), ":2:1: no samples after the header");
  EXPECT_THROW(loadTrajectoryCsv("/nonexistent/x.csv"), std::runtime_error);
}

HapticLoopParameters loopParameters() {
  HapticLoopParameters p;
  p.coupling.scale = 3.0;
  p.rendering.scale = 0.15;
  return p;
}

struct PushRun {
  std::vector<double> wall_force;
  std::vector<Eigen::Vector3d> targets;
  double device_force = 0.0;
  std::uint64_t wrenches = 0;
};

PushRun runPush(double seconds, bool passivity) {
  SimClock clock;
  PushParameters push;
  push.target_force_n = 5.0;
  auto human = std::make_shared<HumanOperatorModel>(HandParameters{}, push);
  SimDevice device(clock, SimDeviceParameters{}, human);
  SpringWallParameters wall;
  LoopbackSpringWall link(clock, wall);
  HapticLoopParameters p = loopParameters();
  p.passivity = passivity ? PassivityLayer::kOnePort : PassivityLayer::kOff;
  HapticLoop loop(clock, device, link, p);
  device.open();
  PushRun run;
  for (int k = 0; k < static_cast<int>(seconds * 1000); ++k) {
    loop.tick();
    run.wall_force.push_back(link.wallForce().x());
    run.targets.push_back(loop.state().target.x_d_world);
    clock.advance(kMs);
  }
  run.device_force = loop.state().force_device.x();
  run.wrenches = loop.counters().wrenches_received;
  return run;
}

TEST(HapticLoop, PushingOnTheLoopbackWallReachesTheForceBalance) {
  const PushRun run = runPush(10.0, false);
  // At rest the hand's 5 N is balanced by the device force: scale x the wall's force on the robot,
  // less the deadband.
  const ForceRenderingParameters r = loopParameters().rendering;
  const double wall = run.wall_force.back();
  EXPECT_NEAR(wall, -(5.0 + r.deadband_n) / r.scale, 0.01 * 5.0 / r.scale);
  EXPECT_NEAR(run.device_force, -5.0, 0.05);
  EXPECT_GT(run.wrenches, 9000u);
  // And it is quiet there: no oscillation over the last two seconds.
  double lo = 1e9, hi = -1e9;
  for (std::size_t k = run.wall_force.size() - 2000; k < run.wall_force.size(); ++k) {
    lo = std::min(lo, run.wall_force[k]);
    hi = std::max(hi, run.wall_force[k]);
  }
  EXPECT_LT(hi - lo, 0.05);
}

/// The loopback wall, with what the loop hands the link for observers kept.
class RenderedCapture final : public OperatorLink {
 public:
  explicit RenderedCapture(LoopbackSpringWall& wall) : wall_(wall) {}
  void publishTarget(const TargetCommand& t) override { wall_.publishTarget(t); }
  bool takeWrench(WrenchSample& out) override { return wall_.takeWrench(out); }
  bool takeRobotPose(RobotPoseSample& out) override { return wall_.takeRobotPose(out); }
  std::string describe() const override { return "capture"; }
  void publishRendered(const RenderedForce& r) override { rendered.push_back(r); }
  std::vector<RenderedForce> rendered;

 private:
  LoopbackSpringWall& wall_;
};

TEST(HapticLoop, WhatTheDeviceRendersIsHandedOnInWorldFrameAndRobotNewtons) {
  for (const PassivityLayer layer : {PassivityLayer::kOff, PassivityLayer::kOnePort}) {
    SimClock clock;
    PushParameters push;
    push.target_force_n = 5.0;
    auto human = std::make_shared<HumanOperatorModel>(HandParameters{}, push);
    SimDevice device(clock, SimDeviceParameters{}, human);
    LoopbackSpringWall wall(clock, SpringWallParameters{});
    RenderedCapture link(wall);
    HapticLoopParameters p = loopParameters();
    p.passivity = layer;
    HapticLoop loop(clock, device, link, p);
    device.open();
    double largest_cut = 0.0;
    for (int k = 0; k < 3000; ++k) {
      loop.tick();
      if (link.rendered.empty()) {
        clock.advance(kMs);
        continue;
      }
      const RenderedForce& r = link.rendered.back();
      ASSERT_EQ(r.seq, link.rendered.size());
      ASSERT_EQ(r.stamp_ns, clock.now());
      // The device's force back in F_w (the loop's yaw frame) and robot newtons.
      const Eigen::Vector3d expected =
          deviceToWorldVector(loop.robotYawFrame(), p.coupling.device_to_robot,
                              loop.state().force_device) /
          p.rendering.scale;
      ASSERT_LT((r.force_world - expected).norm(), 1e-12) << k;
      ASSERT_EQ(r.measured_force_world, loop.state().force_world);
      ASSERT_EQ(r.clutch_engaged, loop.state().clutch_engaged);
      largest_cut = std::max(largest_cut, r.passivity_cut_world.norm());
      clock.advance(kMs);
    }
    ASSERT_GT(link.rendered.size(), 2900u);
    const RenderedForce& last = link.rendered.back();
    EXPECT_GT(last.wrench_seq, 0u);
    // Pushing 5 N on the wall: the robot feels about 5 N / scale, and so the rendered force says.
    EXPECT_GT(last.force_world.norm(), 20.0);
    if (layer == PassivityLayer::kOff) {
      EXPECT_EQ(largest_cut, 0.0);
    }
    std::printf("passivity %s: largest cut %.3g N\n", toString(layer), largest_cut);
  }
}

TEST(HapticLoop, LockstepRunsAreBitIdentical) {
  const PushRun a = runPush(3.0, true), b = runPush(3.0, true);
  ASSERT_EQ(a.wall_force.size(), b.wall_force.size());
  for (std::size_t k = 0; k < a.wall_force.size(); ++k) {
    ASSERT_EQ(a.wall_force[k], b.wall_force[k]);
    ASSERT_EQ(a.targets[k], b.targets[k]);
  }
}

TEST(HapticLoop, ReplayThroughClutchOutAndInKeepsTheTargetContinuous) {
  // Engaged 0-1 s moving +x, clutch out 1-2 s moving back, engaged again 2-3 s moving +y.
  std::string csv = "t,x,y,z,clutch\n";
  for (int k = 0; k <= 3000; k += 10) {
    const double t = k * 1e-3;
    const double x = t < 1 ? 0.02 * t : t < 2 ? 0.02 - 0.04 * (t - 1) : -0.02;
    const double y = t < 2 ? 0.0 : 0.01 * (t - 2);
    csv += fmt::format("{},{},{},0,{}\n", t, x, y, (t >= 1.0 && t < 2.0) ? 0 : 1);
  }
  SimClock clock;
  ReplayDevice device(clock, loadTrajectoryCsv(writeFile("replay.csv", csv)));
  LoopbackSpringWall link(clock, SpringWallParameters{});
  HapticLoop loop(clock, device, link, loopParameters());
  device.open();
  Eigen::Vector3d previous = Eigen::Vector3d::Constant(NAN);
  double max_step = 0.0;
  for (int k = 0; k <= 3000; ++k) {
    loop.tick();
    const Eigen::Vector3d x_d = loop.state().target.x_d_world;
    if (previous.allFinite()) max_step = std::max(max_step, (x_d - previous).norm());
    previous = x_d;
    clock.advance(kMs);
  }
  EXPECT_LT(max_step, 3.0 * 0.02 * 1e-3 + 1e-9);  // never more than scale x device speed x dt
  // Net: 3 x the engaged device motion (the backward motion was clutched out): x up to the last
  // engaged tick at 0.999 s, y from 2 s to 3 s.
  const Eigen::Vector3d start = SpringWallParameters{}.ee_start_world;
  EXPECT_LT((previous - (start + Eigen::Vector3d(3 * 0.02 * 0.999, 3 * 0.01, 0))).norm(), 1e-9);
  EXPECT_EQ(loop.counters().clutch_engagements, 2u);
}

TEST(HapticLoop, NoTargetIsSentBeforeTheRobotIsKnown) {
  class SilentLink final : public OperatorLink {
   public:
    void publishTarget(const TargetCommand&) override { ++sent; }
    bool takeWrench(WrenchSample&) override { return false; }
    bool takeRobotPose(RobotPoseSample&) override { return false; }
    std::string describe() const override { return "silent"; }
    int sent = 0;
  } link;
  SimClock clock;
  SimDevice device(clock, SimDeviceParameters{}, nullptr);
  HapticLoop loop(clock, device, link, loopParameters());
  device.open();
  for (int k = 0; k < 100; ++k) {
    loop.tick();
    clock.advance(kMs);
  }
  EXPECT_EQ(link.sent, 0);
  EXPECT_EQ(loop.state().force_device, Eigen::Vector3d::Zero());
}

TEST(PluginDevice, TheInTreePluginBehavesExactlyAsTheSimDevice) {
  SimClock clock;
  PluginDevice plugin(clock, TETHER_SIM_PLUGIN_PATH, "motion=circle,amplitude=0.03");
  SimDevice direct(clock, SimDeviceParameters{},
                   std::make_shared<HumanOperatorModel>(HandParameters{}, makeCircle(0.03, 4.0)));
  EXPECT_EQ(plugin.name(), "plugin:tether sim device");
  EXPECT_DOUBLE_EQ(plugin.specs().max_force_n, 12.0);
  plugin.open();
  direct.open();
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Vector3d f(0.5 * std::sin(k * 1e-3), 0.2, 0.0);
    plugin.commandForce(f);
    direct.commandForce(f);
    clock.advance(kMs);
    const DeviceReading a = plugin.read(), b = direct.read();
    ASSERT_EQ(a.position_m, b.position_m) << "tick " << k;
    ASSERT_EQ(a.buttons, b.buttons);
  }
  EXPECT_GT(direct.read().position_m.norm(), 0.01);
  EXPECT_TRUE(plugin.status().forces_enabled);
}

TEST(PluginDevice, ThroughAbiVersion2TheWristAndTheTorqueAreTheSimDevicesExactly) {
  SimClock clock;
  PluginDevice plugin(clock, TETHER_SIM_PLUGIN_PATH,
                      "motion=pose,seed=4,amplitude=0.03,inertia=2e-4,max_torque=0.1");
  SimDeviceParameters parameters;
  parameters.rotation_inertia_kg_m2 = 2e-4;
  parameters.specs.renders_torque = true;
  parameters.specs.max_torque_nm = 0.1;
  const auto human = [] {
    return std::make_shared<HumanOperatorModel>(
        HandParameters{}, std::make_unique<PoseReachSequence>(4, 0.03, 0.6, 1.0, 0.5));
  };
  SimDevice direct(clock, parameters, human());
  SimDevice untwisted(clock, parameters, human());  // the same, commanded the force alone
  EXPECT_EQ(plugin.abiVersion(), 2u);
  EXPECT_TRUE(plugin.specs().renders_torque);
  EXPECT_DOUBLE_EQ(plugin.specs().max_torque_nm, 0.1);
  plugin.open();
  direct.open();
  untwisted.open();
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Vector3d f(0.5 * std::sin(k * 1e-3), 0.2, 0.0);
    const Eigen::Vector3d tau(0.0, 0.01, 0.03 * std::sin(k * 3e-3));
    plugin.commandWrench(f, tau);
    direct.commandWrench(f, tau);
    untwisted.commandForce(f);
    clock.advance(kMs);
    const DeviceReading a = plugin.read(), b = direct.read();
    untwisted.read();
    ASSERT_EQ(a.position_m, b.position_m) << "tick " << k;
    ASSERT_TRUE(a.has_orientation);
    // Normalised on the way in (a real SDK's quaternion is not exactly unit): to rounding.
    ASSERT_LT((a.orientation.coeffs() - b.orientation.coeffs()).norm(), 1e-15) << "tick " << k;
    ASSERT_EQ(a.angular_velocity_rad_s, b.angular_velocity_rad_s) << "tick " << k;
  }
  // The torque reached the handle: without it the handle turns otherwise.
  EXPECT_GT(direct.read().orientation.angularDistance(untwisted.read().orientation), 0.05);
}

TEST(PluginDevice, AVersion1PluginLoadsAndIsPositionAndForceOnly) {
  SimClock clock;
  PluginDevice plugin(clock, TETHER_SIM_PLUGIN_V1_PATH,
                      "motion=pose,seed=4,amplitude=0.03,max_torque=0.1");
  SimDeviceParameters parameters;
  parameters.specs.renders_torque = true;
  parameters.specs.max_torque_nm = 0.1;
  SimDevice direct(
      clock, parameters,
      std::make_shared<HumanOperatorModel>(
          HandParameters{}, std::make_unique<PoseReachSequence>(4, 0.03, 0.6, 1.0, 0.5)));
  EXPECT_EQ(plugin.abiVersion(), 1u);
  EXPECT_EQ(plugin.name(), "plugin:tether sim device (ABI 1)");
  EXPECT_FALSE(plugin.specs().renders_torque);
  plugin.open();
  direct.open();
  for (int k = 0; k < 1000; ++k) {
    const Eigen::Vector3d f(0.3, -0.2 * std::cos(k * 2e-3), 0.1);
    plugin.commandWrench(f, Eigen::Vector3d(0.0, 0.0, 0.05));  // the torque cannot pass
    direct.commandForce(f);
    clock.advance(kMs);
    const DeviceReading a = plugin.read(), b = direct.read();
    ASSERT_EQ(a.position_m, b.position_m) << "tick " << k;
    ASSERT_FALSE(a.has_orientation);
  }
  EXPECT_TRUE(direct.read().has_orientation);  // the wrist is there, not seen through version 1
}

TEST(PluginDevice, LoadErrorsNameTheFile) {
  SimClock clock;
  try {
    PluginDevice bad(clock, "/nonexistent/libnothing.so", "");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(
        std::string(e.what()).rfind("device plugin /nonexistent/libnothing.so: cannot load", 0), 0u)
        << e.what();
  }
  try {
    PluginDevice bad(clock, TETHER_SIM_PLUGIN_PATH, "motion=dance");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(
                  "create failed: motion must be random, circle, figure8, pose or none (got "
                  "'dance')"),
              std::string::npos)
        << e.what();
  }
}

TEST(GamepadDevice, SticksGiveVelocityIntegratedToPositionAndAButtonIsTheClutch) {
  SimClock clock;
  // /dev/null opens and reads as an empty event stream; the events come from the test.
  GamepadDevice pad(
      clock,
      {.path = "/dev/null", .max_speed_m_s = 0.1, .deadzone = 0.1, .workspace_radius_m = 0.075});
  pad.open();
  for (int code : {ABS_X, ABS_Y, ABS_RY}) pad.setAxisRange(code, -100, 100);
  auto event = [&](int type, int code, int value) {
    input_event e{};
    e.type = static_cast<__u16>(type);
    e.code = static_cast<__u16>(code);
    e.value = value;
    pad.applyEvent(e);
  };
  event(EV_ABS, ABS_Y, -100);  // left stick fully up: forward at full speed
  event(EV_ABS, ABS_X, 5);     // inside the deadzone: no sideways motion
  event(EV_KEY, BTN_SOUTH, 1);
  clock.advance(500 * kMs);
  DeviceReading r = pad.read();
  EXPECT_LT((r.position_m - Eigen::Vector3d(0.05, 0, 0)).norm(), 1e-12);
  EXPECT_LT((r.velocity_m_s - Eigen::Vector3d(0.1, 0, 0)).norm(), 1e-12);
  EXPECT_EQ(r.buttons, 1u);
  // Half stick past the deadzone: (0.55 - 0.1) / 0.9 = 0.5 of full speed, to the left (+y).
  event(EV_ABS, ABS_Y, 0);
  event(EV_ABS, ABS_X, -55);
  event(EV_KEY, BTN_SOUTH, 0);
  clock.advance(200 * kMs);
  r = pad.read();
  EXPECT_LT((r.position_m - Eigen::Vector3d(0.05, 0.01, 0)).norm(), 1e-12);
  EXPECT_EQ(r.buttons, 0u);
  // The workspace sphere bounds the integrated position.
  event(EV_ABS, ABS_X, 0);
  event(EV_ABS, ABS_Y, -100);
  clock.advance(2000 * kMs);
  r = pad.read();
  EXPECT_NEAR(r.position_m.norm(), 0.075, 1e-12);
  EXPECT_FALSE(pad.specs().renders_force);
}

TEST(OperatorSettings, TheShippedFileLoadsAndBadKeysAreNamed) {
  const OperatorSettings s =
      loadOperatorSettings(std::string(TETHER_SOURCE_DIR) + "/deploy/operator.yaml");
  EXPECT_EQ(s.loop.rate_hz, 1000.0);
  EXPECT_EQ(s.sim_device.specs.max_force_n, 12.0);
  EXPECT_EQ(s.loop.rendering.max_force_n, 12.0);
  const std::string path = writeFile("op.yaml", "coupling:\n  scale: -2\n");
  try {
    loadOperatorSettings(path);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), path + ": coupling.scale must be > 0 (got -2)");
  }
  const std::string typo = writeFile("op2.yaml", "rendering:\n  scal: 0.2\n");
  try {
    loadOperatorSettings(typo);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), typo + ": unknown key rendering.scal (line 2)");
  }
  EXPECT_EQ(s.loop.passivity_method, PassivityMethod::kEnergyBounding);
  const std::string damper = writeFile("op3.yaml", "passivity:\n  method: capped_damper\n");
  EXPECT_EQ(loadOperatorSettings(damper).loop.passivity_method, PassivityMethod::kCappedDamper);
  const std::string bad = writeFile("op4.yaml", "passivity:\n  method: wave\n");
  try {
    loadOperatorSettings(bad);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(bad + ": passivity.method must be energy_bounding"),
              std::string::npos)
        << e.what();
  }
  // The layer: deploy/operator.yaml's two_port; the older `enabled` key still means one_port; a
  // drift key belongs to the robot's file, so it is unknown here.
  EXPECT_EQ(s.loop.passivity, PassivityLayer::kTwoPort);
  EXPECT_DOUBLE_EQ(s.loop.two_port.reserve_j, 0.05);
  const std::string old = writeFile("op5.yaml", "passivity:\n  enabled: true\n");
  EXPECT_EQ(loadOperatorSettings(old).loop.passivity, PassivityLayer::kOnePort);
  const auto errorOf = [&](const std::string& name, const std::string& text) {
    const std::string path = writeFile(name, text);
    try {
      loadOperatorSettings(path);
    } catch (const ConfigError& e) {
      return std::string(e.what()).substr(path.size());
    }
    return std::string("no error");
  };
  EXPECT_EQ(errorOf("op6.yaml", "passivity:\n  layer: three_port\n"),
            ": passivity.layer must be off, one_port or two_port (got 'three_port')");
  EXPECT_EQ(errorOf("op7.yaml", "passivity:\n  layer: off\n  enabled: true\n"),
            ": passivity.enabled give layer (off, one_port, two_port) or the older enabled, not "
            "both");
  EXPECT_EQ(errorOf("op8.yaml", "passivity:\n  drift_gain_per_s: 5\n"),
            ": unknown key passivity.drift_gain_per_s (line 2)");
  EXPECT_EQ(errorOf("op9.yaml", "passivity:\n  reserve_j: -1\n"),
            ": passivity.reserve_j must be >= 0 (got -1)");
  // The base command's limits within what a robot server accepts in a target (2 m/s, 3 rad/s).
  EXPECT_EQ(errorOf("op10.yaml", "walk:\n  rate_band:\n    max_speed_m_s: 2.5\n"),
            ": walk.rate_band.max_speed_m_s must be in (0, 2] m/s (the base command a robot "
            "server accepts) (got 2.5)");
  EXPECT_EQ(errorOf("op11.yaml", "walk:\n  base_input:\n    max_yaw_rate_rad_s: 3.5\n"),
            ": walk.base_input.max_yaw_rate_rad_s must be in (0, 3] rad/s (the base command a "
            "robot server accepts) (got 3.5)");
  EXPECT_EQ(errorOf("op12.yaml", "walk:\n  base_input:\n    max_speed_m_s: 2\n"), "no error");
}

}  // namespace
}  // namespace tether

namespace tether {
namespace {

// A device moving at constant velocity whose buttons the test sets.
class ScriptedDevice final : public HapticDevice {
 public:
  explicit ScriptedDevice(const Clock& clock) : clock_(clock) {}
  void open() override {}
  void close() override {}
  DeviceReading read() override {
    DeviceReading r;
    r.velocity_m_s = Eigen::Vector3d(0.02, 0, 0);
    r.position_m = r.velocity_m_s * nsToSeconds(clock_.now());
    r.buttons = buttons;
    return r;
  }
  void commandForce(const Eigen::Vector3d& f) override { last_force = f; }
  void enableForces(bool) override {}
  DeviceSpecs specs() const override { return {}; }
  DeviceStatus status() const override { return {true, ForceOffCause::kNone}; }
  std::string name() const override { return "scripted"; }
  std::uint32_t buttons = 0;
  Eigen::Vector3d last_force = Eigen::Vector3d::Zero();

 private:
  const Clock& clock_;
};

TEST(HapticLoop, ReleasingTheDeadmanButtonDecouplesAndZeroesTheForceAtOnce) {
  SimClock clock;
  ScriptedDevice device(clock);
  SpringWallParameters wall;
  wall.wall_point_world = Eigen::Vector3d(0.55, 0, 0);  // the end effector starts in contact
  LoopbackSpringWall link(clock, wall);
  HapticLoopParameters p = loopParameters();
  p.deadman_button = 1;
  p.rendering.engage_below_n = 1e6;  // render the contact force from the start
  p.rendering.ramp_s = 0.01;
  HapticLoop loop(clock, device, link, p);
  auto run = [&](std::uint32_t buttons, int ticks) {
    device.buttons = buttons;
    for (int k = 0; k < ticks; ++k) {
      loop.tick();
      clock.advance(kMs);
    }
  };
  run(0b01, 200);  // clutch held, deadman not: nothing moves, no force
  EXPECT_FALSE(loop.state().clutch_engaged);
  EXPECT_EQ(device.last_force, Eigen::Vector3d::Zero());
  const Eigen::Vector3d x_d_start = loop.state().target.x_d_world;
  run(0b11, 500);  // both held: coupled, forces on
  EXPECT_TRUE(loop.state().clutch_engaged);
  EXPECT_GT(device.last_force.norm(), 0.1);
  const Eigen::Vector3d x_d_engaged = loop.state().target.x_d_world;
  EXPECT_NEAR((x_d_engaged - x_d_start).x(), 3 * 0.02 * 0.499, 1e-9);
  run(0b01, 1);  // deadman released: one tick later everything is off
  EXPECT_FALSE(loop.state().clutch_engaged);
  EXPECT_EQ(device.last_force, Eigen::Vector3d::Zero());
  EXPECT_EQ(loop.state().target.v_d_world, Eigen::Vector3d::Zero());
  run(0b01, 300);
  EXPECT_LT((loop.state().target.x_d_world - x_d_engaged).norm(),
            3 * 0.02 * 1e-3 + 1e-12);  // frozen
}

// A robot turned a quarter turn about z that measures a constant torque about the tool point.
class TorqueLink final : public OperatorLink {
 public:
  TorqueLink(const Clock& clock, const Eigen::Vector3d& torque,
             const Eigen::Vector3d& force = Eigen::Vector3d::Zero())
      : clock_(clock), torque_(torque), force_(force) {}
  void publishTarget(const TargetCommand&) override {}
  void publishRendered(const RenderedForce& r) override { rendered = r; }
  bool takeWrench(WrenchSample& out) override {
    out = WrenchSample{};
    out.seq = ++seq_;
    out.stamp_ns = out.received_ns = clock_.now();
    out.torque_world = torque_;
    out.force_world = force_;
    return true;
  }
  bool takeRobotPose(RobotPoseSample& out) override {
    out = RobotPoseSample{};
    out.received_ns = clock_.now();
    out.base_world.rotation = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).matrix();
    out.ee_world = Eigen::Vector3d(0.5, 0.0, 0.5);
    out.running = true;
    return true;
  }
  std::string describe() const override { return "torque"; }
  RenderedForce rendered;

 private:
  const Clock& clock_;
  Eigen::Vector3d torque_, force_;
  std::uint64_t seq_ = 0;
};

// A handle held still that records the wrench commanded to it.
class WrenchDevice final : public HapticDevice {
 public:
  explicit WrenchDevice(bool renders_torque) : renders_torque_(renders_torque) {}
  void open() override {}
  void close() override {}
  DeviceReading read() override { return reading; }
  void commandForce(const Eigen::Vector3d& f) override {
    force = f;
    ++force_commands;
  }
  void commandWrench(const Eigen::Vector3d& f, const Eigen::Vector3d& t) override {
    force = f;
    torque = t;
    ++wrench_commands;
  }
  void enableForces(bool) override {}
  DeviceSpecs specs() const override {
    return {.max_force_n = 10.0, .renders_torque = renders_torque_, .max_torque_nm = max_torque_nm};
  }
  DeviceStatus status() const override { return {true, ForceOffCause::kNone}; }
  std::string name() const override { return renders_torque_ ? "wrist" : "stylus"; }
  DeviceReading reading;  // held still unless a test turns it
  Eigen::Vector3d force = Eigen::Vector3d::Zero(), torque = Eigen::Vector3d::Zero();
  int force_commands = 0, wrench_commands = 0;
  double max_torque_nm = 0.03;

 private:
  bool renders_torque_;
};

TEST(HapticLoop, TheTorqueAboutTheToolPointIsRenderedInTheDeviceFrameScaledAndSaturated) {
  // F_w -> F_h through the robot's yaw (a quarter turn) and a coupling yawed by another quarter:
  // (0.1, -0.05, 0.08) N m in F_w is (-0.1, 0.05, 0.08) N m in F_h (a half turn about z).
  SimClock clock;
  const Eigen::Vector3d tau_w(0.1, -0.05, 0.08);
  TorqueLink link(clock, tau_w);
  WrenchDevice device(true);
  HapticLoopParameters p = loopParameters();
  p.coupling.device_to_robot = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).matrix();
  p.torque_rendering.scale = 0.2;
  p.torque_rendering.engage_below_n = 1.0;  // engage at once (the torque is there from the start)
  p.torque_rendering.ramp_s = 0.01;
  HapticLoop loop(clock, device, link, p);
  for (int k = 0; k < 500; ++k) {
    loop.tick();
    clock.advance(kMs);
  }
  EXPECT_TRUE(loop.rendersTorque());
  EXPECT_EQ(device.force_commands, 0);
  EXPECT_EQ(device.wrench_commands, 500);
  // Scaled by 0.2 (0.0283 N m), less the deadband of 0.002 N m along it: below the device's
  // 0.03 N m.
  const Eigen::Vector3d tau_h = 0.2 * Eigen::Vector3d(-0.1, 0.05, 0.08);
  const Eigen::Vector3d expected = tau_h * (1.0 - 0.002 / tau_h.norm());
  EXPECT_LT((device.torque - expected).norm(), 1e-9) << device.torque.transpose();
  // Observers get it back in F_w and robot newton metres, beside what it came from.
  EXPECT_LT((link.rendered.torque_world - expected.norm() / tau_h.norm() * tau_w).norm(), 1e-9);
  EXPECT_EQ(link.rendered.measured_torque_world, tau_w);
  EXPECT_EQ(link.rendered.passivity_torque_cut_world, Eigen::Vector3d::Zero());

  // Twice the torque: saturated at the device's 0.03 N m, along itself.
  SimClock clock2;
  TorqueLink strong(clock2, 2.0 * tau_w);
  WrenchDevice device2(true);
  HapticLoop loop2(clock2, device2, strong, p);
  for (int k = 0; k < 500; ++k) {
    loop2.tick();
    clock2.advance(kMs);
  }
  EXPECT_NEAR(device2.torque.norm(), 0.03, 1e-12);
  EXPECT_LT((device2.torque.normalized() - tau_h.normalized()).norm(), 1e-9);
}

TEST(HapticLoop, TheForceSaturatesAtTheDevicesContinuousForceWhenThatIsLowerAndSaysSo) {
  test::LogCapture log;
  SimClock clock;
  // 200 N measured, 30 N after the 0.15 scale: above the device's 10 N and the configured 12 N.
  TorqueLink link(clock, Eigen::Vector3d::Zero(), Eigen::Vector3d(0.0, 200.0, 0.0));
  WrenchDevice device(false);
  HapticLoopParameters p = loopParameters();
  p.rendering.max_force_n = 12.0;
  p.rendering.engage_below_n = 100.0;  // engage at once
  p.rendering.ramp_s = 0.01;
  HapticLoop loop(clock, device, link, p);
  for (int k = 0; k < 500; ++k) {
    loop.tick();
    clock.advance(kMs);
  }
  EXPECT_NEAR(device.force.norm(), 10.0, 1e-9) << device.force.transpose();
  const std::vector<std::string> said = log.linesWith("renders at most", spdlog::level::info);
  ASSERT_EQ(said.size(), 1u);
  EXPECT_EQ(said[0],
            "operator_station: device 'stylus' renders at most 10 N: the force rendering saturates "
            "there (device.sim.max_force_n is 12 N)");
}

TEST(HapticLoop, TheTorqueSaturatesAtTheLowerOfTheConfiguredAndTheDevicesLimitAndSaysWhichOnce) {
  // 0.1 N m about the tool point, 0.05 N m after the 0.5 scale: above both limits below.
  const auto saturated = [](double configured_nm, double device_nm) {
    SimClock clock;
    TorqueLink link(clock, Eigen::Vector3d(0.0, 0.0, 0.1));
    WrenchDevice device(true);
    device.max_torque_nm = device_nm;
    HapticLoopParameters p = loopParameters();
    p.torque_rendering.scale = 0.5;
    p.torque_rendering.max_force_n = configured_nm;
    p.torque_rendering.engage_below_n = 1.0;
    p.torque_rendering.ramp_s = 0.01;
    HapticLoop loop(clock, device, link, p);
    for (int k = 0; k < 500; ++k) {
      loop.tick();
      clock.advance(kMs);
    }
    return device.torque.norm();
  };
  test::LogCapture log;
  EXPECT_NEAR(saturated(0.02, 0.03), 0.02, 1e-12);  // the configured limit is kept
  EXPECT_TRUE(log.linesWith("N m: the torque rendering", spdlog::level::info).empty());
  EXPECT_NEAR(saturated(0.04, 0.03), 0.03, 1e-12);  // the device's, lower
  const std::vector<std::string> said =
      log.linesWith("N m: the torque rendering", spdlog::level::info);
  ASSERT_EQ(said.size(), 1u);
  EXPECT_EQ(said[0],
            "operator_station: device 'wrist' renders at most 0.03 N m: the torque rendering "
            "saturates there (rendering.max_torque_nm is 0.04 N m)");
}

TEST(HapticLoop, ADeviceWithoutTorqueSaysOnceThatTheTorqueIsDropped) {
  test::LogCapture log;
  SimClock clock;
  TorqueLink link(clock, Eigen::Vector3d(0.0, 0.0, 0.2));
  WrenchDevice device(false);
  HapticLoop loop(clock, device, link, loopParameters());
  for (int k = 0; k < 300; ++k) {
    loop.tick();
    clock.advance(kMs);
  }
  EXPECT_FALSE(loop.rendersTorque());
  EXPECT_EQ(device.wrench_commands, 0);
  EXPECT_EQ(device.force_commands, 300);
  EXPECT_EQ(link.rendered.torque_world, Eigen::Vector3d::Zero());
  EXPECT_EQ(link.rendered.measured_torque_world, Eigen::Vector3d(0.0, 0.0, 0.2));
  const std::vector<std::string> said = log.linesWith("renders no torque", spdlog::level::warn);
  ASSERT_EQ(said.size(), 1u);
  EXPECT_EQ(said[0],
            "operator_station: the robot measures 0.200 N m about the tool point, but device "
            "'stylus' renders no torque: the torque is dropped");
}

// The handle turning at 1 rad/s about -z of F_h while the robot's torque pushes it along its turn
// (an active port) and across it. Returns the torque rendered on the last tick; energy: the
// rotational port's energy observed independently, -dT sum tau . omega.
struct SpinRun {
  Eigen::Vector3d torque = Eigen::Vector3d::Zero();
  Eigen::Vector3d cut_world = Eigen::Vector3d::Zero();
  double energy = 0.0;
  double layer_energy = 0.0;
};
SpinRun spinAgainstTorque(PassivityLayer layer, bool measures_turn) {
  SimClock clock;
  TorqueLink link(clock, Eigen::Vector3d(0.1, 0.05, -0.08));
  WrenchDevice device(true);
  device.reading.has_orientation = measures_turn;
  device.reading.angular_velocity_rad_s =
      measures_turn ? Eigen::Vector3d(0.0, 0.0, -1.0) : Eigen::Vector3d::Zero();
  HapticLoopParameters p = loopParameters();
  p.passivity = layer;
  p.torque_rendering.scale = 0.2;
  p.torque_rendering.engage_below_n = 1.0;
  p.torque_rendering.ramp_s = 0.01;
  HapticLoop loop(clock, device, link, p);
  SpinRun run;
  for (int k = 0; k < 500; ++k) {
    loop.tick();
    run.energy -= 1e-3 * device.torque.dot(device.reading.angular_velocity_rad_s);
    clock.advance(kMs);
  }
  run.torque = device.torque;
  run.cut_world = link.rendered.passivity_torque_cut_world;
  if (loop.rotationalPassivity() != nullptr)
    run.layer_energy = loop.rotationalPassivity()->energy();
  return run;
}

TEST(HapticLoop, TheOnePortLayerKeepsTheRotationalPortPassiveAndOffRendersTheTorqueAsItComes) {
  // Off: the torque as rendered without a layer (the robot's quarter turn maps F_w's (0.1, 0.05,
  // -0.08) to F_h's (0.05, -0.1, -0.08), scaled by 0.2, less the deadband); its z component
  // drives the handle's turn about -z: the port releases energy.
  const SpinRun off = spinAgainstTorque(PassivityLayer::kOff, true);
  const Eigen::Vector3d tau_h = 0.2 * Eigen::Vector3d(0.05, -0.1, -0.08);
  const Eigen::Vector3d full = tau_h * (1.0 - 0.002 / tau_h.norm());
  EXPECT_LT((off.torque - full).norm(), 1e-9) << off.torque.transpose();
  EXPECT_LT(off.energy, -0.005);  // about -0.5 s x 0.0157 N m x 1 rad/s
  // One-port (energy bounding): the component along the turn is cut to zero, the one across it
  // passes unchanged, and the port's energy stays at zero (observed here and by the layer).
  const SpinRun one = spinAgainstTorque(PassivityLayer::kOnePort, true);
  EXPECT_LT((one.torque - Eigen::Vector3d(full.x(), full.y(), 0.0)).norm(), 1e-12)
      << one.torque.transpose();
  EXPECT_GE(one.energy, -1e-15);
  EXPECT_EQ(one.layer_energy, 0.0);
  // Observers get the cut back in robot newton metres and F_w: F_h's z is F_w's z.
  EXPECT_NEAR(one.cut_world.z(), full.z() / 0.2, 1e-9);
  EXPECT_NEAR(one.cut_world.head<2>().norm(), 0.0, 1e-12);
}

TEST(HapticLoop, ATorqueWhoseTurnTheDeviceDoesNotMeasureIsNotRenderedUnderALayerAndSaysSo) {
  test::LogCapture log;
  const SpinRun blind = spinAgainstTorque(PassivityLayer::kOnePort, false);
  EXPECT_EQ(blind.torque, Eigen::Vector3d::Zero());
  const std::vector<std::string> said = log.linesWith("cannot observe", spdlog::level::warn);
  ASSERT_EQ(said.size(), 1u);
  EXPECT_EQ(said[0],
            "operator_station: device 'wrist' renders torque but measures no angular velocity: the "
            "passivity layer cannot observe its rotational port, so the torque is not rendered");
}

TEST(OperatorSettings, TheTorqueRenderingKeysAreRead) {
  const auto errorOf = [&](const std::string& name, const std::string& text) {
    const std::string path = writeFile(name, text);
    try {
      loadOperatorSettings(path);
    } catch (const ConfigError& e) {
      return std::string(e.what()).substr(path.size());
    }
    return std::string("no error");
  };
  const OperatorSettings s = loadOperatorSettings(
      writeFile("torque.yaml",
                "rendering:\n  torque_scale: 0.3\n  torque_deadband_nm: 0.01\n"
                "  max_torque_nm: 0.2\n  torque_engage_below_nm: 0.02\n  ramp_s: 0.4\n"));
  const ForceRenderingParameters& t = s.loop.torque_rendering;
  EXPECT_EQ(t.scale, 0.3);
  EXPECT_EQ(t.deadband_n, 0.01);
  EXPECT_EQ(t.max_force_n, 0.2);
  EXPECT_EQ(t.engage_below_n, 0.02);
  EXPECT_EQ(t.ramp_s, 0.4);  // the force's
  EXPECT_EQ(errorOf("torque2.yaml", "rendering:\n  torque_scale: -1\n"),
            ": rendering.torque_scale must be >= 0 (got -1)");
  EXPECT_EQ(errorOf("torque3.yaml", "rendering:\n  torque_scaling: 1\n"),
            ": unknown key rendering.torque_scaling (line 2)");
}

}  // namespace
}  // namespace tether

namespace tether {
namespace {

/// A robot walking +x at 0.3 m/s (and turning at 0.2 rad/s), its end effector 0.7 m ahead.
class WalkingRobotLink final : public OperatorLink {
 public:
  explicit WalkingRobotLink(SimClock& clock) : clock_(clock) {}
  void publishTarget(const TargetCommand& t) override { last = t; }
  bool takeWrench(WrenchSample&) override { return false; }
  bool takeRobotPose(RobotPoseSample& out) override {
    const double t = nsToSeconds(clock_.now());
    out.seq = ++seq_;
    out.received_ns = clock_.now();
    out.base_world =
        Transform{Eigen::AngleAxisd(0.2 * t, Eigen::Vector3d::UnitZ()).toRotationMatrix(),
                  Eigen::Vector3d(0.3 * t, 0.0, 0.5)};
    out.ee_world = out.base_world.transformPoint(Eigen::Vector3d(0.7, 0.0, 0.4));
    out.running = true;
    return true;
  }
  std::string describe() const override { return "walking"; }
  TargetCommand last;

 private:
  SimClock& clock_;
  std::uint64_t seq_ = 0;
};

TEST(HapticLoop, WalkingTheTargetStaysInTheWorldWhileTheBaseMovesAndStrokesStartWhereItWasLeft) {
  // Engaged 0-1 s moving +x, clutch out 1-2 s moving back, engaged again 2-3 s moving +x.
  std::string csv = "t,x,y,z,clutch\n";
  for (int k = 0; k <= 3000; k += 10) {
    const double t = k * 1e-3;
    const double x = t < 1 ? 0.02 * t : t < 2 ? 0.02 - 0.02 * (t - 1) : 0.02 * (t - 2);
    csv += fmt::format("{},{},0,0,{}\n", t, x, (t >= 1.0 && t < 2.0) ? 0 : 1);
  }
  auto run = [&](bool walk) {
    SimClock clock;
    ReplayDevice device(clock, loadTrajectoryCsv(writeFile("walk_replay.csv", csv)));
    WalkingRobotLink link(clock);
    HapticLoopParameters p = loopParameters();
    p.walk = walk;
    p.coupling.target_min_robot = Eigen::Vector3d::Constant(-10.0);
    p.coupling.target_max_robot = Eigen::Vector3d::Constant(10.0);
    HapticLoop loop(clock, device, link, p);
    device.open();
    std::vector<Eigen::Vector3d> x_d;
    for (int k = 0; k <= 3000; ++k) {
      loop.tick();
      x_d.push_back(loop.state().target.x_d_world);
      clock.advance(kMs);
    }
    return x_d;
  };
  const std::vector<Eigen::Vector3d> walking = run(true), riding = run(false);
  // Clutched out (1.1 to 1.9 s): held in F_w walking; riding along with the base otherwise.
  EXPECT_LT((walking[1900] - walking[1100]).norm(), 1e-12);
  EXPECT_GT((riding[1900] - riding[1100]).norm(), 0.2);
  // The first stroke from the end effector at 0 s in F_r of its start (the base at rest, yaw 0):
  // 3 x 0.02 m along x.
  const Eigen::Vector3d ee0(0.7, 0.0, 0.9);
  EXPECT_LT((walking[999] - (ee0 + Eigen::Vector3d(3 * 0.02 * 0.999, 0, 0))).norm(), 1e-9);
  // The second stroke starts where the target was left, along x of F_r at its start (yaw 0.4).
  const Eigen::Vector3d heading(std::cos(0.4), std::sin(0.4), 0.0);
  const Eigen::Vector3d expected = walking[1500] + 3 * 0.02 * 0.999 * heading;
  EXPECT_LT((walking[2999] - expected).norm(), 1e-6);
}

}  // namespace
}  // namespace tether

// The station's side of walking over the wire (version 4): each target carries the station's
// walk.enabled and its base command (zero with the clutch released); a robot whose wrench says it
// walks otherwise is said once, naming which end walks.

#include <unistd.h>

#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "operator_station/device/base_input.hpp"
#include "operator_station/device/replay_device.hpp"
#include "operator_station/human/intended_trajectory.hpp"
#include "operator_station/loop/haptic_loop.hpp"
#include "test/util/log_capture.hpp"

namespace tether {
namespace {

/// A robot standing still at the origin whose wrenches say whether it walks.
class RobotLink final : public OperatorLink {
 public:
  RobotLink(SimClock& clock, bool walks) : clock_(clock), walks_(walks) {}
  void publishTarget(const TargetCommand& t) override { sent.push_back(t); }
  bool takeWrench(WrenchSample& out) override {
    out = WrenchSample{};
    out.seq = ++wrench_seq_;
    out.received_ns = clock_.now();
    out.robot_walks = walks_;
    return true;
  }
  bool takeRobotPose(RobotPoseSample& out) override {
    out.seq = ++pose_seq_;
    out.received_ns = clock_.now();
    out.base_world = Transform{Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.0, 0.0, 0.5)};
    out.ee_world = Eigen::Vector3d(0.7, 0.0, 0.9);
    out.running = true;
    return true;
  }
  std::string describe() const override { return "standing"; }
  std::vector<TargetCommand> sent;

 private:
  SimClock& clock_;
  bool walks_;
  std::uint64_t wrench_seq_ = 0, pose_seq_ = 0;
};

/// The hand still at the centre, clutched for the first second, released for the next.
std::string clutchThenRelease() {
  const std::string path = ::testing::TempDir() + "walk_mismatch_hand.csv";
  std::ofstream out(path);
  out << "t,x,y,z,clutch\n";
  for (int k = 0; k <= 20; ++k) out << k * 0.1 << ",0,0,0," << (k < 10 ? 1 : 0) << "\n";
  return path;
}

/// A key held forward (w), repeated, as a terminal would.
struct ForwardKey {
  int fds[2] = {-1, -1};
  ForwardKey() { EXPECT_EQ(pipe(fds), 0); }
  ~ForwardKey() {
    close(fds[0]);
    close(fds[1]);
  }
  void press() { EXPECT_EQ(write(fds[1], "w", 1), 1); }
};

HapticLoopParameters loop(bool walk) {
  HapticLoopParameters p;
  p.walk = walk;
  p.coupling.target_min_robot = Eigen::Vector3d::Constant(-10.0);
  p.coupling.target_max_robot = Eigen::Vector3d::Constant(10.0);
  p.rate_band.max_accel_m_s2 = 1.0;
  return p;
}

TEST(WalkOnTheWire, TargetsCarryTheCommandWhileClutchedAndZeroOnceReleased) {
  BaseInputParameters keys_parameters;
  keys_parameters.max_speed_m_s = 0.25;
  keys_parameters.hold_s = 0.6;
  ForwardKey key;
  KeyboardBaseInput keys(keys_parameters, key.fds[0]);
  keys.open();
  SimClock clock;
  ReplayDevice device(clock, loadTrajectoryCsv(clutchThenRelease()));
  RobotLink link(clock, true);
  HapticLoop haptic(clock, device, link, loop(true));
  haptic.setBaseInput(&keys);
  device.open();
  for (int k = 0; k < 1500; ++k) {  // 1.5 s; the key repeated every 0.1 s
    if (k % 100 == 0) key.press();
    haptic.tick();
    clock.advance(1'000'000);
  }
  ASSERT_EQ(link.sent.size(), 1500u);
  // Clutched at 0.9 s: 0.25 m/s, reached at 1 m/s^2 in 0.25 s.
  const TargetCommand& clutched = link.sent[899];
  EXPECT_TRUE(clutched.walk_enabled);
  EXPECT_TRUE(clutched.clutch_engaged);
  EXPECT_NEAR(clutched.base_velocity_robot.x(), 0.25, 1e-12);
  EXPECT_EQ(clutched.base_velocity_robot.y(), 0.0);
  // Released at 1 s: the command is zero from the first released target on, the key held, and
  // the target stands still with it.
  std::size_t first_released = 0;
  while (first_released < link.sent.size() && link.sent[first_released].clutch_engaged) {
    ++first_released;
  }
  ASSERT_GT(first_released, 899u);
  ASSERT_LT(first_released, 1100u);
  for (std::size_t k = first_released; k < link.sent.size(); ++k) {
    const TargetCommand& released = link.sent[k];
    EXPECT_FALSE(released.clutch_engaged) << k;
    EXPECT_TRUE(released.walk_enabled) << k;
    EXPECT_EQ(released.base_velocity_robot.x(), 0.0) << k;
    EXPECT_EQ(released.base_yaw_rate, 0.0) << k;
    EXPECT_EQ(released.x_d_world, link.sent[first_released].x_d_world) << k;
  }
  keys.close();
}

TEST(WalkOnTheWire, AMismatchWithTheRobotIsSaidOnceNamingWhichEndWalks) {
  struct Case {
    bool station_walks, robot_walks;
    const char* line;
  };
  const std::vector<Case> cases = {
      {false, true,
       "operator_station: walk: the robot walks (walk.enabled) but this station does not: x_d "
       "stays in the station's box about the base, so the robot does not walk after it"},
      {true, false,
       "operator_station: walk: this station walks (walk.enabled) but the robot does not: the "
       "target beyond the robot's workspace box is clamped to it by the server, and the base "
       "command is not followed"},
      {true, true, nullptr},
      {false, false, nullptr},
  };
  for (const Case& c : cases) {
    test::LogCapture log;
    SimClock clock;
    ReplayDevice device(clock, loadTrajectoryCsv(clutchThenRelease()));
    RobotLink link(clock, c.robot_walks);
    HapticLoop haptic(clock, device, link, loop(c.station_walks));
    device.open();
    for (int k = 0; k < 300; ++k) {
      haptic.tick();
      clock.advance(1'000'000);
    }
    EXPECT_EQ(link.sent.back().walk_enabled, c.station_walks);
    const std::vector<std::string> said = log.linesWith("walk:", spdlog::level::warn);
    if (c.line == nullptr) {
      EXPECT_TRUE(said.empty()) << said.front();
    } else {
      ASSERT_EQ(said.size(), 1u) << c.station_walks << c.robot_walks;
      EXPECT_EQ(said[0], c.line);
    }
  }
}

}  // namespace
}  // namespace tether

// The operator station's DDS link against an in-process robot peer (a kinematic end effector at
// the target in front of a spring wall), over loopback DDS in real time.

#include <atomic>
#include <chrono>
#include <map>
#include <mutex>
#include <thread>

#include <gtest/gtest.h>

#include "common/clock.hpp"
#include "operator_station/device/sim_device.hpp"
#include "operator_station/link/dds_operator_link.hpp"
#include "operator_station/loop/haptic_loop.hpp"
#include "protocol/dds.hpp"

namespace tether {
namespace {

constexpr int kDomain = 175;
constexpr double kWallX = 0.75;
constexpr double kWallStiffness = 2000.0;

double wallForce(double x_d) {
  return x_d > kWallX ? -kWallStiffness * (x_d - kWallX) : 0.0;
}

// The robot side: echoes a wrench for every target, publishes status at 50 Hz, and once sends a
// wrench with a NaN force, which the operator must reject.
class SpringWallRobotPeer {
 public:
  explicit SpringWallRobotPeer(std::string robot)
      : participant_(kDomain),
        target_topic_(participant_, robot),
        wrench_topic_(participant_, robot),
        status_topic_(participant_, robot),
        wrench_writer_(participant_, wrench_topic_),
        status_writer_(participant_, status_topic_),
        target_reader_(participant_, target_topic_) {
    target_reader_.onData(
        [this](const tether_TeleopTarget& t, const dds_sample_info_t&) { onTarget(t); });
    status_thread_ = std::thread([this] {
      while (!stop_) {
        publishStatus();
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
    });
  }
  ~SpringWallRobotPeer() {
    stop_ = true;
    status_thread_.join();
  }
  std::uint64_t targetsReceived() const { return targets_; }

 private:
  void onTarget(const tether_TeleopTarget& t) {
    std::lock_guard lock(mutex_);
    ++targets_;
    last_x_d_ = t.x_d[0];
    tether_WrenchFeedback w{};
    w.seq = ++wrench_seq_;
    w.stamp_ns = clock_.now();
    w.force_world[0] = wallForce(t.x_d[0]);
    w.applied_target_seq = t.seq;
    w.applied_target_stamp_ns = t.stamp_ns;
    w.applied_target_received_ns = clock_.now();
    if (targets_ == 500) w.force_world[1] = NAN;
    wrench_writer_.write(w);
  }
  void publishStatus() {
    std::lock_guard lock(mutex_);
    tether_RobotStatus s{};
    s.seq = ++status_seq_;
    s.stamp_ns = clock_.now();
    s.mode = tether_ROBOT_MODE_RUNNING;
    s.base_pose_world.position[2] = 0.5;
    s.base_pose_world.orientation[0] = 1.0;
    s.ee_pose_world.position[0] = last_x_d_;
    s.ee_pose_world.position[2] = 0.5;
    s.ee_pose_world.orientation[0] = 1.0;
    status_writer_.write(s);
  }

  SteadyClock clock_;
  Participant participant_;
  Topic<tether_TeleopTarget> target_topic_;
  Topic<tether_WrenchFeedback> wrench_topic_;
  Topic<tether_RobotStatus> status_topic_;
  Writer<tether_WrenchFeedback> wrench_writer_;
  Writer<tether_RobotStatus> status_writer_;
  std::mutex mutex_;
  std::uint64_t targets_ = 0, wrench_seq_ = 0, status_seq_ = 0;
  double last_x_d_ = 0.6;
  std::atomic<bool> stop_{false};
  std::thread status_thread_;
  Reader<tether_TeleopTarget> target_reader_;  // last: destroyed first
};

// Forwards to the DDS link and keeps what was sent, to check every echo against it.
class RecordingLink final : public OperatorLink {
 public:
  explicit RecordingLink(OperatorLink& inner) : inner_(inner) {}
  void publishTarget(const TargetCommand& t) override {
    sent_[t.seq] = t;
    inner_.publishTarget(t);
  }
  bool takeWrench(WrenchSample& out) override {
    if (!inner_.takeWrench(out)) return false;
    received_.push_back(out);
    return true;
  }
  bool takeRobotPose(RobotPoseSample& out) override { return inner_.takeRobotPose(out); }
  std::string describe() const override { return inner_.describe(); }
  std::map<std::uint64_t, TargetCommand> sent_;
  std::vector<WrenchSample> received_;

 private:
  OperatorLink& inner_;
};

struct PeerRun {
  std::vector<WrenchSample> wrenches;
  std::map<std::uint64_t, TargetCommand> sent;
  std::uint64_t nan_rejects = 0;
  bool forces_finite = true;
};

PeerRun runAgainstPeer(const std::string& robot, const LinkImpairment& impairment, double seconds) {
  SpringWallRobotPeer peer(robot);
  SteadyClock clock;
  PushParameters push;
  push.target_force_n = 3.0;
  auto human = std::make_shared<HumanOperatorModel>(HandParameters{}, push);
  SimDevice device(clock, SimDeviceParameters{}, human);
  DdsOperatorLink dds(clock, {kDomain, robot, impairment, SecurityOptions{}});
  RecordingLink link(dds);
  HapticLoopParameters p;
  p.coupling.scale = 3.0;
  p.rendering.scale = 0.15;
  HapticLoop loop(clock, device, link, p);
  device.open();
  PeerRun run;
  const TimeNs end = clock.now() + secondsToNs(seconds);
  for (TimeNs next = clock.now(); next < end; next += 1'000'000) {
    clock.sleepUntil(next);
    loop.tick();
    run.forces_finite = run.forces_finite && loop.state().force_device.allFinite();
  }
  run.wrenches = link.received_;
  run.sent = link.sent_;
  run.nan_rejects = dds.wrenchRejects()[RejectReason::kNotANumber];
  return run;
}

TEST(DdsOperatorLink, EveryEchoMatchesATargetWeSentAndItsWallForce) {
  const PeerRun run = runAgainstPeer("optest", LinkImpairment{}, 4.0);
  ASSERT_GT(run.wrenches.size(), 500u) << "the robot peer's wrenches did not arrive";
  bool touched_wall = false;
  for (const WrenchSample& w : run.wrenches) {
    const auto sent = run.sent.find(w.applied_target_seq);
    ASSERT_NE(sent, run.sent.end()) << "echo of a target never sent: " << w.applied_target_seq;
    EXPECT_EQ(w.applied_target_stamp_ns, sent->second.stamp_ns);
    // Doubles cross the wire bit for bit: the force is exactly the wall's for that target.
    EXPECT_EQ(w.force_world.x(), wallForce(sent->second.x_d_world.x()));
    EXPECT_GE(w.received_ns, sent->second.stamp_ns);
    touched_wall = touched_wall || w.force_world.x() < -1.0;
  }
  EXPECT_TRUE(touched_wall) << "the simulated operator never pushed on the wall";
  EXPECT_EQ(run.nan_rejects, 1u);  // the peer's one NaN wrench, dropped and counted
  EXPECT_TRUE(run.forces_finite);
}

TEST(DdsOperatorLink, DownlinkDelayHoldsEveryWrenchBack) {
  LinkImpairment impairment;
  impairment.down = parseImpairment("delay=30ms");
  const PeerRun run = runAgainstPeer("optestdelay", impairment, 3.0);
  ASSERT_GT(run.wrenches.size(), 200u);
  for (const WrenchSample& w : run.wrenches) {
    // Round trip = uplink (none) + robot + 30 ms downlink: never less than the delay.
    ASSERT_GE(w.received_ns - w.applied_target_stamp_ns, 30'000'000);
  }
}

}  // namespace
}  // namespace tether

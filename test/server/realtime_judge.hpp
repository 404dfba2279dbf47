#pragma once
// What a real-time test asks of the machine, judged by the MPC rate it reached: a test that
// tracks a target over DDS measures the MPC rate robot_server reports (RobotStatus.mpc_rate_hz,
// over one-second windows) while it streams, and gives the robot time and tolerance from it.
//
// The model: the MPC is a real-time iteration (one Gauss-Newton step per call), so reaching a
// target takes a number of MPC updates, not a time: the robot gets max(nominal time,
// kSettleUpdates / f_mpc) to settle. The WBC follows a policy computed from a state up to two MPC
// periods old (one computing, up to one waiting), so a target moving at speed v is followed with
// up to v * 2 / f_mpc more error. A static target keeps the nominal tolerance. Below kMinMpcHz
// the tracking is not judged: the test skips, saying what the machine reached.

#include <algorithm>
#include <chrono>
#include <thread>
#include <vector>

#include "common/clock.hpp"
#include "protocol/dds.hpp"
#include "protocol/idl/tether.h"
#include "test/server/operator_stub.hpp"

// Built with a sanitizer: the code runs several times slower, by design of the build.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define TETHER_TEST_SANITIZED 1
#else
#define TETHER_TEST_SANITIZED 0
#endif

namespace tether::test {

/// Tracking is judged only at or above this MPC rate (a machine slower than this cannot
/// teleoperate: a policy then ages past a fifth of a second).
constexpr double kMinMpcHz = 5.0;
/// MPC updates the robot gets to settle on a step of the target (measured on ServerSecure's 8 cm
/// step: 1.6 mm after 8 s at 84 Hz, and after 100 updates, 13.3 s, at 7.6 Hz with the test on one
/// core shared with six busy loops; 78 mm after 23 updates, 8 s at 2.9 Hz, in a slower run). A
/// normal machine (>= 12.5 Hz) keeps the nominal time.
constexpr double kSettleUpdates = 100.0;
/// The settling time is capped: at kMinMpcHz, 20 s.
constexpr double kMaxSettleSeconds = kSettleUpdates / kMinMpcHz;

/// The MPC rates robot_server reported while the test streamed: their median.
class MpcRateMeter {
 public:
  void add(const tether_RobotStatus& status) {
    if (status.mpc_rate_hz > 0.0 && status.seq != last_seq_) rates_.push_back(status.mpc_rate_hz);
    last_seq_ = status.seq;
  }
  /// 0 before any report.
  double median() const {
    if (rates_.empty()) return 0.0;
    std::vector<double> r = rates_;
    std::nth_element(r.begin(), r.begin() + static_cast<long>(r.size() / 2), r.end());
    return r[r.size() / 2];
  }
  bool enough() const { return median() >= kMinMpcHz; }

 private:
  std::vector<double> rates_;
  unsigned long long last_seq_ = 0;
};

/// Seconds to stream a step target before judging, at the measured MPC rate.
inline double settleSeconds(double nominal_s, double mpc_hz) {
  if (mpc_hz <= 0.0) return nominal_s;
  return std::clamp(kSettleUpdates / mpc_hz, nominal_s, std::max(nominal_s, kMaxSettleSeconds));
}

/// The end-effector error allowed: the nominal one, plus the lag behind a target moving at
/// target_speed (m/s) through a policy two MPC periods old.
inline double trackingBound(double nominal_m, double target_speed, double mpc_hz) {
  return nominal_m + target_speed * 2.0 / std::max(mpc_hz, kMinMpcHz);
}

/// Streams the target goal (500 Hz) for the nominal time, or longer when the measured MPC rate
/// needs it (settleSeconds), reading the statuses meanwhile; `status` is the last one. Returns the
/// seconds streamed.
inline double streamUntilSettled(Writer<tether_TeleopTarget>& targets,
                                 Reader<tether_RobotStatus>& statuses, const double (&goal)[3],
                                 double nominal_s, MpcRateMeter& meter,
                                 tether_RobotStatus& status) {
  SteadyClock clock;
  const TimeNs start = clock.now();
  const TargetStreamer stream(targets, goal);
  for (;;) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    if (statuses.takeLatest(status)) meter.add(status);
    const double elapsed = nsToSeconds(clock.now() - start);
    if (elapsed >= settleSeconds(nominal_s, meter.median())) return elapsed;
  }
}

}  // namespace tether::test

// Walking while teleoperating, end to end in lockstep on the in-process simulator with the deployed
// settings and walk.enabled: a target beyond the arm's reach walks the base after it on a trot, the
// end effector tracking the target on the way; a target behind turns the robot around; a 2 m
// excursion and back. Every figure is the simulator's ground truth.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "test/server/server_test_util.hpp"

namespace tether {
namespace {

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1))];
}

/// Along a distance at speed, speeding up and slowing down over ramp seconds (smoothstep
/// velocity): how far along at time tau, and how fast.
struct Ramped {
  double position = 0.0, velocity = 0.0;
};
Ramped rampedMotion(double distance, double speed, double ramp, double tau) {
  const double total = distance / speed + ramp;
  auto up = [&](double t) {
    const double s = std::clamp(t / ramp, 0.0, 1.0);
    return Ramped{speed * ramp * (s * s * s - 0.5 * s * s * s * s),
                  speed * s * s * (3.0 - 2.0 * s)};
  };
  if (tau <= 0.0) return {};
  if (tau >= total) return {distance, 0.0};
  if (tau < ramp) return up(tau);
  if (tau > total - ramp) {
    const Ramped r = up(total - tau);
    return {distance - r.position, r.velocity};
  }
  return {up(ramp).position + speed * (tau - ramp), speed};
}

/// What a walk showed, from the simulator's ground truth after every WBC tick.
struct WalkTrial {
  std::vector<double> walking_errors;  // m, |ee - x_d| while the gait runs
  double max_slip = 0.0;               // m, a stance foot's horizontal travel since touch-down
  double min_height = 1e9;             // m, the base
  double max_tilt = 0.0;               // rad
  Eigen::Vector3d base = Eigen::Vector3d::Zero();
  double yaw = 0.0;
  double end_error = 0.0;  // m, |ee - x_d| at the end
  bool walking_at_end = true;
  std::uint64_t walks = 0;
  std::uint64_t qp_failures = 0, mpc_failures = 0;
  double settled_at = std::nan("");   // s since the target started: standing, within 3 cm for good
  std::vector<double> walking_force;  // N, |the F/T contact force| while the gait runs (free space)
};

using TargetPath = std::function<void(double tau, Eigen::Vector3d& x, Eigen::Vector3d& v)>;

WalkTrial walk(const TargetPath& path, double seconds, bool tool_inertia = true) {
  ServerSettings settings = test::serverSettingsFor(test::kQuadrupedUrdf);
  settings.walk.enabled = true;
  settings.walk.tool_inertia = tool_inertia;
  SimSettings sim = test::simSettingsFor(*settings.robot);
  sim.block_enabled = false;  // the contact experiments' block stands 0.9 m ahead
  test::LockstepRig rig(settings, sim, true);
  rig.run(0.5);
  const double t0 = rig.now();
  const std::vector<std::string>& feet = rig.world().settings().foot_links;
  std::vector<Eigen::Vector3d> touchdown(feet.size());
  std::vector<bool> was_contact(feet.size(), true);
  for (std::size_t k = 0; k < feet.size(); ++k) {
    touchdown[k] = rig.world().linkPose(feet[k]).translation;
  }
  WalkTrial out;
  rig.run(
      seconds,
      [&](double t) {
        Eigen::Vector3d x, v;
        path(t - t0, x, v);
        rig.send(x, v);
      },
      [&] {
        const double error = (rig.eePosition() - rig.server().lastTick().x_d).norm();
        const bool walking = rig.server().follower()->walking();
        if (walking) {
          out.walking_errors.push_back(error);
          out.walking_force.push_back(rig.server().lastTick().contact_force.norm());
        }
        if (walking || error > 0.03) {
          out.settled_at = std::nan("");
        } else if (std::isnan(out.settled_at)) {
          out.settled_at = rig.now() - t0;
        }
        const Transform base = rig.world().linkPose("base");
        out.min_height = std::min(out.min_height, base.translation.z());
        out.max_tilt =
            std::max(out.max_tilt, std::acos(std::clamp(base.rotation(2, 2), -1.0, 1.0)));
        const SimState& state = rig.world().state();
        for (std::size_t k = 0; k < feet.size(); ++k) {
          const Eigen::Vector3d p = rig.world().linkPose(feet[k]).translation;
          const bool contact = state.feet[k].in_contact;
          if (contact && !was_contact[k]) touchdown[k] = p;
          if (contact) out.max_slip = std::max(out.max_slip, (p - touchdown[k]).head<2>().norm());
          was_contact[k] = contact;
        }
        out.end_error = error;
      });
  const Transform base = rig.world().linkPose("base");
  out.base = base.translation;
  out.yaw = std::atan2(base.rotation(1, 0), base.rotation(0, 0));
  out.walking_at_end = rig.server().follower()->walking();
  out.walks = rig.server().follower()->walksStarted();
  out.qp_failures = rig.server().counters().qp_failures;
  out.mpc_failures = rig.server().mpc()->numFailures();
  return out;
}

/// The nominal end effector (the hold's x_d of an unmoved robot).
const Eigen::Vector3d kEe(0.766, 0.0, 0.981);

/// A straight line from the end effector's start, at speed with 1 s ramps.
TargetPath line(const Eigen::Vector3d& offset, double speed) {
  return [offset, speed](double tau, Eigen::Vector3d& x, Eigen::Vector3d& v) {
    const Ramped r = rampedMotion(offset.norm(), speed, 1.0, tau);
    x = kEe + r.position * offset.normalized();
    v = r.velocity * offset.normalized();
  };
}

void expectStanding(const WalkTrial& w) {
  EXPECT_GT(w.min_height, 0.8 * 0.55);  // no fall: the base near its standing height, level
  EXPECT_LT(w.max_tilt, 0.2);
  EXPECT_LT(w.max_slip, 0.02);
  EXPECT_FALSE(w.walking_at_end);
  EXPECT_EQ(w.qp_failures, 0u);
  EXPECT_EQ(w.mpc_failures, 0u);
}

TEST(TeleopLockstepWalk, WalkingAfterATargetAtAThirdOfAMetrePerSecondTheEndEffectorKeepsUp) {
  for (const Eigen::Vector3d& offset :
       {Eigen::Vector3d(1.2, 0.0, 0.0), Eigen::Vector3d(0.0, 1.0, 0.0)}) {
    const WalkTrial w = walk(line(offset, 0.3), 7.5);
    const double median = percentile(w.walking_errors, 0.5),
                 p90 = percentile(w.walking_errors, 0.9);
    std::printf(
        "target %.1f m %s at 0.3 m/s: walking %.2f s, end-effector error median %.4f m, p90 %.4f "
        "m; base at (%.3f, %.3f); stance foot slip %.4f m, lowest base %.3f m, tilt %.3f rad\n",
        offset.norm(), offset.x() > 0 ? "ahead" : "to the left",
        0.0025 * static_cast<double>(w.walking_errors.size()), median, p90, w.base.x(), w.base.y(),
        w.max_slip, w.min_height, w.max_tilt);
    EXPECT_LE(median, 0.02);
    EXPECT_LE(p90, 0.04);
    EXPECT_GT(w.walking_errors.size(), 800u);  // it walked for 2 s and more
    // Facing the target (ahead: straight on; to the left: turned towards it), which is at the
    // arm's nominal reach again.
    const Eigen::Vector2d target = kEe.head<2>() + offset.head<2>();
    const Eigen::Vector2d nominal_ee =
        w.base.head<2>() + Eigen::Rotation2Dd(w.yaw).toRotationMatrix() * kEe.head<2>();
    EXPECT_LT((nominal_ee - target).norm(), 0.05);
    EXPECT_GT(w.base.head<2>().norm(), 0.4);
    EXPECT_LT(w.end_error, 0.01);
    EXPECT_EQ(w.walks, 1u);
    expectStanding(w);
  }
}

TEST(TeleopLockstepWalk, TheOperatorFeelsLessOfTheGaitWithTheToolsInertiaRemoved) {
  // In free space the F/T sensor feels only the tool's weight and inertia: the weight is removed
  // either way, the inertial force of the gait's accelerations only with walk.tool_inertia.
  const TargetPath ahead = line(Eigen::Vector3d(1.0, 0.0, 0.0), 0.3);
  const WalkTrial with = walk(ahead, 5.0, true), without = walk(ahead, 5.0, false);
  const double p90_with = percentile(with.walking_force, 0.9);
  const double p90_without = percentile(without.walking_force, 0.9);
  std::printf(
      "free-space force while walking, p90: %.3f N with the tool's inertia removed, %.3f N "
      "without\n",
      p90_with, p90_without);
  EXPECT_GT(p90_without, 0.2);  // the gait shakes the tool
  EXPECT_LT(p90_with, 0.6 * p90_without);
}

TEST(TeleopLockstepWalk, ATargetBehindTheRobotTurnsItAround) {
  // The target swings around the robot at 0.8 m from the base, 150 degrees to its left-behind.
  const double radius = 0.8, angle = 150.0 * M_PI / 180.0, seconds = 5.0;
  const TargetPath arc = [&](double tau, Eigen::Vector3d& x, Eigen::Vector3d& v) {
    const Ramped r = rampedMotion(angle, 1.2 * angle / seconds, 1.0, tau);
    x = Eigen::Vector3d(radius * std::cos(r.position), radius * std::sin(r.position), kEe.z());
    v = radius * r.velocity * Eigen::Vector3d(-std::sin(r.position), std::cos(r.position), 0.0);
  };
  const WalkTrial w = walk(arc, seconds + 5.0);
  std::printf(
      "target behind: base yaw %.3f rad at (%.3f, %.3f), end-effector error %.4f m, walked "
      "%.2f s\n",
      w.yaw, w.base.x(), w.base.y(), w.end_error,
      0.0025 * static_cast<double>(w.walking_errors.size()));
  const Eigen::Vector2d target(radius * std::cos(angle), radius * std::sin(angle));
  // Facing the target, which is at the arm's nominal reach again.
  const double bearing = std::atan2(target.y() - w.base.y(), target.x() - w.base.x());
  EXPECT_LT(std::abs(std::remainder(w.yaw - bearing, 2.0 * M_PI)), 0.15);
  EXPECT_GT(w.yaw, 1.5);
  EXPECT_LT(w.end_error, 0.02);
  expectStanding(w);
}

TEST(TeleopLockstepWalk, ATwoMetreExcursionAndBackTakesLessThanTwentySeconds) {
  const double distance = 2.0, speed = 0.3;
  const double leg = distance / speed + 1.0;  // each way, with its ramps
  const TargetPath there_and_back = [&](double tau, Eigen::Vector3d& x, Eigen::Vector3d& v) {
    const bool back = tau > leg;
    const Ramped r = rampedMotion(distance, speed, 1.0, back ? tau - leg : tau);
    x = kEe + Eigen::Vector3d(back ? distance - r.position : r.position, 0.0, 0.0);
    v = Eigen::Vector3d(back ? -r.velocity : r.velocity, 0.0, 0.0);
  };
  const WalkTrial w = walk(there_and_back, 20.0);
  std::printf(
      "2 m and back: settled (standing, within 3 cm) %.2f s after the target left; walking "
      "error median %.4f m, p90 %.4f m; base back at (%.3f, %.3f)\n",
      w.settled_at, percentile(w.walking_errors, 0.5), percentile(w.walking_errors, 0.9),
      w.base.x(), w.base.y());
  EXPECT_LE(w.settled_at, 20.0);
  EXPECT_LT(w.base.head<2>().norm(), 0.1);
  expectStanding(w);
}

}  // namespace
}  // namespace tether

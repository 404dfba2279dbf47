#include "robot_server/teleop/base_follower.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include <spdlog/spdlog.h>

namespace tether {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kArriveYaw = 0.05;       // rad
constexpr double kStartYaw = 0.1;         // rad: more yaw to go starts the gait
constexpr double kMinBearingRange = 0.3;  // m: a target nearer the base does not turn it
constexpr double kArriveLag = 0.05;       // m: the base within it of its reference has arrived
constexpr double kSettleTime = 2.0;       // s: or the reference at rest this long

Eigen::Matrix2d planar(double yaw) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  return (Eigen::Matrix2d() << c, -s, s, c).finished();
}

/// The highest speed from which steps of dt, slowing by acceleration dt each, stop within distance:
/// v^2 / 2a + v dt / 2 <= distance.
double brakingSpeed(double distance, double acceleration, double dt) {
  const double half = 0.5 * acceleration * dt;
  return std::sqrt(half * half + 2.0 * acceleration * distance) - half;
}

/// One axis towards its goal at most at rate, braking in time at acceleration: the new rate.
double approach(double error, double rate, double max_rate, double acceleration, double dt) {
  const double wanted =
      std::copysign(std::min(max_rate, brakingSpeed(std::abs(error), acceleration, dt)), error);
  return rate + std::clamp(wanted - rate, -acceleration * dt, acceleration * dt);
}

/// p strictly inside the box (on a face is outside: where the reference is held).
bool within(const Eigen::AlignedBox2d& box, const Eigen::Vector2d& p) {
  return (p.array() > box.min().array()).all() && (p.array() < box.max().array()).all();
}

/// Where a segment first enters the box's inside: at s along it, through the face at `face` across
/// `axis` (-1: the segment starts inside).
struct BoxEntry {
  double s = kInf;  // infinity: the segment stays out (it may run along a face or leave one)
  int axis = -1;
  double face = 0.0;
};

/// The segment from p by d, s in [0, 1], against the box's open inside.
BoxEntry segmentEntry(const Eigen::AlignedBox2d& box, const Eigen::Vector2d& p,
                      const Eigen::Vector2d& d) {
  BoxEntry entry;
  double enter = 0.0, leave = 1.0;
  for (int i = 0; i < 2; ++i) {
    if (d(i) == 0.0) {
      if (p(i) <= box.min()(i) || p(i) >= box.max()(i)) return {};
      continue;
    }
    double a = (box.min()(i) - p(i)) / d(i), b = (box.max()(i) - p(i)) / d(i);
    double face = box.min()(i);
    if (a > b) {
      std::swap(a, b);
      face = box.max()(i);
    }
    if (a >= enter) {
      enter = a;
      entry.axis = i;
      entry.face = face;
    }
    leave = std::min(leave, b);
    if (enter >= leave) return {};
  }
  entry.s = enter;
  return entry;
}

/// p moved from `from` by s d, short of the box: on the entry's face exactly (p + s d rounds to
/// either side of it).
Eigen::Vector2d cutAt(const BoxEntry& entry, const Eigen::Vector2d& from,
                      const Eigen::Vector2d& d) {
  Eigen::Vector2d p = from + entry.s * d;
  if (entry.axis >= 0) p(entry.axis) = entry.face;
  return p;
}

/// A point inside the box by a rounding put on its nearest face.
Eigen::Vector2d ontoNearestFace(const Eigen::AlignedBox2d& box, Eigen::Vector2d p) {
  const Eigen::Array2d to_min = p.array() - box.min().array(),
                       to_max = box.max().array() - p.array();
  const Eigen::Array2d nearest = to_min.min(to_max);
  const int axis = nearest(0) <= nearest(1) ? 0 : 1;
  p(axis) = to_min(axis) <= to_max(axis) ? box.min()(axis) : box.max()(axis);
  return p;
}

}  // namespace

BaseFollower::BaseFollower(std::shared_ptr<WalkPlanBoard> board, double dt)
    : board_(std::move(board)), model_(board_->model()), settings_(model_.settings), dt_(dt) {}

void BaseFollower::reset() {
  started_ = false;
  walking_ = false;
  driven_this_walk_ = false;
  plan_.trot = GaitWindow{kInf};
  keep_out_ = Eigen::AlignedBox2d();  // judged again from the restarted reference
}

const WalkPlan& BaseFollower::update(double t, const BaseMeasurement& base,
                                     const Eigen::Matrix3Xd& feet, const Eigen::Vector3d& x_d,
                                     const Eigen::Vector3d& v_d, const BaseDrive& drive) {
  if (!started_) {
    started_ = true;
    plan_.base.pose = base.pose;
    plan_.base.rate.setZero();
    plan_.goal = base.pose;
    at_rest_since_ = t;
  }
  plan_.t = t;
  plan_.base_measured = base.pose;
  plan_.base_velocity = base.velocity;
  commanded_ = !drive.halt && !drive.command.isZero(0.0);
  const Eigen::Vector2d previous_reference = plan_.base.pose.head<2>();
  judgeKeepOut(drive.keep_out, previous_reference);
  if (drive.halt) {
    if (!scheduleDrive(t, base, drive)) scheduleGait(t, base);
    brakeReference();
  } else if (commanded_) {
    // Driven: the gait at once, and the heading and the yaw rate the operator's (the goal's
    // heading turns at the commanded rate, the reference's after it). The translation
    // follows where the target will be, which the station carries with the command (its
    // velocity in v_d): the base then leads the hand as when it follows the target, where
    // integrating the command alone left it as far behind as it lagged its reference.
    scheduleDrive(t, base, drive);
    const double yaw_rate = std::clamp(drive.command.z(), -settings_.yaw_rate, settings_.yaw_rate);
    plan_.goal.z() += yaw_rate * dt_;
    aimGoal(x_d + settings_.preview_time * v_d);
    if (!drive.keep_out.isEmpty()) keepOut(drive.keep_out, previous_reference);
    moveReference(t, base);
  } else {
    aimGoal(x_d + settings_.preview_time * v_d);
    // The goal short of the keep-out before the gait judges what is left to walk.
    if (!drive.keep_out.isEmpty()) keepOut(drive.keep_out, previous_reference);
    scheduleGait(t, base);
    moveReference(t, base);
  }
  if (!drive.keep_out.isEmpty()) keepOut(drive.keep_out, previous_reference);
  if (escaping_keep_out_ && !within(drive.keep_out, plan_.base.pose.head<2>())) {
    escaping_keep_out_ = false;
    spdlog::info(
        "robot_server: walk: the base reference is out of the keep-out; held out of it from here");
  }
  trackFeet(t, feet);
  board_->publish(plan_);
  return plan_;
}

void BaseFollower::aimGoal(const Eigen::Vector3d& x_d) {
  const Eigen::Vector2d target = x_d.head<2>();
  const Eigen::Vector3d& goal = plan_.goal;
  const Eigen::Vector2d off_reach =
      planar(goal.z()).transpose() * (target - goal.head<2>()) - model_.ee_offset;
  // Standing, a target within the comfortable reach moves nothing; walking, the goal follows it.
  if (!walking_ && off_reach.norm() <= settings_.reach_radius) return;
  const Eigen::Vector3d& ref = plan_.base.pose;
  const Eigen::Vector2d from_base = planar(ref.z()).transpose() * (target - ref.head<2>());
  double yaw = goal.z();
  // After the operator drove the base this walk, the heading is the operator's: the base settles
  // under the target without turning to it.
  if (from_base.norm() > kMinBearingRange && !driven_this_walk_) {
    const double bearing = std::atan2(from_base.y(), from_base.x());
    const double heading = ref.z() + bearing;
    if (std::abs(std::remainder(heading - goal.z(), 2.0 * M_PI)) > settings_.face_bearing) {
      yaw = heading;
    }
  }
  plan_.goal.z() = yaw;
  plan_.goal.head<2>() = target - planar(yaw) * model_.ee_offset;
}

void BaseFollower::scheduleGait(double t, const BaseMeasurement& base) {
  const Eigen::Vector3d& ref = plan_.base.pose;
  const double distance = (plan_.goal.head<2>() - ref.head<2>()).norm();
  const double yaw_error = std::abs(plan_.goal.z() - ref.z());
  const bool must_move = distance > settings_.start_distance || yaw_error > kStartYaw;
  GaitWindow& trot = plan_.trot;
  if (!walking_) {
    if (!must_move) return;
    startWalk(t);
    spdlog::info(
        "robot_server: walk: the target left the arm's reach; stepping {:.2f} m, turning {:.2f} "
        "rad to ({:.2f}, {:.2f}, yaw {:.2f})",
        distance, plan_.goal.z() - ref.z(), plan_.goal.x(), plan_.goal.y(), plan_.goal.z());
    return;
  }
  if (trot.stop < kInf) {  // stopping
    if (t >= trot.stop) {
      stand(base);
    } else if (must_move && trot.stop > t + settings_.lead_time) {
      trot.stop = kInf;  // on again before the stop came
    }
    return;
  }
  const bool at_rest = plan_.base.rate.norm() < 1e-9;
  if (!at_rest || must_move) at_rest_since_ = t;
  const double lag = (base.pose.head<2>() - ref.head<2>()).norm();
  const bool reference_arrived =
      distance < settings_.arrive_distance && yaw_error < kArriveYaw && at_rest;
  if (!reference_arrived) return;
  if (lag > kArriveLag && t - at_rest_since_ < kSettleTime) return;
  stopOnCycleBoundary(t);
}

void BaseFollower::judgeKeepOut(const Eigen::AlignedBox2d& keep_out,
                                const Eigen::Vector2d& reference) {
  if (keep_out.min() == keep_out_.min() && keep_out.max() == keep_out_.max()) return;
  keep_out_ = keep_out;
  escaping_keep_out_ = !keep_out.isEmpty() && within(keep_out, reference);
  if (escaping_keep_out_) {
    spdlog::info(
        "robot_server: walk: the base reference ({:.2f}, {:.2f}) starts inside the keep-out "
        "({:.2f}, {:.2f}) to ({:.2f}, {:.2f}); let out, then held out",
        reference.x(), reference.y(), keep_out.min().x(), keep_out.min().y(), keep_out.max().x(),
        keep_out.max().y());
  }
}

void BaseFollower::keepOut(const Eigen::AlignedBox2d& keep_out,
                           const Eigen::Vector2d& previous_reference) {
  if (escaping_keep_out_) return;
  Eigen::Vector3d& ref = plan_.base.pose;
  const Eigen::Vector2d to_goal = plan_.goal.head<2>() - previous_reference;
  const BoxEntry goal_entry = segmentEntry(keep_out, previous_reference, to_goal);
  if (goal_entry.s < kInf) plan_.goal.head<2>() = cutAt(goal_entry, previous_reference, to_goal);
  const Eigen::Vector2d step = ref.head<2>() - previous_reference;
  const BoxEntry step_entry = segmentEntry(keep_out, previous_reference, step);
  if (step_entry.s < kInf) {
    ref.head<2>() = cutAt(step_entry, previous_reference, step);
    plan_.base.rate.head<2>().setZero();
  }
  // A step's end within rounding of a face, which the entry's arithmetic missed.
  if (within(keep_out, ref.head<2>())) {
    ref.head<2>() = ontoNearestFace(keep_out, ref.head<2>());
    plan_.base.rate.head<2>().setZero();
  }
  if (within(keep_out, plan_.goal.head<2>())) {
    plan_.goal.head<2>() = ontoNearestFace(keep_out, plan_.goal.head<2>());
  }
}

void BaseFollower::startWalk(double t) {
  walking_ = true;
  ++walks_started_;
  plan_.trot = GaitWindow{t + settings_.lead_time};
}

void BaseFollower::stand(const BaseMeasurement& base) {
  walking_ = false;
  driven_this_walk_ = false;
  plan_.trot = GaitWindow{kInf};
  spdlog::info("robot_server: walk: standing at ({:.2f}, {:.2f}, yaw {:.2f})", base.pose.x(),
               base.pose.y(), base.pose.z());
}

void BaseFollower::stopOnCycleBoundary(double t) {
  GaitWindow& trot = plan_.trot;
  const double period = model_.gait->settings().period;
  const double cycles = std::ceil((t + settings_.lead_time - trot.start) / period);
  trot.stop = std::min(trot.stop, trot.start + std::max(1.0, cycles) * period);
}

bool BaseFollower::scheduleDrive(double t, const BaseMeasurement& base, const BaseDrive& drive) {
  GaitWindow& trot = plan_.trot;
  if (commanded_) {
    const Eigen::Vector3d& c = drive.command;
    // Driven too late to cancel a stop (within the lead time of it), the trot stopped: it starts
    // again, a lead time on.
    if (walking_ && t >= trot.stop) stand(base);
    if (!walking_) {
      startWalk(t);
      spdlog::info(
          "robot_server: walk: the operator drives the base at ({:.2f}, {:.2f}) m/s, {:.2f} rad/s "
          "(F_r); trotting",
          c.x(), c.y(), c.z());
    } else if (trot.stop < kInf && trot.stop > t + settings_.lead_time) {
      trot.stop = kInf;  // driven again before the stop came
    }
    driven_this_walk_ = true;
    at_rest_since_ = t;
    return true;
  }
  // Halted.
  if (!walking_) return true;
  if (t < trot.start) {  // scheduled, no foot lifted yet: the start is cancelled
    walking_ = false;
    driven_this_walk_ = false;
    trot = GaitWindow{kInf};
    spdlog::info("robot_server: walk: halted before the first step; standing");
    return true;
  }
  if (plan_.base.rate.isZero(0.0)) stopOnCycleBoundary(t);
  // The stop itself (and its line) as the gait's own schedule has it.
  return trot.stop >= kInf;
}

void BaseFollower::brakeReference() {
  Eigen::Vector3d& rate = plan_.base.rate;
  Eigen::Vector2d change = -rate.head<2>();
  const double max_change = settings_.acceleration * dt_;
  if (change.norm() > max_change) change *= max_change / change.norm();
  rate.head<2>() += change;
  const double max_yaw_change = settings_.yaw_acceleration * dt_;
  rate.z() += std::clamp(-rate.z(), -max_yaw_change, max_yaw_change);
  plan_.base.pose += rate * dt_;
  plan_.goal = plan_.base.pose;  // when the halt ends, the target's goal takes over from here
}

void BaseFollower::moveReference(double t, const BaseMeasurement& base) {
  Eigen::Vector3d& ref = plan_.base.pose;
  Eigen::Vector3d& rate = plan_.base.rate;
  const bool stepping = walking_ && t >= plan_.trot.start && t < plan_.trot.stop;
  // Yaw.
  const double yaw_error = plan_.goal.z() - ref.z();
  rate.z() =
      stepping ? approach(yaw_error, rate.z(), settings_.yaw_rate, settings_.yaw_acceleration, dt_)
               : 0.0;
  if (std::abs(rate.z() * dt_) >= std::abs(yaw_error)) {
    ref.z() = plan_.goal.z();
    rate.z() = 0.0;
  } else {
    ref.z() += rate.z() * dt_;
  }
  // Translation: not while much turning is left, nor while the base lags behind; a base ahead of
  // its reference (the arm pulling it on) takes the reference with it.
  Eigen::Vector2d to_goal = plan_.goal.head<2>() - ref.head<2>();
  double distance = to_goal.norm();
  if (distance > 0.0) {
    const Eigen::Vector2d direction = to_goal / distance;
    const double ahead = (base.pose.head<2>() - ref.head<2>()).dot(direction);
    if (ahead > 0.0) {
      ref.head<2>() += std::min(ahead, distance) * direction;
      to_goal = plan_.goal.head<2>() - ref.head<2>();
      distance = to_goal.norm();
    }
  }
  const double lag =
      distance > 0.0 ? (ref.head<2>() - base.pose.head<2>()).dot(to_goal) / distance : 0.0;
  const bool translate =
      stepping && std::abs(yaw_error) <= settings_.turn_in_place && lag <= settings_.max_lag;
  Eigen::Vector2d wanted = Eigen::Vector2d::Zero();
  if (translate && distance > 0.0) {
    wanted = to_goal / distance *
             std::min(settings_.speed, brakingSpeed(distance, settings_.acceleration, dt_));
  }
  Eigen::Vector2d change = wanted - rate.head<2>();
  const double max_change = settings_.acceleration * dt_;
  if (change.norm() > max_change) change *= max_change / change.norm();
  rate.head<2>() += change;
  if (rate.head<2>().norm() * dt_ >= distance) {
    ref.head<2>() = plan_.goal.head<2>();
    rate.head<2>().setZero();
  } else {
    ref.head<2>() += rate.head<2>() * dt_;
  }
}

void BaseFollower::trackFeet(double t, const Eigen::Matrix3Xd& feet) {
  for (int k = 0; k < model_.num_feet; ++k) {
    if (inContact(model_, plan_, k, t)) plan_.foot_start[k] = feet.col(k);
  }
}

}  // namespace tether

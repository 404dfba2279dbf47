#include "robot_server/teleop/walk_plan.hpp"

#include <algorithm>
#include <cmath>

namespace tether {
namespace {

constexpr SettingsField<WalkSettings> kWalkFields[] = {
    {"enabled", &WalkSettings::enabled},
    {"speed", &WalkSettings::speed, Bound{0.0, true, 1.0, false, "must be within (0, 1] m/s"}},
    {"acceleration", &WalkSettings::acceleration, Bound::positive()},
    {"yaw_rate", &WalkSettings::yaw_rate, Bound::positive()},
    {"yaw_acceleration", &WalkSettings::yaw_acceleration, Bound::positive()},
    {"reach_radius", &WalkSettings::reach_radius, Bound::positive()},
    {"face_bearing", &WalkSettings::face_bearing,
     Bound{0.0, true, M_PI, false, "must be within (0, pi] rad"}},
    {"turn_in_place", &WalkSettings::turn_in_place, Bound::positive()},
    {"start_distance", &WalkSettings::start_distance, Bound::positive()},
    {"arrive_distance", &WalkSettings::arrive_distance, Bound::positive()},
    {"lead_time", &WalkSettings::lead_time, Bound::positive()},
    {"preview_time", &WalkSettings::preview_time, Bound::nonNegative()},
    {"max_lag", &WalkSettings::max_lag, Bound::positive()},
    {"capture_gain", &WalkSettings::capture_gain, Bound::nonNegative()},
    {"max_step", &WalkSettings::max_step, Bound::positive()},
    {"base_position_weight", &WalkSettings::base_position_weight, Bound::nonNegative()},
    {"base_yaw_weight", &WalkSettings::base_yaw_weight, Bound::nonNegative()},
    {"base_velocity_weight", &WalkSettings::base_velocity_weight, Bound::nonNegative()},
    {"swing_position_gain", &WalkSettings::swing_position_gain, Bound::nonNegative()},
    {"tool_inertia", &WalkSettings::tool_inertia},
};

constexpr SettingsTable<WalkSettings> kWalkTable{"walk.", kWalkFields};

/// The rotation by yaw in the ground plane.
Eigen::Matrix2d planar(double yaw) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  return (Eigen::Matrix2d() << c, -s, s, c).finished();
}

}  // namespace

const SettingsTable<WalkSettings>& WalkSettings::table() {
  return kWalkTable;
}

void WalkSettings::validate() const {
  checkFields(kWalkTable, *this);
  if (!(arrive_distance < start_distance)) {
    throw std::invalid_argument("walk.arrive_distance must be < walk.start_distance (got " +
                                describeSetting(arrive_distance) + " and " +
                                describeSetting(start_distance) + ")");
  }
}

WalkSettings readWalkSettings(const ConfigNode& walk) {
  WalkSettings s;
  readValidated(walk, WalkSettings::table(), s);
  return s;
}

BasePose2 baseReference(const WalkPlan& plan, double t) {
  BasePose2 out = plan.base;
  const double tau = std::max(0.0, t - plan.t);
  // Translation: on along the rate, up to the goal.
  const Eigen::Vector2d to_goal = plan.goal.head<2>() - plan.base.pose.head<2>();
  const double speed = plan.base.rate.head<2>().norm();
  if (speed > 0.0) {
    const double travel = std::min(speed * tau, to_goal.norm());
    out.pose.head<2>() += travel / speed * plan.base.rate.head<2>();
    if (speed * tau >= to_goal.norm()) out.rate.head<2>().setZero();
  }
  const double yaw_to_goal = plan.goal.z() - plan.base.pose.z();
  const double yaw_rate = plan.base.rate.z();
  if (yaw_rate != 0.0) {
    const double turn = std::min(std::abs(yaw_rate) * tau, std::abs(yaw_to_goal));
    out.pose.z() += std::copysign(turn, yaw_rate);
    if (std::abs(yaw_rate) * tau >= std::abs(yaw_to_goal)) out.rate.z() = 0.0;
  }
  return out;
}

bool inContact(const WalkModel& model, const WalkPlan& plan, int foot, double t) {
  return model.gait->footPhase(foot, t, plan.trot).contact;
}

Eigen::Vector3d foothold(const WalkModel& model, const WalkPlan& plan, int foot,
                         double t_touchdown) {
  const BasePose2 base = baseReference(plan, t_touchdown);
  const Eigen::Vector3d planned = plan.base_measured + (base.pose - plan.base.pose);
  const Eigen::Vector2d nominal = planned.head<2>() + planar(planned.z()) * model.foot_offset[foot];
  const GaitSettings& gait = model.gait->settings();
  const double stance = gait.duty * gait.period;
  const Eigen::Vector2d v_ref = base.rate.head<2>();
  const Eigen::Vector2d v_now = baseReference(plan, plan.t).rate.head<2>();
  Eigen::Vector2d step = 0.5 * stance * v_ref + model.settings.capture_gain *
                                                    (plan.base_velocity - v_now) *
                                                    std::sqrt(model.com_height / model.gravity);
  const double reach = step.norm();
  if (reach > model.settings.max_step) step *= model.settings.max_step / reach;
  const Eigen::Vector2d xy = nominal + step;
  return Eigen::Vector3d(xy.x(), xy.y(), plan.foot_start[foot].z());
}

SwingFootReference swingPath(const WalkModel& model, const WalkPlan& plan, int foot, double t) {
  const GaitSchedule& gait = *model.gait;
  if (gait.footPhase(foot, t, plan.trot).contact) {
    SwingFootReference out;  // only a swing's path is read
    out.position = plan.foot_start[foot];
    return out;
  }
  const SwingTimes times = gait.swingTimes(foot, t, plan.trot);
  const double period = gait.settings().period;
  const double previous_touchdown = times.touchdown - period;
  const bool previous_in_plan =
      previous_touchdown > plan.t && times.liftoff - period >= plan.trot.start - 1e-9 * period;
  const Eigen::Vector3d liftoff =
      previous_in_plan ? foothold(model, plan, foot, previous_touchdown) : plan.foot_start[foot];
  return gait.swingFootReference(foot, t, plan.trot, liftoff,
                                 foothold(model, plan, foot, times.touchdown));
}

}  // namespace tether

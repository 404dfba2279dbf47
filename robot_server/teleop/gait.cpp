#include "robot_server/teleop/gait.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace tether {
namespace {

// Phases within this fraction of a cycle of a boundary snap to it, so node times that are exact
// multiples of the half period in decimal (0.3 s of 0.6 s) land on the intended side.
constexpr double kPhaseTolerance = 1e-9;

/// Position in the cycle, in [0, 1), of a pair whose swing starts at offset (fraction of a cycle).
double cyclePhase(double t, double start_time, double period, double offset) {
  const double cycles = (t - start_time) / period - offset;
  const double phase = cycles - std::floor(cycles + kPhaseTolerance);
  return phase < 0.0 ? 0.0 : phase;
}

constexpr SettingsField<GaitSettings> kGaitFields[] = {
    {"gait_period", &GaitSettings::period, Bound::positive()},
    {"gait_duty", &GaitSettings::duty,
     Bound{0.5, false, 1.0, true, "must be in [0.5, 1) (a trot without flight phase)"}},
    {"swing_height", &GaitSettings::swing_height, Bound::positive()},
    {"swing_position_gain", &GaitSettings::swing_position_gain, Bound::nonNegative()},
    {"gait_start_time", &GaitSettings::start_time},  // any finite time
};

constexpr SettingsTable<GaitSettings> kGaitTable{"legged_manipulator.", kGaitFields};

}  // namespace

GaitType parseGaitType(const std::string& name) {
  if (name == "standing") return GaitType::kStanding;
  if (name == "trot") return GaitType::kTrot;
  throw std::invalid_argument("unknown gait '" + name + "' (expected standing or trot)");
}

const SettingsTable<GaitSettings>& GaitSettings::table() {
  return kGaitTable;
}

void GaitSettings::validate() const {
  checkFields(kGaitTable, *this);
}

double swingHeight(double height, double s) {
  const double a = s * (1.0 - s);
  return 64.0 * height * a * a * a;
}

double swingHeightRate(double height, double s) {
  const double a = s * (1.0 - s);
  return 192.0 * height * a * a * (1.0 - 2.0 * s);
}

double swingHeightCurvature(double height, double s) {
  const double a = s * (1.0 - s);
  const double b = 1.0 - 2.0 * s;
  return 384.0 * height * a * (b * b - a);
}

GaitSchedule::GaitSchedule(const GaitSettings& settings, std::vector<int> foot_group)
    : settings_(settings), foot_group_(std::move(foot_group)) {
  settings_.validate();
  for (const int g : foot_group_) {
    if (g < -1) throw std::invalid_argument("gait: a foot's group must be >= -1");
    num_groups_ = std::max(num_groups_, g + 1);
  }
  if (settings_.type != GaitType::kTrot) return;
  if (num_groups_ < 2) {
    throw std::invalid_argument(
        "gait: a trot needs two or more gait groups of feet (the robot profile's gait_groups)");
  }
  if (1.0 - settings_.duty > 1.0 / num_groups_ + kPhaseTolerance) {
    throw std::invalid_argument(
        "gait: with " + std::to_string(num_groups_) +
        " gait groups the duty must be >= " + std::to_string(1.0 - 1.0 / num_groups_) +
        " (one group in the air at a time), not " + std::to_string(settings_.duty));
  }
}

std::vector<int> GaitSchedule::footGroups(int num_feet,
                                          const std::vector<std::vector<int>>& groups) {
  std::vector<int> out(static_cast<std::size_t>(std::max(num_feet, 0)), -1);
  for (std::size_t g = 0; g < groups.size(); ++g) {
    for (const int foot : groups[g]) {
      if (foot < 0 || foot >= num_feet || out[static_cast<std::size_t>(foot)] != -1) {
        throw std::invalid_argument("gait: foot " + std::to_string(foot) +
                                    " is not a foot or is in two gait groups");
      }
      out[static_cast<std::size_t>(foot)] = static_cast<int>(g);
    }
  }
  return out;
}

double GaitSchedule::swingDuration() const {
  return settings_.type == GaitType::kTrot ? (1.0 - settings_.duty) * settings_.period : 0.0;
}

FootPhase GaitSchedule::footPhase(int foot, double t) const {
  if (foot < 0) throw std::invalid_argument("gait: foot must be >= 0");
  if (settings_.type == GaitType::kStanding) return {};
  return footPhase(foot, t, GaitWindow{settings_.start_time});
}

FootPhase GaitSchedule::footPhase(int foot, double t, const GaitWindow& window) const {
  if (foot < 0) throw std::invalid_argument("gait: foot must be >= 0");
  FootPhase out;
  if (static_cast<std::size_t>(foot) >= foot_group_.size()) {
    throw std::invalid_argument("gait: foot " + std::to_string(foot) + " not in [0, " +
                                std::to_string(foot_group_.size()) + ")");
  }
  const int group = foot_group_[static_cast<std::size_t>(foot)];
  if (group < 0) return out;  // never swings
  const double T = settings_.period;
  if (t < window.start - kPhaseTolerance * T) return out;  // standing until the start
  if (t >= window.stop - kPhaseTolerance * T) return out;  // and from the stop on
  // Group 0 swings first, in [0, 1 - duty) of the cycle; group g a fraction g / G later.
  const double offset = static_cast<double>(group) / num_groups_;
  const double phase = cyclePhase(t, window.start, T, offset);
  const double swing = 1.0 - settings_.duty;
  if (phase < swing - kPhaseTolerance) {
    out.contact = false;
    out.swing_phase = phase / swing;
  }
  return out;
}

SwingTimes GaitSchedule::swingTimes(int foot, double t, const GaitWindow& window) const {
  const FootPhase p = footPhase(foot, t, window);
  const double T = trotSwingDuration();
  SwingTimes out;
  out.liftoff = t - p.swing_phase * T;
  out.touchdown = out.liftoff + T;
  return out;
}

double GaitSchedule::swingHeightReference(int foot, double t) const {
  const FootPhase p = footPhase(foot, t);
  return p.contact ? 0.0 : swingHeight(settings_.swing_height, p.swing_phase);
}

double GaitSchedule::swingVelocityReference(int foot, double t) const {
  const FootPhase p = footPhase(foot, t);
  return p.contact ? 0.0 : swingHeightRate(settings_.swing_height, p.swing_phase) / swingDuration();
}

double GaitSchedule::swingAccelerationReference(int foot, double t) const {
  const FootPhase p = footPhase(foot, t);
  if (p.contact) return 0.0;
  const double T = swingDuration();
  return swingHeightCurvature(settings_.swing_height, p.swing_phase) / (T * T);
}

SwingFootReference GaitSchedule::swingFootReference(int foot, double t,
                                                    const Eigen::Vector3d& liftoff,
                                                    const Eigen::Vector3d& touchdown) const {
  return swingPath(footPhase(foot, t), swingDuration(), liftoff, touchdown);
}

SwingFootReference GaitSchedule::swingFootReference(int foot, double t, const GaitWindow& window,
                                                    const Eigen::Vector3d& liftoff,
                                                    const Eigen::Vector3d& touchdown) const {
  return swingPath(footPhase(foot, t, window), trotSwingDuration(), liftoff, touchdown);
}

SwingFootReference GaitSchedule::swingPath(const FootPhase& p, double T,
                                           const Eigen::Vector3d& liftoff,
                                           const Eigen::Vector3d& touchdown) const {
  SwingFootReference out;
  if (p.contact) {
    out.position = touchdown;
    return out;
  }
  const double s = p.swing_phase;
  const double blend = s * s * (3.0 - 2.0 * s);
  const double blend_rate = 6.0 * s * (1.0 - s) / T;
  const double blend_curvature = (6.0 - 12.0 * s) / (T * T);
  const Eigen::Vector3d step = touchdown - liftoff;
  const double h = settings_.swing_height;
  out.position = liftoff + blend * step;
  out.position.z() += swingHeight(h, s);
  out.velocity = blend_rate * step;
  out.velocity.z() += swingHeightRate(h, s) / T;
  out.acceleration = blend_curvature * step;
  out.acceleration.z() += swingHeightCurvature(h, s) / (T * T);
  return out;
}

}  // namespace tether

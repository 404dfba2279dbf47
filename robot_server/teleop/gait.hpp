#pragma once
// A legged robot's gait schedule as a pure function of absolute time: standing (every foot in
// contact) or a trot, in which the robot profile's gait groups swing one after another (two
// groups: the diagonal pairs of a quadruped alternate), with a smooth swing height profile for
// the swing feet. Foot order as the force blocks of u (the profile's feet).

#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/settings_table.hpp"

namespace tether {

enum class GaitType { kStanding, kTrot };

/// "standing" | "trot"; throws std::invalid_argument naming the accepted values otherwise.
GaitType parseGaitType(const std::string& name);

struct GaitSettings {
  GaitType type = GaitType::kStanding;
  double period = 0.6;         // s, one full trot cycle (both pairs swing once)
  double duty = 0.5;           // stance fraction of the period per foot, in [0.5, 1)
  double swing_height = 0.08;  // m, apex of the swing height profile above lift-off
  double start_time = 0.0;     // s, absolute time at which the trot's phase is 0 (standing before)
  double swing_position_gain = 0.0;  // 1/s, swing height feedback (0: pure velocity tracking)

  /// The numeric fields' YAML keys (in the legged_manipulator map) and bounds; type is read apart.
  static const SettingsTable<GaitSettings>& table();
  /// Throws std::invalid_argument naming the offending field.
  void validate() const;
};

/// A swing foot's Cartesian reference (F_w) at one time.
struct SwingFootReference {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();
};

/// When a trot runs, in absolute time: the gait's phase 0 at start, every foot in contact before
/// start and from stop on (a stop on a cycle boundary cuts no swing short).
struct GaitWindow {
  double start = 0.0;
  double stop = std::numeric_limits<double>::infinity();
};

/// A swing's lift-off and touch-down times.
struct SwingTimes {
  double liftoff = 0.0;
  double touchdown = 0.0;
};

/// Contact state of one foot at one time.
struct FootPhase {
  bool contact = true;
  double swing_phase = 0.0;  // s in [0, 1) while in swing, 0 in stance
};

/// z_ref(s) = 64 h s^3 (1 - s)^3: 0 at s = 0 and 1, h at s = 1/2, zero velocity and acceleration
/// at lift-off and touch-down.
double swingHeight(double height, double s);
/// dz_ref/ds.
double swingHeightRate(double height, double s);
/// d^2 z_ref/ds^2 = 384 h a ((1 - 2 s)^2 - a) with a = s (1 - s).
double swingHeightCurvature(double height, double s);

class GaitSchedule {
 public:
  GaitSchedule() = default;  // standing, any number of feet
  /// foot_group: per foot (force-block order) its gait group in [0, G), or -1 for a foot that
  /// never swings. Group g swings at the phase offset g / G of the cycle. A trot needs G >= 2 and
  /// a duty >= 1 - 1/G (one group in the air at a time); throws std::invalid_argument otherwise.
  GaitSchedule(const GaitSettings& settings, std::vector<int> foot_group);

  const GaitSettings& settings() const { return settings_; }
  /// Swing duration of one foot, (1 - duty) period (0 when standing).
  double swingDuration() const;
  /// The profile's groups as foot_group entries: groups[g] lists feet by index.
  static std::vector<int> footGroups(int num_feet, const std::vector<std::vector<int>>& groups);

  FootPhase footPhase(int foot, double t) const;
  /// The trot's phase in the window instead of the settings' start time (a trot's structure:
  /// period, duty, groups; the settings' type is not read).
  FootPhase footPhase(int foot, double t, const GaitWindow& window) const;
  /// Of the swing foot is in at t (in the window): when it lifted off and when it touches down.
  SwingTimes swingTimes(int foot, double t, const GaitWindow& window) const;
  /// The trot's swing duration, (1 - duty) period, whatever the settings' type.
  double trotSwingDuration() const { return (1.0 - settings_.duty) * settings_.period; }
  bool inContact(int foot, double t) const { return footPhase(foot, t).contact; }
  int numGroups() const { return num_groups_; }
  /// Swing foot height above its lift-off height, z_ref(s(t)) (0 in stance).
  double swingHeightReference(int foot, double t) const;
  /// d/dt of swingHeightReference: dz_ref/ds / swingDuration() (0 in stance).
  double swingVelocityReference(int foot, double t) const;
  /// d^2/dt^2 of swingHeightReference: d^2 z_ref/ds^2 / swingDuration()^2 (0 in stance).
  double swingAccelerationReference(int foot, double t) const;
  /// The swing foot from where it lifted off to where it touches down: p = p_lo + b(s) (p_td -
  /// p_lo)
  /// + z_ref(s) e_z with the blend b(s) = 3 s^2 - 2 s^3 (at rest at both ends), and its first two
  /// time derivatives. In stance: p_td at rest.
  SwingFootReference swingFootReference(int foot, double t, const Eigen::Vector3d& liftoff,
                                        const Eigen::Vector3d& touchdown) const;
  /// The same in the window (a trot's swing duration).
  SwingFootReference swingFootReference(int foot, double t, const GaitWindow& window,
                                        const Eigen::Vector3d& liftoff,
                                        const Eigen::Vector3d& touchdown) const;

 private:
  SwingFootReference swingPath(const FootPhase& phase, double swing_duration,
                               const Eigen::Vector3d& liftoff,
                               const Eigen::Vector3d& touchdown) const;

  GaitSettings settings_;
  std::vector<int> foot_group_;
  int num_groups_ = 0;
};

}  // namespace tether

#pragma once
// What the simulated operator means to do: an intended hand trajectory in the device frame F_h,
// with the clutch button the operator holds. Built-in motions and CSV files share this interface.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace tether {

struct IntendedSample {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();      // F_h [m]
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();      // F_h [m/s]
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();  // F_h [m/s^2], exact where analytic
  bool clutch = true;                                      // clutch button held
  /// The wrist: motions with an orientation (the others hold the handle at the identity).
  bool has_orientation = false;
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // handle in F_h
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();       // F_h [rad/s]
};

class IntendedTrajectory {
 public:
  virtual ~IntendedTrajectory() = default;
  virtual IntendedSample sample(double t) const = 0;
  /// Seconds until the motion is over (infinity for endless motions).
  virtual double duration() const = 0;
  virtual std::string describe() const = 0;
};

/// Sum of sinusoids per axis with seeded random frequencies (up to bandwidth_hz) and phases;
/// smooth at every order, bounded by amplitude_m per axis.
std::unique_ptr<IntendedTrajectory> makeSmoothRandom(std::uint64_t seed, double amplitude_m,
                                                     double bandwidth_hz);
/// Circle in the x-y plane of F_h.
std::unique_ptr<IntendedTrajectory> makeCircle(double radius_m, double period_s);
/// Figure-eight (lemniscate of Gerono) in the x-y plane.
std::unique_ptr<IntendedTrajectory> makeFigureEight(double size_m, double period_s);
/// Minimum-jerk reaches between seeded random points inside a sphere, with a hold at each.
std::unique_ptr<IntendedTrajectory> makeReachSequence(std::uint64_t seed, double radius_m,
                                                      double move_s, double hold_s);
/// Side to side along y between -amplitude and +amplitude with minimum-jerk strokes, while
/// moving forward along x at advance_m_s.
std::unique_ptr<IntendedTrajectory> makeZigZag(double amplitude_m, double stroke_s,
                                               double advance_m_s);

/// Minimum-jerk reaches between seeded random poses: a point inside a sphere of radius_m and a
/// turn of the handle of up to max_angle_rad about a random axis, each move along the straight
/// line and the geodesic at once, with a hold at each pose. moving(t) tells the moves apart.
class PoseReachSequence final : public IntendedTrajectory {
 public:
  PoseReachSequence(std::uint64_t seed, double radius_m, double max_angle_rad, double move_s,
                    double hold_s);
  IntendedSample sample(double t) const override;
  double duration() const override;
  std::string describe() const override;
  /// Whether t falls in a move (not in a hold).
  bool moving(double t) const;

 private:
  std::uint64_t seed_;
  double radius_, max_angle_, move_s_, hold_s_;
  std::vector<Eigen::Vector3d> positions_;
  std::vector<Eigen::Quaterniond> orientations_;
};

/// Strokes back and forth along the y axis of F_h at a constant speed, each ending in an abrupt
/// reversal: the velocity turns from +speed to -speed over reversal_s (minimum-jerk in velocity:
/// the acceleration peaks at 1.875 x 2 speed / reversal_s). The first stroke starts from rest
/// at the centre with the same blend; every stroke then spans 2 amplitude_m.
class ReversingStrokes final : public IntendedTrajectory {
 public:
  ReversingStrokes(double amplitude_m, double speed_m_s, double reversal_s);
  IntendedSample sample(double t) const override;
  double duration() const override;
  std::string describe() const override;
  /// The times of the reversals (velocity zero) up to t_max, and where they turn (F_h y).
  std::vector<double> reversalTimes(double t_max) const;
  double turnPosition(int k) const;  // of the k-th reversal (0: the first)

 private:
  double amplitude_, speed_, reversal_s_;
  double stroke_s_;      // time between two reversals
  double first_turn_s_;  // the first reversal's middle
};

/// Piecewise-linear samples (t, position, clutch[, orientation]), e.g. from a CSV file; holds the
/// ends. The orientation is interpolated along the geodesic (slerp).
class SampledTrajectory final : public IntendedTrajectory {
 public:
  struct Point {
    double t;
    Eigen::Vector3d position;
    bool clutch;
    Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  };
  /// has_orientation: the points carry an orientation (the samples then do too).
  SampledTrajectory(std::vector<Point> points, std::string description,
                    bool has_orientation = false);
  IntendedSample sample(double t) const override;
  double duration() const override;
  std::string describe() const override { return description_; }
  const std::vector<Point>& points() const { return points_; }
  bool hasOrientation() const { return has_orientation_; }

 private:
  std::vector<Point> points_;
  std::string description_;
  bool has_orientation_ = false;
};

/// Reads a CSV with header t,x,y,z[,clutch][,qw,qx,qy,qz] (seconds, metres in F_h, clutch 0/1,
/// the handle's orientation in F_h as a unit quaternion, |q| within 1e-3 of 1, normalized), times
/// strictly increasing. Throws std::runtime_error "<file>:<line>:<column>: <what>" on malformed
/// input.
SampledTrajectory loadTrajectoryCsv(const std::string& path);

}  // namespace tether

#pragma once
// What the simulated operator means to do: an intended hand trajectory in the device frame F_h,
// with the clutch button the operator holds. Built-in motions and CSV files share this interface.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace tether {

struct IntendedSample {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // F_h [m]
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  // F_h [m/s]
  bool clutch = true;                                  // clutch button held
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

/// Piecewise-linear samples (t, position, clutch), e.g. from a CSV file; holds the ends.
class SampledTrajectory final : public IntendedTrajectory {
 public:
  struct Point {
    double t;
    Eigen::Vector3d position;
    bool clutch;
  };
  SampledTrajectory(std::vector<Point> points, std::string description);
  IntendedSample sample(double t) const override;
  double duration() const override;
  std::string describe() const override { return description_; }
  const std::vector<Point>& points() const { return points_; }

 private:
  std::vector<Point> points_;
  std::string description_;
};

/// Reads a CSV with header t,x,y,z[,clutch] (seconds, metres in F_h, clutch 0/1), times strictly
/// increasing. Throws std::runtime_error "<file>:<line>:<column>: <what>" on malformed input.
SampledTrajectory loadTrajectoryCsv(const std::string& path);

}  // namespace tether

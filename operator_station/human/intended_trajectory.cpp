#include "operator_station/human/intended_trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>

#include "common/rotations.hpp"

namespace tether {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

class SmoothRandom final : public IntendedTrajectory {
 public:
  SmoothRandom(std::uint64_t seed, double amplitude, double bandwidth) : seed_(seed) {
    if (!(amplitude > 0) || !(bandwidth > 0)) {
      throw std::invalid_argument("smooth random motion: amplitude and bandwidth must be > 0");
    }
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> frequency(0.1 * bandwidth, bandwidth);
    std::uniform_real_distribution<double> phase(0.0, 2.0 * M_PI);
    std::uniform_real_distribution<double> weight(0.5, 1.0);
    for (int axis = 0; axis < 3; ++axis) {
      double total = 0.0;
      for (int k = 0; k < kTerms; ++k) {
        terms_[axis][k] = {weight(rng), 2.0 * M_PI * frequency(rng), phase(rng)};
        total += terms_[axis][k].amplitude;
      }
      // Scale so that the sum never exceeds the amplitude; start at the centre (offset by
      // sin(phase)).
      for (auto& term : terms_[axis]) term.amplitude *= amplitude / total;
    }
    description_ = fmt::format("smooth random (seed {}, amplitude {} m, bandwidth {} Hz)", seed,
                               amplitude, bandwidth);
  }

  IntendedSample sample(double t) const override {
    IntendedSample s;
    for (int axis = 0; axis < 3; ++axis) {
      for (const Term& term : terms_[axis]) {
        s.position(axis) +=
            term.amplitude * (std::sin(term.omega * t + term.phase) - std::sin(term.phase));
        s.velocity(axis) += term.amplitude * term.omega * std::cos(term.omega * t + term.phase);
        s.acceleration(axis) -=
            term.amplitude * term.omega * term.omega * std::sin(term.omega * t + term.phase);
      }
    }
    // The offset keeps the start at the centre; halve to stay within the amplitude.
    s.position *= 0.5;
    s.velocity *= 0.5;
    s.acceleration *= 0.5;
    return s;
  }
  double duration() const override { return kInfinity; }
  std::string describe() const override { return description_; }

 private:
  struct Term {
    double amplitude, omega, phase;
  };
  static constexpr int kTerms = 5;
  std::uint64_t seed_;
  Term terms_[3][kTerms];
  std::string description_;
};

class Circle final : public IntendedTrajectory {
 public:
  Circle(double radius, double period) : radius_(radius), omega_(2 * M_PI / period) {
    if (!(radius > 0) || !(period > 0))
      throw std::invalid_argument("circle: radius and period must be > 0");
  }
  IntendedSample sample(double t) const override {
    // Starts at the centre-adjacent point (radius, 0) shifted so that t = 0 is the origin.
    IntendedSample s;
    s.position = {radius_ * (std::cos(omega_ * t) - 1.0), radius_ * std::sin(omega_ * t), 0.0};
    s.velocity = {-radius_ * omega_ * std::sin(omega_ * t), radius_ * omega_ * std::cos(omega_ * t),
                  0.0};
    const double w2 = omega_ * omega_;
    s.acceleration = {-radius_ * w2 * std::cos(omega_ * t), -radius_ * w2 * std::sin(omega_ * t),
                      0.0};
    return s;
  }
  double duration() const override { return kInfinity; }
  std::string describe() const override {
    return fmt::format("circle (radius {} m, period {} s)", radius_, 2 * M_PI / omega_);
  }

 private:
  double radius_, omega_;
};

class FigureEight final : public IntendedTrajectory {
 public:
  FigureEight(double size, double period) : size_(size), omega_(2 * M_PI / period) {
    if (!(size > 0) || !(period > 0))
      throw std::invalid_argument("figure-eight: size and period must be > 0");
  }
  IntendedSample sample(double t) const override {
    const double w = omega_ * t;
    IntendedSample s;
    s.position = {size_ * std::sin(w), size_ * std::sin(w) * std::cos(w), 0.0};
    s.velocity = {size_ * omega_ * std::cos(w), size_ * omega_ * std::cos(2 * w), 0.0};
    const double w2 = omega_ * omega_;
    s.acceleration = {-size_ * w2 * std::sin(w), -2.0 * size_ * w2 * std::sin(2 * w), 0.0};
    return s;
  }
  double duration() const override { return kInfinity; }
  std::string describe() const override {
    return fmt::format("figure-eight (size {} m, period {} s)", size_, 2 * M_PI / omega_);
  }

 private:
  double size_, omega_;
};

// Minimum-jerk blend s(tau) for tau in [0, 1] and its derivative ds/dtau.
double minJerk(double tau) {
  return tau * tau * tau * (10 - 15 * tau + 6 * tau * tau);
}
double minJerkRate(double tau) {
  return 30 * tau * tau * (1 - tau) * (1 - tau);
}
double minJerkCurvature(double tau) {
  return 60 * tau * (1 - tau) * (1 - 2 * tau);
}
// Its integral from 0 to tau: the position of a velocity blended by minJerk.
double minJerkIntegral(double tau) {
  return tau * tau * tau * tau * (2.5 - 3 * tau + tau * tau);
}

class ReachSequence final : public IntendedTrajectory {
 public:
  ReachSequence(std::uint64_t seed, double radius, double move_s, double hold_s)
      : seed_(seed), radius_(radius), move_s_(move_s), hold_s_(hold_s) {
    if (!(radius > 0) || !(move_s > 0) || !(hold_s >= 0)) {
      throw std::invalid_argument("reach sequence: radius and move time must be > 0, hold >= 0");
    }
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    waypoints_.push_back(Eigen::Vector3d::Zero());
    while (waypoints_.size() < 64) {
      const Eigen::Vector3d p(u(rng), u(rng), u(rng));
      if (p.norm() <= 1.0) waypoints_.push_back(radius * p);
    }
  }
  IntendedSample sample(double t) const override {
    const double segment = move_s_ + hold_s_;
    const auto k = static_cast<std::size_t>(std::max(0.0, t) / segment) % (waypoints_.size() - 1);
    const double local = std::fmod(std::max(0.0, t), segment);
    const Eigen::Vector3d& a = waypoints_[k];
    const Eigen::Vector3d& b = waypoints_[k + 1];
    IntendedSample s;
    if (local >= move_s_) {
      s.position = b;
      return s;
    }
    const double tau = local / move_s_;
    s.position = a + (b - a) * minJerk(tau);
    s.velocity = (b - a) * minJerkRate(tau) / move_s_;
    s.acceleration = (b - a) * minJerkCurvature(tau) / (move_s_ * move_s_);
    return s;
  }
  double duration() const override { return kInfinity; }
  std::string describe() const override {
    return fmt::format("reach sequence (seed {}, radius {} m, move {} s, hold {} s)", seed_,
                       radius_, move_s_, hold_s_);
  }

 private:
  std::uint64_t seed_;
  double radius_, move_s_, hold_s_;
  std::vector<Eigen::Vector3d> waypoints_;
};

class ZigZag final : public IntendedTrajectory {
 public:
  ZigZag(double amplitude, double stroke_s, double advance)
      : amplitude_(amplitude), stroke_s_(stroke_s), advance_(advance) {
    if (!(amplitude > 0) || !(stroke_s > 0))
      throw std::invalid_argument("zig-zag: amplitude and stroke time must be > 0");
  }
  IntendedSample sample(double t) const override {
    t = std::max(0.0, t);
    IntendedSample s;
    s.position.x() = advance_ * t;
    s.velocity.x() = advance_;
    // First a half stroke from 0 to +A, then full strokes between +A and -A.
    if (t < 0.5 * stroke_s_) {
      const double tau = t / (0.5 * stroke_s_);
      s.position.y() = amplitude_ * minJerk(tau);
      s.velocity.y() = amplitude_ * minJerkRate(tau) / (0.5 * stroke_s_);
      s.acceleration.y() = amplitude_ * minJerkCurvature(tau) / (0.25 * stroke_s_ * stroke_s_);
      return s;
    }
    const double since = t - 0.5 * stroke_s_;
    const auto k = static_cast<long>(since / stroke_s_);
    const double tau = (since - static_cast<double>(k) * stroke_s_) / stroke_s_;
    const double from = (k % 2 == 0) ? amplitude_ : -amplitude_;
    s.position.y() = from - 2.0 * from * minJerk(tau);
    s.velocity.y() = -2.0 * from * minJerkRate(tau) / stroke_s_;
    s.acceleration.y() = -2.0 * from * minJerkCurvature(tau) / (stroke_s_ * stroke_s_);
    return s;
  }
  double duration() const override { return kInfinity; }
  std::string describe() const override {
    return fmt::format("zig-zag (amplitude {} m, stroke {} s, advance {} m/s)", amplitude_,
                       stroke_s_, advance_);
  }

 private:
  double amplitude_, stroke_s_, advance_;
};

[[noreturn]] void csvError(const std::string& path, std::size_t line, std::size_t column,
                           const std::string& what) {
  throw std::runtime_error(fmt::format("{}:{}:{}: {}", path, line, column, what));
}

std::vector<std::string> splitCells(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  std::stringstream ss(line);
  while (std::getline(ss, cell, ',')) cells.push_back(cell);
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

std::string trim(const std::string& s) {
  const auto begin = s.find_first_not_of(" \t\r");
  if (begin == std::string::npos) return "";
  return s.substr(begin, s.find_last_not_of(" \t\r") - begin + 1);
}

}  // namespace

std::unique_ptr<IntendedTrajectory> makeSmoothRandom(std::uint64_t seed, double amplitude_m,
                                                     double bandwidth_hz) {
  return std::make_unique<SmoothRandom>(seed, amplitude_m, bandwidth_hz);
}
std::unique_ptr<IntendedTrajectory> makeCircle(double radius_m, double period_s) {
  return std::make_unique<Circle>(radius_m, period_s);
}
std::unique_ptr<IntendedTrajectory> makeFigureEight(double size_m, double period_s) {
  return std::make_unique<FigureEight>(size_m, period_s);
}
std::unique_ptr<IntendedTrajectory> makeReachSequence(std::uint64_t seed, double radius_m,
                                                      double move_s, double hold_s) {
  return std::make_unique<ReachSequence>(seed, radius_m, move_s, hold_s);
}
std::unique_ptr<IntendedTrajectory> makeZigZag(double amplitude_m, double stroke_s,
                                               double advance_m_s) {
  return std::make_unique<ZigZag>(amplitude_m, stroke_s, advance_m_s);
}

// ---- PoseReachSequence ----

PoseReachSequence::PoseReachSequence(std::uint64_t seed, double radius_m, double max_angle_rad,
                                     double move_s, double hold_s)
    : seed_(seed), radius_(radius_m), max_angle_(max_angle_rad), move_s_(move_s), hold_s_(hold_s) {
  if (!(radius_m > 0) || !(max_angle_rad > 0) || !(max_angle_rad < M_PI) || !(move_s > 0) ||
      !(hold_s >= 0)) {
    throw std::invalid_argument(
        "pose reach sequence: radius and move time must be > 0, the angle in (0, pi), hold >= 0");
  }
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  positions_.push_back(Eigen::Vector3d::Zero());
  orientations_.push_back(Eigen::Quaterniond::Identity());
  while (positions_.size() < 64) {
    const Eigen::Vector3d p(u(rng), u(rng), u(rng));
    const Eigen::Vector3d axis(u(rng), u(rng), u(rng));
    const double angle = max_angle_rad * (0.5 + 0.25 * (u(rng) + 1.0));  // [max/2, max]
    if (p.norm() > 1.0 || axis.norm() > 1.0 || axis.norm() < 0.1) continue;
    positions_.push_back(radius_m * p);
    orientations_.emplace_back(Eigen::AngleAxisd(angle, axis.normalized()));
  }
}

IntendedSample PoseReachSequence::sample(double t) const {
  const double segment = move_s_ + hold_s_;
  const double since = std::max(0.0, t);
  const auto k = static_cast<std::size_t>(since / segment) % (positions_.size() - 1);
  const double local = std::fmod(since, segment);
  const Eigen::Matrix3d R_a = orientations_[k].toRotationMatrix();
  const Eigen::Matrix3d R_b = orientations_[k + 1].toRotationMatrix();
  // The geodesic from R_a to R_b: R(s) = Exp(s turn) R_a, omega = ds/dt turn (F_h).
  const Eigen::Vector3d turn = so3Log(R_b * R_a.transpose());
  const Eigen::Vector3d& a = positions_[k];
  const Eigen::Vector3d& b = positions_[k + 1];
  IntendedSample s;
  s.has_orientation = true;
  if (local >= move_s_) {
    s.position = b;
    s.orientation = orientations_[k + 1];
    return s;
  }
  const double tau = local / move_s_;
  s.position = a + (b - a) * minJerk(tau);
  s.velocity = (b - a) * minJerkRate(tau) / move_s_;
  s.acceleration = (b - a) * minJerkCurvature(tau) / (move_s_ * move_s_);
  s.orientation = Eigen::Quaterniond(so3Exp(minJerk(tau) * turn) * R_a).normalized();
  s.angular_velocity = turn * minJerkRate(tau) / move_s_;
  return s;
}

double PoseReachSequence::duration() const {
  return kInfinity;
}

bool PoseReachSequence::moving(double t) const {
  return std::fmod(std::max(0.0, t), move_s_ + hold_s_) < move_s_;
}

std::string PoseReachSequence::describe() const {
  return fmt::format(
      "pose reach sequence (seed {}, radius {} m, turns up to {} rad, move {} s, hold {} s)", seed_,
      radius_, max_angle_, move_s_, hold_s_);
}

// ---- ReversingStrokes ----
// The velocity's reversal v = d V (1 - 2 s(tau)) over reversal_s is odd about its middle (the
// turn), so a blend starts and ends at the same place, kHalfBlend V reversal_s short of the turn.

namespace {
constexpr double kHalfBlend = 0.34375;  // integral of 1 - 2 s over tau in [0, 1/2]
}

ReversingStrokes::ReversingStrokes(double amplitude_m, double speed_m_s, double reversal_s)
    : amplitude_(amplitude_m), speed_(speed_m_s), reversal_s_(reversal_s) {
  if (!(amplitude_m > 0) || !(speed_m_s > 0) || !(reversal_s > 0)) {
    throw std::invalid_argument(
        "reversing strokes: amplitude, speed and reversal time must be > 0");
  }
  // The start (from rest to +V over reversal_s) and the first half blend fit in the amplitude.
  if (!(amplitude_m > (0.5 + kHalfBlend) * speed_m_s * reversal_s)) {
    throw std::invalid_argument(fmt::format(
        "reversing strokes: amplitude {} m is too short for speed {} m/s and reversal {} s "
        "(needs > {:.4f} m)",
        amplitude_m, speed_m_s, reversal_s, (0.5 + kHalfBlend) * speed_m_s * reversal_s));
  }
  stroke_s_ = 2.0 * amplitude_m / speed_m_s + (1.0 - 2.0 * kHalfBlend) * reversal_s;
  first_turn_s_ =
      1.5 * reversal_s + (amplitude_m - (0.5 + kHalfBlend) * speed_m_s * reversal_s) / speed_m_s;
}

std::vector<double> ReversingStrokes::reversalTimes(double t_max) const {
  std::vector<double> out;
  for (double t = first_turn_s_; t <= t_max; t += stroke_s_) out.push_back(t);
  return out;
}

double ReversingStrokes::turnPosition(int k) const {
  return k % 2 == 0 ? amplitude_ : -amplitude_;
}

IntendedSample ReversingStrokes::sample(double t) const {
  t = std::max(0.0, t);
  const double V = speed_, T = reversal_s_;
  IntendedSample s;
  if (t < T) {  // from rest to +V
    const double tau = t / T;
    s.position.y() = V * T * minJerkIntegral(tau);
    s.velocity.y() = V * minJerk(tau);
    s.acceleration.y() = V * minJerkRate(tau) / T;
    return s;
  }
  const double u = t - first_turn_s_;
  if (u < -0.5 * T) {  // the first stroke's cruise
    s.position.y() = 0.5 * V * T + V * (t - T);
    s.velocity.y() = V;
    return s;
  }
  const auto k = static_cast<long>(std::floor((u + 0.5 * T) / stroke_s_));
  const double local = u - static_cast<double>(k) * stroke_s_;  // [-T/2, stroke - T/2)
  const double d = k % 2 == 0 ? 1.0 : -1.0;                     // direction before reversal k
  const double blend_start = d * amplitude_ - d * kHalfBlend * V * T;
  if (local < 0.5 * T) {
    const double tau = (local + 0.5 * T) / T;
    s.position.y() = blend_start + d * V * T * (tau - 2.0 * minJerkIntegral(tau));
    s.velocity.y() = d * V * (1.0 - 2.0 * minJerk(tau));
    s.acceleration.y() = -2.0 * d * V * minJerkRate(tau) / T;
    return s;
  }
  s.position.y() = blend_start - d * V * (local - 0.5 * T);
  s.velocity.y() = -d * V;
  return s;
}

double ReversingStrokes::duration() const {
  return kInfinity;
}

std::string ReversingStrokes::describe() const {
  return fmt::format("reversing strokes (amplitude {} m, speed {} m/s, reversal {} s)", amplitude_,
                     speed_, reversal_s_);
}

// ---- SampledTrajectory ----

SampledTrajectory::SampledTrajectory(std::vector<Point> points, std::string description,
                                     bool has_orientation)
    : points_(std::move(points)),
      description_(std::move(description)),
      has_orientation_(has_orientation) {
  if (points_.empty()) throw std::invalid_argument("sampled trajectory: no points");
}

IntendedSample SampledTrajectory::sample(double t) const {
  IntendedSample s;
  s.has_orientation = has_orientation_;
  if (t <= points_.front().t || points_.size() == 1) {
    s.position = points_.front().position;
    s.clutch = points_.front().clutch;
    s.orientation = points_.front().orientation;
    return s;
  }
  if (t >= points_.back().t) {
    s.position = points_.back().position;
    s.clutch = points_.back().clutch;
    s.orientation = points_.back().orientation;
    return s;
  }
  const auto upper = std::upper_bound(points_.begin(), points_.end(), t,
                                      [](double value, const Point& p) { return value < p.t; });
  const Point& b = *upper;
  const Point& a = *(upper - 1);
  const double alpha = (t - a.t) / (b.t - a.t);
  s.position = a.position + alpha * (b.position - a.position);
  s.velocity = (b.position - a.position) / (b.t - a.t);
  s.clutch = a.clutch;  // the button state holds until the next sample
  if (has_orientation_) {
    // Along the geodesic: R = Exp(alpha turn) R_a, omega = turn / (t_b - t_a) (F_h).
    const Eigen::Matrix3d R_a = a.orientation.toRotationMatrix();
    const Eigen::Vector3d turn = so3Log(b.orientation.toRotationMatrix() * R_a.transpose());
    s.orientation = Eigen::Quaterniond(so3Exp(alpha * turn) * R_a).normalized();
    s.angular_velocity = turn / (b.t - a.t);
  }
  return s;
}

double SampledTrajectory::duration() const {
  return points_.back().t - points_.front().t;
}

SampledTrajectory loadTrajectoryCsv(const std::string& path) {
  constexpr const char* kHeader = "t,x,y,z[,clutch][,qw,qx,qy,qz]";
  constexpr double kUnitTolerance = 1e-3;
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open the trajectory file");
  std::string line;
  if (!std::getline(in, line))
    csvError(path, 1, 1, fmt::format("empty file; expected the header {}", kHeader));
  std::vector<std::string> header = splitCells(line);
  for (auto& cell : header) cell = trim(cell);
  const std::vector<std::string> required = {"t", "x", "y", "z"};
  for (std::size_t i = 0; i < required.size(); ++i) {
    if (i >= header.size() || header[i] != required[i]) {
      csvError(path, 1, i + 1,
               fmt::format("header column {} must be '{}' (header must be {})", i + 1, required[i],
                           kHeader));
    }
  }
  const bool has_clutch = header.size() >= 5 && header[4] == "clutch";
  const std::size_t q0 = has_clutch ? 5 : 4;  // where the quaternion's columns would start
  const bool has_orientation = header.size() > q0;
  const std::vector<std::string> quaternion = {"qw", "qx", "qy", "qz"};
  if (has_orientation) {
    for (std::size_t i = 0; i < quaternion.size(); ++i) {
      if (q0 + i >= header.size() || header[q0 + i] != quaternion[i]) {
        csvError(path, 1, q0 + i + 1,
                 fmt::format("header column {} must be '{}' (header must be {})", q0 + i + 1,
                             i == 0 && !has_clutch ? "clutch' or 'qw" : quaternion[i], kHeader));
      }
    }
    if (header.size() > q0 + 4)
      csvError(path, 1, q0 + 5, fmt::format("too many header columns (expected {})", kHeader));
  }
  const std::size_t columns = header.size();

  std::vector<SampledTrajectory::Point> points;
  std::size_t line_number = 1;
  while (std::getline(in, line)) {
    ++line_number;
    if (trim(line).empty()) continue;
    const std::vector<std::string> cells = splitCells(line);
    if (cells.size() != columns) {
      csvError(path, line_number, std::min(cells.size(), columns) + 1,
               fmt::format("expected {} values, found {}", columns, cells.size()));
    }
    double values[9] = {0, 0, 0, 0, 1, 1, 0, 0, 0};
    for (std::size_t c = 0; c < columns; ++c) {
      const std::string cell = trim(cells[c]);
      std::size_t used = 0;
      double value = 0.0;
      try {
        value = std::stod(cell, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (cell.empty() || used != cell.size() || !std::isfinite(value)) {
        csvError(path, line_number, c + 1,
                 fmt::format("'{}' is not a finite number (column {})", cell, header[c]));
      }
      // Stored as t, x, y, z, clutch, qw, qx, qy, qz whatever columns the file has.
      values[c < q0 || has_clutch ? c : c + 1] = value;
    }
    if (has_clutch && values[4] != 0.0 && values[4] != 1.0) {
      csvError(path, line_number, 5, fmt::format("clutch must be 0 or 1 (got {})", trim(cells[4])));
    }
    if (!points.empty() && !(values[0] > points.back().t)) {
      csvError(
          path, line_number, 1,
          fmt::format("time {} s does not increase (previous {} s)", values[0], points.back().t));
    }
    SampledTrajectory::Point point{values[0], Eigen::Vector3d(values[1], values[2], values[3]),
                                   values[4] != 0.0};
    if (has_orientation) {
      const Eigen::Quaterniond q(values[5], values[6], values[7], values[8]);
      if (std::abs(q.norm() - 1.0) > kUnitTolerance) {
        csvError(path, line_number, q0 + 1,
                 fmt::format("the quaternion (qw, qx, qy, qz) = ({}, {}, {}, {}) is not a unit "
                             "quaternion (norm {:.6f}, must be within {} of 1)",
                             q.w(), q.x(), q.y(), q.z(), q.norm(), kUnitTolerance));
      }
      point.orientation = q.normalized();
    }
    points.push_back(point);
  }
  if (points.empty()) csvError(path, line_number + 1, 1, "no samples after the header");
  return SampledTrajectory(std::move(points), "csv " + path, has_orientation);
}

}  // namespace tether

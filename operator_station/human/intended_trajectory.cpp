#include "operator_station/human/intended_trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>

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
      }
    }
    // The offset keeps the start at the centre; halve to stay within the amplitude.
    s.position *= 0.5;
    s.velocity *= 0.5;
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
      return s;
    }
    const double since = t - 0.5 * stroke_s_;
    const auto k = static_cast<long>(since / stroke_s_);
    const double tau = (since - static_cast<double>(k) * stroke_s_) / stroke_s_;
    const double from = (k % 2 == 0) ? amplitude_ : -amplitude_;
    s.position.y() = from - 2.0 * from * minJerk(tau);
    s.velocity.y() = -2.0 * from * minJerkRate(tau) / stroke_s_;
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

SampledTrajectory::SampledTrajectory(std::vector<Point> points, std::string description)
    : points_(std::move(points)), description_(std::move(description)) {
  if (points_.empty()) throw std::invalid_argument("sampled trajectory: no points");
}

IntendedSample SampledTrajectory::sample(double t) const {
  IntendedSample s;
  if (t <= points_.front().t || points_.size() == 1) {
    s.position = points_.front().position;
    s.clutch = points_.front().clutch;
    return s;
  }
  if (t >= points_.back().t) {
    s.position = points_.back().position;
    s.clutch = points_.back().clutch;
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
  return s;
}

double SampledTrajectory::duration() const {
  return points_.back().t - points_.front().t;
}

SampledTrajectory loadTrajectoryCsv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open the trajectory file");
  std::string line;
  if (!std::getline(in, line))
    csvError(path, 1, 1, "empty file; expected the header t,x,y,z[,clutch]");
  std::vector<std::string> header = splitCells(line);
  for (auto& cell : header) cell = trim(cell);
  const std::vector<std::string> required = {"t", "x", "y", "z"};
  for (std::size_t i = 0; i < required.size(); ++i) {
    if (i >= header.size() || header[i] != required[i]) {
      csvError(path, 1, i + 1,
               fmt::format("header column {} must be '{}' (header must be t,x,y,z[,clutch])", i + 1,
                           required[i]));
    }
  }
  const bool has_clutch = header.size() >= 5;
  if (has_clutch && header[4] != "clutch")
    csvError(path, 1, 5, "header column 5 must be 'clutch' or absent");
  if (header.size() > 5)
    csvError(path, 1, 6, "too many header columns (expected t,x,y,z[,clutch])");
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
    double values[5] = {0, 0, 0, 0, 1};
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
      values[c] = value;
    }
    if (has_clutch && values[4] != 0.0 && values[4] != 1.0) {
      csvError(path, line_number, 5, fmt::format("clutch must be 0 or 1 (got {})", trim(cells[4])));
    }
    if (!points.empty() && !(values[0] > points.back().t)) {
      csvError(
          path, line_number, 1,
          fmt::format("time {} s does not increase (previous {} s)", values[0], points.back().t));
    }
    points.push_back(
        {values[0], Eigen::Vector3d(values[1], values[2], values[3]), values[4] != 0.0});
  }
  if (points.empty()) csvError(path, line_number + 1, 1, "no samples after the header");
  return SampledTrajectory(std::move(points), "csv " + path);
}

}  // namespace tether

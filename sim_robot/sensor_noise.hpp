#pragma once
// Seeded white Gaussian noise on the simulator's measured outputs (SimNoiseSettings).

#include <random>

#include "sim_robot/sim_config.hpp"
#include "sim_robot/sim_world.hpp"

namespace tether {

class SensorNoise {
 public:
  explicit SensorNoise(const SimNoiseSettings& settings);

  /// measured = truth + noise; allocates nothing once measured has truth's sizes.
  void apply(const SimState& truth, SimState& measured);

 private:
  double draw(double sigma);
  Eigen::Vector3d draw3(double sigma);

  SimNoiseSettings settings_;
  std::mt19937_64 engine_;
  std::normal_distribution<double> unit_{0.0, 1.0};
};

}  // namespace tether

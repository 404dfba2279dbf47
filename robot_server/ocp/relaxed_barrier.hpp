#pragma once
// The relaxed log barrier for h >= 0 (Hauser and Saccon; as in OCS2):
//   B(h) = -mu ln(h)                                        for h > delta,
//   B(h) = mu/2 (((h - 2 delta) / delta)^2 - 1) - mu ln(delta)  for h <= delta,
// C2-continuous at delta, defined for every h, so slightly infeasible iterates stay usable.

#include <cmath>

namespace tether {

struct RelaxedBarrier {
  double mu = 1e-2;
  double delta = 1e-3;

  double value(double h) const {
    if (h > delta) return -mu * std::log(h);
    const double r = (h - 2.0 * delta) / delta;
    return 0.5 * mu * (r * r - 1.0) - mu * std::log(delta);
  }
  double derivative(double h) const {
    if (h > delta) return -mu / h;
    return mu * (h - 2.0 * delta) / (delta * delta);
  }
  double secondDerivative(double h) const {
    if (h > delta) return mu / (h * h);
    return mu / (delta * delta);
  }
};

}  // namespace tether

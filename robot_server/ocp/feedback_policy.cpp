#include "robot_server/ocp/feedback_policy.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace tether {
namespace {

/// Up to this many states, evaluation uses a stack vector and one matrix-vector product.
constexpr int kMaxStackStates = 128;
using StackVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 2 * kMaxStackStates, 1>;

}  // namespace

FeedbackPolicy::FeedbackPolicy(int state_dim, int input_dim, int num_nodes) {
  resize(state_dim, input_dim, num_nodes);
  times_.setZero();
  x_bar_.setZero();
  u_bar_.setZero();
  K_.setZero();
}

void FeedbackPolicy::resize(int state_dim, int input_dim, int num_nodes) {
  times_.resize(num_nodes);
  x_bar_.resize(state_dim, num_nodes);
  u_bar_.resize(input_dim, num_nodes);
  K_.resize(input_dim, static_cast<Eigen::Index>(state_dim) * num_nodes);
}

PolicyPoint FeedbackPolicy::locate(double t) const {
  const int last = numNodes() - 1;
  if (last <= 0 || t <= times_(0) || std::isnan(t)) return {0, 0.0};
  if (t >= times_(last)) return {last, 0.0};
  // First node time > t; t lies in [times_(n), times_(n + 1)).
  const double* begin = times_.data();
  const int upper = static_cast<int>(std::upper_bound(begin, begin + last + 1, t) - begin);
  const int n = upper - 1;
  return {n, (t - times_(n)) / (times_(n + 1) - times_(n))};
}

void FeedbackPolicy::interpolate(const Matrix& columns, const PolicyPoint& at, VectorRef out) {
  if (at.alpha == 0.0) {
    out = columns.col(at.node);
  } else {
    out = (1.0 - at.alpha) * columns.col(at.node) + at.alpha * columns.col(at.node + 1);
  }
}

void FeedbackPolicy::evaluate(const PolicyPoint& at, ConstVectorRef x, VectorRef u_out) const {
  assert(!empty() && x.size() == stateDim() && u_out.size() == inputDim());
  const int n = at.node;
  const double alpha = at.alpha;
  const Eigen::Index nx = stateDim();
  const Eigen::Index base0 = n * nx;
  if (alpha == 0.0) {
    u_out = u_bar_.col(n);
    if (nx <= kMaxStackStates) {
      StackVector dx = x - x_bar_.col(n);
      u_out.noalias() += K_.middleCols(base0, nx) * dx;
    } else {
      for (Eigen::Index j = 0; j < nx; ++j) u_out += (x(j) - x_bar_(j, n)) * K_.col(base0 + j);
    }
    return;
  }
  const double w0 = 1.0 - alpha;
  const double w1 = alpha;
  u_out = w0 * u_bar_.col(n) + w1 * u_bar_.col(n + 1);
  if (nx <= kMaxStackStates) {
    // K(t) dx = [K_n K_{n+1}] [w0 dx; w1 dx]: the two gains are adjacent in storage, one product.
    StackVector weighted(2 * nx);
    auto dx = weighted.head(nx);
    dx = x - (w0 * x_bar_.col(n) + w1 * x_bar_.col(n + 1));
    weighted.tail(nx) = w1 * dx;
    dx *= w0;
    u_out.noalias() += K_.middleCols(base0, 2 * nx) * weighted;
    return;
  }
  const Eigen::Index base1 = base0 + nx;
  for (Eigen::Index j = 0; j < nx; ++j) {
    const double dx = x(j) - (w0 * x_bar_(j, n) + w1 * x_bar_(j, n + 1));
    u_out += (w0 * dx) * K_.col(base0 + j) + (w1 * dx) * K_.col(base1 + j);
  }
}

void FeedbackPolicy::evaluateSubset(const PolicyPoint& at, std::span<const int> indices,
                                    ConstVectorRef x_subset_values, VectorRef u_out) const {
  assert(!empty() && x_subset_values.size() == static_cast<Eigen::Index>(indices.size()) &&
         u_out.size() == inputDim());
  const int n = at.node;
  const double alpha = at.alpha;
  const Eigen::Index nx = stateDim();
  const Eigen::Index base0 = n * nx;
  if (alpha == 0.0) {
    u_out = u_bar_.col(n);
    for (std::size_t i = 0; i < indices.size(); ++i) {
      const int j = indices[i];
      u_out += (x_subset_values(static_cast<Eigen::Index>(i)) - x_bar_(j, n)) * K_.col(base0 + j);
    }
    return;
  }
  const double w0 = 1.0 - alpha;
  const double w1 = alpha;
  const Eigen::Index base1 = base0 + nx;
  u_out = w0 * u_bar_.col(n) + w1 * u_bar_.col(n + 1);
  for (std::size_t i = 0; i < indices.size(); ++i) {
    const int j = indices[i];
    const double dx =
        x_subset_values(static_cast<Eigen::Index>(i)) - (w0 * x_bar_(j, n) + w1 * x_bar_(j, n + 1));
    u_out += (w0 * dx) * K_.col(base0 + j) + (w1 * dx) * K_.col(base1 + j);
  }
}

}  // namespace tether

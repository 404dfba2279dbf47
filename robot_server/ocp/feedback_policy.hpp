#pragma once
// The solver's output, evaluated by the whole-body controller:
//   u(t, x) = u_bar(t) + K(t) (x - x_bar(t)),
// u_bar, x_bar and K linearly interpolated between node times, held constant outside them.
// Stored contiguously (one matrix per quantity) so that copying into a same-size policy (the
// TripleBuffer slots) allocates nothing; evaluation allocates nothing either.

#include <cstdint>
#include <span>

#include "robot_server/ocp/types.hpp"

namespace tether {

class FeedbackPolicy {
 public:
  FeedbackPolicy() = default;
  FeedbackPolicy(int state_dim, int input_dim, int num_nodes);

  /// Resizes storage (allocates only when the sizes change).
  void resize(int state_dim, int input_dim, int num_nodes);

  int stateDim() const { return static_cast<int>(x_bar_.rows()); }
  int inputDim() const { return static_cast<int>(u_bar_.rows()); }
  int numNodes() const { return static_cast<int>(times_.size()); }
  bool empty() const { return times_.size() == 0; }

  /// Node times t_n, strictly increasing (s).
  Vector& times() { return times_; }
  const Vector& times() const { return times_; }
  /// x_bar_n as column n (nx x num_nodes).
  Matrix& nominalStates() { return x_bar_; }
  const Matrix& nominalStates() const { return x_bar_; }
  /// u_bar_n as column n (nu x num_nodes).
  Matrix& nominalInputs() { return u_bar_; }
  const Matrix& nominalInputs() const { return u_bar_; }
  /// K_n as columns [n nx, (n + 1) nx) (nu x nx num_nodes).
  Matrix& gains() { return K_; }
  const Matrix& gains() const { return K_; }
  auto gain(int n) { return K_.middleCols(static_cast<Eigen::Index>(n) * stateDim(), stateDim()); }
  auto gain(int n) const {
    return K_.middleCols(static_cast<Eigen::Index>(n) * stateDim(), stateDim());
  }

  /// u_out = u_bar(t) + K(t) (x - x_bar(t)).
  void evaluate(double t, ConstVectorRef x, VectorRef u_out) const;
  /// Feedback on the listed state indices only: u_out = u_bar(t) + sum_i K(t)_{:,j_i} (x_i -
  /// x_bar(t)_{j_i}) with j = indices, x_subset_values(i) the value of state j_i.
  void evaluateSubset(double t, std::span<const int> indices, ConstVectorRef x_subset_values,
                      VectorRef u_out) const;
  /// u_bar(t).
  void nominalInput(double t, VectorRef u_out) const;
  /// x_bar(t).
  void nominalState(double t, VectorRef x_out) const;

  /// Time of the observation the policy was computed for (s) and a running id, set by the MPC.
  double stamp() const { return stamp_; }
  std::uint64_t id() const { return id_; }
  void setStamp(double stamp, std::uint64_t id) {
    stamp_ = stamp;
    id_ = id;
  }

 private:
  /// Interval [n, n + 1] containing t and the weight of node n + 1 (0 outside the node times).
  void locate(double t, int& n, double& alpha) const;
  /// Column-wise linear interpolation of node values at t, held outside the horizon.
  void interpolate(const Matrix& columns, double t, VectorRef out) const;

  Vector times_;
  Matrix x_bar_;
  Matrix u_bar_;
  Matrix K_;
  double stamp_ = 0.0;
  std::uint64_t id_ = 0;
};

}  // namespace tether

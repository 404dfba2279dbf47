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

/// Where t falls in a policy's node times: the interval [node, node + 1] and the weight of node + 1
/// (0 outside the node times). Located once, it serves every evaluation at that t.
struct PolicyPoint {
  int node = 0;
  double alpha = 0.0;
};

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

  /// The interval containing t (the first node before the horizon or at NaN, the last after it).
  PolicyPoint locate(double t) const;

  /// u_out = u_bar(t) + K(t) (x - x_bar(t)).
  void evaluate(const PolicyPoint& at, ConstVectorRef x, VectorRef u_out) const;
  void evaluate(double t, ConstVectorRef x, VectorRef u_out) const {
    evaluate(locate(t), x, u_out);
  }
  /// Feedback on the listed state indices only: u_out = u_bar(t) + sum_i K(t)_{:,j_i} (x_i -
  /// x_bar(t)_{j_i}) with j = indices, x_subset_values(i) the value of state j_i.
  void evaluateSubset(const PolicyPoint& at, std::span<const int> indices,
                      ConstVectorRef x_subset_values, VectorRef u_out) const;
  void evaluateSubset(double t, std::span<const int> indices, ConstVectorRef x_subset_values,
                      VectorRef u_out) const {
    evaluateSubset(locate(t), indices, x_subset_values, u_out);
  }
  /// u_bar(t).
  void nominalInput(const PolicyPoint& at, VectorRef u_out) const {
    interpolate(u_bar_, at, u_out);
  }
  void nominalInput(double t, VectorRef u_out) const { nominalInput(locate(t), u_out); }
  /// x_bar(t).
  void nominalState(const PolicyPoint& at, VectorRef x_out) const {
    interpolate(x_bar_, at, x_out);
  }
  void nominalState(double t, VectorRef x_out) const { nominalState(locate(t), x_out); }

  /// Time of the observation the policy was computed for (s) and a running id, set by the MPC.
  double stamp() const { return stamp_; }
  std::uint64_t id() const { return id_; }
  void setStamp(double stamp, std::uint64_t id) {
    stamp_ = stamp;
    id_ = id;
  }

 private:
  /// Column-wise linear interpolation of node values at a point, held outside the horizon.
  static void interpolate(const Matrix& columns, const PolicyPoint& at, VectorRef out);

  Vector times_;
  Matrix x_bar_;
  Matrix u_bar_;
  Matrix K_;
  double stamp_ = 0.0;
  std::uint64_t id_ = 0;
};

}  // namespace tether

// FeedbackPolicy: interpolation at and between nodes, hold outside, subset feedback, no allocation
// in evaluation or in a same-size copy through the TripleBuffer.

#include <array>
#include <cmath>

#include <gtest/gtest.h>

#include "common/triple_buffer.hpp"
#include "robot_server/ocp/feedback_policy.hpp"
#include "test/ocp/test_systems.hpp"
#include "test/util/allocation_counter.hpp"

namespace tether {
namespace {

constexpr int kNx = 36, kNu = 30, kNodes = 5;

FeedbackPolicy makePolicy() {
  FeedbackPolicy policy(kNx, kNu, kNodes);
  policy.times() << 0.0, 0.1, 0.25, 0.3, 0.5;  // non-uniform on purpose
  policy.nominalStates() = test::randomMatrix(kNx, kNodes, 21);
  policy.nominalInputs() = test::randomMatrix(kNu, kNodes, 22);
  policy.gains() = test::randomMatrix(kNu, kNx * kNodes, 23);
  return policy;
}

/// The formula with explicitly interpolated u_bar, x_bar and K (dense, allocating).
Vector reference(const FeedbackPolicy& p, int n, double alpha, const Vector& x) {
  const Vector u_bar = (1 - alpha) * p.nominalInputs().col(n) +
                       alpha * p.nominalInputs().col(std::min(n + 1, kNodes - 1));
  const Vector x_bar = (1 - alpha) * p.nominalStates().col(n) +
                       alpha * p.nominalStates().col(std::min(n + 1, kNodes - 1));
  const Matrix K =
      (1 - alpha) * Matrix(p.gain(n)) + alpha * Matrix(p.gain(std::min(n + 1, kNodes - 1)));
  return u_bar + K * (x - x_bar);
}

TEST(FeedbackPolicy, InterpolatesAtAndBetweenNodesAndHoldsOutside) {
  const FeedbackPolicy policy = makePolicy();
  const Vector x = test::randomMatrix(kNx, 1, 24);
  Vector u(kNu);
  for (int n = 0; n < kNodes; ++n) {
    policy.evaluate(policy.times()(n), x, u);
    EXPECT_LT((u - reference(policy, n, 0.0, x)).cwiseAbs().maxCoeff(), 1e-12) << "node " << n;
  }
  // t = 0.15 is a third of the way from node 1 (0.1) to node 2 (0.25).
  policy.evaluate(0.15, x, u);
  EXPECT_LT((u - reference(policy, 1, 1.0 / 3.0, x)).cwiseAbs().maxCoeff(), 1e-12);
  policy.evaluate(0.45, x, u);
  EXPECT_LT((u - reference(policy, 3, 0.75, x)).cwiseAbs().maxCoeff(), 1e-12);
  // Interpolating the product u_bar + K (x - x_bar) node-wise would differ: make sure it does.
  const Vector product_of_nodes =
      (2.0 / 3.0) * reference(policy, 1, 0.0, x) + (1.0 / 3.0) * reference(policy, 2, 0.0, x);
  policy.evaluate(0.15, x, u);
  EXPECT_GT((u - product_of_nodes).cwiseAbs().maxCoeff(), 1e-3);
  // Zero-order hold outside [t_0, t_N].
  policy.evaluate(-2.0, x, u);
  EXPECT_LT((u - reference(policy, 0, 0.0, x)).cwiseAbs().maxCoeff(), 1e-12);
  policy.evaluate(7.0, x, u);
  EXPECT_LT((u - reference(policy, kNodes - 1, 0.0, x)).cwiseAbs().maxCoeff(), 1e-12);
  Vector x_bar(kNx);
  policy.nominalState(0.15, x_bar);
  EXPECT_LT((x_bar - (2.0 / 3.0 * policy.nominalStates().col(1) +
                      1.0 / 3.0 * policy.nominalStates().col(2)))
                .cwiseAbs()
                .maxCoeff(),
            1e-12);
}

TEST(FeedbackPolicy, SubsetFeedbackEqualsFullFormulaWithOtherDeviationsZero) {
  const FeedbackPolicy policy = makePolicy();
  const std::array<int, 4> indices = {3, 7, 20, 35};
  const Vector values = test::randomMatrix(4, 1, 25);
  for (double t : {-1.0, 0.0, 0.15, 0.3, 0.42, 3.0}) {
    Vector x(kNx);
    policy.nominalState(t, x);
    for (int i = 0; i < 4; ++i) x(indices[i]) = values(i);
    Vector u_full(kNu), u_subset(kNu);
    policy.evaluate(t, x, u_full);
    policy.evaluateSubset(t, indices, values, u_subset);
    EXPECT_LT((u_full - u_subset).cwiseAbs().maxCoeff(), 1e-12) << "t = " << t;
    // And the subset is not just the nominal input.
    Vector u_bar(kNu);
    policy.nominalInput(t, u_bar);
    EXPECT_GT((u_subset - u_bar).cwiseAbs().maxCoeff(), 1e-3);
  }
}

TEST(FeedbackPolicy, OneLocatedPointServesEveryEvaluationAtItsTime) {
  const FeedbackPolicy policy = makePolicy();
  // Node times 0, 0.1, 0.25, 0.3, 0.5: 0.15 is a third of the way from node 1 to node 2, 0.45
  // three quarters from node 3 to node 4; before, at NaN and after: the end nodes, weight 0.
  const std::array<std::array<double, 3>, 6> cases = {{{0.15, 1, 1.0 / 3.0},
                                                       {0.45, 3, 0.75},
                                                       {0.1, 1, 0.0},
                                                       {-1.0, 0, 0.0},
                                                       {std::nan(""), 0, 0.0},
                                                       {2.0, 4, 0.0}}};
  const Vector x = test::randomMatrix(kNx, 1, 26);
  for (const auto& [t, node, alpha] : cases) {
    const PolicyPoint at = policy.locate(t);
    EXPECT_EQ(at.node, static_cast<int>(node)) << "t = " << t;
    EXPECT_NEAR(at.alpha, alpha, 1e-12) << "t = " << t;
    // Each evaluation at the point is the one at t, to the bit.
    Vector u_at(kNu), u_t(kNu), x_at(kNx), x_t(kNx);
    policy.evaluate(at, x, u_at);
    policy.evaluate(t, x, u_t);
    EXPECT_EQ(u_at, u_t);
    policy.nominalInput(at, u_at);
    policy.nominalInput(t, u_t);
    EXPECT_EQ(u_at, u_t);
    policy.nominalState(at, x_at);
    policy.nominalState(t, x_t);
    EXPECT_EQ(x_at, x_t);
  }
}

TEST(FeedbackPolicy, EvaluationAndSameSizeCopiesDoNotAllocate) {
  const FeedbackPolicy policy = makePolicy();
  TripleBuffer<FeedbackPolicy> buffer(policy);
  const Vector x = test::randomMatrix(kNx, 1, 26);
  const Vector values = test::randomMatrix(3, 1, 27);
  const std::array<int, 3> indices = {0, 1, 2};
  Vector u(kNu);
  const std::size_t before = test::allocationCount();
  for (double t = -0.1; t < 0.6; t += 0.01) {
    policy.evaluate(t, x, u);
    policy.evaluateSubset(t, indices, values, u);
  }
  buffer.writeSlot() = policy;
  buffer.publish();
  const FeedbackPolicy& latest = buffer.latest();
  latest.evaluate(0.2, x, u);
  EXPECT_EQ(test::allocationCount() - before, 0u);
  EXPECT_TRUE(latest.gains() == policy.gains());
  // The counter sees allocations inside the library too.
  FeedbackPolicy resized = policy;
  const std::size_t probe = test::allocationCount();
  resized.resize(kNx, kNu, kNodes + 1);
  EXPECT_GT(test::allocationCount(), probe);
}

}  // namespace
}  // namespace tether

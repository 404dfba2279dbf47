#include "robot_server/server/policy_source.hpp"

#include <limits>

namespace tether {

PolicySource::PolicySource(const TeleopOcp& ocp, const TeleopMpcSettings& settings,
                           TimeNs emulated_latency, Clock& clock, ClockMode mode)
    : clock_(clock),
      mode_(mode),
      evaluator_(settings.mode, ocp.layout),
      x_aug_(Vector::Zero(ocp.layout.stateDim())) {
  const int num_nodes = settings.numNodes();
  if (settings.mode == ControllerMode::kOracle) {
    oracle_ =
        std::make_unique<OracleController>(ocp.problem, settings, ocp.coldStartInputs(num_nodes));
  } else {
    MpcSettings ms = settings.toMpcSettings();
    ms.emulated_latency = emulated_latency;
    mpc_ =
        std::make_unique<MpcRunner>(ocp.problem, ms, ocp.coldStartInputs(num_nodes), clock_, mode);
  }
}

void PolicySource::start() {
  if (mpc_ && mode_ == ClockMode::kRealTime) mpc_->start();
}

void PolicySource::stop() {
  if (mpc_ && mode_ == ClockMode::kRealTime) mpc_->stop();
}

void PolicySource::corrupt() {
  int remaining = inject_faults_.load(std::memory_order_acquire);
  while (remaining > 0 && !inject_faults_.compare_exchange_weak(remaining, remaining - 1)) {
  }
  if (remaining <= 0) return;
  x_aug_(0) = std::numeric_limits<double>::quiet_NaN();
  injected_.fetch_add(1, std::memory_order_relaxed);
}

bool PolicySource::observe(double t, ConstVectorRef x, const TargetState& target) {
  evaluator_.observation(x, target, x_aug_);
  if (!mpc_) return false;  // oracle: solved in input()
  const double first = x_aug_(0);
  if (mode_ == ClockMode::kLockstep) {
    mpc_->publishDue();
    if (mpc_->solverFree()) {
      corrupt();
      mpc_->trigger(t, x_aug_);
    }
  } else {
    corrupt();
    mpc_->setObservation(t, x_aug_);
  }
  x_aug_(0) = first;
  if (!mpc_->policyBuffer().update()) return false;
  have_policy_ = true;
  const FeedbackPolicy& policy = mpc_->policyBuffer().read();
  if (policy.id() == policy_id_) return false;
  policy_id_ = policy.id();
  return true;
}

PolicySource::Input PolicySource::input(double t, VectorRef u) {
  if (oracle_) {
    // Along its own trajectory (oracle_controller.hpp): the WBC gets a plan to track, not the
    // measured posture back.
    const SolverResult& result = oracle_->input(t, x_aug_, u, OracleStart::kOwnTrajectory);
    if (!result.policy_valid && oracle_->plan().empty()) return {};
    return {&oracle_->plan(), oracle_->plan().locate(t)};
  }
  if (!have_policy_) return {};
  const FeedbackPolicy& policy = mpc_->policyBuffer().read();
  if (policy.empty() || t > policy.times()(policy.numNodes() - 1)) return {};
  const PolicyPoint at = policy.locate(t);
  evaluator_.evaluate(policy, at, x_aug_, u);
  return {&policy, at};
}

}  // namespace tether

#pragma once
// The policy source: the MPC as the WBC sees it. Observations go in (its own thread in real time,
// solves triggered behind the emulated latency in lockstep, the oracle's re-solve per tick); the
// newest usable policy and this tick's input u come out.

#include <atomic>
#include <cstdint>
#include <memory>

#include "common/clock.hpp"
#include "robot_server/mpc/mpc_runner.hpp"
#include "robot_server/teleop/oracle_controller.hpp"
#include "robot_server/teleop/teleop_ocp.hpp"
#include "robot_server/teleop/teleop_settings.hpp"
#include "robot_server/wbc/policy_evaluation.hpp"

namespace tether {

class PolicySource {
 public:
  /// emulated_latency: lockstep only, the time a solve takes before its policy is visible.
  PolicySource(const TeleopOcp& ocp, const TeleopMpcSettings& settings, TimeNs emulated_latency,
               Clock& clock, ClockMode mode);

  void start();  // the MPC thread (real time)
  void stop();

  /// Hands the MPC its observation (t, x, target); an injected fault corrupts this observation
  /// only. Returns true when a policy the WBC has not seen arrived.
  bool observe(double t, ConstVectorRef x, const TargetState& target);
  /// The policy the WBC follows at t, located at t once for every evaluation of this tick, with u
  /// its input for the last observe()'s measured state and target; policy nullptr when there is no
  /// usable policy (none, or t beyond it).
  struct Input {
    const FeedbackPolicy* policy = nullptr;
    PolicyPoint at;
  };
  Input input(double t, VectorRef u);
  /// Forgets the policy (it was made for a robot that has moved since): none until the next.
  void drop() { have_policy_ = false; }

  const MpcRunner* mpc() const { return mpc_.get(); }
  /// The next `calls` MPC observations are corrupted with a NaN: those solves fail for real.
  void injectFaults(int calls) { inject_faults_.store(calls, std::memory_order_release); }
  std::uint64_t injectedFaults() const { return injected_.load(std::memory_order_relaxed); }

 private:
  void corrupt();

  Clock& clock_;
  ClockMode mode_;
  std::unique_ptr<MpcRunner> mpc_;
  std::unique_ptr<OracleController> oracle_;
  TeleopPolicyEvaluator evaluator_;
  Vector x_aug_;  // the last observation
  bool have_policy_ = false;
  std::uint64_t policy_id_ = 0;
  std::atomic<int> inject_faults_{0};
  std::atomic<std::uint64_t> injected_{0};
};

}  // namespace tether

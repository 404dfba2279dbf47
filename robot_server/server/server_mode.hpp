#pragma once
// The robot server's modes, in one place: the states, what makes the server enter each, and the
// one action its entry takes (TeleopServer::enter). The WBC tick decides the mode anew every tick,
// in this order of precedence:
//
//   mode          entered when                               entry action
//   kNoState      the robot's state is silent beyond          count, log; forget the plan, the
//                 safety.state_timeout_s (from any mode)      posture and the safe stop; start
//                                                             again from the robot's next state
//   kDamping      a non-finite state or torque, a failed QP,  count, log; forget the plan, the
//                 or an e-stop with safety.stop: damping      posture and the safe stop
//   kSafeStop     an e-stop with safety.stop: safe, and       - (the safe stop's own phases:
//                 until the robot stood up after release      StopPhase)
//   kRunning      a usable policy and the operator's target   -
//   kHold         a usable policy, the target held (why:      - (the target governor freezes x_d)
//                 HoldReason)
//   kPostureHold  no usable policy, or a fault cleared        - (the reference takes the posture
//                                                             the robot has on its first tick)
//
// While damping, every tick sends the damping command and nothing else runs; while the state is
// silent, no command is sent at all (the robot's driver falls back to its own hold).

#include <cstdint>

namespace tether {

enum class ServerMode : std::uint8_t {
  kRunning,
  kHold,
  kPostureHold,
  kDamping,
  kSafeStop,
  kNoState
};
const char* serverModeName(ServerMode mode);

}  // namespace tether

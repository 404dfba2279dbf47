#include "robot_server/server/server_mode.hpp"

namespace tether {

const char* serverModeName(ServerMode mode) {
  switch (mode) {
    case ServerMode::kRunning:
      return "running";
    case ServerMode::kHold:
      return "hold";
    case ServerMode::kPostureHold:
      return "posture hold";
    case ServerMode::kDamping:
      return "damping";
    case ServerMode::kSafeStop:
      return "safe stop";
    case ServerMode::kNoState:
      return "no robot state";
  }
  return "unknown";
}

}  // namespace tether

#include "robot_server/daemon/console.hpp"

#include <poll.h>
#include <unistd.h>

#include <spdlog/spdlog.h>

namespace tether {

ConsoleCommand parseConsoleCommand(std::string line) {
  while (!line.empty() && (line.back() == '\n' || line.back() == '\r' || line.back() == ' ')) {
    line.pop_back();
  }
  ConsoleCommand c;
  if (line.rfind("grant ", 0) == 0) {
    c.kind = ConsoleCommand::Kind::kGrant;
    c.argument = line.substr(6);
  } else if (line == "revoke") {
    c.kind = ConsoleCommand::Kind::kRevoke;
  } else if (line == "estop") {
    c.kind = ConsoleCommand::Kind::kEstop;
  } else if (line.rfind("release ", 0) == 0 && line.size() > 8) {
    c.kind = ConsoleCommand::Kind::kRelease;
    c.argument = line.substr(8);
  } else if (line == "status") {
    c.kind = ConsoleCommand::Kind::kStatus;
  } else if (!line.empty()) {
    c.kind = ConsoleCommand::Kind::kUnknown;
    c.argument = line;
  }
  return c;
}

namespace {

void carryOut(const ConsoleCommand& c, DdsServerLink& link, TeleopServer& server, Clock& clock) {
  switch (c.kind) {
    case ConsoleCommand::Kind::kNone:
      return;
    case ConsoleCommand::Kind::kGrant:
      if (link.control().grantTo(c.argument)) {
        spdlog::info("robot_server: control granted to '{}' by the robot's operator", c.argument);
      } else {
        spdlog::warn("robot_server: cannot grant control to '{}': it has not asked for it",
                     c.argument);
      }
      return;
    case ConsoleCommand::Kind::kRevoke:
      link.control().authority().revoke(clock.now());
      spdlog::info("robot_server: control revoked by the robot's operator");
      return;
    case ConsoleCommand::Kind::kEstop:
      link.estops().engageFromConsole(clock.now());
      link.applyEstops();
      spdlog::warn("robot_server: e-stop engaged by the robot's console");
      return;
    case ConsoleCommand::Kind::kRelease: {
      const int released = link.estops().releaseFromConsole(c.argument);
      link.applyEstops();
      if (released == 0) {
        spdlog::warn("robot_server: console: no e-stop under '{}' (engaged: {})", c.argument,
                     link.estops().describe());
      } else {
        spdlog::warn(
            "robot_server: {} e-stop(s) released by the robot's console; still engaged: {}",
            released, link.estops().describe());
      }
      return;
    }
    case ConsoleCommand::Kind::kStatus: {
      const TickRecord& t = server.statusTick();
      const ControlState state = link.control().authority().state();
      spdlog::info("robot_server: {} | control {} | e-stops {} | ee [{:.3f} {:.3f} {:.3f}]",
                   serverModeName(server.mode()),
                   state.held ? "held by '" + state.holder + "'" : "free", link.estops().describe(),
                   t.ee_position.x(), t.ee_position.y(), t.ee_position.z());
      return;
    }
    case ConsoleCommand::Kind::kUnknown:
      spdlog::warn(
          "robot_server: console: unknown command '{}' (grant <operator_id>, revoke, estop, "
          "release <source>|all, status)",
          c.argument);
      return;
  }
}

}  // namespace

bool pollConsole(DdsServerLink& link, TeleopServer& server, Clock& clock) {
  pollfd fd{STDIN_FILENO, POLLIN, 0};
  if (poll(&fd, 1, 0) <= 0) return true;
  if ((fd.revents & (POLLIN | POLLHUP)) == 0) return true;
  char buffer[256];
  const ssize_t n = read(STDIN_FILENO, buffer, sizeof(buffer) - 1);
  if (n <= 0) return false;
  buffer[n] = '\0';
  carryOut(parseConsoleCommand(buffer), link, server, clock);
  return true;
}

}  // namespace tether

#pragma once
// The robot-side operator's console on standard input: `grant <operator_id>` hands control to an
// operator that has asked for it, `revoke` takes it away, `estop` stops the robot, `release
// <source>` (or `release all`) releases e-stops whoever engaged them (the override of the robot's
// own operator), `status` prints one line.

#include <string>

#include "common/clock.hpp"
#include "robot_server/server/dds_server_link.hpp"
#include "robot_server/server/teleop_server.hpp"

namespace tether {

struct ConsoleCommand {
  enum class Kind {
    kNone,
    kGrant,
    kRevoke,
    kEstop,
    kRelease,
    kStatus,
    kUnknown
  } kind = Kind::kNone;
  std::string argument;  // grant: the operator_id; release: the source or "all"; unknown: the line
};

/// One console line (trailing newline and spaces ignored).
ConsoleCommand parseConsoleCommand(std::string line);

/// Reads and carries out the lines waiting on standard input, without blocking; false once
/// standard input is closed.
bool pollConsole(DdsServerLink& link, TeleopServer& server, Clock& clock);

}  // namespace tether

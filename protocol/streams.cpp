#include "protocol/streams.hpp"

#include <stdexcept>

namespace tether {

const char* streamName(Stream stream) {
  switch (stream) {
    case Stream::kTarget:
      return "target";
    case Stream::kWrench:
      return "wrench";
    case Stream::kStatus:
      return "status";
    case Stream::kState:
      return "state";
    case Stream::kCommand:
      return "command";
    case Stream::kControl:
      return "control";
    case Stream::kControlRequest:
      return "control_request";
    case Stream::kEstop:
      return "estop";
  }
  return "unknown";
}

std::string topicName(std::string_view robot, Stream stream) {
  bool ok = !robot.empty();
  for (char c : robot) {
    const bool alnum = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9');
    ok = ok && (alnum || c == '_');
  }
  if (!ok) {
    throw std::invalid_argument("robot name '" + std::string(robot) +
                                "' must be non-empty and hold only letters, digits and '_'");
  }
  return "tether/" + std::string(robot) + "/" + streamName(stream);
}

StreamQos periodicQos(TimeNs period, int deadline_periods, TimeNs lease) {
  if (period <= 0 || deadline_periods <= 0) {
    throw std::invalid_argument("periodicQos: period and deadline_periods must be > 0");
  }
  StreamQos qos;
  qos.reliable = false;
  qos.transient_local = false;
  qos.depth = 1;
  qos.deadline = period * deadline_periods;
  qos.lease = lease;
  return qos;
}

StreamQos statusQos() {
  StreamQos qos;
  qos.reliable = true;
  qos.transient_local = true;
  qos.depth = 1;
  return qos;
}

StreamQos controlQos() {
  StreamQos qos;
  qos.reliable = true;
  qos.transient_local = true;
  qos.depth = 1;
  return qos;
}

StreamQos defaultQos(Stream stream) {
  switch (stream) {
    case Stream::kTarget:
      return periodicQos(1'000'000);
    case Stream::kWrench:
      return periodicQos(2'500'000);
    case Stream::kState:
      return periodicQos(1'000'000);
    case Stream::kCommand:
      return periodicQos(1'000'000);
    case Stream::kStatus:
      return statusQos();
    case Stream::kControl:
    case Stream::kControlRequest:
    case Stream::kEstop:
      return controlQos();
  }
  return statusQos();
}

}  // namespace tether

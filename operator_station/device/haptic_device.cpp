#include "operator_station/device/haptic_device.hpp"

namespace tether {

const char* toString(ForceOffCause cause) {
  switch (cause) {
    case ForceOffCause::kNone:
      return "on";
    case ForceOffCause::kButton:
      return "button";
    case ForceOffCause::kWatchdog:
      return "watchdog";
    case ForceOffCause::kOverSpeed:
      return "over-speed";
    case ForceOffCause::kSoftware:
      return "software";
    case ForceOffCause::kDisconnected:
      return "disconnected";
  }
  return "unknown";
}

}  // namespace tether

#include "common/log.hpp"

#include <stdexcept>

namespace tether {

void setLogLevel(std::string_view level) {
  const auto parsed = spdlog::level::from_str(std::string(level));
  // spdlog maps unknown names to "off"; only the literal "off" may mean off.
  if (parsed == spdlog::level::off && level != "off") {
    throw std::invalid_argument("log level must be one of " + std::string(logLevelNames()) +
                                " (got '" + std::string(level) + "')");
  }
  spdlog::set_level(parsed);
}

const char* logLevelNames() {
  return "trace, debug, info, warn, error, critical, off";
}

}  // namespace tether

#include "common/log.hpp"

#include <memory>
#include <stdexcept>

#include <spdlog/sinks/stdout_color_sinks.h>

namespace tether {
namespace {

// spdlog's own default logger writes to stdout, which carries a program's output (--json): every
// Tether executable logs to stderr instead, from before main.
const bool kLogsToStderr = [] {
  spdlog::set_default_logger(std::make_shared<spdlog::logger>(
      "", std::make_shared<spdlog::sinks::stderr_color_sink_mt>()));
  return true;
}();

}  // namespace

// Referenced by the linker option in common/CMakeLists.txt, so that every executable linking
// tether_common links this file, and its initializer above, even when it calls nothing here.
extern "C" const bool tether_logs_to_stderr = kLogsToStderr;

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

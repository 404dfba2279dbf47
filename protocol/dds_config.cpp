#include "protocol/dds_config.hpp"

#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <stdexcept>

namespace tether {
namespace {

constexpr const char* kSourceConfig = TETHER_SOURCE_DIR "/deploy/cyclonedds.xml";
constexpr const char* kInstalledConfig = TETHER_INSTALL_DATA_DIR "/cyclonedds.xml";

}  // namespace

std::string defaultDdsConfigPath() {
  std::error_code ec;
  if (std::filesystem::is_regular_file(kSourceConfig, ec)) return kSourceConfig;
  if (std::filesystem::is_regular_file(kInstalledConfig, ec)) return kInstalledConfig;
  return "";
}

std::string useTetherDdsConfig() {
  static std::once_flag once;
  static std::string uri;
  static std::string error;
  std::call_once(once, [] {
    if (const char* set = std::getenv("CYCLONEDDS_URI"); set != nullptr && set[0] != '\0') {
      uri = set;
      return;
    }
    const std::string path = defaultDdsConfigPath();
    if (path.empty()) {
      error = std::string(
                  "Cyclone DDS configuration not found: CYCLONEDDS_URI is not set and neither ") +
              kSourceConfig + " nor " + kInstalledConfig + " exists";
      return;
    }
    uri = "file://" + path;
    setenv("CYCLONEDDS_URI", uri.c_str(), 0);
  });
  if (!error.empty()) throw std::runtime_error(error);
  return uri;
}

}  // namespace tether

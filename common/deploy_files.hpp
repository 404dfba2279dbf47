#pragma once
// Files that Tether ships in deploy/ (configs, robot descriptions), found the same way from the
// build tree and from an installation.

#include <filesystem>
#include <string>

namespace tether {

/// The path of a shipped file, relative to deploy/ (e.g. "operator.yaml", "robots/x.urdf"): the
/// source tree's copy when it exists, otherwise the installed one under <prefix>/share/tether.
inline std::string deployFile(const std::string& relative) {
  const std::filesystem::path source =
      std::filesystem::path(TETHER_SOURCE_DIR) / "deploy" / relative;
  if (std::filesystem::exists(source)) return source.string();
  return (std::filesystem::path(TETHER_INSTALL_DATA_DIR) / relative).string();
}

}  // namespace tether

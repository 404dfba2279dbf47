#pragma once
// Finding Tether's files the same way from the build tree and from an installation: deploy/
// (configs, robot descriptions) and paths written relative to the project.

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

/// A path as a user or a config writes it (e.g. "deploy/robots/x.urdf"): as given when it exists
/// or is absolute, else relative to the source tree, else (for deploy/...) the installed copy
/// under <prefix>/share/tether; as given when none exists, so the error names what was written.
inline std::string projectFile(const std::string& path) {
  namespace fs = std::filesystem;
  const fs::path given(path);
  if (fs::exists(given) || given.is_absolute()) return path;
  const fs::path source = fs::path(TETHER_SOURCE_DIR) / given;
  if (fs::exists(source)) return source.string();
  const fs::path in_deploy = given.lexically_normal().lexically_relative("deploy");
  if (!in_deploy.empty() && *in_deploy.begin() != "..") {
    const fs::path installed = fs::path(TETHER_INSTALL_DATA_DIR) / in_deploy;
    if (fs::exists(installed)) return installed.string();
  }
  return path;
}

}  // namespace tether

#pragma once
// YAML configuration mapped onto typed settings structs. Every error names the file, the full key
// and the offending value ("deploy/robot.yaml: mpc.horizon must be > 0 (got -1)"), and keys that no
// settings struct reads are errors too (a typo must not silently fall back to a default).
//
//   ConfigFile file = ConfigFile::load("deploy/robot.yaml");
//   ConfigNode mpc = file.root().child("mpc");
//   settings.horizon = mpc.get<double>("horizon", positive, "must be > 0");
//   file.finish();  // throws on any key nobody read

#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>
#include <Eigen/Core>

namespace tether {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

namespace detail {
struct ConfigState;
}

class ConfigNode {
 public:
  bool has(const std::string& key) const;

  /// A required value; throws ConfigError when missing or of the wrong type.
  template <typename T>
  T get(const std::string& key) const {
    return convert<T>(key, required(key));
  }

  /// A required value that must satisfy valid(value); requirement reads after the key in the
  /// error, e.g. "must be > 0".
  template <typename T, typename Predicate>
  T get(const std::string& key, Predicate valid, const std::string& requirement) const {
    const YAML::Node node = required(key);
    T value = convert<T>(key, node);
    if (!valid(value)) fail(key, requirement + " (got " + describe(node) + ")");
    return value;
  }

  /// An optional value: fallback when the key is absent, checked like get() when present.
  template <typename T>
  T getOr(const std::string& key, const T& fallback) const {
    return has(key) ? get<T>(key) : fallback;
  }
  template <typename T, typename Predicate>
  T getOr(const std::string& key, const T& fallback, Predicate valid,
          const std::string& requirement) const {
    return has(key) ? get<T>(key, valid, requirement) : fallback;
  }

  /// A required nested map.
  ConfigNode child(const std::string& key) const;
  /// An optional nested map; an empty map when absent (so its getOr() defaults apply).
  ConfigNode childOr(const std::string& key) const;
  /// A required list of maps ([{link: ee, radius: 0.04}, ...]): one node per element, whose keys
  /// read as "key[i].name" and are checked by finish() like any other.
  std::vector<ConfigNode> childList(const std::string& key) const;
  /// This map's keys in file order (a map whose keys are names, e.g. joint: value); reading them
  /// is still up to get().
  std::vector<std::string> keys() const;

  /// "mpc.horizon" for key "horizon" in this node.
  std::string keyPath(const std::string& key) const;
  const std::string& fileName() const;

  /// Throws ConfigError "<file>: <key path> <message>".
  [[noreturn]] void fail(const std::string& key, const std::string& message) const;

 private:
  friend class ConfigFile;
  ConfigNode(std::shared_ptr<detail::ConfigState> state, YAML::Node node, std::string path);

  YAML::Node required(const std::string& key) const;
  template <typename T>
  T convert(const std::string& key, const YAML::Node& node) const;
  static std::string describe(const YAML::Node& node);

  std::shared_ptr<detail::ConfigState> state_;
  YAML::Node node_;
  std::string path_;
  std::set<std::string>* read_keys_ = nullptr;
};

class ConfigFile {
 public:
  /// Reads and parses; throws ConfigError naming the file (and line for syntax errors).
  static ConfigFile load(const std::string& path);
  /// Parses text as if it came from a file named source_name (tests, command-line overrides).
  static ConfigFile fromString(const std::string& text, const std::string& source_name);

  ConfigNode root() const;
  /// Throws ConfigError for the first key (in file order) that nothing read.
  void finish() const;

 private:
  explicit ConfigFile(std::shared_ptr<detail::ConfigState> state) : state_(std::move(state)) {}
  std::shared_ptr<detail::ConfigState> state_;
};

// ---- predicates for get() ----
inline bool positive(double v) {
  return v > 0;
}
inline bool nonNegative(double v) {
  return v >= 0;
}

template <>
double ConfigNode::convert<double>(const std::string& key, const YAML::Node& node) const;
template <>
int ConfigNode::convert<int>(const std::string& key, const YAML::Node& node) const;
template <>
bool ConfigNode::convert<bool>(const std::string& key, const YAML::Node& node) const;
template <>
std::string ConfigNode::convert<std::string>(const std::string& key, const YAML::Node& node) const;
template <>
std::vector<double> ConfigNode::convert<std::vector<double>>(const std::string& key,
                                                             const YAML::Node& node) const;
template <>
std::vector<std::string> ConfigNode::convert<std::vector<std::string>>(
    const std::string& key, const YAML::Node& node) const;
template <>
std::vector<std::vector<std::string>> ConfigNode::convert<std::vector<std::vector<std::string>>>(
    const std::string& key, const YAML::Node& node) const;
template <>
Eigen::Vector3d ConfigNode::convert<Eigen::Vector3d>(const std::string& key,
                                                     const YAML::Node& node) const;

}  // namespace tether

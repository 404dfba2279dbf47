#include "common/config.hpp"

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

namespace tether {
namespace detail {

struct ConfigState {
  std::string file;
  YAML::Node root;
  // Keys read, per map node visited (keyed by key path; "" is the root).
  std::map<std::string, std::set<std::string>> read_keys;
};

}  // namespace detail

namespace {

std::string lineOf(const YAML::Node& node) {
  const YAML::Mark mark = node.Mark();
  return mark.line >= 0 ? " (line " + std::to_string(mark.line + 1) + ")" : "";
}

// Walks the document in file order and reports the first key that no visited node read.
void checkUnread(const detail::ConfigState& state, const YAML::Node& node,
                 const std::string& path) {
  if (node.IsSequence()) {  // elements read as maps (childList) are checked like maps
    for (std::size_t i = 0; i < node.size(); ++i) {
      const std::string element_path = path + "[" + std::to_string(i) + "]";
      if (state.read_keys.count(element_path) != 0) checkUnread(state, node[i], element_path);
    }
    return;
  }
  if (!node.IsMap()) return;
  const auto visited = state.read_keys.find(path);
  for (const auto& entry : node) {
    const std::string key = entry.first.as<std::string>();
    const std::string key_path = path.empty() ? key : path + "." + key;
    if (visited == state.read_keys.end() || visited->second.count(key) == 0) {
      throw ConfigError(state.file + ": unknown key " + key_path + lineOf(entry.first));
    }
    checkUnread(state, entry.second, key_path);
  }
}

}  // namespace

ConfigNode::ConfigNode(std::shared_ptr<detail::ConfigState> state, YAML::Node node,
                       std::string path)
    : state_(std::move(state)), node_(std::move(node)), path_(std::move(path)) {
  read_keys_ = &state_->read_keys[path_];
}

bool ConfigNode::has(const std::string& key) const {
  return node_.IsMap() && node_[key].IsDefined() && !node_[key].IsNull();
}

std::string ConfigNode::keyPath(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

const std::string& ConfigNode::fileName() const {
  return state_->file;
}

void ConfigNode::fail(const std::string& key, const std::string& message) const {
  throw ConfigError(state_->file + ": " + keyPath(key) + " " + message);
}

YAML::Node ConfigNode::required(const std::string& key) const {
  if (!has(key)) throw ConfigError(state_->file + ": missing key " + keyPath(key));
  read_keys_->insert(key);
  return node_[key];
}

ConfigNode ConfigNode::child(const std::string& key) const {
  const YAML::Node node = required(key);
  if (!node.IsMap()) fail(key, "must be a map of settings (got " + describe(node) + ")");
  return ConfigNode(state_, node, keyPath(key));
}

ConfigNode ConfigNode::childOr(const std::string& key) const {
  if (!has(key)) return ConfigNode(state_, YAML::Node(YAML::NodeType::Map), keyPath(key));
  return child(key);
}

std::vector<ConfigNode> ConfigNode::childList(const std::string& key) const {
  const YAML::Node node = required(key);
  if (!node.IsSequence()) fail(key, "must be a list (got " + describe(node) + ")");
  std::vector<ConfigNode> elements;
  for (std::size_t i = 0; i < node.size(); ++i) {
    const std::string element = key + "[" + std::to_string(i) + "]";
    if (!node[i].IsMap()) fail(element, "must be a map (got " + describe(node[i]) + ")");
    elements.push_back(ConfigNode(state_, node[i], keyPath(element)));
  }
  return elements;
}

std::vector<std::string> ConfigNode::keys() const {
  std::vector<std::string> names;
  if (!node_.IsMap()) return names;
  for (const auto& entry : node_) names.push_back(entry.first.as<std::string>());
  return names;
}

std::string ConfigNode::describe(const YAML::Node& node) {
  if (node.IsScalar()) return node.Scalar();
  if (node.IsSequence()) return "a list";
  if (node.IsMap()) return "a map";
  return "nothing";
}

template <>
double ConfigNode::convert<double>(const std::string& key, const YAML::Node& node) const {
  double value = 0.0;
  if (!node.IsScalar() || !YAML::convert<double>::decode(node, value) || !std::isfinite(value)) {
    fail(key, "must be a finite number (got " + describe(node) + ")");
  }
  return value;
}

template <>
int ConfigNode::convert<int>(const std::string& key, const YAML::Node& node) const {
  int value = 0;
  if (!node.IsScalar() || !YAML::convert<int>::decode(node, value)) {
    fail(key, "must be an integer (got " + describe(node) + ")");
  }
  return value;
}

template <>
bool ConfigNode::convert<bool>(const std::string& key, const YAML::Node& node) const {
  bool value = false;
  if (!node.IsScalar() || !YAML::convert<bool>::decode(node, value)) {
    fail(key, "must be true or false (got " + describe(node) + ")");
  }
  return value;
}

template <>
std::string ConfigNode::convert<std::string>(const std::string& key, const YAML::Node& node) const {
  if (!node.IsScalar()) fail(key, "must be a string (got " + describe(node) + ")");
  return node.Scalar();
}

template <>
std::vector<double> ConfigNode::convert<std::vector<double>>(const std::string& key,
                                                             const YAML::Node& node) const {
  if (!node.IsSequence()) fail(key, "must be a list of numbers (got " + describe(node) + ")");
  std::vector<double> values;
  for (std::size_t i = 0; i < node.size(); ++i) {
    double value = 0.0;
    if (!node[i].IsScalar() || !YAML::convert<double>::decode(node[i], value) ||
        !std::isfinite(value)) {
      fail(key + "[" + std::to_string(i) + "]",
           "must be a finite number (got " + describe(node[i]) + ")");
    }
    values.push_back(value);
  }
  return values;
}

template <>
std::vector<std::string> ConfigNode::convert<std::vector<std::string>>(
    const std::string& key, const YAML::Node& node) const {
  if (!node.IsSequence()) fail(key, "must be a list of strings (got " + describe(node) + ")");
  std::vector<std::string> values;
  for (std::size_t i = 0; i < node.size(); ++i) {
    if (!node[i].IsScalar())
      fail(key + "[" + std::to_string(i) + "]", "must be a string (got " + describe(node[i]) + ")");
    values.push_back(node[i].Scalar());
  }
  return values;
}

template <>
std::vector<std::vector<std::string>> ConfigNode::convert<std::vector<std::vector<std::string>>>(
    const std::string& key, const YAML::Node& node) const {
  if (!node.IsSequence()) fail(key, "must be a list of lists (got " + describe(node) + ")");
  std::vector<std::vector<std::string>> values;
  for (std::size_t i = 0; i < node.size(); ++i) {
    values.push_back(
        convert<std::vector<std::string>>(key + "[" + std::to_string(i) + "]", node[i]));
  }
  return values;
}

template <>
Eigen::Vector3d ConfigNode::convert<Eigen::Vector3d>(const std::string& key,
                                                     const YAML::Node& node) const {
  const std::vector<double> values = convert<std::vector<double>>(key, node);
  if (values.size() != 3) {
    fail(key, "must be a list of 3 numbers (got " + std::to_string(values.size()) + ")");
  }
  return Eigen::Vector3d(values[0], values[1], values[2]);
}

ConfigFile ConfigFile::load(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open the configuration file");
  std::stringstream text;
  text << in.rdbuf();
  return fromString(text.str(), path);
}

ConfigFile ConfigFile::fromString(const std::string& text, const std::string& source_name) {
  auto state = std::make_shared<detail::ConfigState>();
  state->file = source_name;
  try {
    state->root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw ConfigError(source_name + ":" + std::to_string(e.mark.line + 1) + ":" +
                      std::to_string(e.mark.column + 1) + ": YAML syntax error: " + e.msg);
  }
  if (state->root.IsNull()) state->root = YAML::Node(YAML::NodeType::Map);
  if (!state->root.IsMap())
    throw ConfigError(source_name + ": the top level must be a map of settings");
  return ConfigFile(std::move(state));
}

ConfigNode ConfigFile::root() const {
  return ConfigNode(state_, state_->root, "");
}

void ConfigFile::finish() const {
  checkUnread(*state_, state_->root, "");
}

}  // namespace tether

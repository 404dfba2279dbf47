#include "sim_robot/sim_config.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/settings_table.hpp"

namespace tether {

namespace {

// The sections' numeric keys and their bounds, declared once for the loader and
// validateSimSettings().
constexpr SettingsField<SimSettings> kPhysicsFields[] = {
    {"rate_hz", &SimSettings::rate_hz, Bound::within(100.0, 4000.0, "must be in [100, 4000] Hz")},
    {"solver_iterations", &SimSettings::solver_iterations,
     Bound::within(1.0, 1000.0, "must be in [1, 1000]")},
    {"solver_residual_threshold", &SimSettings::solver_residual_threshold,
     Bound::atLeast(0.0, "must be >= 0 (N s)^2")},
    {"gravity", &SimSettings::gravity_world},
    {"linear_damping", &SimSettings::linear_damping, Bound::nonNegative()},
    {"angular_damping", &SimSettings::angular_damping, Bound::nonNegative()},
    {"max_coordinate_velocity", &SimSettings::max_coordinate_velocity, Bound::positive()},
    {"self_collision", &SimSettings::self_collision},
    {"link_friction", &SimSettings::link_friction, Bound::nonNegative()},
};
constexpr SettingsTable<SimSettings> kPhysics{"physics.", kPhysicsFields};

constexpr Bound kSigma = Bound::atLeast(0.0, "must be a standard deviation >= 0");
constexpr SettingsField<SimNoiseSettings> kNoiseFields[] = {
    {"joint_position", &SimNoiseSettings::joint_position, kSigma},
    {"joint_velocity", &SimNoiseSettings::joint_velocity, kSigma},
    {"base_position", &SimNoiseSettings::base_position, kSigma},
    {"base_orientation", &SimNoiseSettings::base_orientation, kSigma},
    {"base_linear_velocity", &SimNoiseSettings::base_linear_velocity, kSigma},
    {"base_angular_velocity", &SimNoiseSettings::base_angular_velocity, kSigma},
    {"ft_force", &SimNoiseSettings::ft_force, kSigma},
    {"ft_torque", &SimNoiseSettings::ft_torque, kSigma},
};
constexpr SettingsTable<SimNoiseSettings> kNoise{"noise.", kNoiseFields};

constexpr SettingsField<HoldSettings> kHoldFields[] = {
    {"kp_per_effort", &HoldSettings::kp_per_effort, Bound::nonNegative()},
    {"kd_per_effort", &HoldSettings::kd_per_effort, Bound::nonNegative()},
};
constexpr SettingsTable<HoldSettings> kHold{"hold.", kHoldFields};

bool atLeastZero(double v) {
  return v >= 0.0;
}

/// A box from its map; keys absent from the map keep the values of `defaults`, except that
/// position and size are required when required_geometry is set.
SimBoxSettings readBox(const ConfigNode& node, const SimBoxSettings& defaults, bool soft_contact,
                       bool required_geometry) {
  SimBoxSettings box = defaults;
  box.position_world = required_geometry
                           ? node.get<Eigen::Vector3d>("position")
                           : node.getOr<Eigen::Vector3d>("position", box.position_world);
  box.euler_zyx = node.getOr<Eigen::Vector3d>("euler_zyx", box.euler_zyx);
  box.size = required_geometry ? node.get<Eigen::Vector3d>("size")
                               : node.getOr<Eigen::Vector3d>("size", box.size);
  if (!(box.size.array() > 0.0).all()) {
    node.fail("size", "must have three edge lengths > 0 m");
  }
  box.friction = node.getOr<double>("friction", box.friction, atLeastZero, "must be >= 0");
  if (soft_contact) {
    box.contact_stiffness = node.getOr<double>("contact_stiffness", box.contact_stiffness,
                                               atLeastZero, "must be >= 0 N/m (0: rigid)");
    box.contact_damping = node.getOr<double>("contact_damping", box.contact_damping, atLeastZero,
                                             "must be >= 0 N s/m");
  }
  return box;
}

// The ConfigNode API reads keys by name; the names of the static boxes are the user's, so they are
// listed from the raw document and then read (and checked for unknown keys) through ConfigNode.
std::vector<std::string> mapKeys(const YAML::Node& root, const std::string& key) {
  std::vector<std::string> keys;
  const YAML::Node node = root[key];
  if (!node.IsDefined() || !node.IsMap()) return keys;
  for (const auto& entry : node) keys.push_back(entry.first.as<std::string>());
  return keys;
}

SimSettings readSettings(const ConfigFile& file, const YAML::Node& raw) {
  SimSettings s;
  const ConfigNode root = file.root();
  s.source = root.fileName();

  const ConfigNode robot = root.childOr("robot");
  s.urdf_path = robot.getOr<std::string>("urdf", s.urdf_path);
  // A relative description path is relative to the configuration file, wherever it is run from.
  if (robot.has("urdf") && std::filesystem::path(s.urdf_path).is_relative()) {
    s.urdf_path =
        (std::filesystem::path(s.source).parent_path() / s.urdf_path).lexically_normal().string();
  }
  const std::string base = robot.getOr<std::string>("base", "floating");
  if (base == "floating") {
    s.base_type = BaseType::kFloating;
  } else if (base == "fixed") {
    s.base_type = BaseType::kFixed;
  } else {
    robot.fail("base", "must be floating or fixed (got " + base + ")");
  }
  s.foot_links = robot.getOr<std::vector<std::string>>("foot_links", s.foot_links);
  s.ft_sensor_link = robot.getOr<std::string>("ft_sensor_link", s.ft_sensor_link);
  const std::string mesh = robot.getOr<std::string>("mesh_collision", "convex_hull");
  if (mesh == "convex_hull") {
    s.mesh_collision = MeshCollision::kConvexHull;
  } else if (mesh == "bounding_box") {
    s.mesh_collision = MeshCollision::kBoundingBox;
  } else {
    robot.fail("mesh_collision", "must be convex_hull or bounding_box (got " + mesh + ")");
  }

  const ConfigNode physics = root.childOr("physics");
  readFields(physics, kPhysics, s);
  if (physics.has("self_collision_exclude")) {
    s.self_collision_exclude.clear();
    for (const std::string& pair :
         physics.get<std::vector<std::string>>("self_collision_exclude")) {
      std::istringstream words(pair);
      std::string first, second, extra;
      if (!(words >> first >> second) || (words >> extra)) {
        physics.fail("self_collision_exclude",
                     "entries must be two link names separated by a space (got '" + pair + "')");
      }
      s.self_collision_exclude.emplace_back(first, second);
    }
  }

  const ConfigNode ground = root.childOr("ground");
  s.ground_height = ground.getOr<double>("height", s.ground_height);
  s.ground_friction =
      ground.getOr<double>("friction", s.ground_friction, atLeastZero, "must be >= 0");

  if (root.has("block")) {
    const ConfigNode block = root.child("block");
    s.block_enabled = block.getOr<bool>("enabled", true);
    if (s.block_enabled) s.block = readBox(block, s.block, true, false);
  }

  if (root.has("static_boxes")) {
    const ConfigNode boxes = root.child("static_boxes");
    for (const std::string& name : mapKeys(raw, "static_boxes")) {
      SimBoxSettings defaults;
      defaults.name = name;
      s.static_boxes.push_back(readBox(boxes.child(name), defaults, false, true));
    }
  }

  const ConfigNode noise = root.childOr("noise");
  s.noise.seed = static_cast<std::uint64_t>(noise.getOr<int>(
      "seed", static_cast<int>(s.noise.seed), [](int v) { return v >= 0; }, "must be >= 0"));
  readFields(noise, kNoise, s.noise);

  const ConfigNode hold = root.childOr("hold");
  readFields(hold, kHold, s.hold);

  const ConfigNode process = root.childOr("process");
  s.report_interval_s =
      process.getOr<double>("report_interval_s", s.report_interval_s, positive, "must be > 0 s");
  s.publish_decimation = process.getOr<int>(
      "publish_decimation", s.publish_decimation, [](int v) { return v >= 1; }, "must be >= 1");
  s.network = readDdsNetwork(root.childOr("network"));

  file.finish();
  validateSimSettings(s);
  return s;
}

}  // namespace

SimBoxSettings defaultBlock() {
  SimBoxSettings block;
  block.name = "block";
  block.position_world = Eigen::Vector3d(0.9, 0.0, 0.2);
  block.size = Eigen::Vector3d(0.3, 0.4, 0.4);
  block.friction = 0.5;
  block.contact_stiffness = 3.0e4;
  block.contact_damping = 300.0;
  return block;
}

bool SimNoiseSettings::enabled() const {
  return joint_position > 0 || joint_velocity > 0 || base_position > 0 || base_orientation > 0 ||
         base_linear_velocity > 0 || base_angular_velocity > 0 || ft_force > 0 || ft_torque > 0;
}

SimSettings simSettingsFromString(const std::string& text, const std::string& source_name) {
  const ConfigFile file = ConfigFile::fromString(text, source_name);
  return readSettings(file, YAML::Load(text));
}

void useFixedBaseRobot(SimSettings& settings, const std::string& urdf_path) {
  settings.urdf_path = urdf_path;
  settings.base_type = BaseType::kFixed;
  settings.foot_links.clear();
  settings.self_collision_exclude.clear();
  settings.block_enabled = false;
}

SimSettings loadSimSettings(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open the configuration file");
  std::stringstream text;
  text << in.rdbuf();
  return simSettingsFromString(text.str(), path);
}

void validateSimSettings(const SimSettings& s) {
  const auto fail = [&](const std::string& message) {
    throw ConfigError(s.source + ": " + message);
  };
  try {
    checkFields(kPhysics, s);
    checkFields(kNoise, s.noise);
    checkFields(kHold, s.hold);
  } catch (const std::invalid_argument& e) {
    fail(e.what());
  }
  for (std::size_t i = 0; i < s.static_boxes.size(); ++i) {
    for (std::size_t j = i + 1; j < s.static_boxes.size(); ++j) {
      if (s.static_boxes[i].name == s.static_boxes[j].name) {
        fail("static_boxes." + s.static_boxes[i].name + " is defined twice");
      }
    }
  }
}

}  // namespace tether

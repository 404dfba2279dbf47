#pragma once
// A settings struct's fields declared once, as {YAML key, member, bound}: the loader reads through
// the table (ConfigError "<file>: wbc.rate_hz must be within [50, 1000] Hz (got 10)") and the
// struct's validate() checks through it (std::invalid_argument "wbc.rate_hz must be ... (got 10)").
//
//   constexpr SettingsField<WbcSettings> kFields[] = {
//       {"rate_hz", &WbcSettings::rate_hz, Bound::within(50.0, 1000.0, "must be within [50,
//       1000]")},
//       {"base_kp", &WbcSettings::base_kp, Bound::nonNegative()}};
//   constexpr SettingsTable<WbcSettings> kTable{"wbc.", kFields};
//   readFields(node, kTable, settings);  // loader
//   checkFields(kTable, settings);       // validate()

#include <cmath>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <variant>

#include <Eigen/Core>

#include "common/config.hpp"

namespace tether {

/// lo <= v (lo < v when lo_open) and v <= hi (v < hi when hi_open), for every component of a
/// vector; requirement is what an error says after the key.
struct Bound {
  static constexpr double kInf = std::numeric_limits<double>::infinity();

  double lo = -kInf;
  bool lo_open = false;
  double hi = kInf;
  bool hi_open = false;
  const char* requirement = "must be finite";

  static constexpr Bound positive() { return {0.0, true, kInf, false, "must be > 0"}; }
  static constexpr Bound nonNegative() { return {0.0, false, kInf, false, "must be >= 0"}; }
  static constexpr Bound atLeast(double lo, const char* requirement) {
    return {lo, false, kInf, false, requirement};
  }
  /// The closed interval [lo, hi].
  static constexpr Bound within(double lo, double hi, const char* requirement) {
    return {lo, false, hi, false, requirement};
  }

  constexpr bool admits(double v) const {
    return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
  bool admits(const Eigen::Vector3d& v) const {
    return admits(v.x()) && admits(v.y()) && admits(v.z());
  }
};

template <typename Settings>
struct SettingsField {
  using Member = std::variant<double Settings::*, int Settings::*, bool Settings::*,
                              Eigen::Vector3d Settings::*>;
  const char* key;
  Member member;
  Bound bound = {};  // ignored for bool
};

template <typename Settings>
struct SettingsTable {
  /// What validate()'s errors start with: "wbc." names wbc.rate_hz as the YAML file does.
  const char* prefix;
  std::span<const SettingsField<Settings>> fields;
};

/// The value as an error quotes it: the shortest text that reads back to it ("0.1", "1e-06").
std::string describeSetting(double value);
std::string describeSetting(int value);
std::string describeSetting(const Eigen::Vector3d& value);

/// Reads every field of the table present in node into settings (absent keys keep their values);
/// a value out of its bound throws ConfigError naming the file, the key and the value.
template <typename Settings>
void readFields(const ConfigNode& node, const SettingsTable<Settings>& table, Settings& settings) {
  for (const SettingsField<Settings>& field : table.fields) {
    std::visit(
        [&](auto member) {
          using T = std::remove_reference_t<decltype(settings.*member)>;
          if constexpr (std::is_same_v<T, bool>) {
            settings.*member = node.getOr<bool>(field.key, settings.*member);
          } else {
            const Bound& bound = field.bound;
            settings.*member = node.getOr<T>(
                field.key, settings.*member, [&bound](const T& v) { return bound.admits(v); },
                bound.requirement);
          }
        },
        field.member);
  }
}

/// Throws std::invalid_argument "<prefix><key> <requirement> (got <value>)" for the first field
/// out of its bound (or not finite).
template <typename Settings>
void checkFields(const SettingsTable<Settings>& table, const Settings& settings) {
  for (const SettingsField<Settings>& field : table.fields) {
    std::visit(
        [&](auto member) {
          using T = std::remove_cvref_t<decltype(settings.*member)>;
          if constexpr (!std::is_same_v<T, bool>) {
            const T& value = settings.*member;
            bool finite = true;
            if constexpr (std::is_same_v<T, double>) finite = std::isfinite(value);
            if constexpr (std::is_same_v<T, Eigen::Vector3d>) finite = value.allFinite();
            if (!finite || !field.bound.admits(value)) {
              throw std::invalid_argument(std::string(table.prefix) + field.key + " " +
                                          field.bound.requirement + " (got " +
                                          describeSetting(value) + ")");
            }
          }
        },
        field.member);
  }
}

/// readFields, then settings.validate() (the table again and the cross-field checks), whose
/// std::invalid_argument becomes a ConfigError naming the file.
template <typename Settings>
void readValidated(const ConfigNode& node, const SettingsTable<Settings>& table,
                   Settings& settings) {
  readFields(node, table, settings);
  try {
    settings.validate();
  } catch (const std::invalid_argument& e) {
    throw ConfigError(node.fileName() + ": " + e.what());
  }
}

}  // namespace tether

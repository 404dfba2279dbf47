#pragma once
// Which Cyclone DDS configuration Tether's processes use.

#include <string>

namespace tether {

/// Points CYCLONEDDS_URI at Tether's deploy/cyclonedds.xml (source tree first, then the installed
/// share/tether copy) unless the variable is already set, and returns the URI in effect. Called by
/// the first Participant; call it earlier to pass the same configuration on to child processes.
/// Throws std::runtime_error naming the paths it tried when neither file exists.
std::string useTetherDdsConfig();

/// The default configuration file that useTetherDdsConfig() would choose ("" when none exists).
std::string defaultDdsConfigPath();

}  // namespace tether

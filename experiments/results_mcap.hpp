#pragma once
// A run's traces (the CSV files' content) as one MCAP file, to replay or plot in Foxglove or
// Lichtblick: per experiment and controller mode a JSON channel of its samples, and /tf with the
// commanded target and the end effector of each free-motion and constraint run as frames.

#include <cstdint>
#include <map>
#include <string>

#include "experiments/results_io.hpp"

namespace tether {

/// Writes path (zstd chunks, summary, indexes); returns the messages written per topic. Log times
/// are the simulated time of each sample. Throws mcap::McapError naming the path.
std::map<std::string, std::uint64_t> writeResultsMcap(const ExperimentResults& results,
                                                      const std::string& path);

}  // namespace tether

#pragma once
// The experiments' outputs: DIR/results.json (per mode the free-motion error, the contact force
// std, unstable trials, peak and hold std, the cage clearance; and the settings used),
// DIR/details.json (diagnostics per trial), CSV traces, PNG plots and the terminal table.

#include <optional>
#include <string>
#include <vector>

#include "experiments/experiments.hpp"

namespace tether {

struct ExperimentResults {
  ExperimentOptions options;
  std::vector<FreeMotionResult> free_motion;
  std::vector<ContactResult> contact;
  std::vector<ConstraintResult> constraint;
};

/// results.json as text.
std::string resultsJson(const ExperimentResults& results);
/// details.json as text (per-trial diagnostics, holds, watchdog ticks).
std::string detailsJson(const ExperimentResults& results);
/// The table printed to the terminal (and into RESULTS.md).
std::string resultsTable(const ExperimentResults& results);
/// Writes results.json, details.json, the CSV traces and run.mcap (the traces for Foxglove or
/// Lichtblick) into dir (created); returns the files.
std::vector<std::string> writeResults(const ExperimentResults& results, const std::string& dir);

/// The PNG figures in the manner of the paper's (per-axis traces, error box plots, force after
/// contact, the zig-zag over the cage); appends their paths to files.
void writePlots(const ExperimentResults& results, const std::string& dir,
                std::vector<std::string>& files);

/// "14ms", "0.014s", "14000us", "0.014" (seconds); throws std::invalid_argument naming option.
double parseDurationSeconds(const std::string& text, const std::string& option);

}  // namespace tether

#pragma once
// The --impair options, the same on every executable (header-only: only apps link CLI11).

#include <string>

#include <CLI/CLI.hpp>

#include "protocol/impairment.hpp"

namespace tether {

struct ImpairmentOptions {
  std::string both;
  std::string up;
  std::string down;

  /// Throws std::invalid_argument naming the option and the bad token.
  LinkImpairment parse() const { return parseLinkImpairment(both, up, down); }
};

/// Adds --impair, and with per_direction also --impair-up and --impair-down.
inline void addImpairmentOptions(CLI::App& app, ImpairmentOptions& options,
                                 bool per_direction = true) {
  app.add_option(
      "--impair", options.both,
      "network impairments, e.g. delay=50ms,jitter=10ms,loss=5%,seed=1 (keys: delay, jitter, "
      "dist=uniform|normal, loss, ge=p_gb:p_bg:loss_good:loss_bad, reorder=on|off, dup, "
      "rate=2Mbit, seed)");
  if (per_direction) {
    app.add_option("--impair-up", options.up, "operator -> robot impairments (override --impair)");
    app.add_option("--impair-down", options.down,
                   "robot -> operator impairments (override --impair)");
  }
}

}  // namespace tether

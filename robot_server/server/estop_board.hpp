#pragma once
// Who stopped the robot: the e-stops engaged, each owned by the participant that engaged it.
// A stop is released only by its owner (the participant whose writer engaged it; in secure mode its
// identity, which DDS Security binds to the certificate) or by the robot's own console. A release
// under the same source name from anyone else is refused and said once per attempt.
//
//   EstopBoard board(/*by_identity=*/security.enabled);
//   board.fromPeer(participant, "safety_officer", true, now);   // the stop's reader
//   board.fromConsole("all");                                   // the robot's operator
//   server.setEstop(board.engaged());

#include <cstdint>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include "common/clock.hpp"
#include "protocol/dds.hpp"

namespace tether {

enum class EstopOutcome : std::uint8_t {
  kEngaged,         // a new stop
  kAlreadyEngaged,  // this owner's stop under this source was engaged already
  kReleased,        // its owner released it
  kNotEngaged,      // a release of nothing (no stop under this source)
  kRefused,         // a release of a stop that another participant engaged: ignored
  kOverflow,        // engaged, beyond the table: only the console releases it
};

class EstopBoard {
 public:
  /// by_identity: owners are compared by the identity part of their GUID (DDS Security derives the
  /// first 6 bytes of a participant's GUID from its certificate's subject), so a restarted tool
  /// with the same certificate releases its own stop; otherwise by the whole participant GUID (a
  /// restarted tool is another participant: the console releases what it left engaged).
  explicit EstopBoard(bool by_identity, std::size_t capacity = 32);

  /// An EmergencyStop sample from `participant` (the writer's participant) under `source`.
  EstopOutcome fromPeer(const Guid& participant, std::string_view source, bool engaged, TimeNs now);
  /// The robot's console engages a stop of its own ("console").
  void engageFromConsole(TimeNs now);
  /// The robot's console releases every stop under `source`, or every stop with "all"; returns
  /// how many it released.
  int releaseFromConsole(std::string_view source);

  bool engaged() const;
  /// "'officer' (participant 0a1b...), console" or "none".
  std::string describe() const;
  std::uint64_t refusedReleases() const;

 private:
  struct Stop {
    Guid owner;
    bool console = false;
    std::string source;
    TimeNs since = 0;
  };
  bool sameOwner(const Guid& a, const Guid& b) const;

  bool by_identity_;
  std::size_t capacity_;
  mutable std::mutex mutex_;
  std::vector<Stop> stops_;
  bool overflow_ = false;  // an engage found the table full
  std::uint64_t refused_ = 0;
};

}  // namespace tether

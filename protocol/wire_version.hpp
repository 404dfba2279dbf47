#pragma once
// Peers of another wire version: their target and wrench topics have other names (streams.hpp),
// so they are never read, but Cyclone's built-in topics still name them. WireVersionWatch refuses
// each one on this robot's topics, once per participant and topic, with one line saying why.
//
//   WireVersionWatch watch(participant, "sim", "robot_server");  // logs each refusal itself
//   if (watch.present(WirePeer::kRobotServer) > 0) ...          // lock-free, any thread

#include <array>
#include <atomic>
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "protocol/dds.hpp"
#include "protocol/streams.hpp"

namespace tether {

/// Who is at the other end of an endpoint: targets are written by operator stations and read by
/// robot servers, wrenches the reverse.
enum class WirePeer : std::uint8_t { kOperatorStation, kRobotServer };
inline constexpr std::size_t kWirePeerCount = 2;
/// "operator station", "robot_server".
const char* wirePeerName(WirePeer peer);

/// One remote endpoint of another wire version on a topic of this robot.
struct WireVersionRefusal {
  Guid participant;
  std::string topic;  // "tether/sim/target"
  Stream stream = Stream::kTarget;
  std::uint32_t version = 0;  // the peer's wire version, from the topic name
  bool writes = false;        // a writer on `topic` (else a reader)
  WirePeer peer = WirePeer::kOperatorStation;
  /// "refused an operator station speaking Tether wire version 3 (participant ..., writes
  /// tether/sim/target_v3 without the base command): upgrade it to wire version 4"
  std::string description;
};

/// The refusal of an endpoint (a writer when `writes`) of `participant` on `topic`, or nullopt
/// when the topic is not this robot's target or wrench topic under another wire version.
std::optional<WireVersionRefusal> wireVersionRefusal(std::string_view robot, std::string_view topic,
                                                     const Guid& participant, bool writes);

/// Reads the built-in DCPSPublication and DCPSSubscription topics of a participant and refuses
/// every endpoint wireVersionRefusal() names: one error line "<program>: <description>" per
/// (participant, topic), a count, the refusals, and how many such endpoints are present now. The
/// built-in samples are taken in listeners, on Cyclone's own threads (discovery, or the thread
/// creating a local endpoint), never on the caller's: no real-time thread polls it.
class WireVersionWatch {
 public:
  /// `program` starts the log lines ("robot_server", "operator_station").
  WireVersionWatch(const Participant& participant, std::string robot, std::string program);
  ~WireVersionWatch();
  WireVersionWatch(const WireVersionWatch&) = delete;
  WireVersionWatch& operator=(const WireVersionWatch&) = delete;

  /// Refusals so far: one per (participant, topic). Lock-free.
  std::uint64_t count() const { return count_.load(std::memory_order_acquire); }
  /// Endpoints of another wire version of that kind of peer present now (an endpoint leaves when
  /// it is deleted or its participant's lease expires). Lock-free.
  std::uint32_t present(WirePeer peer) const {
    return present_count_[static_cast<std::size_t>(peer)].load(std::memory_order_acquire);
  }
  /// The newest refusal of that kind of peer into `out`; false when there is none. Locks and
  /// copies: not for a real-time tick.
  bool newest(WirePeer peer, WireVersionRefusal& out) const;
  /// Every refusal so far, oldest first. Locks and copies.
  std::vector<WireVersionRefusal> refusals() const;

 private:
  struct PresentEndpoint {
    dds_instance_handle_t instance = 0;
    bool writes = false;
    WirePeer peer = WirePeer::kOperatorStation;
  };
  static void onPublications(dds_entity_t reader, void* arg);
  static void onSubscriptions(dds_entity_t reader, void* arg);
  /// Takes every pending built-in sample of `reader` and logs the new refusals.
  void drain(dds_entity_t reader, bool writes);
  /// Under mutex_: one built-in sample (an endpoint that appeared, changed or left); true when
  /// it is a new refusal (appended to refusals_).
  bool noteLocked(const dds_builtintopic_endpoint_t* endpoint, const dds_sample_info_t& info,
                  bool writes);
  Entity createReader(const Participant& participant, dds_entity_t builtin_topic,
                      dds_on_data_available_fn on_data);

  std::string robot_;
  std::string program_;
  mutable std::mutex mutex_;
  std::vector<WireVersionRefusal> refusals_;
  std::vector<PresentEndpoint> present_;
  std::atomic<std::uint64_t> count_{0};
  std::array<std::atomic<std::uint32_t>, kWirePeerCount> present_count_{};
  // Declared last: deleted first (dds_delete waits for a running listener), so no callback runs
  // into the members above.
  Entity publications_;
  Entity subscriptions_;
};

}  // namespace tether

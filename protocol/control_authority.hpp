#pragma once
// Exclusive control authority: one operator drives the robot at a time.
//
// ControlAuthority is the arbiter the robot server hosts. It decides; the server applies (it
// drops the targets the arbiter rejects and shows the holder in RobotStatus). Authority belongs to
// a DDS participant (the one that wrote the ACQUIRE request; in secure mode its GUID is bound to
// its certificate by the handshake), and is held while a target writer of that participant is
// alive. It is lost on RELEASE, on link loss (the holder's last target writer loses liveliness, or
// none appears within stream_timeout of acquiring), or when the robot's operator grants it to
// another participant or revokes it. Targets from any other writer are rejected and counted.
//
// ControlServer is the robot side on the wire: it reads tether/<robot>/control_request, resolves
// each writer to its participant, feeds the target reader's liveliness events and samples to the
// arbiter and publishes the ControlGrant on tether/<robot>/control whenever it changes.
// ControlClient is the operator side: acquire(), release(), and the latest grant.
//
//   ControlAuthority authority;
//   ControlServer control(participant, "sim", authority, clock);
//   Reader<tether_TeleopTarget> targets(participant, target_topic, &events);
//   targets.onData([&](const tether_TeleopTarget& t, const dds_sample_info_t& info) {
//     if (!control.acceptTarget(targets, info)) return;  // not from the holder: counted
//     ...
//   });
//   // main loop: for each StreamEvent e of the target reader: control.onTargetEvent(targets, e);
//   //            control.poll();

#include <cstdint>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include "common/clock.hpp"
#include "protocol/dds.hpp"
#include "protocol/idl/tether.h"

namespace tether {

enum class ControlChange : std::uint8_t {
  kNone,
  kAcquired,
  kReleased,
  kLinkLost,
  kGranted,
  kRevoked,
  kResumed,  // the holder whose link was lost is back (its target stream) within the window
};
const char* controlChangeName(ControlChange change);

/// What a request came to.
enum class ControlOutcome : std::uint8_t {
  kGranted,      // the requester holds control now
  kAlreadyHeld,  // the requester held it already
  kDenied,       // another participant holds it
  kReleased,     // the requester released it
  kNotHolder,    // a release from a participant that does not hold control: ignored
  kThrottled,    // beyond the request rate allowed (per participant, and for all non-holders)
};

struct ControlState {
  bool held = false;
  std::string holder;  // operator_id
  Guid holder_participant;
  ControlChange change = ControlChange::kNone;
  std::uint64_t version = 0;  // +1 per change (of holder or kind)
  TimeNs changed_at = 0;
  /// +1 each time control goes to another participant than the one that held it last: a new
  /// sender whose targets are numbered on their own (per-holder sequence tracking).
  std::uint64_t holder_epoch = 0;
  std::uint64_t denied_requests = 0;
  std::uint64_t throttled_requests = 0;  // requests beyond the rate limits: not acted on
  std::uint64_t rejected_targets = 0;
  std::uint64_t accepted_targets = 0;

  /// The grant on the wire; `seq` is the grant's own number (ControlServer counts publications).
  void toWire(tether_ControlGrant& out, std::uint64_t seq, TimeNs stamp) const;
};

/// One change of control, as the authority saw it happen (for the log: none is missed, however
/// fast they follow each other).
struct ControlEvent {
  ControlChange change = ControlChange::kNone;
  bool held = false;
  char holder[64] = {};
  Guid participant;
  char previous[64] = {};  // who held control before (empty: nobody)
  Guid previous_participant;
  TimeNs at = 0;
};

struct ControlAuthorityConfig {
  TimeNs stream_timeout = kNsPerSecond;  // after acquiring, a target writer must be alive by then
  /// The holder whose link was lost gets control back when one of its target writers is alive
  /// again within this time, unless control changed meanwhile (someone acquired, was granted, or
  /// it was revoked): a cut path resumes by itself, without waiting on the reliable request path
  /// that a network outage leaves slow to recover. 0: it must ask again.
  TimeNs resume_window = 10 * kNsPerSecond;
  // Target writers tracked: when full, a dead one is dropped, else the oldest live one of a
  // non-holder; the holder's are never dropped.
  std::size_t max_writers = 32;
  /// Requests a participant may make: a token bucket of `request_burst` refilled at
  /// `request_rate_hz`, and one shared by every participant but the holder (a crowd of new
  /// participants gets no more than one). Beyond them a request is counted and ignored. A
  /// station asks at most at 10 Hz, for a second after a gap, then once a second.
  double request_rate_hz = 5.0;
  double request_burst = 15.0;
  double others_request_rate_hz = 20.0;
  double others_request_burst = 40.0;
  /// Participants whose request rate is tracked; when full, the one heard from longest ago (never
  /// the holder) is forgotten.
  std::size_t max_requesters = 32;
};

class ControlAuthority {
 public:
  explicit ControlAuthority(ControlAuthorityConfig config = {});

  /// A request written by `participant`, operator_id as it claims.
  ControlOutcome request(const Guid& participant, std::string_view operator_id,
                         tether_ControlAction action, TimeNs now);
  /// The robot's operator hands control to `participant` (whoever held it loses it).
  void grant(const Guid& participant, std::string_view operator_id, TimeNs now);
  /// The robot's operator takes control away; nobody holds it afterwards.
  void revoke(TimeNs now);

  /// A target writer (publication handle as the reader knows it) of `participant` is alive; the
  /// holder whose link was lost resumes (see ControlAuthorityConfig::resume_window).
  void writerAlive(dds_instance_handle_t writer, const Guid& participant, TimeNs now);
  /// It lost liveliness or was deleted; the holder's last one going means link loss.
  void writerLost(dds_instance_handle_t writer, TimeNs now);
  /// A target sample from this writer arrived: it is alive whatever the liveliness events say yet
  /// (after a cut path they come late), and the holder whose link was lost may resume. Allocates
  /// only when control resumes.
  void noteSample(dds_instance_handle_t writer, TimeNs now);
  /// True when the participant of this writer is known (writerAlive was called for it).
  bool knowsWriter(dds_instance_handle_t writer) const;

  /// The verdict on one target sample by its publication handle: true only for an alive writer of
  /// the holder. Counts both outcomes. With `holder_epoch`, the holder's epoch at the verdict
  /// (ControlState::holder_epoch). Allocates nothing; safe on Cyclone's receive thread.
  bool acceptTarget(dds_instance_handle_t writer, std::uint64_t* holder_epoch = nullptr);

  /// The verdict on one target sample of a known writer, in one call: the writer is noted alive
  /// (noteSample) and the sample judged (acceptTarget). kUnknownWriter when writerAlive was never
  /// called for it (nothing counted: resolve its participant, then acceptTarget). Allocates only
  /// when control resumes; safe on Cyclone's receive thread.
  enum class TargetVerdict : std::uint8_t { kAccepted, kRejected, kUnknownWriter };
  TargetVerdict judgeTarget(dds_instance_handle_t writer, TimeNs now,
                            std::uint64_t* holder_epoch = nullptr);

  /// The arrival check, before a target takes the reader's keep-last slot: true (refused, counted
  /// as rejected) for a known writer of a participant that neither holds control nor may resume
  /// it. Unknown writers pass, to be resolved and judged by acceptTarget(). Allocates nothing and
  /// calls no DDS operation (safe in a SampleFilter).
  bool refuseOnArrival(dds_instance_handle_t writer);

  /// Applies stream_timeout; call on the server's tick.
  void tick(TimeNs now);

  /// Copy of the state (under the lock).
  ControlState state() const;
  /// The version of state(): compare to know whether to publish.
  std::uint64_t version() const;
  /// The oldest change not taken yet; false when there is none. Changes beyond the ring's 16
  /// between two calls are counted in eventsLost().
  bool nextEvent(ControlEvent& out);
  std::uint64_t eventsLost() const;

 private:
  struct RequesterEntry {
    Guid participant;
    double tokens = 0;
    TimeNs last = 0;
  };
  struct WriterEntry {
    dds_instance_handle_t handle = 0;
    Guid participant;
    bool alive = false;
    TimeNs since = 0;
  };
  void changeLocked(bool held, const Guid& participant, std::string_view operator_id,
                    ControlChange change, TimeNs now);
  bool holderHasAliveWriterLocked() const;
  void resumeLocked(const Guid& participant, TimeNs now);
  bool acceptLocked(dds_instance_handle_t writer, std::uint64_t* holder_epoch);
  bool allowRequestLocked(const Guid& participant, TimeNs now);

  ControlAuthorityConfig config_;
  mutable std::mutex mutex_;
  ControlState state_;
  // Who held control when its link was lost (kLinkLost), for the resume window.
  bool may_resume_ = false;
  Guid lost_participant_;
  std::string lost_holder_;
  std::vector<WriterEntry> writers_;
  std::vector<RequesterEntry> requesters_;
  double others_tokens_ = 0;
  TimeNs others_last_ = 0;
  Guid last_holder_;  // who held control last (for holder_epoch)
  static constexpr std::size_t kEventRing = 16;
  ControlEvent events_[kEventRing];
  std::size_t event_head_ = 0;  // the oldest not taken
  std::size_t event_count_ = 0;
  std::uint64_t events_lost_ = 0;
};

/// The robot side of the control topics; see the file comment.
class ControlServer {
 public:
  /// `grant_period`: the grant is also published this often when its counters moved, so that
  /// operators read current figures (a change of hands is published at once).
  ControlServer(const Participant& participant, std::string_view robot, ControlAuthority& authority,
                Clock& clock, TimeNs grant_period = kNsPerSecond);

  /// Takes pending requests, applies the stream timeout, logs every change of hands (one line
  /// each: who held control, who holds it now, the counters) and publishes the grant when it
  /// changed or its period passed with new counts. Returns true when it published. Call on the
  /// server's tick (not the hot path).
  bool poll();

  /// Feeds one event of the target reader to the arbiter (liveliness and matches).
  void onTargetEvent(Reader<tether_TeleopTarget>& targets, const StreamEvent& event);

  /// The verdict on one received target; resolves a writer seen for the first time (allocates
  /// once per writer), otherwise allocation-free. `holder_epoch` as in ControlAuthority.
  bool acceptTarget(Reader<tether_TeleopTarget>& targets, const dds_sample_info_t& info,
                    std::uint64_t* holder_epoch = nullptr);

  /// The robot operator's explicit hand-over to a participant that has requested before, by the
  /// operator_id it used; false when no such requester is known.
  bool grantTo(std::string_view operator_id);

  ControlAuthority& authority() { return authority_; }
  const Topic<tether_ControlGrant>& grantTopic() const { return grant_topic_; }

 private:
  struct Requester {
    std::string operator_id;
    Guid participant;
  };
  void publish(const ControlState& state);
  void logEvents(const ControlState& state);

  ControlAuthority& authority_;
  Clock& clock_;
  TimeNs grant_period_;
  Topic<tether_ControlRequest> request_topic_;
  Topic<tether_ControlGrant> grant_topic_;
  Reader<tether_ControlRequest> requests_;
  Writer<tether_ControlGrant> grants_;
  std::vector<Requester> requesters_;  // at most kMaxRequesters, the ones heard from last
  static constexpr std::size_t kMaxRequesters = 32;
  std::uint64_t published_version_ = ~std::uint64_t{0};
  std::uint64_t grant_seq_ = 0;
  TimeNs published_at_ = 0;
  std::uint64_t published_counts_ = 0;  // denied + throttled + rejected + accepted then
  std::uint64_t said_throttled_ = 0;
  TimeNs said_throttled_at_ = 0;
  std::uint64_t said_events_lost_ = 0;
  std::mutex resolve_mutex_;
};

/// The operator side of the control topics.
class ControlClient {
 public:
  ControlClient(const Participant& participant, std::string_view robot,
                std::string_view operator_id, Clock& clock);

  bool acquire() { return send(tether_CONTROL_ACQUIRE); }
  bool release() { return send(tether_CONTROL_RELEASE); }

  /// Takes pending grants; true when `out` holds the newest grant seen so far.
  bool latest(tether_ControlGrant& out);
  /// True when the newest grant names this participant as the holder.
  bool holding();

  const std::string& operatorId() const { return operator_id_; }
  std::uint32_t matchedServers() const { return requests_.matchedReaders(); }

 private:
  bool send(tether_ControlAction action);

  Clock& clock_;
  std::string operator_id_;
  Topic<tether_ControlRequest> request_topic_;
  Topic<tether_ControlGrant> grant_topic_;
  Writer<tether_ControlRequest> requests_;
  Reader<tether_ControlGrant> grants_;
  Guid own_;
  bool said_impersonated_ = false;
  tether_ControlGrant latest_{};
  bool have_latest_ = false;
  std::uint64_t seq_ = 0;
};

}  // namespace tether

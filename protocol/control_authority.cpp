#include "protocol/control_authority.hpp"

#include <algorithm>
#include <cstring>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

namespace tether {
namespace {

template <std::size_t N>
void copyString(char (&dst)[N], std::string_view src) {
  const std::size_t n = std::min(src.size(), N - 1);
  if (n > 0) std::memcpy(dst, src.data(), n);  // an empty view may hold no pointer at all
  dst[n] = '\0';
}

tether_ControlChange toWire(ControlChange change) {
  switch (change) {
    case ControlChange::kNone:
      return tether_CONTROL_CHANGE_NONE;
    case ControlChange::kAcquired:
      return tether_CONTROL_CHANGE_ACQUIRED;
    case ControlChange::kReleased:
      return tether_CONTROL_CHANGE_RELEASED;
    case ControlChange::kLinkLost:
      return tether_CONTROL_CHANGE_LINK_LOST;
    case ControlChange::kGranted:
      return tether_CONTROL_CHANGE_GRANTED;
    case ControlChange::kRevoked:
      return tether_CONTROL_CHANGE_REVOKED;
    case ControlChange::kResumed:
      return tether_CONTROL_CHANGE_RESUMED;
  }
  return tether_CONTROL_CHANGE_NONE;
}

}  // namespace

const char* controlChangeName(ControlChange change) {
  switch (change) {
    case ControlChange::kNone:
      return "none";
    case ControlChange::kAcquired:
      return "acquired";
    case ControlChange::kReleased:
      return "released";
    case ControlChange::kLinkLost:
      return "link lost";
    case ControlChange::kGranted:
      return "granted";
    case ControlChange::kRevoked:
      return "revoked";
    case ControlChange::kResumed:
      return "resumed";
  }
  return "unknown";
}

void ControlState::toWire(tether_ControlGrant& out, std::uint64_t seq, TimeNs stamp) const {
  out = tether_ControlGrant{};
  out.seq = seq;
  out.stamp_ns = stamp;
  out.held = held;
  copyString(out.holder, holder);
  std::memcpy(out.holder_participant, holder_participant.v, sizeof(out.holder_participant));
  out.change = tether::toWire(change);
  out.denied_requests = denied_requests;
  out.rejected_targets = rejected_targets;
}

ControlAuthority::ControlAuthority(ControlAuthorityConfig config) : config_(config) {
  if (config_.max_writers == 0) config_.max_writers = 1;
  if (config_.max_requesters == 0) config_.max_requesters = 1;
  writers_.reserve(config_.max_writers);
  requesters_.reserve(config_.max_requesters);
  others_tokens_ = config_.others_request_burst;
}

void ControlAuthority::changeLocked(bool held, const Guid& participant,
                                    std::string_view operator_id, ControlChange change,
                                    TimeNs now) {
  may_resume_ = change == ControlChange::kLinkLost && state_.held;
  if (may_resume_) {
    lost_participant_ = state_.holder_participant;
    lost_holder_ = state_.holder;
  }
  ControlEvent& e = events_[(event_head_ + event_count_) % kEventRing];
  if (event_count_ == kEventRing) {
    ++events_lost_;  // the oldest is overwritten
    event_head_ = (event_head_ + 1) % kEventRing;
  } else {
    ++event_count_;
  }
  e.change = change;
  e.held = held;
  copyString(e.holder, held ? operator_id : std::string_view());
  e.participant = held ? participant : Guid{};
  copyString(e.previous, state_.held ? std::string_view(state_.holder) : std::string_view());
  e.previous_participant = state_.held ? state_.holder_participant : Guid{};
  e.at = now;
  if (held && participant != last_holder_) {
    ++state_.holder_epoch;
    last_holder_ = participant;
  }
  state_.held = held;
  state_.holder = held ? std::string(operator_id) : std::string();
  state_.holder_participant = held ? participant : Guid{};
  state_.change = change;
  state_.changed_at = now;
  ++state_.version;
}

bool ControlAuthority::holderHasAliveWriterLocked() const {
  return std::any_of(writers_.begin(), writers_.end(), [&](const WriterEntry& w) {
    return w.alive && w.participant == state_.holder_participant;
  });
}

bool ControlAuthority::allowRequestLocked(const Guid& participant, TimeNs now) {
  const auto refill = [](double& tokens, TimeNs& last, double rate, double burst, TimeNs at) {
    if (at > last) tokens = std::min(burst, tokens + rate * nsToSeconds(at - last));
    last = std::max(last, at);
  };
  auto it = std::find_if(requesters_.begin(), requesters_.end(),
                         [&](const RequesterEntry& r) { return r.participant == participant; });
  if (it == requesters_.end()) {
    if (requesters_.size() >= config_.max_requesters) {
      // Forget the one heard from longest ago, never the holder.
      auto victim = requesters_.end();
      for (auto r = requesters_.begin(); r != requesters_.end(); ++r) {
        if (state_.held && r->participant == state_.holder_participant) continue;
        if (victim == requesters_.end() || r->last < victim->last) victim = r;
      }
      if (victim != requesters_.end()) requesters_.erase(victim);
    }
    requesters_.push_back({participant, config_.request_burst, now});
    it = requesters_.end() - 1;
  }
  refill(it->tokens, it->last, config_.request_rate_hz, config_.request_burst, now);
  const bool is_holder = state_.held && state_.holder_participant == participant;
  if (!is_holder) {
    refill(others_tokens_, others_last_, config_.others_request_rate_hz,
           config_.others_request_burst, now);
  }
  if (it->tokens < 1.0 || (!is_holder && others_tokens_ < 1.0)) {
    ++state_.throttled_requests;
    return false;
  }
  it->tokens -= 1.0;
  if (!is_holder) others_tokens_ -= 1.0;
  return true;
}

ControlOutcome ControlAuthority::request(const Guid& participant, std::string_view operator_id,
                                         tether_ControlAction action, TimeNs now) {
  std::lock_guard lock(mutex_);
  const bool is_holder = state_.held && state_.holder_participant == participant;
  // The holder's release is never throttled: giving control back must always work.
  if (!(is_holder && action == tether_CONTROL_RELEASE) && !allowRequestLocked(participant, now)) {
    return ControlOutcome::kThrottled;
  }
  if (action == tether_CONTROL_RELEASE) {
    if (!is_holder) return ControlOutcome::kNotHolder;
    changeLocked(false, Guid{}, "", ControlChange::kReleased, now);
    return ControlOutcome::kReleased;
  }
  if (is_holder) return ControlOutcome::kAlreadyHeld;
  if (state_.held) {
    ++state_.denied_requests;  // the periodic grant carries the count
    return ControlOutcome::kDenied;
  }
  changeLocked(true, participant, operator_id, ControlChange::kAcquired, now);
  return ControlOutcome::kGranted;
}

void ControlAuthority::grant(const Guid& participant, std::string_view operator_id, TimeNs now) {
  std::lock_guard lock(mutex_);
  changeLocked(true, participant, operator_id, ControlChange::kGranted, now);
}

void ControlAuthority::revoke(TimeNs now) {
  std::lock_guard lock(mutex_);
  if (!state_.held) return;
  changeLocked(false, Guid{}, "", ControlChange::kRevoked, now);
}

void ControlAuthority::writerAlive(dds_instance_handle_t writer, const Guid& participant,
                                   TimeNs now) {
  std::lock_guard lock(mutex_);
  resumeLocked(participant, now);
  for (WriterEntry& w : writers_) {
    if (w.handle == writer) {
      w.participant = participant;
      if (!w.alive) w.since = now;
      w.alive = true;
      return;
    }
  }
  if (writers_.size() >= config_.max_writers) {
    // Forget a dead writer (the one seen longest ago); with none dead, the oldest live writer of
    // someone other than the holder. The holder's writers are never forgotten: a crowd of other
    // writers must not make its link look lost and hand control to the next request. Nothing to
    // forget: the new writer is
    // not tracked, and its targets are refused as those of an unknown writer.
    const auto holders = [&](const WriterEntry& w) {
      return state_.held && w.participant == state_.holder_participant;
    };
    auto victim = writers_.end();
    for (auto it = writers_.begin(); it != writers_.end(); ++it) {
      if (holders(*it)) continue;
      if (!it->alive && (victim == writers_.end() || victim->alive || it->since < victim->since)) {
        victim = it;
      } else if (it->alive && victim == writers_.end()) {
        victim = it;
      }
    }
    if (victim == writers_.end()) return;
    writers_.erase(victim);
  }
  writers_.push_back({writer, participant, true, now});
}

void ControlAuthority::writerLost(dds_instance_handle_t writer, TimeNs now) {
  std::lock_guard lock(mutex_);
  bool was_holders = false;
  for (WriterEntry& w : writers_) {
    if (w.handle == writer && w.alive) {
      w.alive = false;
      w.since = now;
      was_holders = state_.held && w.participant == state_.holder_participant;
    }
  }
  if (was_holders && !holderHasAliveWriterLocked()) {
    changeLocked(false, Guid{}, "", ControlChange::kLinkLost, now);
  }
}

void ControlAuthority::resumeLocked(const Guid& participant, TimeNs now) {
  if (may_resume_ && !state_.held && participant == lost_participant_ &&
      now - state_.changed_at <= config_.resume_window) {
    changeLocked(true, participant, lost_holder_, ControlChange::kResumed, now);
  }
}

void ControlAuthority::noteSample(dds_instance_handle_t writer, TimeNs now) {
  std::lock_guard lock(mutex_);
  for (WriterEntry& w : writers_) {
    if (w.handle != writer) continue;
    if (!w.alive) {
      w.alive = true;
      w.since = now;
    }
    resumeLocked(w.participant, now);
    return;
  }
}

bool ControlAuthority::knowsWriter(dds_instance_handle_t writer) const {
  std::lock_guard lock(mutex_);
  return std::any_of(writers_.begin(), writers_.end(),
                     [&](const WriterEntry& w) { return w.handle == writer; });
}

bool ControlAuthority::acceptTarget(dds_instance_handle_t writer, std::uint64_t* holder_epoch) {
  std::lock_guard lock(mutex_);
  return acceptLocked(writer, holder_epoch);
}

ControlAuthority::TargetVerdict ControlAuthority::judgeTarget(dds_instance_handle_t writer,
                                                              TimeNs now,
                                                              std::uint64_t* holder_epoch) {
  std::lock_guard lock(mutex_);
  const auto known = std::find_if(writers_.begin(), writers_.end(),
                                  [&](const WriterEntry& w) { return w.handle == writer; });
  if (known == writers_.end()) return TargetVerdict::kUnknownWriter;
  if (!known->alive) {
    known->alive = true;
    known->since = now;
  }
  const Guid participant = known->participant;
  resumeLocked(participant, now);
  return acceptLocked(writer, holder_epoch) ? TargetVerdict::kAccepted : TargetVerdict::kRejected;
}

bool ControlAuthority::acceptLocked(dds_instance_handle_t writer, std::uint64_t* holder_epoch) {
  if (holder_epoch != nullptr) *holder_epoch = state_.holder_epoch;
  bool ok = false;
  if (state_.held) {
    for (const WriterEntry& w : writers_) {
      if (w.handle == writer) {
        ok = w.alive && w.participant == state_.holder_participant;
        break;
      }
    }
  }
  if (ok) {
    ++state_.accepted_targets;
  } else {
    ++state_.rejected_targets;
  }
  return ok;
}

bool ControlAuthority::refuseOnArrival(dds_instance_handle_t writer) {
  std::lock_guard lock(mutex_);
  for (const WriterEntry& w : writers_) {
    if (w.handle != writer) continue;
    const bool holders = state_.held && w.participant == state_.holder_participant;
    const bool may_resume = may_resume_ && !state_.held && w.participant == lost_participant_;
    if (holders || may_resume) return false;
    ++state_.rejected_targets;
    return true;
  }
  return false;
}

void ControlAuthority::tick(TimeNs now) {
  std::lock_guard lock(mutex_);
  if (state_.held && now - state_.changed_at > config_.stream_timeout &&
      !holderHasAliveWriterLocked()) {
    changeLocked(false, Guid{}, "", ControlChange::kLinkLost, now);
  }
}

ControlState ControlAuthority::state() const {
  std::lock_guard lock(mutex_);
  return state_;
}

std::uint64_t ControlAuthority::version() const {
  std::lock_guard lock(mutex_);
  return state_.version;
}

bool ControlAuthority::nextEvent(ControlEvent& out) {
  std::lock_guard lock(mutex_);
  if (event_count_ == 0) return false;
  out = events_[event_head_];
  event_head_ = (event_head_ + 1) % kEventRing;
  --event_count_;
  return true;
}

std::uint64_t ControlAuthority::eventsLost() const {
  std::lock_guard lock(mutex_);
  return events_lost_;
}

ControlServer::ControlServer(const Participant& participant, std::string_view robot,
                             ControlAuthority& authority, Clock& clock, TimeNs grant_period)
    : authority_(authority),
      clock_(clock),
      grant_period_(grant_period),
      request_topic_(participant, robot),
      grant_topic_(participant, robot),
      requests_(participant, request_topic_),
      grants_(participant, grant_topic_) {
  requesters_.reserve(kMaxRequesters);
  publish(authority_.state());
}

bool ControlServer::poll() {
  requests_.takeEach([&](const tether_ControlRequest& r, const dds_sample_info_t& info) {
    WriterIdentity id;
    if (!matchedWriterIdentity(requests_.handle(), info.publication_handle, id)) return;
    const std::string_view name(r.operator_id, strnlen(r.operator_id, sizeof(r.operator_id)));
    if (authority_.request(id.participant, name, r.action, clock_.now()) ==
        ControlOutcome::kThrottled) {
      return;  // counted; a flood of requests neither reaches the hand-over list nor grows it
    }
    auto known = std::find_if(requesters_.begin(), requesters_.end(),
                              [&](const Requester& q) { return q.participant == id.participant; });
    if (known != requesters_.end()) {
      std::rotate(known, known + 1, requesters_.end());  // the newest last
      requesters_.back().operator_id.assign(name);
      return;
    }
    if (requesters_.size() >= kMaxRequesters) requesters_.erase(requesters_.begin());
    requesters_.push_back({std::string(name), id.participant});
  });
  const TimeNs now = clock_.now();
  authority_.tick(now);
  const ControlState s = authority_.state();
  logEvents(s);
  const std::uint64_t counts =
      s.denied_requests + s.throttled_requests + s.rejected_targets + s.accepted_targets;
  const bool changed = s.version != published_version_;
  const bool periodic = now - published_at_ >= grant_period_ && counts != published_counts_;
  if (!changed && !periodic) return false;
  publish(s);
  return true;
}

void ControlServer::logEvents(const ControlState& s) {
  const TimeNs now = clock_.now();
  ControlEvent e;
  while (authority_.nextEvent(e)) {
    const std::string before =
        e.previous[0] != '\0' || !e.previous_participant.isNil()
            ? fmt::format("'{}' (participant {})", e.previous, e.previous_participant.str())
            : std::string("nobody");
    const std::string now_held =
        e.held ? fmt::format(" by '{}' (participant {})", e.holder, e.participant.str())
               : std::string(", nobody holds it");
    spdlog::info(
        "robot_server: control {}{}; before: {}; {} requests denied, {} throttled, targets {} "
        "accepted, {} rejected",
        controlChangeName(e.change), now_held, before, s.denied_requests, s.throttled_requests,
        s.accepted_targets, s.rejected_targets);
  }
  if (const std::uint64_t lost = authority_.eventsLost(); lost != said_events_lost_) {
    spdlog::warn("robot_server: {} changes of control came too fast to be logged one by one",
                 lost - said_events_lost_);
    said_events_lost_ = lost;
  }
  if (s.throttled_requests != said_throttled_ && now - said_throttled_at_ >= 5 * kNsPerSecond) {
    spdlog::warn(
        "robot_server: {} control requests ignored (beyond the request rate limit), {} "
        "in all",
        s.throttled_requests - said_throttled_, s.throttled_requests);
    said_throttled_ = s.throttled_requests;
    said_throttled_at_ = now;
  }
}

void ControlServer::publish(const ControlState& s) {
  tether_ControlGrant g;
  const TimeNs now = clock_.now();
  s.toWire(g, ++grant_seq_, now);
  grants_.write(g);
  published_version_ = s.version;
  published_at_ = now;
  published_counts_ =
      s.denied_requests + s.throttled_requests + s.rejected_targets + s.accepted_targets;
}

void ControlServer::onTargetEvent(Reader<tether_TeleopTarget>& targets, const StreamEvent& e) {
  if (e.kind != StreamEvent::Kind::kLivelinessChanged && e.kind != StreamEvent::Kind::kMatched) {
    return;
  }
  if (e.publication_handle == 0) return;
  if (e.alive_change < 0) {  // lost its lease, deleted, or unmatched
    authority_.writerLost(e.publication_handle, clock_.now());
    return;
  }
  if (e.kind == StreamEvent::Kind::kLivelinessChanged && e.alive_change > 0) {
    std::lock_guard lock(resolve_mutex_);
    WriterIdentity id;
    if (matchedWriterIdentity(targets.handle(), e.publication_handle, id)) {
      authority_.writerAlive(e.publication_handle, id.participant, clock_.now());
    }
  }
}

bool ControlServer::acceptTarget(Reader<tether_TeleopTarget>& targets,
                                 const dds_sample_info_t& info, std::uint64_t* holder_epoch) {
  using Verdict = ControlAuthority::TargetVerdict;
  const TimeNs now = clock_.now();
  const Verdict verdict = authority_.judgeTarget(info.publication_handle, now, holder_epoch);
  if (verdict != Verdict::kUnknownWriter) return verdict == Verdict::kAccepted;
  // A writer seen for the first time: its participant, then the verdict.
  std::lock_guard lock(resolve_mutex_);
  WriterIdentity id;
  if (matchedWriterIdentity(targets.handle(), info.publication_handle, id)) {
    authority_.writerAlive(info.publication_handle, id.participant, now);
  }
  return authority_.acceptTarget(info.publication_handle, holder_epoch);
}

bool ControlServer::grantTo(std::string_view operator_id) {
  for (const Requester& r : requesters_) {
    if (r.operator_id == operator_id) {
      authority_.grant(r.participant, r.operator_id, clock_.now());
      return true;
    }
  }
  return false;
}

ControlClient::ControlClient(const Participant& participant, std::string_view robot,
                             std::string_view operator_id, Clock& clock)
    : clock_(clock),
      operator_id_(operator_id),
      request_topic_(participant, robot),
      grant_topic_(participant, robot),
      requests_(participant, request_topic_),
      grants_(participant, grant_topic_) {
  own_ = participantGuid(participant);
}

bool ControlClient::send(tether_ControlAction action) {
  tether_ControlRequest r{};
  copyString(r.operator_id, operator_id_);
  r.seq = ++seq_;
  r.stamp_ns = clock_.now();
  r.action = action;
  return requests_.write(r);
}

bool ControlClient::latest(tether_ControlGrant& out) {
  grants_.takeEach([&](const tether_ControlGrant& g, const dds_sample_info_t&) {
    latest_ = g;  // newest arrival (a restarted server counts seq from 1 again)
    have_latest_ = true;
    // Someone else holds control under this station's name: the GUID tells them apart.
    const bool impersonated =
        g.held && strnlen(g.holder, sizeof(g.holder)) == operator_id_.size() &&
        std::memcmp(g.holder, operator_id_.data(), operator_id_.size()) == 0 &&
        std::memcmp(g.holder_participant, own_.v, sizeof(own_.v)) != 0;
    if (impersonated && !said_impersonated_) {
      Guid other;
      std::memcpy(other.v, g.holder_participant, sizeof(other.v));
      spdlog::error(
          "operator_station: control is held by another participant ({}) under this "
          "station's operator_id '{}' (this station is {})",
          other.str(), operator_id_, own_.str());
    }
    said_impersonated_ = impersonated;
  });
  if (have_latest_) out = latest_;
  return have_latest_;
}

bool ControlClient::holding() {
  tether_ControlGrant g;
  if (!latest(g) || !g.held) return false;
  return std::memcmp(g.holder_participant, own_.v, sizeof(own_.v)) == 0;
}

}  // namespace tether

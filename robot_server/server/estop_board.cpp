#include "robot_server/server/estop_board.hpp"

#include <algorithm>
#include <cstring>

#include <fmt/format.h>

namespace tether {

namespace {
constexpr std::size_t kIdentityBytes = 6;  // the GUID prefix's part DDS Security derives
}

EstopBoard::EstopBoard(bool by_identity, std::size_t capacity)
    : by_identity_(by_identity), capacity_(std::max<std::size_t>(capacity, 1)) {
  stops_.reserve(capacity_);
}

bool EstopBoard::sameOwner(const Guid& a, const Guid& b) const {
  return by_identity_ ? std::memcmp(a.v, b.v, kIdentityBytes) == 0 : a == b;
}

EstopOutcome EstopBoard::fromPeer(const Guid& participant, std::string_view source, bool engaged,
                                  TimeNs now) {
  std::lock_guard lock(mutex_);
  const auto own = std::find_if(stops_.begin(), stops_.end(), [&](const Stop& s) {
    return !s.console && s.source == source && sameOwner(s.owner, participant);
  });
  if (engaged) {
    if (own != stops_.end()) return EstopOutcome::kAlreadyEngaged;
    if (stops_.size() >= capacity_) {
      overflow_ = true;
      return EstopOutcome::kOverflow;
    }
    stops_.push_back({participant, false, std::string(source), now});
    return EstopOutcome::kEngaged;
  }
  if (own != stops_.end()) {
    stops_.erase(own);
    return EstopOutcome::kReleased;
  }
  const bool others = std::any_of(stops_.begin(), stops_.end(),
                                  [&](const Stop& s) { return !s.console && s.source == source; });
  if (!others) return EstopOutcome::kNotEngaged;
  ++refused_;
  return EstopOutcome::kRefused;
}

void EstopBoard::engageFromConsole(TimeNs now) {
  std::lock_guard lock(mutex_);
  const bool have =
      std::any_of(stops_.begin(), stops_.end(), [](const Stop& s) { return s.console; });
  if (!have) stops_.push_back({Guid{}, true, "console", now});  // may exceed capacity: console's
}

int EstopBoard::releaseFromConsole(std::string_view source) {
  std::lock_guard lock(mutex_);
  const std::size_t before = stops_.size() + (overflow_ ? 1 : 0);
  if (source == "all") {
    stops_.clear();
    overflow_ = false;
    return static_cast<int>(before);
  }
  const auto end = std::remove_if(stops_.begin(), stops_.end(),
                                  [&](const Stop& s) { return s.source == source; });
  const int released = static_cast<int>(stops_.end() - end);
  stops_.erase(end, stops_.end());
  return released;
}

bool EstopBoard::engaged() const {
  std::lock_guard lock(mutex_);
  return overflow_ || !stops_.empty();
}

std::string EstopBoard::describe() const {
  std::lock_guard lock(mutex_);
  std::string out;
  for (const Stop& s : stops_) {
    if (!out.empty()) out += ", ";
    out += s.console ? std::string("console")
                     : fmt::format("'{}' (participant {})", s.source, s.owner.str());
  }
  if (overflow_) out += out.empty() ? "more than the table holds" : ", and more";
  return out.empty() ? std::string("none") : out;
}

std::uint64_t EstopBoard::refusedReleases() const {
  std::lock_guard lock(mutex_);
  return refused_;
}

}  // namespace tether

#include "robot_server/server/dds_server_link.hpp"

#include <cstring>

#include <fmt/format.h>

#include "common/log.hpp"

namespace tether {

DdsServerLink::DdsServerLink(Clock& clock, ServerLinkOptions options)
    : clock_(clock),
      options_(std::move(options)),
      participant_(options_.domain, options_.security),
      wire_version_watch_(participant_, options_.robot, "robot_server"),
      target_topic_(participant_, options_.robot),
      wrench_topic_(participant_, options_.robot),
      status_topic_(participant_, options_.robot),
      estop_topic_(participant_, options_.robot),
      wrench_writer_(participant_, wrench_topic_),
      status_writer_(participant_, status_topic_),
      impaired_wrench_(wrench_writer_, options_.impairment.up, clock_),
      impaired_status_(status_writer_, options_.impairment.up, clock_),
      authority_(options_.control),
      control_(participant_, options_.robot, authority_, clock_) {
  if (!clock_.isSimulated()) {
    impaired_wrench_.startThread();
    impaired_status_.startThread();
  }
}

DdsServerLink::~DdsServerLink() {
  target_reader_.reset();
  estop_reader_.reset();
  impaired_wrench_.stopThread();
  impaired_status_.stopThread();
}

std::string DdsServerLink::describe() const {
  return fmt::format("dds domain {} robot '{}'{} (up {})", options_.domain, options_.robot,
                     options_.security.enabled ? " secure as " + options_.security.participant : "",
                     options_.impairment.up.describe());
}

void DdsServerLink::attach(TeleopServer& server) {
  server_ = &server;
  server.judgeTargetsWithOperatorClock();  // the operators have their own computers and clocks
  target_reader_ =
      std::make_unique<Reader<tether_TeleopTarget>>(participant_, target_topic_, &target_events_);
  target_reader_->onData([this](const tether_TeleopTarget& t, const dds_sample_info_t& info) {
    if (!control_.acceptTarget(*target_reader_, info)) {
      rejected_by_authority_.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    server_->receiveTarget(t, clock_.now());
  });
  estop_reader_ = std::make_unique<Reader<tether_EmergencyStop>>(participant_, estop_topic_);
  estop_reader_->onData(
      [this](const tether_EmergencyStop& s, const dds_sample_info_t&) { onEstop(s); });
}

void DdsServerLink::onEstop(const tether_EmergencyStop& stop) {
  bool any = false;
  {
    std::lock_guard<std::mutex> lock(estop_mutex_);
    EstopSource* slot = nullptr;
    for (EstopSource& s : estops_) {
      if (std::strncmp(s.source, stop.source, sizeof(s.source)) == 0 && s.source[0] != '\0') {
        slot = &s;
        break;
      }
    }
    if (slot == nullptr) {
      for (EstopSource& s : estops_) {
        if (s.source[0] == '\0' || !s.engaged) {
          slot = &s;
          break;
        }
      }
    }
    if (slot == nullptr) {
      // Every slot holds an engaged stop: stay stopped (a release from an unknown source cannot
      // release anything).
      any = true;
    } else {
      const std::size_t n = strnlen(stop.source, sizeof(stop.source) - 1);
      std::memcpy(slot->source, stop.source, n);
      slot->source[n] = '\0';
      slot->engaged = stop.engaged;
    }
    for (const EstopSource& s : estops_) any = any || s.engaged;
  }
  spdlog::warn("robot_server: e-stop {} by '{}'", stop.engaged ? "engaged" : "released",
               stop.source);
  if (server_ != nullptr) server_->setEstop(any);
}

void DdsServerLink::publishWrench(const tether_WrenchFeedback& wrench) {
  impaired_wrench_.write(wrench);
  if (clock_.isSimulated()) impaired_wrench_.pump();
}

void DdsServerLink::pollStatus() {
  StreamEvent event;
  while (target_events_.poll(event)) {
    if (target_reader_) control_.onTargetEvent(*target_reader_, event);
  }
  control_.poll();
  if (server_ == nullptr) return;
  server_->fillStatus(status_);
  const ControlState control = authority_.state();
  // Once per change of holder or kind: a denied request bumps the version without changing either.
  if (control.change != said_control_change_ || control.holder != said_control_holder_) {
    said_control_change_ = control.change;
    said_control_holder_ = control.holder;
    spdlog::info("robot_server: control {}{}", controlChangeName(control.change),
                 control.held ? " by '" + control.holder + "'" : std::string(", nobody holds it"));
  }
  const std::size_t n = std::min(sizeof(status_.control_holder) - 1, control.holder.size());
  std::memcpy(status_.control_holder, control.holder.data(), n);
  status_.control_holder[n] = '\0';
  impaired_status_.write(status_);
  if (clock_.isSimulated()) impaired_status_.pump();
}

}  // namespace tether

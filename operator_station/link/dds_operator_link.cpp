#include "operator_station/link/dds_operator_link.hpp"

#include "operator_station/link/wire_samples.hpp"

#include <fmt/format.h>

namespace tether {

DdsOperatorLink::DdsOperatorLink(Clock& clock, DdsLinkOptions options)
    : clock_(clock),
      options_(std::move(options)),
      participant_(options_.domain, options_.security),
      target_topic_(participant_, options_.robot),
      wrench_topic_(participant_, options_.robot),
      status_topic_(participant_, options_.robot),
      target_writer_(participant_, target_topic_),
      impaired_targets_(target_writer_, options_.impairment.up, clock_),
      wrench_inbox_(options_.impairment.down, clock_),
      status_inbox_(options_.impairment.down, clock_),
      wrench_validator_("wrench"),
      status_validator_("status", StatusLimits{}, FreshnessLimits{.max_age = 2 * kNsPerSecond}),
      control_(participant_, options_.robot, options_.operator_id, clock_) {
  if (!clock_.isSimulated()) impaired_targets_.startThread();
  // Ask for control right away: the request is reliable and transient-local, so the robot server
  // sees it as soon as it matches, before the first targets.
  control_.acquire();
  next_acquire_ = clock_.now() + kNsPerSecond;
  wrench_reader_ = std::make_unique<Reader<tether_WrenchFeedback>>(participant_, wrench_topic_);
  wrench_reader_->onData([this](const tether_WrenchFeedback& s, const dds_sample_info_t&) {
    wrench_inbox_.submit(s);
  });
  status_reader_ = std::make_unique<Reader<tether_RobotStatus>>(participant_, status_topic_);
  status_reader_->onData(
      [this](const tether_RobotStatus& s, const dds_sample_info_t&) { status_inbox_.submit(s); });
}

DdsOperatorLink::~DdsOperatorLink() {
  control_.release();
  wrench_reader_.reset();
  status_reader_.reset();
  impaired_targets_.stopThread();
}

std::string DdsOperatorLink::describe() const {
  return fmt::format("dds domain {} robot '{}'{} (up {}, down {})", options_.domain, options_.robot,
                     options_.security.enabled ? " secure as " + options_.security.participant : "",
                     options_.impairment.up.describe(), options_.impairment.down.describe());
}

void DdsOperatorLink::publishTarget(const TargetCommand& target) {
  toWire(target, outgoing_);
  impaired_targets_.write(outgoing_);
  if (clock_.isSimulated()) impaired_targets_.pump();
  if (target.stamp_ns >= next_acquire_) {
    next_acquire_ = target.stamp_ns + kNsPerSecond;
    if (!control_.holding()) control_.acquire();
  }
}

bool DdsOperatorLink::takeWrench(WrenchSample& out) {
  // The time of reception is read after the inbox has decided what is due (it reads the clock
  // itself), so that no sample is stamped earlier than the moment it was let through.
  TimeNs now = -1;
  bool any = false;
  wrench_inbox_.release([&](const tether_WrenchFeedback& m) {
    if (now < 0) now = clock_.now();
    if (!wrench_validator_.accept(m, now)) return;  // counted and logged by the validator
    out = wrenchSampleFromWire(m, now);
    any = true;
  });
  return any;
}

bool DdsOperatorLink::takeRobotPose(RobotPoseSample& out) {
  TimeNs now = -1;  // read once the inbox has released, as in takeWrench()
  bool any = false;
  status_inbox_.release([&](const tether_RobotStatus& m) {
    if (now < 0) now = clock_.now();
    if (!status_validator_.accept(m, now)) return;
    out = robotPoseFromWire(m, now);
    any = true;
  });
  return any;
}

}  // namespace tether

#include "bridge/robot_view.hpp"

#include <cmath>
#include <fstream>
#include <optional>
#include <sstream>

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "common/model/kinematics.hpp"
#include "protocol/observer_codec.hpp"
#include "protocol/state_codec.hpp"
#include "protocol/target_codec.hpp"
#include "protocol/validation.hpp"
#include "protocol/wire_enum.hpp"

namespace tether::bridge {
namespace {

using nlohmann::json;

enum LogLevel { kLogInfo = 2, kLogWarning = 3, kLogError = 4 };

json stamp(std::uint64_t ns) {
  return {{"sec", ns / 1'000'000'000u}, {"nsec", ns % 1'000'000'000u}};
}
json vec3(const double* v) {
  return {{"x", v[0]}, {"y", v[1]}, {"z", v[2]}};
}
json vec3(const Eigen::Vector3d& v) {
  return {{"x", v.x()}, {"y", v.y()}, {"z", v.z()}};
}
json quat(const Eigen::Quaterniond& q) {
  return {{"x", q.x()}, {"y", q.y()}, {"z", q.z()}, {"w", q.w()}};
}
json frame(std::uint64_t ns, const std::string& child, const Eigen::Vector3d& p,
           const Eigen::Quaterniond& q) {
  return {{"timestamp", stamp(ns)},
          {"parent_frame_id", "world"},
          {"child_frame_id", child},
          {"translation", vec3(p)},
          {"rotation", quat(q)}};
}
std::string text(const char* bounded, std::size_t size) {
  return std::string(bounded, strnlen(bounded, size));
}

/// What a content check found wrong, in words ("not_a_number in x_d"); empty when nothing.
std::string problem(const std::optional<ContentError>& error) {
  return error ? describe(*error) : std::string();
}
std::string problem(const std::optional<RejectReason>& reason) {
  return reason ? std::string(rejectReasonName(*reason)) : std::string();
}

const char* modeName(tether_RobotMode mode) {
  switch (mode) {
    case tether_ROBOT_MODE_RUNNING:
      return "running";
    case tether_ROBOT_MODE_HOLD:
      return "hold";
    case tether_ROBOT_MODE_FAULT:
      return "fault";
  }
  return "unknown";
}
const char* controllerName(tether_ControllerMode mode) {
  switch (mode) {
    case tether_CONTROLLER_BASELINE:
      return "baseline";
    case tether_CONTROLLER_FEEDFORWARD:
      return "feedforward";
    case tether_CONTROLLER_AUGMENTED:
      return "augmented";
    case tether_CONTROLLER_FULL_FEEDBACK:
      return "full_feedback";
    case tether_CONTROLLER_ORACLE:
      return "oracle";
  }
  return "unknown";
}
/// The grant's change as the integer it carries (a peer may send any).
const char* changeName(std::int32_t change) {
  switch (change) {
    case tether_CONTROL_CHANGE_NONE:
      return "none";
    case tether_CONTROL_CHANGE_ACQUIRED:
      return "acquired";
    case tether_CONTROL_CHANGE_RELEASED:
      return "released";
    case tether_CONTROL_CHANGE_LINK_LOST:
      return "link_lost";
    case tether_CONTROL_CHANGE_GRANTED:
      return "granted";
    case tether_CONTROL_CHANGE_REVOKED:
      return "revoked";
    case tether_CONTROL_CHANGE_RESUMED:
      return "resumed";
  }
  return "unknown";
}

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

std::uint64_t periodNs(double rate_hz) {
  return rate_hz > 0.0 ? static_cast<std::uint64_t>(1e9 / rate_hz) : 0;
}

}  // namespace

const char* poseSourceName(PoseSource source) {
  switch (source) {
    case PoseSource::kNone:
      return "none";
    case PoseSource::kObserved:
      return "observed";
    case PoseSource::kState:
      return "state";
  }
  return "unknown";
}

RobotView::RobotView(const Participant& participant, ChannelHub& hub, const RobotSetup& robot,
                     RobotViewOptions options)
    : robot_(robot),
      model_(robot.model()),
      options_(std::move(options)),
      hub_(hub),
      data_(model_),
      q_(model_.nominal_configuration),
      ft_frame_(robot.ftFrame()),
      state_topic_(participant, options_.robot_name),
      wrench_topic_(participant, options_.robot_name),
      target_topic_(participant, options_.robot_name),
      status_topic_(participant, options_.robot_name),
      control_topic_(participant, options_.robot_name),
      estop_topic_(participant, options_.robot_name),
      observed_topic_(participant, options_.robot_name),
      rendered_topic_(participant, options_.robot_name),
      state_reader_(participant, state_topic_),
      wrench_reader_(participant, wrench_topic_),
      target_reader_(participant, target_topic_),
      status_reader_(participant, status_topic_),
      control_reader_(participant, control_topic_),
      estop_reader_(participant, estop_topic_),
      observed_reader_(participant, observed_topic_),
      rendered_reader_(participant, rendered_topic_),
      tf_limit_(options_.tf_rate_hz),
      ee_reference_limit_(options_.tf_rate_hz),
      operator_force_limit_(options_.wrench_rate_hz) {
  ch_tf_ = hub_.addChannel("/tf", frameTransformsSchema());
  ch_joints_ = hub_.addChannel("/joint_states", jointStateSchema());
  ch_wrench_ = hub_.addChannel("/wrench", wrenchSchema());
  ch_arrow_ = hub_.addChannel("/wrench_arrow", sceneUpdateSchema());
  ch_target_ = hub_.addChannel("/target", targetSchema());
  ch_status_ = hub_.addChannel("/status", statusSchema(), Delivery::kLatched);
  ch_link_ = hub_.addChannel("/link_stats", linkStatsSchema(), Delivery::kLatched);
  ch_control_ = hub_.addChannel("/control", controlSchema(), Delivery::kLatched);
  ch_log_ = hub_.addChannel("/log", logSchema(), Delivery::kEvents);
  ch_description_ =
      hub_.addChannel("/robot_description", robotDescriptionSchema(), Delivery::kLatched);
  ch_ee_reference_ = hub_.addChannel("/ee_reference", eeReferenceSchema());
  ch_operator_force_ = hub_.addChannel("/operator_force", operatorForceSchema());
  ch_operator_arrow_ = hub_.addChannel("/operator_force_arrow", sceneUpdateSchema());
  hub_.publish(ch_description_, wallClockNs(),
               json{{"data", readFile(robot_.profile().urdf_path)}}.dump());
  if (ft_frame_ < 0) {
    spdlog::info("tether_bridge: {}: no F/T sensor in the robot's profile: no wrench arrow",
                 robot_.profile().urdf_path);
  }
}

bool RobotView::refused(const std::string& problem, bool& said, const char* what) {
  if (problem.empty()) return false;
  if (!said) {
    spdlog::error("tether_bridge: {} is malformed ({}): not shown", what, problem);
    said = true;
  }
  ++counts_.malformed;
  return true;
}

void RobotView::poll(std::uint64_t wall_ns) {
  counts_.states +=
      state_reader_.takeEach([&](const tether_RobotState& s, const auto&) { onState(s); });
  // A malformed sample is not shown (its NaN would be JSON's null where the schema has a number),
  // said once per stream.
  counts_.wrenches += wrench_reader_.takeEach([&](const tether_WrenchFeedback& w, const auto&) {
    if (refused(problem(checkContent(w, WrenchLimits{})), warned_wrench_content_,
                "a wrench from the robot")) {
      return;
    }
    wrench_ = w;
    have_wrench_ = new_wrench_ = true;
  });
  counts_.targets += target_reader_.takeEach([&](const tether_TeleopTarget& t, const auto&) {
    if (refused(problem(check(t, TargetLimits{})), warned_target_content_,
                "a target from the operator")) {
      return;
    }
    target_ = t;
    have_target_ = new_target_ = true;
  });
  counts_.statuses += status_reader_.takeEach(
      [&](const tether_RobotStatus& s, const auto&) { onStatus(s, wall_ns); });
  counts_.grants += control_reader_.takeEach(
      [&](const tether_ControlGrant& g, const auto&) { onGrant(g, wall_ns); });
  counts_.estops += estop_reader_.takeEach(
      [&](const tether_EmergencyStop& e, const auto&) { onEstop(e, wall_ns); });
  counts_.observations += observed_reader_.takeEach(
      [&](const tether_RobotObservation& o, const auto&) { onObservation(o, wall_ns); });
  counts_.rendered += rendered_reader_.takeEach(
      [&](const tether_OperatorRendered& r, const auto&) { onRendered(r); });
  const PoseSource source = selectSource(wall_ns);
  if (source != source_) {
    const std::string why =
        source == PoseSource::kObserved
            ? "the robot server's estimate (" + observed_topic_.name() + ")"
            : "the driver's state (" + state_topic_.name() + ")" +
                  (have_observation_
                       ? fmt::format(": no estimate for {:.1f} s", options_.observed_timeout_s)
                       : std::string(": no estimate from the robot server"));
    spdlog::info("tether_bridge: /tf and /joint_states from {}", why);
    log(wall_ns, kLogInfo, "/tf and /joint_states from " + why);
    source_ = source;
    ++counts_.source_changes;
  }
  const bool new_pose = (source_ == PoseSource::kObserved && new_observation_) ||
                        (source_ == PoseSource::kState && new_state_);
  if (new_pose && tf_limit_.due(wall_ns)) publishTf(wall_ns, source_);
  if (new_ee_reference_ && ee_reference_limit_.due(wall_ns)) publishEeReference(wall_ns);
  if (new_rendered_ && operator_force_limit_.due(wall_ns)) publishOperatorForce(wall_ns);
  if (new_wrench_ && wall_ns >= next_wrench_) publishWrench(wall_ns);
  if (new_target_ && wall_ns >= next_target_) publishTarget(wall_ns);
}

void RobotView::onState(const tether_RobotState& s) {
  const int nj = static_cast<int>(model_.joint_names.size());
  if (static_cast<int>(s.num_joints) != nj) {
    if (!warned_joints_) {
      spdlog::error("tether_bridge: the robot reports {} joints, {} has {}: no /tf", s.num_joints,
                    robot_.profile().urdf_path, nj);
      warned_joints_ = true;
    }
    return;
  }
  if (refused(problem(decode(s, RobotStateLimits{}, state_)), warned_content_,
              "the robot's state")) {
    return;
  }
  have_state_ = new_state_ = true;
}

void RobotView::onObservation(const tether_RobotObservation& o, std::uint64_t wall_ns) {
  // Before the server's first state, and while its state is silent, it estimates nothing.
  if (!o.have_state || wireEnum(o.mode) == tether_SERVER_MODE_NO_STATE) return;
  const int nj = static_cast<int>(model_.joint_names.size());
  if (static_cast<int>(o.num_joints) != nj) {
    if (!warned_observed_joints_) {
      spdlog::error(
          "tether_bridge: the robot server's estimate has {} joints, {} has {}: not shown",
          o.num_joints, robot_.profile().urdf_path, nj);
      warned_observed_joints_ = true;
    }
    return;
  }
  if (refused(problem(decodeState(o, RobotStateLimits{}, observed_state_)),
              warned_observed_content_, "the robot server's estimate")) {
    return;
  }
  observation_ = o;
  last_observation_ns_ = wall_ns;
  have_observation_ = new_observation_ = new_ee_reference_ = true;
}

void RobotView::onRendered(const tether_OperatorRendered& r) {
  if (refused(problem(check(r)), warned_rendered_content_, "the operator's rendered force")) return;
  rendered_ = r;
  have_rendered_ = new_rendered_ = true;
}

PoseSource RobotView::selectSource(std::uint64_t wall_ns) const {
  const bool fresh =
      have_observation_ && wall_ns - last_observation_ns_ <=
                               static_cast<std::uint64_t>(options_.observed_timeout_s * 1e9);
  if (fresh) return PoseSource::kObserved;
  if (have_state_) return PoseSource::kState;
  return have_observation_ ? PoseSource::kObserved : PoseSource::kNone;
}

void RobotView::publishTf(std::uint64_t wall_ns, PoseSource source) {
  const bool observed = source == PoseSource::kObserved;
  (observed ? new_observation_ : new_state_) = false;
  const RobotStateSample& pose = observed ? observed_state_ : state_;
  const int nb = model_.num_base_dofs;
  // The base's yaw as measured, in (-pi, pi]: the view shows poses, it integrates nothing.
  modelConfiguration(pose, nb, q_);
  forwardKinematics(model_, data_, q_);
  updateFramePlacements(model_, data_);

  json transforms = json::array();
  for (int k = 0; k < model_.numFrames(); ++k) {
    const Transform& T = data_.frame_placement[k];
    transforms.push_back(
        frame(wall_ns, model_.frames[k].name, T.translation, Eigen::Quaterniond(T.rotation)));
  }
  if (have_target_) {
    const Eigen::Vector3d x_d(target_.x_d[0], target_.x_d[1], target_.x_d[2]);
    transforms.push_back(frame(wall_ns, "x_d", x_d, Eigen::Quaterniond::Identity()));
    if (have_wrench_) {
      const Eigen::Vector3d drift(wrench_.target_drift[0], wrench_.target_drift[1],
                                  wrench_.target_drift[2]);
      transforms.push_back(
          frame(wall_ns, "x_d_applied", x_d - drift, Eigen::Quaterniond::Identity()));
    }
  }
  if (have_observation_) {
    const Eigen::Vector3d ref(observation_.ee_reference_world[0],
                              observation_.ee_reference_world[1],
                              observation_.ee_reference_world[2]);
    transforms.push_back(frame(wall_ns, "ee_reference", ref, Eigen::Quaterniond::Identity()));
  }
  hub_.publish(ch_tf_, wall_ns, json{{"transforms", std::move(transforms)}}.dump());
  ++counts_.tf_published;
  ++(observed ? counts_.tf_from_observed : counts_.tf_from_state);
  have_pose_ = true;

  // The estimate has no torques: its effort is empty.
  const int nj = model_.nq - nb;
  json joints = {{"seq", pose.seq},
                 {"stamp_ns", pose.stamp_ns},
                 {"source", poseSourceName(source)},
                 {"name", model_.joint_names},
                 {"position", std::vector<double>(pose.q.data(), pose.q.data() + nj)},
                 {"velocity", std::vector<double>(pose.dq.data(), pose.dq.data() + nj)},
                 {"effort", observed ? std::vector<double>()
                                     : std::vector<double>(pose.tau.data(), pose.tau.data() + nj)},
                 {"q", std::vector<double>(q_.data(), q_.data() + q_.size())},
                 {"base_position", vec3(pose.base_position)},
                 {"base_orientation",
                  {{"w", pose.base_orientation.w()},
                   {"x", pose.base_orientation.x()},
                   {"y", pose.base_orientation.y()},
                   {"z", pose.base_orientation.z()}}}};
  hub_.publish(ch_joints_, wall_ns, joints.dump());
}

void RobotView::publishWrench(std::uint64_t wall_ns) {
  new_wrench_ = false;
  next_wrench_ = wall_ns + periodNs(options_.wrench_rate_hz);
  const tether_WrenchFeedback& w = wrench_;
  hub_.publish(ch_wrench_, wall_ns,
               json{{"seq", w.seq},
                    {"stamp_ns", w.stamp_ns},
                    {"force", vec3(w.force_world)},
                    {"torque", vec3(w.torque_world)},
                    {"applied_target_seq", w.applied_target_seq},
                    {"target_drift", vec3(w.target_drift)}}
                   .dump());
  ++counts_.wrench_published;
  publishArrow(ch_arrow_, wall_ns, "wrench", w.force_world, 1.0, 0.3, 0.1);
}

void RobotView::publishEeReference(std::uint64_t wall_ns) {
  new_ee_reference_ = false;
  const tether_RobotObservation& o = observation_;
  const double error[3] = {o.ee_reference_world[0] - o.ee_position_world[0],
                           o.ee_reference_world[1] - o.ee_position_world[1],
                           o.ee_reference_world[2] - o.ee_position_world[2]};
  hub_.publish(ch_ee_reference_, wall_ns,
               json{{"seq", o.seq},
                    {"stamp_ns", o.stamp_ns},
                    {"mode", observedModeName(o.mode)},
                    {"ee_reference", vec3(o.ee_reference_world)},
                    {"ee_position", vec3(o.ee_position_world)},
                    {"error", vec3(error)},
                    {"x_d", vec3(o.x_d)},
                    {"v_d", vec3(o.v_d)}}
                   .dump());
  ++counts_.ee_reference_published;
}

void RobotView::publishOperatorForce(std::uint64_t wall_ns) {
  new_rendered_ = false;
  const tether_OperatorRendered& r = rendered_;
  hub_.publish(ch_operator_force_, wall_ns,
               json{{"seq", r.seq},
                    {"stamp_ns", r.stamp_ns},
                    {"force", vec3(r.force_world)},
                    {"measured_force", vec3(r.measured_force_world)},
                    {"wrench_seq", r.wrench_seq},
                    {"passivity_cut", vec3(r.passivity_cut_world)},
                    {"torque", vec3(r.torque_world)},
                    {"measured_torque", vec3(r.measured_torque_world)},
                    {"passivity_torque_cut", vec3(r.passivity_torque_cut_world)},
                    {"clutch_engaged", r.clutch_engaged},
                    {"deadman_held", r.deadman_held}}
                   .dump());
  ++counts_.operator_force_published;
  publishArrow(ch_operator_arrow_, wall_ns, "operator_force", r.force_world, 0.2, 0.5, 1.0);
}

void RobotView::publishArrow(ChannelId channel, std::uint64_t wall_ns, const char* id,
                             const double* force, double r, double g, double b) {
  if (ft_frame_ < 0 || !have_pose_) return;
  // The arrow: from the F/T frame along the force, 1 cm per newton (x is the arrow's axis).
  const Eigen::Vector3d f(force[0], force[1], force[2]);
  const double length = std::min(0.01 * f.norm(), 1.0);
  const Eigen::Quaterniond along =
      f.norm() > 1e-9 ? Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitX(), f)
                      : Eigen::Quaterniond::Identity();
  const json arrow = {{"pose",
                       {{"position", vec3(data_.frame_placement[ft_frame_].translation)},
                        {"orientation", quat(along)}}},
                      {"shaft_length", length * 0.8},
                      {"shaft_diameter", 0.01},
                      {"head_length", length * 0.2},
                      {"head_diameter", 0.025},
                      {"color", {{"r", r}, {"g", g}, {"b", b}, {"a", 1.0}}}};
  const json entity = {
      {"timestamp", stamp(wall_ns)},    {"frame_id", "world"},    {"id", id},
      {"lifetime", stamp(0)},           {"frame_locked", false},  {"metadata", json::array()},
      {"arrows", json::array({arrow})}, {"cubes", json::array()}, {"spheres", json::array()},
      {"cylinders", json::array()},     {"lines", json::array()}, {"triangles", json::array()},
      {"texts", json::array()},         {"models", json::array()}};
  hub_.publish(channel, wall_ns,
               json{{"deletions", json::array()}, {"entities", json::array({entity})}}.dump());
}

void RobotView::publishTarget(std::uint64_t wall_ns) {
  new_target_ = false;
  next_target_ = wall_ns + periodNs(options_.target_rate_hz);
  hub_.publish(
      ch_target_, wall_ns,
      json{{"seq", target_.seq},
           {"stamp_ns", target_.stamp_ns},
           {"clutch_engaged", target_.clutch_engaged},
           {"x_d", vec3(target_.x_d)},
           {"v_d", vec3(target_.v_d)},
           {"walk_enabled", target_.walk_enabled},
           {"base_velocity_robot",
            {{"x", target_.base_velocity_robot[0]}, {"y", target_.base_velocity_robot[1]}}},
           {"base_yaw_rate", target_.base_yaw_rate}}
          .dump());
}

void RobotView::onStatus(const tether_RobotStatus& s, std::uint64_t wall_ns) {
  if (refused(problem(checkContent(s, StatusLimits{})), warned_status_content_,
              "a status from the robot")) {
    return;
  }
  const std::string message = text(s.message, sizeof(s.message));
  const std::string holder = text(s.control_holder, sizeof(s.control_holder));
  const tether_RejectCounters& r = s.target_rejects;
  hub_.publish(ch_status_, wall_ns,
               json{{"seq", s.seq},
                    {"stamp_ns", s.stamp_ns},
                    {"mode", modeName(s.mode)},
                    {"controller_mode", controllerName(s.controller_mode)},
                    {"message", message},
                    {"control_holder", holder},
                    {"mpc_rate_hz", s.mpc_rate_hz},
                    {"mpc_solve_time_s", s.mpc_solve_time_s},
                    {"policy_age_s", s.policy_age_s},
                    {"ee_position", vec3(s.ee_pose_world.position)},
                    {"base_position", vec3(s.base_pose_world.position)},
                    {"target_rejects",
                     {{"not_a_number", r.not_a_number},
                      {"infinite", r.infinite},
                      {"out_of_bounds", r.out_of_bounds},
                      {"stale", r.stale},
                      {"future", r.future},
                      {"duplicate", r.duplicate},
                      {"reordered", r.reordered}}}}
                   .dump());
  const tether_LinkStats& l = s.target_link;
  const tether_ClockSyncStats& c = s.operator_clock;
  hub_.publish(ch_link_, wall_ns,
               json{{"stamp_ns", s.stamp_ns},
                    {"target_link",
                     {{"rate_hz", l.rate_hz},
                      {"latency_mean_s", l.latency_mean_s},
                      {"latency_max_s", l.latency_max_s},
                      {"rtt_mean_s", l.rtt_mean_s},
                      {"jitter_s", l.jitter_s},
                      {"received", l.received},
                      {"lost", l.lost},
                      {"reordered", l.reordered},
                      {"duplicates", l.duplicates}}},
                    {"operator_clock",
                     {{"synchronized", c.synchronized},
                      {"offset_s", c.offset_s},
                      {"uncertainty_s", c.uncertainty_s},
                      {"drift_ppm", c.drift_ppm},
                      {"rtt_s", c.rtt_s},
                      {"resets", c.resets}}}}
                   .dump());
  // The log: a line per change of mode or of the reason (hold, damping, e-stop, fault).
  if (static_cast<int>(s.mode) != last_mode_ || message != last_message_) {
    const int level = s.mode == tether_ROBOT_MODE_RUNNING ? kLogInfo
                      : s.mode == tether_ROBOT_MODE_HOLD  ? kLogWarning
                                                          : kLogError;
    log(wall_ns, level,
        std::string("robot ") + modeName(s.mode) + (message.empty() ? "" : ": " + message));
    last_mode_ = static_cast<int>(s.mode);
    last_message_ = message;
  }
}

void RobotView::onGrant(const tether_ControlGrant& g, std::uint64_t wall_ns) {
  const std::string holder = text(g.holder, sizeof(g.holder));
  hub_.publish(ch_control_, wall_ns,
               json{{"seq", g.seq},
                    {"stamp_ns", g.stamp_ns},
                    {"held", g.held},
                    {"holder", holder},
                    {"change", changeName(wireEnum(g.change))},
                    {"denied_requests", g.denied_requests},
                    {"rejected_targets", g.rejected_targets}}
                   .dump());
  const std::int32_t change = wireEnum(g.change);
  if (change != last_change_ || holder != last_holder_) {
    log(wall_ns, change == tether_CONTROL_CHANGE_LINK_LOST ? kLogWarning : kLogInfo,
        std::string("control ") + changeName(change) +
            (holder.empty() ? ": nobody holds control" : ": held by '" + holder + "'"));
    last_change_ = change;
    last_holder_ = holder;
  }
  last_grant_seq_ = g.seq;
}

void RobotView::onEstop(const tether_EmergencyStop& e, std::uint64_t wall_ns) {
  const std::string source = text(e.source, sizeof(e.source));
  log(wall_ns, e.engaged ? kLogError : kLogInfo,
      std::string("e-stop ") + (e.engaged ? "engaged" : "released") + " by '" + source + "'");
}

void RobotView::log(std::uint64_t wall_ns, int level, const std::string& message) {
  hub_.publish(ch_log_, wall_ns,
               json{{"timestamp", stamp(wall_ns)},
                    {"level", level},
                    {"message", message},
                    {"name", options_.robot_name},
                    {"file", ""},
                    {"line", 0}}
                   .dump());
  ++counts_.log_published;
}

}  // namespace tether::bridge

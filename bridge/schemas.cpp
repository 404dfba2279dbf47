#include "bridge/schemas.hpp"

#include <nlohmann/json.hpp>

namespace tether::bridge {
namespace {

using nlohmann::json;

// A double that is not finite (policy_age_s before the first policy) is null in the message; the
// schema says number, one type per field as in Foxglove's own schemas.
json number() {
  return {{"type", "number"}};
}
json integer() {
  return {{"type", "integer"}};
}
json boolean() {
  return {{"type", "boolean"}};
}
json string() {
  return {{"type", "string"}};
}
json arrayOf(json items) {
  return {{"type", "array"}, {"items", std::move(items)}};
}
json object(json properties) {
  json required = json::array();
  for (const auto& [key, value] : properties.items()) required.push_back(key);
  return {{"type", "object"}, {"properties", std::move(properties)}, {"required", required}};
}
json time() {
  return object({{"sec", integer()}, {"nsec", integer()}});
}
json vector2() {
  return object({{"x", number()}, {"y", number()}});
}
json vector3() {
  return object({{"x", number()}, {"y", number()}, {"z", number()}});
}
json quaternion() {
  return object({{"x", number()}, {"y", number()}, {"z", number()}, {"w", number()}});
}
json pose() {
  return object({{"position", vector3()}, {"orientation", quaternion()}});
}
json color() {
  return object({{"r", number()}, {"g", number()}, {"b", number()}, {"a", number()}});
}
json frameTransform() {
  return object({{"timestamp", time()},
                 {"parent_frame_id", string()},
                 {"child_frame_id", string()},
                 {"translation", vector3()},
                 {"rotation", quaternion()}});
}
json linkStats() {
  return object({{"rate_hz", number()},
                 {"latency_mean_s", number()},
                 {"latency_max_s", number()},
                 {"rtt_mean_s", number()},
                 {"jitter_s", number()},
                 {"received", integer()},
                 {"lost", integer()},
                 {"reordered", integer()},
                 {"duplicates", integer()}});
}

ChannelSchema make(std::string name, std::string title, json properties) {
  json schema = object(std::move(properties));
  schema["title"] = std::move(title);
  schema["$schema"] = "http://json-schema.org/draft-07/schema#";
  return {std::move(name), schema.dump()};
}

}  // namespace

ChannelSchema frameTransformsSchema() {
  return make("foxglove.FrameTransforms", "foxglove.FrameTransforms",
              {{"transforms", arrayOf(frameTransform())}});
}

ChannelSchema logSchema() {
  json level = {{"type", "integer"},
                {"description", "0 UNKNOWN, 1 DEBUG, 2 INFO, 3 WARNING, 4 ERROR, 5 FATAL"},
                {"enum", {0, 1, 2, 3, 4, 5}}};
  return make("foxglove.Log", "foxglove.Log",
              {{"timestamp", time()},
               {"level", level},
               {"message", string()},
               {"name", string()},
               {"file", string()},
               {"line", integer()}});
}

ChannelSchema sceneUpdateSchema() {
  json arrow = object({{"pose", pose()},
                       {"shaft_length", number()},
                       {"shaft_diameter", number()},
                       {"head_length", number()},
                       {"head_diameter", number()},
                       {"color", color()}});
  json entity = object({{"timestamp", time()},
                        {"frame_id", string()},
                        {"id", string()},
                        {"lifetime", time()},
                        {"frame_locked", boolean()},
                        {"metadata", arrayOf(object({{"key", string()}, {"value", string()}}))},
                        {"arrows", arrayOf(arrow)},
                        {"cubes", arrayOf(object({}))},
                        {"spheres", arrayOf(object({}))},
                        {"cylinders", arrayOf(object({}))},
                        {"lines", arrayOf(object({}))},
                        {"triangles", arrayOf(object({}))},
                        {"texts", arrayOf(object({}))},
                        {"models", arrayOf(object({}))}});
  return make("foxglove.SceneUpdate", "foxglove.SceneUpdate",
              {{"deletions", arrayOf(object({}))}, {"entities", arrayOf(entity)}});
}

ChannelSchema robotDescriptionSchema() {
  return make("std_msgs/String", "the robot's URDF", {{"data", string()}});
}

ChannelSchema jointStateSchema() {
  return make("tether.JointState",
              "the robot's joints: the robot server's estimate (RobotObservation; source "
              "'observed', no effort) or the driver's measured state (RobotState; 'state')",
              {{"seq", integer()},
               {"stamp_ns", integer()},
               {"source", string()},
               {"name", arrayOf(string())},
               {"position", arrayOf(number())},
               {"velocity", arrayOf(number())},
               {"effort", arrayOf(number())},
               {"q", arrayOf(number())},
               {"base_position", vector3()},
               {"base_orientation", quaternion()}});
}

ChannelSchema wrenchSchema() {
  return make("tether.WrenchFeedback", "the F/T wrench in F_w the robot streams back",
              {{"seq", integer()},
               {"stamp_ns", integer()},
               {"force", vector3()},
               {"torque", vector3()},
               {"applied_target_seq", integer()},
               {"target_drift", vector3()}});
}

ChannelSchema targetSchema() {
  return make("tether.TeleopTarget", "the operator's target x_d, v_d in F_w",
              {{"seq", integer()},
               {"stamp_ns", integer()},
               {"clutch_engaged", boolean()},
               {"x_d", vector3()},
               {"v_d", vector3()},
               {"walk_enabled", boolean()},
               {"base_velocity_robot", vector2()},
               {"base_yaw_rate", number()}});
}

ChannelSchema statusSchema() {
  json rejects = object({{"not_a_number", integer()},
                         {"infinite", integer()},
                         {"out_of_bounds", integer()},
                         {"stale", integer()},
                         {"future", integer()},
                         {"duplicate", integer()},
                         {"reordered", integer()}});
  return make("tether.RobotStatus", "the robot server's status",
              {{"seq", integer()},
               {"stamp_ns", integer()},
               {"mode", string()},
               {"controller_mode", string()},
               {"message", string()},
               {"control_holder", string()},
               {"mpc_rate_hz", number()},
               {"mpc_solve_time_s", number()},
               {"policy_age_s", number()},
               {"ee_position", vector3()},
               {"base_position", vector3()},
               {"target_rejects", rejects}});
}

ChannelSchema linkStatsSchema() {
  json clock = object({{"synchronized", boolean()},
                       {"offset_s", number()},
                       {"uncertainty_s", number()},
                       {"drift_ppm", number()},
                       {"rtt_s", number()},
                       {"resets", integer()}});
  return make("tether.LinkStats", "the operator -> robot target link, as the robot measures it",
              {{"stamp_ns", integer()}, {"target_link", linkStats()}, {"operator_clock", clock}});
}

ChannelSchema controlSchema() {
  return make("tether.ControlGrant", "who holds control of the robot",
              {{"seq", integer()},
               {"stamp_ns", integer()},
               {"held", boolean()},
               {"holder", string()},
               {"change", string()},
               {"denied_requests", integer()},
               {"rejected_targets", integer()}});
}

ChannelSchema eeReferenceSchema() {
  return make("tether.EeReference",
              "the robot server's end-effector reference for its WBC and the estimate, in F_w",
              {{"seq", integer()},
               {"stamp_ns", integer()},
               {"mode", string()},
               {"ee_reference", vector3()},
               {"ee_position", vector3()},
               {"error", vector3()},
               {"x_d", vector3()},
               {"v_d", vector3()}});
}

ChannelSchema operatorForceSchema() {
  return make("tether.OperatorForce",
              "the force and the torque about the tool point the operator's device renders, in "
              "F_w, robot newtons and newton metres",
              {{"seq", integer()},
               {"stamp_ns", integer()},
               {"force", vector3()},
               {"measured_force", vector3()},
               {"wrench_seq", integer()},
               {"passivity_cut", vector3()},
               {"torque", vector3()},
               {"measured_torque", vector3()},
               {"passivity_torque_cut", vector3()},
               {"clutch_engaged", boolean()},
               {"deadman_held", boolean()}});
}

}  // namespace tether::bridge

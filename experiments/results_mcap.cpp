#include "experiments/results_mcap.hpp"

#include <fmt/format.h>

#include <cmath>

#include "bridge/mcap/mcap_writer.hpp"

namespace tether {
namespace {

constexpr const char* kFreeMotionSchema =
    R"({"title":"tether.FreeMotionSample","type":"object","properties":{"t":{"type":"number"},)"
    R"("x_cmd":{"type":"array","items":{"type":"number"}},"ee":{"type":"array","items":{"type":"number"}},)"
    R"("force":{"type":"array","items":{"type":"number"}},"drift":{"type":"number"},"error":{"type":"number"}}})";
constexpr const char* kContactSchema =
    R"({"title":"tether.ContactSample","type":"object","properties":{"trial":{"type":"integer"},)"
    R"("seed":{"type":"integer"},"t_since_contact":{"type":"number"},"force_n":{"type":"number"},)"
    R"("rendered_n":{"type":"number"},"drift_m":{"type":"number"}}})";
constexpr const char* kConstraintSchema =
    R"({"title":"tether.ConstraintSample","type":"object","properties":{"t":{"type":"number"},)"
    R"("x_cmd":{"type":"array","items":{"type":"number"}},"ee":{"type":"array","items":{"type":"number"}},)"
    R"("cage_distance":{"type":"number"}}})";
constexpr const char* kFrameTransformsSchema =
    R"({"title":"foxglove.FrameTransforms","type":"object","properties":{"transforms":{"type":"array",)"
    R"("items":{"type":"object","properties":{"timestamp":{"type":"object","properties":{"sec":)"
    R"({"type":"integer"},"nsec":{"type":"integer"}}},"parent_frame_id":{"type":"string"},)"
    R"("child_frame_id":{"type":"string"},"translation":{"type":"object","properties":{"x":)"
    R"({"type":"number"},"y":{"type":"number"},"z":{"type":"number"}}},"rotation":{"type":"object",)"
    R"("properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"},"w":)"
    R"({"type":"number"}}}}}}}})";

std::uint64_t ns(double t) {
  return t > 0.0 ? static_cast<std::uint64_t>(std::llround(t * 1e9)) : 0;
}
/// JSON has no NaN or infinity: null.
std::string num(double x) {
  return std::isfinite(x) ? fmt::format("{}", x) : "null";
}
std::string vec(const Eigen::Vector3d& v) {
  return fmt::format("[{},{},{}]", num(v.x()), num(v.y()), num(v.z()));
}
std::string frame(std::uint64_t time, const std::string& child, const Eigen::Vector3d& p) {
  return fmt::format(
      R"({{"timestamp":{{"sec":{},"nsec":{}}},"parent_frame_id":"world","child_frame_id":"{}",)"
      R"("translation":{{"x":{},"y":{},"z":{}}},"rotation":{{"x":0,"y":0,"z":0,"w":1}}}})",
      time / 1'000'000'000u, time % 1'000'000'000u, child, num(p.x()), num(p.y()), num(p.z()));
}

}  // namespace

std::map<std::string, std::uint64_t> writeResultsMcap(const ExperimentResults& r,
                                                      const std::string& path) {
  mcap::McapOptions options;
  options.compression = mcap::McapCompression::kZstd;
  mcap::McapWriter writer(path, options);
  std::map<std::string, std::uint64_t> counts;
  const std::uint16_t free_schema =
      writer.addSchema("tether.FreeMotionSample", "jsonschema", kFreeMotionSchema);
  const std::uint16_t contact_schema =
      writer.addSchema("tether.ContactSample", "jsonschema", kContactSchema);
  const std::uint16_t constraint_schema =
      writer.addSchema("tether.ConstraintSample", "jsonschema", kConstraintSchema);
  const std::uint16_t tf_schema =
      writer.addSchema("foxglove.FrameTransforms", "jsonschema", kFrameTransformsSchema);
  const std::uint16_t tf = writer.addChannel(tf_schema, "/tf", "json");
  auto put = [&](std::uint16_t channel, const std::string& topic, std::uint64_t time,
                 const std::string& text) {
    writer.write(channel, time, time, text);
    ++counts[topic];
  };
  for (const FreeMotionResult& f : r.free_motion) {
    const std::string name = controllerModeName(f.mode);
    const std::string topic = "/free_motion/" + name;
    const std::uint16_t channel = writer.addChannel(free_schema, topic, "json");
    for (std::size_t i = 0; i < f.t.size(); ++i) {
      const std::uint64_t time = ns(f.t[i]);
      put(channel, topic, time,
          fmt::format(R"({{"t":{},"x_cmd":{},"ee":{},"force":{},"drift":{},"error":{}}})",
                      num(f.t[i]), vec(f.x_cmd[i]), vec(f.ee[i]), vec(f.force[i]), num(f.drift[i]),
                      num(f.errors[i])));
      put(tf, "/tf", time,
          fmt::format(R"({{"transforms":[{},{}]}})",
                      frame(time, "free_motion/" + name + "/x_cmd", f.x_cmd[i]),
                      frame(time, "free_motion/" + name + "/ee", f.ee[i])));
    }
  }
  for (const ContactResult& c : r.contact) {
    const std::string topic = std::string("/contact/") + controllerModeName(c.mode);
    const std::uint16_t channel = writer.addChannel(contact_schema, topic, "json");
    for (std::size_t k = 0; k < c.trials.size(); ++k) {
      const ContactTrial& t = c.trials[k];
      for (std::size_t i = 0; i < t.t.size(); ++i) {
        put(channel, topic, ns(t.t[i]),
            fmt::format(
                R"({{"trial":{},"seed":{},"t_since_contact":{},"force_n":{},"rendered_n":{},"drift_m":{}}})",
                k, t.seed, num(t.t[i] - t.t_contact), num(t.force_n[i]), num(t.rendered_n[i]),
                num(t.drift_m[i])));
      }
    }
  }
  for (const ConstraintResult& c : r.constraint) {
    const std::string name = controllerModeName(c.mode);
    const std::string topic = "/constraint/" + name;
    const std::uint16_t channel = writer.addChannel(constraint_schema, topic, "json");
    for (std::size_t i = 0; i < c.t.size(); ++i) {
      const std::uint64_t time = ns(c.t[i]);
      put(channel, topic, time,
          fmt::format(R"({{"t":{},"x_cmd":{},"ee":{},"cage_distance":{}}})", num(c.t[i]),
                      vec(c.x_cmd[i]), vec(c.ee[i]), num(c.distance[i])));
      put(tf, "/tf", time,
          fmt::format(R"({{"transforms":[{},{}]}})",
                      frame(time, "constraint/" + name + "/x_cmd", c.x_cmd[i]),
                      frame(time, "constraint/" + name + "/ee", c.ee[i])));
    }
  }
  writer.close();
  return counts;
}

}  // namespace tether

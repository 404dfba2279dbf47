// tether_bridge next to robot_server_sim (the simulator in the server's process: no driver, no
// DDS state) and an operator_station, on domain 218 (WebSocket port 18618), judged by the official
// @foxglove/ws-protocol client (js/bridge_client.js). The bridge shows the robot from the server's
// estimate (tether/sim/observed): /tf equals model_info's frame positions for the observation
// samples this test received on DDS (by seq) to 1e-9 m, with the WBC's end-effector reference as
// a frame and on /ee_reference; /operator_force equals the operator_rendered samples this test
// received (by seq). Both streams keep their rates (at most T * rate + 1 in any T s). Label
// integration, RUN_SERIAL (real time).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "protocol/dds.hpp"
#include "test/bridge/observation_configuration.hpp"
#include "test/bridge/session_util.hpp"
#include "test/protocol/child_process.hpp"
#include "tether_source_paths.hpp"

namespace tether {
namespace {

using nlohmann::json;
using test::capture;
using test::ChildProcess;
using test::readJson;
using test::readText;
using test::shell;

constexpr int kDomain = 218;
constexpr int kPort = 18618;
const std::string kUrdf =
    std::string(TETHER_SOURCE_DIR) + "/deploy/robots/quadruped_manipulator.urdf";

/// The most stamps (sorted) within any window [t, t + window).
std::size_t mostInAnyWindow(std::vector<long long> stamps, long long window) {
  std::sort(stamps.begin(), stamps.end());
  std::size_t best = 0, begin = 0;
  for (std::size_t end = 0; end < stamps.size(); ++end) {
    while (stamps[end] - stamps[begin] >= window) ++begin;
    best = std::max(best, end - begin + 1);
  }
  return best;
}

/// What the robot server and the operator station published, as this test's readers got it.
struct Published {
  std::mutex mutex;
  std::map<std::uint64_t, tether_RobotObservation> observed;
  std::map<std::uint64_t, tether_OperatorRendered> rendered;
};

TEST(BridgeObservedSession, TheRobotIsShownFromTheServersEstimateWithoutADriver) {
  const std::string dir = std::string(TETHER_SOURCE_DIR) + "/build/test-output-bridge-observed";
  std::filesystem::create_directories(dir);
  const std::string js = std::string(TETHER_SOURCE_DIR) + "/test/bridge/js/";
  const std::string url = "ws://127.0.0.1:" + std::to_string(kPort);
  const std::string domain = std::to_string(kDomain);

  Participant participant(kDomain);
  Topic<tether_RobotObservation> observed_topic(participant, "sim");
  Topic<tether_OperatorRendered> rendered_topic(participant, "sim");
  Topic<tether_RobotState> state_topic(participant, "sim");
  Reader<tether_RobotObservation> observed_reader(participant, observed_topic);
  Reader<tether_OperatorRendered> rendered_reader(participant, rendered_topic);
  Reader<tether_RobotState> state_reader(participant, state_topic);
  Published published;
  std::size_t states = 0;
  ReceiveThread receive(participant);
  receive.add(observed_reader, [&](const tether_RobotObservation& o, const dds_sample_info_t&) {
    std::lock_guard<std::mutex> lock(published.mutex);
    published.observed[o.seq] = o;
  });
  receive.add(rendered_reader, [&](const tether_OperatorRendered& r, const dds_sample_info_t&) {
    std::lock_guard<std::mutex> lock(published.mutex);
    published.rendered[r.seq] = r;
  });
  receive.add(state_reader, [&](const tether_RobotState&, const dds_sample_info_t&) {
    std::lock_guard<std::mutex> lock(published.mutex);
    ++states;
  });
  receive.start();

  ChildProcess server(
      {"/bin/sh", "-c",
       shell(std::string(TETHER_ROBOT_SERVER_SIM_EXE) + " --domain " + domain + " --duration 16",
             dir + "/robot_server_sim.out", dir + "/robot_server_sim.log")});
  ChildProcess bridge(
      {"/bin/sh", "-c",
       shell(std::string(TETHER_BRIDGE_EXE) + " --domain " + domain + " --port " +
                 std::to_string(kPort) + " --urdf " + kUrdf + " --duration 15 --json",
             dir + "/bridge.json", dir + "/bridge.log")});
  std::this_thread::sleep_for(std::chrono::seconds(3));
  ASSERT_TRUE(bridge.running()) << readText(dir + "/bridge.log");
  ASSERT_TRUE(server.running()) << readText(dir + "/robot_server_sim.log");
  ChildProcess watch({"node", js + "bridge_client.js", "--url", url, "--out", dir + "/watch.json",
                      "--seconds", "10", "--mode", "watch"},
                     true, dir + "/watch.log");
  std::this_thread::sleep_for(std::chrono::seconds(1));
  ChildProcess op({"/bin/sh", "-c",
                   shell(std::string(TETHER_OPERATOR_STATION_EXE) + " --link dds --domain " +
                             domain + " --device sim --motion circle --duration 8",
                         dir + "/operator.out", dir + "/operator.log")});
  EXPECT_EQ(watch.wait(30.0), 0) << readText(dir + "/watch.log");
  EXPECT_EQ(op.wait(30.0), 0) << readText(dir + "/operator.log");
  EXPECT_EQ(bridge.wait(30.0), 0) << readText(dir + "/bridge.log");
  EXPECT_EQ(server.wait(30.0), 0) << readText(dir + "/robot_server_sim.log");
  receive.stop();

  const json counts = readJson(dir + "/bridge.json");
  const json w = readJson(dir + "/watch.json");
  ASSERT_TRUE(w.is_object() && counts.is_object());
  std::printf("bridge: %s\n", counts.dump().c_str());
  std::printf("robot_server_sim: %s",
              capture("grep observed " + dir + "/robot_server_sim.out").c_str());
  std::printf("operator_station: %s", capture("grep rendered " + dir + "/operator.out").c_str());

  // The client was served by this bridge (not another one on the port).
  ASSERT_GT(counts["frames_sent"].get<double>(), 0.0)
      << "the watching client got its frames elsewhere";
  // No driver on DDS: the robot is on the screen only through the server's estimate.
  EXPECT_EQ(states, 0u);
  EXPECT_EQ(counts["dds"]["states"], 0);
  EXPECT_EQ(counts["tf_source"]["last"], "observed");
  EXPECT_EQ(counts["tf_source"]["state"], 0);
  EXPECT_GT(counts["tf_source"]["observed"].get<int>(), 300);
  EXPECT_NE(readText(dir + "/bridge.log")
                .find("/tf and /joint_states from the robot server's "
                      "estimate (tether/sim/observed)"),
            std::string::npos)
      << readText(dir + "/bridge.log");
  for (const char* topic : {"/tf", "/joint_states", "/ee_reference", "/operator_force",
                            "/operator_force_arrow", "/wrench_arrow"}) {
    ASSERT_TRUE(w["topics"].contains(topic)) << topic << " got no message";
    EXPECT_EQ(w["topics"][topic]["schema_ok"], true) << topic << ": " << w["topics"][topic];
  }
  EXPECT_EQ(w["channels"]["/operator_force_arrow"]["schemaName"], "foxglove.SceneUpdate");
  auto rate = [&](const char* topic) {
    const json& t = w["topics"][topic];
    return (t["count"].get<double>() - 1.0) /
           (t["last_s"].get<double>() - t["first_s"].get<double>());
  };
  std::printf("rates [Hz]: /tf %.1f, /ee_reference %.1f, /operator_force %.1f\n", rate("/tf"),
              rate("/ee_reference"), rate("/operator_force"));
  EXPECT_GT(rate("/tf"), 40.0);  // the estimate at 50 Hz, /tf at 50 Hz: not halved by jitter
  EXPECT_LT(rate("/tf"), 52.0);
  EXPECT_GT(rate("/operator_force"), 50.0);  // 8 s of the operator's 10 s window at 100 Hz
  EXPECT_LT(rate("/operator_force"), 102.0);

  std::lock_guard<std::mutex> lock(published.mutex);
  // The streams' rates as published: at most T * rate + 1 in any T seconds (the senders' stamps).
  std::vector<long long> observed_stamps, rendered_stamps;
  for (const auto& [seq, o] : published.observed) observed_stamps.push_back(o.stamp_ns);
  for (const auto& [seq, r] : published.rendered) rendered_stamps.push_back(r.stamp_ns);
  const std::size_t observed_per_s = mostInAnyWindow(observed_stamps, 1'000'000'000);
  const std::size_t rendered_per_s = mostInAnyWindow(rendered_stamps, 1'000'000'000);
  std::printf(
      "DDS: %zu observations (at most %zu in a second), %zu rendered forces (at most %zu)\n",
      published.observed.size(), observed_per_s, published.rendered.size(), rendered_per_s);
  EXPECT_LE(observed_per_s, 51u);
  EXPECT_GE(observed_per_s, 45u);
  EXPECT_LE(rendered_per_s, 101u);
  EXPECT_GE(rendered_per_s, 80u);

  // /tf against model_info for the observation of the same seq, every link, to 1e-9 m; the
  // end-effector reference frame is the observation's.
  ASSERT_GE(w["pairs"].size(), 4u);
  std::size_t compared = 0;
  double worst_all = 0.0;
  for (const json& pair : w["pairs"]) {
    EXPECT_EQ(pair["joint_states"]["source"], "observed");
    const auto it = published.observed.find(pair["joint_states"]["seq"].get<std::uint64_t>());
    if (it == published.observed.end()) continue;  // this test's reader missed it
    const tether_RobotObservation& o = it->second;
    const std::string text =
        capture(std::string(TETHER_MODEL_INFO_EXE) + " --urdf " + kUrdf + " --base floating --q " +
                test::commaSeparated(test::configurationOf(o)));
    const json info = json::parse(text, nullptr, false);
    ASSERT_FALSE(info.is_discarded()) << text.substr(0, 400);
    std::map<std::string, json> tf;
    for (const json& t : pair["tf"]["transforms"]) tf[t["child_frame_id"]] = t;
    std::size_t frames = 0;
    double worst = 0.0;
    for (const auto& [name, frame] : info["frames"].items()) {
      ASSERT_TRUE(tf.count(name)) << "/tf has no frame " << name;
      const json& p = tf[name]["translation"];
      const double d[3] = {p["x"].get<double>() - frame["position"][0].get<double>(),
                           p["y"].get<double>() - frame["position"][1].get<double>(),
                           p["z"].get<double>() - frame["position"][2].get<double>()};
      for (const double e : d) worst = std::max(worst, std::abs(e));
      ++frames;
    }
    ASSERT_TRUE(tf.count("ee_reference")) << "/tf has no ee_reference frame";
    const json& ref = tf["ee_reference"]["translation"];
    EXPECT_EQ(ref["x"].get<double>(), o.ee_reference_world[0]);
    EXPECT_EQ(ref["y"].get<double>(), o.ee_reference_world[1]);
    EXPECT_EQ(ref["z"].get<double>(), o.ee_reference_world[2]);
    std::printf("/tf vs model_info of observation %llu: %zu frames, largest difference %.3g m\n",
                static_cast<unsigned long long>(o.seq), frames, worst);
    EXPECT_LT(worst, 1e-9);
    EXPECT_GT(frames, 20u);
    worst_all = std::max(worst_all, worst);
    ++compared;
  }
  EXPECT_GE(compared, 3u);
  std::printf("/tf: %zu pairs compared with the observation's FK, largest difference %.3g m\n",
              compared, worst_all);

  // /ee_reference equals the observation of its seq.
  std::size_t ee_matched = 0;
  for (const json& m : w["ee_reference"]) {
    const auto it = published.observed.find(m["seq"].get<std::uint64_t>());
    if (it == published.observed.end()) continue;
    ++ee_matched;
    const tether_RobotObservation& o = it->second;
    EXPECT_EQ(m["ee_reference"]["x"].get<double>(), o.ee_reference_world[0]);
    EXPECT_EQ(m["ee_reference"]["z"].get<double>(), o.ee_reference_world[2]);
    EXPECT_EQ(m["ee_position"]["y"].get<double>(), o.ee_position_world[1]);
    EXPECT_EQ(m["x_d"]["x"].get<double>(), o.x_d[0]);
  }
  std::printf("/ee_reference: %zu messages, %zu matched by seq\n", w["ee_reference"].size(),
              ee_matched);
  EXPECT_GT(ee_matched, 0.8 * w["ee_reference"].size());

  // /operator_force equals the operator's samples of its seq, field by field.
  std::size_t matched = 0, pushing = 0;
  for (const json& m : w["operator_force"]) {
    const auto it = published.rendered.find(m["seq"].get<std::uint64_t>());
    if (it == published.rendered.end()) continue;
    ++matched;
    const tether_OperatorRendered& r = it->second;
    const char* axes[3] = {"x", "y", "z"};
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(m["force"][axes[i]].get<double>(), r.force_world[i]);
      EXPECT_EQ(m["measured_force"][axes[i]].get<double>(), r.measured_force_world[i]);
      EXPECT_EQ(m["passivity_cut"][axes[i]].get<double>(), r.passivity_cut_world[i]);
      EXPECT_EQ(m["torque"][axes[i]].get<double>(), r.torque_world[i]);
      EXPECT_EQ(m["measured_torque"][axes[i]].get<double>(), r.measured_torque_world[i]);
      EXPECT_EQ(m["passivity_torque_cut"][axes[i]].get<double>(), r.passivity_torque_cut_world[i]);
    }
    // (stamp_ns not compared: a JavaScript number holds 53 bits, a monotonic stamp may need more)
    EXPECT_EQ(m["wrench_seq"].get<std::uint64_t>(), r.wrench_seq);
    EXPECT_EQ(m["clutch_engaged"].get<bool>(), r.clutch_engaged);
    EXPECT_EQ(m["deadman_held"].get<bool>(), r.deadman_held);
    pushing += r.wrench_seq > 0 ? 1 : 0;
  }
  std::printf("/operator_force: %zu messages, %zu matched by seq, %zu rendered from a wrench\n",
              w["operator_force"].size(), matched, pushing);
  EXPECT_GT(w["operator_force"].size(), 400u);
  EXPECT_GT(matched, 0.8 * w["operator_force"].size());
  EXPECT_GT(pushing, 0u);
}

}  // namespace
}  // namespace tether
